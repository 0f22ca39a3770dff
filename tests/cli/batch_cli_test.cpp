// End-to-end: `viaface batch` makes every condition of a small plan (streams, sound, SNR, the
// incongruent item's sound), reports every bad row before any work, resumes after being killed
// without redoing what was made, and two shards merged equal one run byte for byte.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "cli_fixture.h"
#include "run_viaface.h"
#include "test_assets.h"
#include "viaface/base/checksum.h"
#include "viaface/corpus/audio.h"
#include "viaface/render/movie_writer.h"
#include "viaface/synth/batch_item.h"

namespace fs = std::filesystem;

namespace {

using viaface::testing::Quote;
using viaface::testing::RunViaface;
using viaface::testing::RunViafaceOrThrow;

// A codex of three simulated sentences (the plans say them) and posed markers.
std::unique_ptr<viaface::testing::CliFixture> NewFixture() {
  return std::make_unique<viaface::testing::CliFixture>("batch-cli", [](const fs::path& folder) {
    viaface::testing::SimulateEnglishScript(folder, viaface::testing::kThreeEnglishSentences, 5);
    RunViafaceOrThrow("codex build " + Quote(folder / "sim-en") + " -o " + Quote(folder / "en.codex"));
    RunViafaceOrThrow("face pose --face builtin --sequence relaxed:0.4,open:0.5,relaxed:0.4 -o " + Quote(folder / "posed.csv"));
  });
}

TEST(MakeFixtures, BatchCliCodex) {
  const auto made = NewFixture();
  EXPECT_TRUE(fs::is_regular_file(made->FixtureDir() / "en.codex"));
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::map<std::string, nlohmann::json> Manifest(const fs::path& path) {
  std::map<std::string, nlohmann::json> out;
  std::istringstream in(ReadText(path));
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) {
      auto j = nlohmann::json::parse(line);
      out[j["id"].get<std::string>()] = j;
    }
  return out;
}

class BatchCliTest : public viaface::testing::CliSuite<NewFixture> {
 protected:
  static fs::path Codex() { return Fixture().FixtureDir() / "en.codex"; }
  static std::string Batch(const fs::path& plan, const fs::path& out, const std::string& more = "") {
    return "batch " + Quote(plan) + " -o " + Quote(out) + " --codex " + Quote(Codex()) + " --preset ultrafast " + more;
  }
  fs::path WritePlan(const std::string& name, const std::string& text) {
    const fs::path path = Dir() / name;
    std::ofstream(path) << text;
    return path;
  }
};

// `batch merge` of a folder of shards gives the single run's manifest, conditions file and
// stimuli, byte for byte.
void ExpectMergedEqual(const fs::path& sharded, const fs::path& whole) {
  const auto merged = RunViaface("batch merge " + Quote(sharded));
  ASSERT_EQ(merged.exit_code, 0) << merged.output;
  EXPECT_EQ(ReadText(sharded / "manifest.jsonl"), ReadText(whole / "manifest.jsonl")) << sharded;
  EXPECT_EQ(ReadText(sharded / "conditions.csv"), ReadText(whole / "conditions.csv")) << sharded;
  for (const char* file : {"a.mp4", "b.mp4", "b.wav", "c.mp4", "d.mp4", "d.wav"}) {
    EXPECT_EQ(ReadText(sharded / file), ReadText(whole / file)) << sharded / file;
  }
}

constexpr const char* kHeader = "id,text,markers,face,size,condition,audio_from,snr_db,noise\n";

TEST_F(BatchCliTest, EveryConditionGivesTheStreamsAndSoundItPromises) {
  const fs::path plan = WritePlan(
      "conditions.csv",
      std::string(kHeader) +
          "canoe,The birch canoe slid on the smooth planks.,,builtin,160x120,av,,,\n"
          "map,A big map of the world hung by the window.,,builtin,160x120,av,,,\n"
          "canoe-noisy,The birch canoe slid on the smooth planks.,,builtin,160x120,av,,-6,white\n"
          "canoe-babble,The birch canoe slid on the smooth planks.,,builtin,160x120,audio,,0,babble\n"
          "canoe-silent,The birch canoe slid on the smooth planks.,,builtin,160x120,video,,,\n"
          "canoe-with-map,The birch canoe slid on the smooth planks.,,builtin,160x120,incongruent,map,,\n"
          "posed,," + (Fixture().FixtureDir() / "posed.csv").string() +
          ",builtin,160x120,video,,,\n");
  const fs::path out = Dir() / "conditions";
  const auto run = RunViaface(Batch(plan, out, "--jobs 2"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto manifest = Manifest(out / "manifest.jsonl");
  ASSERT_EQ(manifest.size(), 7u);
  for (const auto& [id, record] : manifest) {
    EXPECT_EQ(record["status"], "ok") << id;
    for (const auto& file : record["files"]) {
      EXPECT_EQ(viaface::base::Sha256OfFile(out / file["path"].get<std::string>()), file["sha256"]) << id;
    }
  }
  namespace render = viaface::render;
  const auto av = render::ProbeMovie(out / "canoe.mp4");
  EXPECT_TRUE(av.has_video && av.has_audio);
  EXPECT_NEAR(av.audio_duration_s, av.video_duration_s, 1.0 / 60);
  EXPECT_GT(manifest.at("canoe")["link_r"].get<double>(), 0.3) << "the face and its own speech";

  const auto silent = render::ProbeMovie(out / "canoe-silent.mp4");
  EXPECT_TRUE(silent.has_video);
  EXPECT_FALSE(silent.has_audio);
  EXPECT_EQ(silent.video_frames, av.video_frames);
  // The same face as the av item, picture for picture (its video stream copied from the same render).
  EXPECT_EQ(render::DecodeMovieFrame(out / "canoe-silent.mp4", 40).rgb, render::DecodeMovieFrame(out / "canoe.mp4", 40).rgb);
  EXPECT_FALSE(render::ProbeMovie(out / "posed.mp4").has_audio);

  // Audio only: the first frame held throughout.
  {
    const auto first = render::DecodeMovieFrame(out / "canoe-babble.mp4", 0).rgb;
    const auto last = render::DecodeMovieFrame(out / "canoe-babble.mp4", av.video_frames - 1).rgb;
    ASSERT_EQ(first.size(), last.size());
    double sum = 0;
    int worst = 0;
    for (std::size_t i = 0; i < first.size(); ++i) {
      const int d = std::abs(int(first[i]) - int(last[i]));
      sum += d, worst = std::max(worst, d);
    }
    EXPECT_LT(sum / double(first.size()), 0.5) << "the still frame moves (x264 may wobble by a level or two)";
    EXPECT_LE(worst, 8);
  }
  EXPECT_TRUE(render::ProbeMovie(out / "canoe-babble.mp4").has_audio);

  // Speech in noise: the SNR asked for, on the P.56 active level.
  for (const char* id : {"canoe-noisy", "canoe-babble"}) {
    const auto& r = manifest.at(id);
    EXPECT_NEAR(r["snr_db_achieved"].get<double>(), r["snr_db_requested"].get<double>(), 0.2) << id;
  }
  // Incongruent: the map item's speech (same level, clean) under the canoe item's face, trimmed
  // or padded to the canoe's length, and a weaker face–sound link than the congruent item's.
  const auto other = viaface::corpus::ReadAudio(out / "map.wav");
  const auto played = viaface::corpus::ReadAudio(out / "canoe-with-map.wav");
  const auto own = viaface::corpus::ReadAudio(out / "canoe.wav");
  ASSERT_EQ(played.samples.size(), own.samples.size());
  const std::size_t n = std::min(other.samples.size(), played.samples.size());
  for (std::size_t i = 0; i < n; i += 97) ASSERT_EQ(played.samples[i], other.samples[i]) << "sample " << i;
  EXPECT_LT(manifest.at("canoe-with-map")["link_r"].get<double>(), manifest.at("canoe")["link_r"].get<double>());

  // PsychoPy's conditions file: a row per item.
  const std::string conditions = ReadText(out / "conditions.csv");
  EXPECT_EQ(std::count(conditions.begin(), conditions.end(), '\n'), 8);
  EXPECT_NE(conditions.find("canoe-noisy,canoe-noisy.mp4,canoe-noisy.wav,av,-6"), std::string::npos) << conditions;
}

TEST_F(BatchCliTest, EveryBadRowIsReportedWithItsNumberBeforeAnyWork) {
  const fs::path plan = WritePlan("bad.csv",
                                  "id,text,markers,condition,snr_db,colour\n"
                                  "ok,The birch canoe slid on the smooth planks.,,av,,\n"
                                  "noisy,The birch canoe slid on the smooth planks.,,av,loud,\n"
                                  "gone,,missing.csv,video,,\n"
                                  "far,The birch canoe slid on the smooth planks.,,av,90,\n"
                                  "ok,The birch canoe slid on the smooth planks.,,mime,,\n");
  const fs::path out = Dir() / "bad";
  const auto run = RunViaface(Batch(plan, out));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  for (const char* expected : {"row 1: unknown column 'colour'", "row 3: snr_db 'loud' is not a number",
                               "row 4: markers file 'missing.csv' does not exist", "row 5: snr_db 90 is outside",
                               "row 6: condition 'mime'", "row 6: id 'ok' is also row 2"}) {
    EXPECT_NE(run.output.find(expected), std::string::npos) << expected << "\n" << run.output;
  }
  EXPECT_FALSE(fs::exists(out)) << "nothing is made when the plan is bad";
}

// McGurk-style: the face of "Ba." with the speech of "Ga.", placed by their phones; the shift is
// the one the two items' own TextGrids give, and the sound is the partner's, delayed by it.
TEST_F(BatchCliTest, AnIncongruentPairIsAlignedByItsPhones) {
  const fs::path plan = WritePlan("mcgurk.csv",
                                  "id,text,face,size,condition,audio_from,align,also\n"
                                  "ba,Ba.,builtin,160x120,av,,,textgrid\n"
                                  "ga,Ga.,builtin,160x120,av,,,textgrid\n"
                                  "ga-on-ba,Ba.,builtin,160x120,incongruent,ga,phones,\n");
  const fs::path out = Dir() / "mcgurk";
  const auto run = RunViaface(Batch(plan, out));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto manifest = Manifest(out / "manifest.jsonl");
  const double shift = viaface::synth::PhoneAlignmentShift(out / "ba.TextGrid", out / "ga.TextGrid");
  ASSERT_TRUE(manifest.at("ga-on-ba").contains("audio_shift_s")) << manifest.at("ga-on-ba");
  EXPECT_NEAR(manifest.at("ga-on-ba")["audio_shift_s"].get<double>(), shift, 1e-5);
  const auto partner = viaface::corpus::ReadAudio(out / "ga.wav");
  const auto played = viaface::corpus::ReadAudio(out / "ga-on-ba.wav");
  const long offset = std::lround(shift * partner.rate_hz);
  int compared = 0;
  for (long i = std::max(0L, offset); i < long(played.samples.size()) && i - offset < long(partner.samples.size()); i += 31) {
    ASSERT_EQ(played.samples[i], partner.samples[i - offset]) << "sample " << i;
    ++compared;
  }
  EXPECT_GT(compared, 100);
}

// A text item's view and background reach say: the corner of the frame is the plan's colour.
TEST_F(BatchCliTest, ViewAndBackgroundOfATextItemReachTheMovie) {
  const fs::path plan = WritePlan("view.csv",
                                  "id,text,face,size,condition,view,background\n"
                                  "turned,Ba.,builtin,160x120,video,\"30,5\",#204080\n"
                                  "front,Ba.,builtin,160x120,video,,\n");
  const fs::path out = Dir() / "view";
  const auto run = RunViaface(Batch(plan, out));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto turned = viaface::render::DecodeMovieFrame(out / "turned.mp4", 10);
  const auto front = viaface::render::DecodeMovieFrame(out / "front.mp4", 10);
  const auto corner = turned.Pixel(3, 3);
  EXPECT_NEAR(corner[0], 0x20, 6);
  EXPECT_NEAR(corner[1], 0x40, 6);
  EXPECT_NEAR(corner[2], 0x80, 6);
  EXPECT_NEAR(front.Pixel(3, 3)[2], 0x8a, 6) << "the default grey";
  int differ = 0;
  for (int y = 20; y < 100; y += 2)
    for (int x = 40; x < 120; x += 2) differ += std::abs(int(turned.Pixel(x, y)[1]) - int(front.Pixel(x, y)[1])) > 20;
  EXPECT_GT(differ, 200) << "the turned face looks like the front view";
}

// An item that fails at run time (its marker file is not one) is recorded with its error and the
// batch goes on; --fail-fast stops starting new items.
TEST_F(BatchCliTest, AFailingItemIsRecordedAndTheBatchGoesOn) {
  std::ofstream(Dir() / "garbage.csv") << "this is not,a marker file\n1,2\n";
  const fs::path plan = WritePlan("failing.csv", std::string(kHeader) +
                                                     "bad,,garbage.csv,builtin,160x120,video,,,\n"
                                                     "good,The birch canoe slid on the smooth planks.,,builtin,160x120,video,,,\n");
  const fs::path out = Dir() / "failing";
  const auto run = RunViaface(Batch(plan, out));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("item bad (row 2) failed"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("1 made now, 0 kept, 1 failed"), std::string::npos) << run.output;
  const auto manifest = Manifest(out / "manifest.jsonl");
  ASSERT_EQ(manifest.size(), 2u);
  EXPECT_EQ(manifest.at("bad")["status"], "failed");
  EXPECT_NE(manifest.at("bad")["error"].get<std::string>().find("garbage.csv"), std::string::npos) << manifest.at("bad");
  EXPECT_EQ(manifest.at("good")["status"], "ok");
  EXPECT_FALSE(fs::exists(out / "bad.mp4"));

  const fs::path fast = Dir() / "fail-fast";
  const auto stopped = RunViaface(Batch(plan, fast, "--fail-fast"));
  EXPECT_EQ(stopped.exit_code, 1) << stopped.output;
  EXPECT_NE(stopped.output.find("1 not run"), std::string::npos) << stopped.output;
  EXPECT_FALSE(fs::exists(fast / "good.mp4"));
}

std::string FourItems() {
  return std::string(kHeader) +
         "a,The birch canoe slid on the smooth planks.,,builtin,160x120,av,,,\n"
         "b,Please bring me my blue umbrella.,,builtin,160x120,av,,-3,speech-shaped\n"
         "c,A big map of the world hung by the window.,,builtin,160x120,audio,,,\n"
         "d,Please bring me my blue umbrella.,,builtin,160x120,incongruent,a,,\n";
}

TEST_F(BatchCliTest, TwoShardsMergedEqualOneRunByteForByte) {
  const fs::path plan = WritePlan("four.csv", FourItems());
  const fs::path whole = Dir() / "whole", sharded = Dir() / "sharded";
  ASSERT_EQ(RunViaface(Batch(plan, whole)).exit_code, 0);
  for (const char* shard : {"1/2", "0/2"}) {
    const auto run = RunViaface(Batch(plan, sharded, std::string("--shard ") + shard));
    ASSERT_EQ(run.exit_code, 0) << run.output;
  }
  ExpectMergedEqual(sharded, whole);

  // The two ways the README gives for many machines. GNU parallel, both shards at once into one folder:
  if (std::system("command -v parallel > /dev/null") != 0) {
    if (viaface::testing::AssetsRequired()) FAIL() << "GNU parallel is not installed (tools/debian-packages-test.txt)";
    GTEST_SKIP() << "GNU parallel is not installed";
  }
  const fs::path with_parallel = Dir() / "parallel";
  const auto parallel = viaface::testing::RunShell("parallel --halt now,fail=1 " + std::string(VIAFACE_BINARY) + " --quiet " +
                                                   Batch(plan, with_parallel, "--shard {}/2") + " ::: 0 1");
  ASSERT_EQ(parallel.exit_code, 0) << parallel.output;
  ExpectMergedEqual(with_parallel, whole);
  // A Slurm job array: the project's job script, run as two array tasks would run it.
  const fs::path with_slurm = Dir() / "slurm";
  const fs::path script = fs::path(VIAFACE_SOURCE_DIR) / "tools" / "slurm" / "batch_array.sbatch";
  for (int task : {0, 1}) {
    const auto run = viaface::testing::RunShell("SLURM_ARRAY_TASK_ID=" + std::to_string(task) + " SLURM_ARRAY_TASK_COUNT=2 VIAFACE=" +
                                                std::string(VIAFACE_BINARY) + " bash " + Quote(script) + " " + Quote(plan) + " " +
                                                Quote(with_slurm) + " --codex " + Quote(Codex()) + " --preset ultrafast");
    ASSERT_EQ(run.exit_code, 0) << run.output;
  }
  ExpectMergedEqual(with_slurm, whole);
}

// Kills a batch (the whole process group, as Ctrl-C or a cluster's scheduler does) once the
// first item is made; the rerun keeps that item as it is and makes the rest.
TEST_F(BatchCliTest, AKilledBatchLeavesNoPartialFileAndTheRerunKeepsWhatWasMade) {
  const fs::path plan = WritePlan("resume.csv", FourItems());
  const fs::path out = Dir() / "resume";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    setpgid(0, 0);
    const std::string command = std::string(VIAFACE_BINARY) + " --quiet " + Batch(plan, out) + " > /dev/null 2>&1";
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  setpgid(pid, pid);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(out / ".batch" / "records" / "a.json") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(fs::exists(out / ".batch" / "records" / "a.json")) << "the first item was never made";
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // into the second item
  kill(-pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  // The workers hold the folder's lock too (they inherit it, so that a rerun cannot start while
  // a killed batch's workers live on): wait until the whole group is gone.
  for (int i = 0; i < 500 && kill(-pid, 0) == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  // Under the output names: only whole files (a stimulus is renamed into place when complete).
  std::map<std::string, std::string> before;
  for (const auto& entry : fs::directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name[0] != '.') before[name] = ReadText(entry.path());
  }
  EXPECT_TRUE(before.count("a.mp4"));
  EXPECT_FALSE(fs::exists(out / "manifest.jsonl")) << "the manifest is written at the end";
  const auto a_time = fs::last_write_time(out / "a.mp4");

  const auto rerun = RunViaface(Batch(plan, out));
  ASSERT_EQ(rerun.exit_code, 0) << rerun.output;
  EXPECT_NE(rerun.output.find("kept"), std::string::npos) << rerun.output;
  EXPECT_EQ(fs::last_write_time(out / "a.mp4"), a_time) << "a finished item was made again";
  const auto manifest = Manifest(out / "manifest.jsonl");
  EXPECT_EQ(manifest.size(), 4u);
  for (const auto& [id, record] : manifest) EXPECT_EQ(record["status"], "ok") << id;
  EXPECT_TRUE(fs::is_empty(out / ".batch" / "work")) << "the killed run's work folders are gone";
  for (const auto& entry : fs::directory_iterator(out)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  }
  // A second rerun makes nothing.
  const auto again = RunViaface(Batch(plan, out));
  EXPECT_EQ(again.exit_code, 0);
  EXPECT_NE(again.output.find("0 made now, 4 kept"), std::string::npos) << again.output;
}

}  // namespace
