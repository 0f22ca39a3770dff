// Determinism across processes: the same command with the same seed, run twice as separate
// processes, writes identical bytes — corpus simulation, codex, .vpt, .acm, say's WAV, CSV,
// TextGrid and .vpt side files, and the movie (compared also frame by frame, decoded).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include "cli_fixture.h"
#include "run_viaface.h"
#include "viaface/base/checksum.h"
#include "viaface/render/movie_writer.h"

namespace fs = std::filesystem;

namespace {

using viaface::testing::Quote;
using viaface::testing::RunViafaceOrThrow;

// Every file under `dir`, relative path → sha256.
std::map<std::string, std::string> Digests(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = viaface::base::Sha256OfFile(e.path());
  return out;
}

// Runs the whole chain into `dir`: corpus, codex, via points, acoustic model, a movie.
void RunChain(const fs::path& dir) {
  fs::create_directories(dir);
  std::ofstream(dir / "script.txt") << viaface::testing::kThreeEnglishSentences;
  RunViafaceOrThrow("corpus simulate --face builtin --script " + Quote(dir / "script.txt") + " --out " + Quote(dir / "corpus") +
                    " --seed 11");
  RunViafaceOrThrow("codex build " + Quote(dir / "corpus") + " -o " + Quote(dir / "en.codex"));
  RunViafaceOrThrow("acoustics train " + Quote(dir / "corpus") + " -o " + Quote(dir / "en.acm"));
  RunViafaceOrThrow("say --face builtin \"Please bring me my blue umbrella.\" --codex " + Quote(dir / "en.codex") +
                    " --size 160x120 --seed 4 --also wav,csv,textgrid,vpt -o " + Quote(dir / "say.mp4"));
  RunViafaceOrThrow("viapoint encode " + Quote(dir / "say.csv") + " -o " + Quote(dir / "say-again.vpt") + " --error 1.0");
}

TEST(DeterminismCliTest, TheSameCommandsInTwoProcessesWriteTheSameBytes) {
  const fs::path root = viaface::testing::ScratchDir("determinism");
  RunChain(root / "one");
  RunChain(root / "two");
  const auto one = Digests(root / "one"), two = Digests(root / "two");
  ASSERT_GT(one.size(), 10u);
  EXPECT_EQ(one.size(), two.size());
  for (const auto& [file, digest] : one) {
    ASSERT_TRUE(two.count(file)) << file;
    EXPECT_EQ(two.at(file), digest) << file << " differs between two processes";
  }
  for (const char* file : {"en.codex", "en.acm", "say.mp4", "say.wav", "say.csv", "say.TextGrid", "say.vpt", "say-again.vpt"}) {
    EXPECT_TRUE(one.count(file)) << file << " was not made";
  }
  // The pictures themselves, decoded.
  const auto info = viaface::render::ProbeMovie(root / "one" / "say.mp4");
  auto frame_digest = [](const fs::path& movie, int f) {
    const auto rgb = viaface::render::DecodeMovieFrame(movie, f).rgb;
    return viaface::base::Sha256Hex(std::string(rgb.begin(), rgb.end()));
  };
  ASSERT_GT(info.video_frames, 30);
  for (int f = 0; f < info.video_frames; f += 7) {
    EXPECT_EQ(frame_digest(root / "one" / "say.mp4", f), frame_digest(root / "two" / "say.mp4", f)) << "frame " << f;
  }
  fs::remove_all(root);
}

}  // namespace
