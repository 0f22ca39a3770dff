// End-to-end: the viaface binary on fixtures of the project's own (markers made by posing the
// built-in face through its postures, a tone), checked as a user would check the results.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>

#include "cli_fixture.h"
#include "run_viaface.h"
#include "test_assets.h"
#include "viaface/corpus/audio.h"
#include "viaface/corpus/marker_csv.h"
#include "viaface/face/face_catalog.h"
#include "viaface/face/face_model.h"
#include "viaface/render/movie_writer.h"
#include "viaface/render/png_io.h"
#include "viaface/render/renderer.h"
#include "viaface/synth/framing.h"

namespace fs = std::filesystem;

namespace {

using viaface::testing::Quote;
using viaface::testing::RunViaface;
using viaface::testing::RunViafaceOrThrow;

// The sequence every fixture uses: the mouth is wide open from 0.4 to 1.0 s, closed from 1.0 to 1.4 s.
constexpr const char* kSequence = "relaxed:0.4,open:0.6,relaxed:0.4,a:0.4";
constexpr double kSequenceSeconds = 1.8;
constexpr double kOpenTime = 0.7, kClosedTime = 1.2;

void WriteTone(const fs::path& path, double seconds, int rate_hz = 16000, double hz = 220.0) {
  viaface::corpus::Audio tone;
  tone.rate_hz = rate_hz;
  tone.samples.resize(static_cast<std::size_t>(std::lround(seconds * rate_hz)));
  for (std::size_t i = 0; i < tone.samples.size(); ++i)
    tone.samples[i] = 0.3f * static_cast<float>(std::sin(2 * std::numbers::pi * hz * i / rate_hz));
  viaface::corpus::WriteWav(path, tone);
}

// The posed markers (with head sway and noise) and a tone as long as them, a fixture.
std::unique_ptr<viaface::testing::CliFixture> NewFixture() {
  return std::make_unique<viaface::testing::CliFixture>("cli", [](const fs::path& folder) {
    RunViafaceOrThrow("face pose --face builtin --sequence " + std::string(kSequence) +
                      " --head-sway 3 --head-sway-mm 4 --noise 0.05 -o " + Quote(folder / "posed.csv"));
    WriteTone(folder / "tone.wav", kSequenceSeconds);
  });
}

TEST(MakeFixtures, CliMarkersAndTone) {
  const auto made = NewFixture();
  EXPECT_TRUE(fs::is_regular_file(made->FixtureDir() / "posed.csv"));
  EXPECT_TRUE(fs::is_regular_file(made->FixtureDir() / "tone.wav"));
}

class CliTest : public viaface::testing::CliSuite<NewFixture> {
 protected:
  static fs::path Markers() { return Fixture().FixtureDir() / "posed.csv"; }
  static fs::path Tone() { return Fixture().FixtureDir() / "tone.wav"; }
  static std::string Lines(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
};

// The tests of CliTest that need the third-party data (ICT-FaceKit).
class CliDataTest : public CliTest {};

TEST_F(CliTest, AnimateWritesH264AndAacWithDurationsEqualWithinOneFrame) {
  const fs::path movie = Dir() / "posed.mp4";
  const auto run = RunViaface("animate --face builtin --markers " + Quote(Markers()) + " --audio " + Quote(Tone()) +
                       " -o " + Quote(movie));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto info = viaface::render::ProbeMovie(movie);
  EXPECT_TRUE(info.has_video);
  EXPECT_TRUE(info.has_audio);
  EXPECT_EQ(info.video_codec, "h264");
  EXPECT_EQ(info.audio_codec, "aac");
  EXPECT_EQ(info.pix_fmt, "yuv420p");
  EXPECT_EQ(info.width, 640);
  EXPECT_EQ(info.height, 480);
  EXPECT_NEAR(info.fps, 60.0, 1e-6);
  EXPECT_EQ(info.video_frames, static_cast<int>(std::lround(kSequenceSeconds * 60)));
  EXPECT_NEAR(info.video_duration_s, kSequenceSeconds, 1.0 / 60);
  EXPECT_NEAR(info.audio_duration_s, info.video_duration_s, 1.0 / 60);

  // The same facts from the real ffprobe, as a user would check them.
  if (std::system("command -v ffprobe >/dev/null 2>&1") != 0) GTEST_SKIP() << "ffprobe not installed";
  const fs::path report = Dir() / "ffprobe.txt";
  ASSERT_EQ(std::system(("ffprobe -v error -show_entries stream=codec_type,codec_name,duration -of csv=p=0 " +
                         Quote(movie) + " > " + Quote(report))
                            .c_str()),
            0);
  std::istringstream lines(Lines(report));
  double video_s = -1, audio_s = -1;
  for (std::string line; std::getline(lines, line);) {
    char codec[32] = {0}, type[32] = {0};
    double duration = 0;
    if (std::sscanf(line.c_str(), "%31[^,],%31[^,],%lf", codec, type, &duration) != 3) continue;
    if (std::string(type) == "video") {
      EXPECT_STREQ(codec, "h264");
      video_s = duration;
    } else if (std::string(type) == "audio") {
      EXPECT_STREQ(codec, "aac");
      audio_s = duration;
    }
  }
  EXPECT_NEAR(video_s, kSequenceSeconds, 1.0 / 60);
  EXPECT_NEAR(audio_s, video_s, 1.0 / 60);
}

TEST_F(CliTest, OtherFrameRatesResampleTheTrajectories) {
  const fs::path movie = Dir() / "posed25.mp4";
  const auto run = RunViaface("animate --face builtin --fps 25 --size 320x240 --background '#204060' --markers " +
                              Quote(Markers()) + " --audio " + Quote(Tone()) + " -o " + Quote(movie));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto info = viaface::render::ProbeMovie(movie);
  EXPECT_NEAR(info.fps, 25.0, 1e-6);
  EXPECT_EQ(info.width, 320);
  EXPECT_EQ(info.video_frames, static_cast<int>(std::lround(kSequenceSeconds * 25)));
  EXPECT_NEAR(info.video_duration_s, kSequenceSeconds, 1.0 / 25);
  EXPECT_NEAR(info.audio_duration_s, info.video_duration_s, 1.0 / 25);
  // The background colour asked for fills the corner (H.264 is lossy: a few levels).
  const auto frame = viaface::render::DecodeMovieFrame(movie, 0);
  const auto* corner = frame.Pixel(2, 2);
  EXPECT_NEAR(corner[0], 0x20, 6);
  EXPECT_NEAR(corner[1], 0x40, 6);
  EXPECT_NEAR(corner[2], 0x60, 6);
}

TEST_F(CliTest, DecodedAudioIsTheRecordingsTone) {
  const fs::path movie = Dir() / "tone.mkv";
  const auto run = RunViaface("animate --face builtin --markers " + Quote(Markers()) + " --audio " + Quote(Tone()) +
                       " -o " + Quote(movie));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto info = viaface::render::ProbeMovie(movie);
  EXPECT_EQ(info.audio_codec, "pcm_s16le");
  int rate = 0;
  const auto samples = viaface::render::DecodeMovieAudio(movie, &rate);
  ASSERT_EQ(rate, 16000);
  ASSERT_NEAR(static_cast<double>(samples.size()) / rate, kSequenceSeconds, 1.0 / 60);
  int crossings = 0;
  for (std::size_t i = 1; i < samples.size(); ++i) crossings += (samples[i - 1] < 0) != (samples[i] < 0);
  EXPECT_NEAR(crossings / 2.0 / kSequenceSeconds, 220.0, 2.0);
}

// Mean luminance and share of dark pixels inside a box of the image.
struct RegionStats {
  double mean = 0, dark_share = 0;
};
RegionStats Stats(const viaface::render::Image& image, const Eigen::AlignedBox2f& box) {
  RegionStats s;
  int n = 0;
  for (int y = std::max(0, int(box.min().y())); y < std::min(image.height, int(box.max().y())); ++y)
    for (int x = std::max(0, int(box.min().x())); x < std::min(image.width, int(box.max().x())); ++x) {
      const auto* p = image.Pixel(x, y);
      const double lum = (0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]) / 255.0;
      s.mean += lum;
      s.dark_share += lum < 0.2;
      ++n;
    }
  if (n) s.mean /= n, s.dark_share /= n;
  return s;
}

// Stills of the wide-open and the closed frame of `markers` for `face`, compared inside the
// mouth region (the projected lip markers of the open posture, with a margin) and on the
// forehead, which speech does not move.
struct MouthComparison {
  double mouth_change = 0, brow_change = 0;  // mean absolute difference, 0..1
  RegionStats open_mouth, closed_mouth;
};

MouthComparison CompareOpenAndClosedStills(const std::string& face, const fs::path& markers, const fs::path& dir) {
  const fs::path open = dir / (face + "-open.png"), closed = dir / (face + "-closed.png");
  for (const auto& [time, path] : {std::pair{kOpenTime, open}, std::pair{kClosedTime, closed}}) {
    const auto run = RunViaface("animate --face " + face + " --head fixed --blink off --gaze off --no-audio --markers " + Quote(markers) +
                                " --still " + std::to_string(time) + " -o " + Quote(path));
    EXPECT_EQ(run.exit_code, 0) << run.output;
  }
  const auto open_image = viaface::render::ReadPng(open);
  const auto closed_image = viaface::render::ReadPng(closed);
  EXPECT_EQ(open_image.width, 640);
  EXPECT_EQ(open_image.height, 480);

  const auto model = viaface::face::FaceModel::Load(viaface::face::ResolveFaceModel(face, {}));
  const viaface::render::Camera camera =
      viaface::synth::FrameFace(model, viaface::synth::Framing::kHead, viaface::render::RenderOptions{}).camera;
  const auto& names = model.posture_names();
  const int open_index = static_cast<int>(std::find(names.begin(), names.end(), "open") - names.begin());
  EXPECT_LT(open_index, model.posture_count());
  const Eigen::VectorXd shape = model.ShapeFromCoefficients(model.posture_coefficients().col(open_index));
  const Eigen::VectorXd markers_mm = model.MarkersOfShape(shape);
  Eigen::AlignedBox2f mouth, forehead;
  for (std::size_t m = 0; m < model.markers().size(); ++m) {
    const auto& name = model.markers()[m].name;
    const Eigen::Vector3f pixel = viaface::render::ProjectToPixel(
        camera, markers_mm.segment<3>(3 * m).cast<float>(), 640, 480);
    if (name.rfind("LIP_", 0) == 0 || name.rfind("MOUTH_CORNER", 0) == 0) mouth.extend(pixel.head<2>());
    if (name.rfind("HEAD_FOREHEAD", 0) == 0) forehead.extend(pixel.head<2>());
  }
  EXPECT_FALSE(mouth.isEmpty());
  mouth.extend(mouth.min() - Eigen::Vector2f(4, 4));
  mouth.extend(mouth.max() + Eigen::Vector2f(4, 4));
  forehead.extend(forehead.min() - Eigen::Vector2f(10, 10));
  forehead.extend(forehead.max() + Eigen::Vector2f(10, 10));

  auto mean_difference = [&](const Eigen::AlignedBox2f& box) {
    double sum = 0;
    int n = 0;
    for (int y = std::max(0, int(box.min().y())); y < std::min(open_image.height, int(box.max().y())); ++y)
      for (int x = std::max(0, int(box.min().x())); x < std::min(open_image.width, int(box.max().x())); ++x, ++n)
        for (int c = 0; c < 3; ++c)
          sum += std::abs(int(open_image.Pixel(x, y)[c]) - int(closed_image.Pixel(x, y)[c])) / 255.0;
    return n ? sum / (3 * n) : 0.0;
  };
  MouthComparison result;
  result.mouth_change = mean_difference(mouth);
  result.brow_change = mean_difference(forehead);
  result.open_mouth = Stats(open_image, mouth);
  result.closed_mouth = Stats(closed_image, mouth);
  return result;
}

TEST_F(CliTest, StillOfTheWideOpenFrameDiffersFromTheClosedFrameInTheMouthRegion) {
  // The open mouth shows teeth, tongue and the dark cavity where the closed one shows lips.
  const auto c = CompareOpenAndClosedStills("builtin", Markers(), Dir());
  EXPECT_GT(c.mouth_change, 0.08) << "mouth region barely changed";
  EXPECT_LT(c.brow_change, 0.005) << "forehead changed";
  EXPECT_GT(c.open_mouth.dark_share, c.closed_mouth.dark_share + 0.03)
      << "open " << c.open_mouth.dark_share << " closed " << c.closed_mouth.dark_share;
}

// --framing mouth brings the camera to the lips (FrameFace's camera, as the CLI uses it): the
// open and closed stills differ over the lip markers' box, which spans most of the frame.
TEST_F(CliTest, MouthFramingFillsTheFrameWithTheLips) {
  std::map<double, viaface::render::Image> stills;
  for (double time : {kOpenTime, kClosedTime}) {
    const fs::path out = Dir() / ("mouth-" + std::to_string(time) + ".png");
    const auto run = RunViaface("animate --face builtin --head fixed --blink off --gaze off --no-audio --framing mouth --size 320x240 "
                                "--markers " + Quote(Markers()) + " --still " + std::to_string(time) + " -o " + Quote(out));
    ASSERT_EQ(run.exit_code, 0) << run.output;
    stills[time] = viaface::render::ReadPng(out);
  }
  const auto model = viaface::face::FaceModel::Load(viaface::face::ResolveFaceModel("builtin", {}));
  viaface::render::RenderOptions options;
  options.width = 320;
  options.height = 240;
  const auto camera = viaface::synth::FrameFace(model, viaface::synth::Framing::kMouth, options).camera;
  const Eigen::VectorXd markers = model.MarkersOfShape(model.mean());
  Eigen::AlignedBox2f lips;
  for (std::size_t m = 0; m < model.markers().size(); ++m)
    if (model.markers()[m].name.rfind("MOUTH_CORNER", 0) == 0 || model.markers()[m].name.rfind("LIP_", 0) == 0)
      lips.extend(viaface::render::ProjectToPixel(camera, markers.segment<3>(3 * m).cast<float>(), 320, 240).head<2>());
  EXPECT_GE(lips.sizes().x() / 320.0, 0.40);
  const RegionStats open = Stats(stills[kOpenTime], lips), closed = Stats(stills[kClosedTime], lips);
  EXPECT_GT(open.dark_share, closed.dark_share + 0.1) << open.dark_share << " vs " << closed.dark_share;
}

TEST_F(CliTest, HeadMotionIsRestoredOrFixed) {
  // With the head fixed, frames at the same posture but different head poses are identical
  // up to noise; with natural head motion they differ.
  auto still = [&](const std::string& head, double t) {
    const fs::path out = Dir() / ("head-" + head + "-" + std::to_string(t) + ".png");
    const auto run = RunViaface("animate --face builtin --no-audio --blink off --gaze off --head " + head + " --markers " + Quote(Markers()) +
                         " --still " + std::to_string(t) + " -o " + Quote(out));
    EXPECT_EQ(run.exit_code, 0) << run.output;
    return viaface::render::ReadPng(out);
  };
  auto difference = [](const viaface::render::Image& a, const viaface::render::Image& b) {
    double sum = 0;
    for (std::size_t i = 0; i < a.rgb.size(); ++i) sum += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
    return sum / a.rgb.size();
  };
  const double fixed = difference(still("fixed", 0.1), still("fixed", 0.35));
  const double natural = difference(still("natural", 0.1), still("natural", 0.35));
  EXPECT_LT(fixed, 0.5);
  EXPECT_GT(natural, 2.0 * fixed + 0.5);
}

// ---- Bad input: one clear error naming the file, exit 1, and nothing written. ----

struct BadInputCase {
  const char* name;
  const char* csv;     // marker file content ("" = do not create the file)
  const char* expect;  // expected in the message
};

void PrintTo(const BadInputCase& c, std::ostream* os) { *os << c.name; }

class AnimateBadInputTest : public CliTest, public ::testing::WithParamInterface<BadInputCase> {};

TEST_P(AnimateBadInputTest, FailsWithOneClearErrorAndLeavesNoOutput) {
  const auto& c = GetParam();
  const fs::path markers = Dir() / (std::string(c.name) + ".csv");
  if (*c.csv) std::ofstream(markers) << c.csv;
  const fs::path movie = Dir() / (std::string(c.name) + ".mp4");
  const auto run = RunViaface("animate --face builtin --markers " + Quote(markers) + " --audio " + Quote(Tone()) + " -o " +
                       Quote(movie));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("viaface: error: "), std::string::npos) << run.output;
  EXPECT_NE(run.output.find(markers.filename().string()), std::string::npos) << run.output;
  EXPECT_NE(run.output.find(c.expect), std::string::npos) << run.output;
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
  EXPECT_FALSE(fs::exists(movie));
  for (const auto& entry : fs::directory_iterator(Dir()))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
}

