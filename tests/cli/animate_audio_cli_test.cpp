// End-to-end: `viaface animate --audio face`, speech synthesised from the markers alone through
// the face-to-acoustics model, muxed into the movie; checked as a user would (ffprobe streams and
// durations, the decoded audio), and the refusals (a model of another marker set, bad options).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.h"
#include "run_viaface.h"
#include "viaface/render/movie_writer.h"

namespace fs = std::filesystem;

namespace {

using viaface::testing::Quote;
using viaface::testing::RunViaface;
using viaface::testing::RunViafaceOrThrow;

// The built-in face through its postures: the mouth at rest, wide open from 0.5 to 1.1 s, at
// rest again from 1.1 to 1.7 s, then an "a". Speech from this face should be loud where the
// mouth is open and quiet where it is closed at rest (as in the pauses the model learnt from).
constexpr const char* kSequence = "relaxed:0.5,open:0.6,relaxed:0.6,a:0.4";
constexpr double kSeconds = 2.1;
constexpr double kOpenFrom = 0.6, kOpenTo = 1.0, kClosedFrom = 1.25, kClosedTo = 1.6;

// The posed markers, a fixture; the suite also reads the default acoustic model of the built-in
// face, which MakeFixtures.TheDefaultCorpusCodexAndAcousticModelAreInTheTestCache makes.
std::unique_ptr<viaface::testing::CliFixture> NewFixture() {
  return std::make_unique<viaface::testing::CliFixture>("animate-audio-cli", [](const fs::path& folder) {
    RunViafaceOrThrow("face pose --face builtin --sequence " + std::string(kSequence) + " -o " +
                      Quote(folder / "posed.csv"));
  });
}

TEST(MakeFixtures, AnimateAudioCliMarkers) {
  const auto made = NewFixture();
  EXPECT_TRUE(fs::is_regular_file(made->FixtureDir() / "posed.csv"));
}

class AnimateAudioCliTest : public viaface::testing::CliSuite<NewFixture> {
 protected:
  static fs::path Markers() { return Fixture().FixtureDir() / "posed.csv"; }
};

double Rms(const std::vector<float>& samples, int rate_hz, double from_s, double to_s) {
  const auto a = static_cast<std::size_t>(from_s * rate_hz), b = static_cast<std::size_t>(to_s * rate_hz);
  double sum = 0;
  for (std::size_t i = a; i < b && i < samples.size(); ++i) sum += double(samples[i]) * samples[i];
  return std::sqrt(sum / static_cast<double>(b - a));
}

// ffprobe's stream durations (s) of a movie: {video, audio}, -1 when a stream is missing.
std::pair<double, double> FfprobeDurations(const fs::path& movie, const fs::path& report) {
  EXPECT_EQ(std::system(("ffprobe -v error -show_entries stream=codec_type,duration -of csv=p=0 " + Quote(movie) +
                         " > " + Quote(report))
                            .c_str()),
            0);
  std::ifstream in(report);
  double video = -1, audio = -1;
  for (std::string line; std::getline(in, line);) {
    char type[32] = {0};
    double duration = 0;
    if (std::sscanf(line.c_str(), "%31[^,],%lf", type, &duration) != 2) continue;
    if (std::string(type) == "video") video = duration;
    if (std::string(type) == "audio") audio = duration;
  }
  return {video, audio};
}

TEST_F(AnimateAudioCliTest, SpeechFromTheMarkersIsMuxedInSyncAndLouderWhereTheMouthIsOpen) {
  const fs::path movie = Dir() / "face.mp4";
  // The default acoustic model of the built-in face (trained into the test cache on first use).
  const auto run = RunViaface("animate --face builtin --size 160x120 --markers " + Quote(Markers()) +
                              " --audio face -o " + Quote(movie));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto info = viaface::render::ProbeMovie(movie);
  ASSERT_TRUE(info.has_video);
  ASSERT_TRUE(info.has_audio);
  EXPECT_EQ(info.audio_codec, "aac");
  EXPECT_EQ(info.video_frames, static_cast<int>(std::lround(kSeconds * 60)));
  EXPECT_NEAR(info.video_duration_s, kSeconds, 1.0 / 60);
  EXPECT_NEAR(info.audio_duration_s, info.video_duration_s, 1.0 / 60);

  int rate = 0;
  const std::vector<float> audio = viaface::render::DecodeMovieAudio(movie, &rate);
  ASSERT_GT(rate, 0);
  EXPECT_NEAR(audio.size() / double(rate), info.video_duration_s, 1.0 / 60);
  const double whole = Rms(audio, rate, 0, kSeconds);
  const double open = Rms(audio, rate, kOpenFrom, kOpenTo), closed = Rms(audio, rate, kClosedFrom, kClosedTo);
  std::printf("speech RMS: whole %.4f, mouth open %.4f, closed %.4f (ratio %.1f)\n", whole, open, closed,
              open / std::max(closed, 1e-9));
  EXPECT_GT(whole, 1e-3) << "the face-driven speech is silent";
  EXPECT_GT(open, 3 * closed) << "open " << open << ", closed " << closed;

  if (std::system("command -v ffprobe >/dev/null 2>&1") != 0) GTEST_SKIP() << "ffprobe not installed";
  const auto [video_s, audio_s] = FfprobeDurations(movie, Dir() / "ffprobe.txt");
  EXPECT_NEAR(video_s, kSeconds, 1.0 / 60);
  EXPECT_NEAR(audio_s, video_s, 1.0 / 60);
}

TEST_F(AnimateAudioCliTest, PhoneLabelsGiveTheVoicingAndAnExplicitModelIsUsed) {
  // The default model's file, from the first run's summary line; then a second movie with it
  // named explicitly and with phone labels on the markers' clock (HTK .lab, 100 ns units).
  const auto first = RunViaface("animate --face builtin --size 160x120 --markers " + Quote(Markers()) +
                                " --audio face -o " + Quote(Dir() / "first.mp4"));
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const fs::path cache = std::getenv("VIAFACE_CACHE") ? fs::path(std::getenv("VIAFACE_CACHE")) : fs::path();
  fs::path model;  // the newest default English model: the one the first run made or used
  if (!cache.empty() && fs::is_directory(cache / "acoustics"))
    for (const auto& entry : fs::directory_iterator(cache / "acoustics"))
      if (entry.path().filename().string().rfind("default-en-", 0) == 0 && entry.path().extension() == ".acm" &&
          (model.empty() || fs::last_write_time(entry.path()) > fs::last_write_time(model)))
        model = entry.path();
  if (model.empty()) GTEST_SKIP() << "VIAFACE_CACHE is not set: the default model's file is not known";
  std::ofstream(Dir() / "posed.lab") << "0 5000000 pau\n5000000 11000000 aa\n11000000 17000000 m\n"
                                        "17000000 21000000 aa\n";
  const fs::path movie = Dir() / "labelled.mp4";
  const auto run = RunViaface("animate --face builtin --size 160x120 --markers " + Quote(Markers()) +
                              " --audio face --acoustic-model " + Quote(model) + " --labels " +
                              Quote(Dir() / "posed.lab") + " -o " + Quote(movie));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto info = viaface::render::ProbeMovie(movie);
  ASSERT_TRUE(info.has_audio);
  EXPECT_NEAR(info.audio_duration_s, info.video_duration_s, 1.0 / 60);
  int rate = 0;
  const std::vector<float> audio = viaface::render::DecodeMovieAudio(movie, &rate);
  EXPECT_GT(Rms(audio, rate, kOpenFrom, kOpenTo), 3 * Rms(audio, rate, kClosedFrom, kClosedTo));
  // The labels changed the excitation (voicing, a Fujisaki contour with an accent), so the
  // speech differs from the first run's, which guessed the voicing from the predicted loudness.
  int first_rate = 0;
  const std::vector<float> unlabelled = viaface::render::DecodeMovieAudio(Dir() / "first.mp4", &first_rate);
  ASSERT_EQ(first_rate, rate);
  std::vector<float> difference(std::min(audio.size(), unlabelled.size()));
  for (std::size_t i = 0; i < difference.size(); ++i) difference[i] = audio[i] - unlabelled[i];
  EXPECT_GT(Rms(difference, rate, kOpenFrom, kOpenTo), 0.1 * Rms(audio, rate, kOpenFrom, kOpenTo));
}

TEST_F(AnimateAudioCliTest, AModelOfAnotherMarkerSetIsRefusedNamingBothSets) {
  // A small simulated corpus whose upper-lip marker is renamed (same length, so the C3D and CSV
  // files stay valid), and a model trained on that marker and the lower lip alone.
  std::ofstream(Dir() / "script.txt") << "Bob bought a big bag of bagels.\nPlease bring me my blue umbrella.\n"
                                         "A big map of the world hung by the window.\n";
  const fs::path corpus = Dir() / "renamed";
  const auto simulate = RunViaface("corpus simulate --face builtin --script " + Quote(Dir() / "script.txt") + " --out " +
                                   Quote(corpus) + " --seed 2");
  ASSERT_EQ(simulate.exit_code, 0) << simulate.output;
  for (const auto& entry : fs::recursive_directory_iterator(corpus)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream buffer;
    buffer << in.rdbuf();
    std::string bytes = buffer.str();
    bool changed = false;
    for (std::size_t at = bytes.find("LIP_UPPER"); at != std::string::npos; at = bytes.find("LIP_UPPER", at + 9)) {
      bytes.replace(at, 9, "UPPERLIP_");
      changed = true;
    }
    if (changed) std::ofstream(entry.path(), std::ios::binary) << bytes;
  }
  const fs::path model = Dir() / "lips.acm";
  const auto train = RunViaface("acoustics train " + Quote(corpus) + " -o " + Quote(model) +
                                " --face none --markers UPPERLIP_,LIP_LOWER --holdout 0");
  ASSERT_EQ(train.exit_code, 0) << train.output;

  const fs::path movie = Dir() / "mismatch.mp4";
  const auto run = RunViaface("animate --face builtin --markers " + Quote(Markers()) + " --audio face --acoustic-model " +
                              Quote(model) + " -o " + Quote(movie));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("lips.acm"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("another marker set (UPPERLIP_,LIP_LOWER)"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("LIP_UPPER"), std::string::npos) << run.output;  // the track's set
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
  EXPECT_FALSE(fs::exists(movie));
}

TEST_F(AnimateAudioCliTest, FaceAudioOptionsAreRefusedWhereTheyCannotApply) {
  const auto viapoints = RunViaface("animate --viapoints " + Quote(Dir() / "any.vpt") + " --audio face -o " +
                                    Quote(Dir() / "v.mp4"));
  EXPECT_EQ(viapoints.exit_code, 2) << viapoints.output;
  EXPECT_NE(viapoints.output.find("--audio face needs --markers"), std::string::npos) << viapoints.output;
  const auto model_alone = RunViaface("animate --markers " + Quote(Markers()) + " --no-audio --acoustic-model m.acm -o " +
                                      Quote(Dir() / "m.mp4"));
  EXPECT_EQ(model_alone.exit_code, 2) << model_alone.output;
  EXPECT_NE(model_alone.output.find("--acoustic-model goes with --audio face"), std::string::npos) << model_alone.output;
  const auto help = RunViaface("animate --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("--audio face -o"), std::string::npos) << help.output;
}

}  // namespace