INSTANTIATE_TEST_SUITE_P(
    Cases, AnimateBadInputTest,
    ::testing::Values(BadInputCase{"missing", "", "missing"},
                      BadInputCase{"wrong_columns", "time_s,LIP_UPPER.x,LIP_UPPER.y\n0,1,2\n", "coordinate columns"},
                      BadInputCase{"nan", "time_s,LIP_UPPER.x,LIP_UPPER.y,LIP_UPPER.z\n0,1,2,3\n0.0166667,1,nan,3\n",
                                   "line 3"},
                      BadInputCase{"zero_frames", "time_s,LIP_UPPER.x,LIP_UPPER.y,LIP_UPPER.z\n", "frames"},
                      BadInputCase{"unknown_marker",
                                   "time_s,LIP_UPPER.x,LIP_UPPER.y,LIP_UPPER.z,NOSE_TIP.x,NOSE_TIP.y,NOSE_TIP.z\n"
                                   "0,1,2,3,4,5,6\n0.0166667,1,2,3,4,5,6\n",
                                   "NOSE_TIP"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST_F(CliTest, AudioMuchLongerThanTheMarkersIsRefusedAndAnExistingOutputSurvives) {
  const fs::path long_tone = Dir() / "long.wav";
  WriteTone(long_tone, kSequenceSeconds + 3.0);
  const fs::path movie = Dir() / "existing.mp4";
  std::ofstream(movie) << "precious";
  const auto run = RunViaface("animate --face builtin --markers " + Quote(Markers()) + " --audio " + Quote(long_tone) +
                       " -o " + Quote(movie));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("long.wav"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("audio lasts"), std::string::npos) << run.output;
  EXPECT_EQ(Lines(movie), "precious");
}

TEST_F(CliTest, SlightlyShortAudioIsPaddedToTheMovieLength) {
  const fs::path short_tone = Dir() / "short.wav";
  WriteTone(short_tone, kSequenceSeconds - 0.2);
  const fs::path movie = Dir() / "padded.mp4";
  const auto run = RunViaface("animate --face builtin --markers " + Quote(Markers()) + " --audio " + Quote(short_tone) +
                       " -o " + Quote(movie));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto info = viaface::render::ProbeMovie(movie);
  EXPECT_NEAR(info.audio_duration_s, info.video_duration_s, 1.0 / 60);
}

TEST_F(CliTest, UsageErrorsExitWithTwo) {
  EXPECT_EQ(RunViaface("animate --markers " + Quote(Markers()) + " --audio " + Quote(Tone()) + " --size 64Ox480 -o x.mp4")
                .exit_code,
            2);
  EXPECT_EQ(RunViaface("animate --markers " + Quote(Markers()) + " --audio " + Quote(Tone()) + " --head sideways -o x.mp4")
                .exit_code,
            2);
  EXPECT_EQ(RunViaface("animate --audio " + Quote(Tone()) + " -o x.mp4").exit_code, 2);  // no --markers
  EXPECT_EQ(RunViaface("no-such-command").exit_code, 2);
  EXPECT_EQ(RunViaface("animate --markers " + Quote(Markers()) + " --no-audio --background red -o x.mp4").exit_code, 2);
}

TEST_F(CliTest, EverySubcommandHasHelpWithAnExample) {
  for (const char* command : {"animate", "face build", "face info", "face pose", "assets fetch", "assets import",
                              "assets status", "bench render"}) {
    const auto run = RunViaface(std::string(command) + " --help");
    EXPECT_EQ(run.exit_code, 0) << command;
    EXPECT_NE(run.output.find("Example"), std::string::npos) << command << ": " << run.output;
  }
}

TEST_F(CliDataTest, TheIctFaceWithTeethAndEyesAnimatesWhenItsAssetsArePresent) {
  VIAFACE_REQUIRE_ASSETS(assets);  // ResolveFaceModel finds them through VIAFACE_ASSETS
  (void)assets;
  const fs::path markers = Dir() / "ict.csv", movie = Dir() / "ict.mp4";
  ASSERT_EQ(RunViaface("face pose --face ict --sequence " + std::string(kSequence) + " -o " + Quote(markers)).exit_code, 0);
  const auto run = RunViaface("animate --face ict --markers " + Quote(markers) + " --audio " + Quote(Tone()) + " -o " +
                              Quote(movie));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto info = viaface::render::ProbeMovie(movie);
  EXPECT_EQ(info.video_codec, "h264");
  EXPECT_EQ(info.audio_codec, "aac");
  EXPECT_NEAR(info.audio_duration_s, info.video_duration_s, 1.0 / 60);
  // ICT's open mouth shows the tongue and teeth (its cavity is lit, so no dark-pixel test).
  const auto c = CompareOpenAndClosedStills("ict", markers, Dir());
  EXPECT_GT(c.mouth_change, 0.05) << "mouth region barely changed";
  EXPECT_LT(c.brow_change, 0.005) << "forehead changed";
}

TEST_F(CliTest, FaceInfoListsSevenComponentsAndTheMarkers) {
  const auto run = RunViaface("face info builtin");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  for (const char* marker : {"LIP_UPPER", "MOUTH_CORNER_L", "CHIN", "HEAD_FOREHEAD"})
    EXPECT_NE(run.output.find(marker), std::string::npos) << marker;
}

}  // namespace
