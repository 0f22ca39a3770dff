// End-to-end: viaface say, checked as a user would check what it makes: the movie's streams and
// durations, the side files read back by the project's readers, the mouth against the phone
// alignment (lip markers and pixels), and what bad input does.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_fixture.h"
#include "run_viaface.h"
#include "test_assets.h"
#include "viaface/codex/codex_file.h"
#include "viaface/codex/viapoint_stream.h"
#include "viaface/corpus/audio.h"
#include "viaface/corpus/corpus_manifest.h"
#include "viaface/corpus/labels.h"
#include "viaface/corpus/marker_file.h"
#include "viaface/face/builtin_head.h"
#include "viaface/face/face_model.h"
#include "viaface/render/gltf_writer.h"
#include "viaface/render/movie_writer.h"
#include "viaface/render/renderer.h"
#include "viaface/synth/codex_training.h"
#include "viaface/synth/corpus_simulation.h"
#include "viaface/synth/face_acoustics.h"
#include "viaface/synth/framing.h"
#include "viaface/synth/gestural_model.h"
#include "viaface/face/arkit_rig.h"
#include "viaface/synth/arkit_export.h"
#include "viaface/synth/say.h"
#include "viaface/synth/viapoint_coding.h"

namespace fs = std::filesystem;

namespace {

using viaface::testing::Quote;
using viaface::testing::RunViaface;
namespace synth = viaface::synth;
namespace face = viaface::face;
namespace corpus = viaface::corpus;
namespace render = viaface::render;

const face::FaceModel& Builtin() {
  static const face::FaceModel model = face::FaceModel::Build(face::MakeBuiltinHeadSource());
  return model;
}

std::string Contents(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int Lines(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

// A codex built with the library from a small simulated corpus (the `viaface codex build`
// command is tested on its own), written where `say --codex` reads it.
void BuildCodex(const synth::SimulationScript& script, const fs::path& dir, const fs::path& codex_file) {
  synth::SimulationOptions options;
  options.seed = 3;
  options.write_csv = false;
  synth::SimulateCorpus(Builtin(), script, dir, options);
  synth::CodexTrainingOptions training = synth::DefaultCodexTrainingOptions(Builtin());
  training.build.threads = 2;
  viaface::codex::WriteCodexFile(codex_file, synth::BuildCodexFromCorpus(corpus::LoadCorpus(dir), training));
}

// The suite's codexes and acoustic models, made with the library from small simulated corpora:
// a fixture. FOLDER/en.codex (every viseme class of flite's inventory, bilabials and open vowels in
// plenty), en.acm (a face-to-acoustics model of that corpus), mocha-lips.acm (a model of another
// marker set, fitted to noise), ja.codex (Momotaro) and tiny.codex (one word).
std::unique_ptr<viaface::testing::CliFixture> NewFixture() {
  return std::make_unique<viaface::testing::CliFixture>("say-cli", [](const fs::path& folder) {
    BuildCodex({{{"en_a", "en", "Bob bought a big bag of bagels."},
                 {"en_b", "en", "Papa may buy a pair of purple boots."},
                 {"en_c", "en", "The quick brown fox jumps over the lazy dog."},
                 {"en_d", "en", "Thank you for the measure of joy and the usual vision."},
                 {"en_e", "en", "Oil boils in the choice pot, and the cow ate hay."},
                 {"en_f", "en", "Who would push the wool hook with a thin thumb?"},
                 {"en_g", "en", "The birch canoe slid on the smooth planks."}}},
               folder / "corpus-en", folder / "en.codex");
    // The default options: all 18 face markers.
    const corpus::Corpus english = corpus::LoadCorpus(folder / "corpus-en");
    synth::FaceAcousticCorpusOptions acoustic = synth::DefaultFaceAcousticOptions(Builtin());
    synth::TrainFaceAcoustics(english, acoustic).model.Save(folder / "en.acm");
    // MOCHA-TIMIT's lip coils.
    viaface::acoustics::FaceAcousticUtterance noise{"noise", Eigen::MatrixXd::Random(400, 6),
                                                    Eigen::MatrixXd::Random(400, 13)};
    std::vector<std::string> outputs;
    for (int i = 1; i <= 12; ++i) outputs.push_back("lsp" + std::to_string(i));
    outputs.push_back("log_rms");
    viaface::acoustics::FaceAcousticModel other = viaface::acoustics::FaceAcousticModel::Train(
        {noise}, {"UL.x", "UL.y", "UL.z", "LL.x", "LL.y", "LL.z"}, outputs);
    other.metadata_json = R"({"basis": "markers", "markers": ["UL", "LL"]})";
    other.Save(folder / "mocha-lips.acm");
    // Every viseme class of the mora front end's inventory.
    BuildCodex({{{"ja_a", "ja", "mukashi mukashi, aru tokoro ni, ojiisan to obaasan ga sunde imashita."},
                 {"ja_b", "ja", "ojiisan wa yama e shibakari ni, obaasan wa kawa e sentaku ni ikimashita."},
                 {"ja_c", "ja", "futari wa sono ko ni momotarou to iu namae o tsukemashita."},
                 {"ja_d", "ja", "michi de inu to saru to kiji ga nakama ni narimashita."},
                 {"ja_e", "ja", "obaasan wa kibidango o tsukutte kuremashita."},
                 {"ja_f", "ja", "kyou wa totemo ii tenki desu ne. shashin o totte mo ii desu ka."},
                 {"ja_g", "ja", "chairo no neko ga mado no soto o mite imasu. ryokou ni ikimashou."}}},
               folder / "corpus-ja", folder / "ja.codex");
    // Far too small: most of the phone set is missing.
    BuildCodex({{{"en_tiny", "en", "Bob."}}}, folder / "corpus-tiny", folder / "tiny.codex");
  });
}

TEST(MakeFixtures, SayCliCodexesAndAcousticModels) {
  const auto made = NewFixture();
  for (const char* file : {"en.codex", "ja.codex", "tiny.codex", "en.acm", "mocha-lips.acm"})
    EXPECT_TRUE(fs::is_regular_file(made->FixtureDir() / file)) << file;
}

class SayCliTest : public viaface::testing::CliSuite<NewFixture> {
 protected:
  static fs::path EnglishCodex() { return Fixture().FixtureDir() / "en.codex"; }
  static fs::path JapaneseCodex() { return Fixture().FixtureDir() / "ja.codex"; }
  static fs::path TinyCodex() { return Fixture().FixtureDir() / "tiny.codex"; }
  static fs::path EnglishAcousticModel() { return Fixture().FixtureDir() / "en.acm"; }
  static fs::path OtherMarkersAcousticModel() { return Fixture().FixtureDir() / "mocha-lips.acm"; }
};

// Mean luminance and share of dark pixels inside a box of the image.
struct RegionStats {
  double mean = 0, dark_share = 0;
};
RegionStats Stats(const render::Image& image, const Eigen::AlignedBox2f& box) {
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

// The mouth region of the built-in face in a width × height frame with the head fixed (in the
// head framing say uses): the projected lip and mouth-corner markers of its wide-open posture,
// with a margin.
Eigen::AlignedBox2f MouthBox(int width, int height) {
  const face::FaceModel& model = Builtin();
  render::RenderOptions options;
  options.width = width;
  options.height = height;
  const render::Camera camera = synth::FrameFace(model, synth::Framing::kHead, options).camera;
  const auto& names = model.posture_names();
  const int open = static_cast<int>(std::find(names.begin(), names.end(), "open") - names.begin());
  const Eigen::VectorXd markers = model.MarkersOfShape(model.ShapeFromCoefficients(model.posture_coefficients().col(open)));
  Eigen::AlignedBox2f mouth;
  for (std::size_t m = 0; m < model.markers().size(); ++m) {
    const auto& name = model.markers()[m].name;
    if (name.rfind("LIP_", 0) != 0 && name.rfind("MOUTH_CORNER", 0) != 0) continue;
    mouth.extend(render::ProjectToPixel(camera, markers.segment<3>(3 * m).cast<float>(), width, height).head<2>());
  }
  mouth.extend(mouth.min() - Eigen::Vector2f(3, 3));
  mouth.extend(mouth.max() + Eigen::Vector2f(3, 3));
  return mouth;
}

bool IsBilabial(const std::string& p) { return p == "p" || p == "b" || p == "m"; }
bool IsOpenVowel(const std::string& p) { return p == "aa" || p == "ae" || p == "ah" || p == "ay" || p == "aw" || p == "a" || p == "a:"; }

// What a user checks of `say ... -o OUT.mp4 --also wav,csv,textgrid,vpt --head fixed`: streams
// and durations, the side files, and that the mouth closes at bilabials and opens at open
// vowels, in the lip markers and in the pixels of the movie.
//
// "Closed" is the codex's closed aperture (synth::CodexClosedLipAperture, the speaker's firm
// closures, about 0.5 mm), which say holds on the frames of every bilabial; the speaker's rest
// (the codex's neutral face, the mean over the corpus's pauses) has the lips about 2–3 mm apart.
void CheckSayOutputs(const fs::path& movie, int width, int height, const fs::path& codex_file) {
  const fs::path stem = fs::path(movie).replace_extension();
  const render::MovieInfo info = render::ProbeMovie(movie);
  ASSERT_TRUE(info.has_video);
  ASSERT_TRUE(info.has_audio);
  EXPECT_EQ(info.video_codec, "h264");
  EXPECT_EQ(info.audio_codec, "aac");
  EXPECT_EQ(info.width, width);
  EXPECT_EQ(info.height, height);
  EXPECT_NEAR(info.fps, 60.0, 1e-6);
  EXPECT_NEAR(info.audio_duration_s, info.video_duration_s, 1.0 / 60.0) << "audio and video durations differ";

  const corpus::Audio wav = corpus::ReadAudio(stem.string() + ".wav");
  EXPECT_NEAR(wav.duration_s(), info.video_frames / 60.0, 1.0 / wav.rate_hz);
  float peak = 0;
  for (float s : wav.samples) peak = std::max(peak, std::abs(s));
  EXPECT_GT(peak, 0.05f) << "the WAV is silent";

  const corpus::Labels labels = corpus::ReadLabels(stem.string() + ".TextGrid");
  const corpus::LabelTier* phones = labels.Find("phones");
  ASSERT_NE(phones, nullptr);
  ASSERT_NE(labels.Find("words"), nullptr);
  EXPECT_NEAR(phones->labels.back().end_s, info.video_frames / 60.0, 1e-6);

  const corpus::MarkerTrack csv = corpus::ReadMarkerFile(stem.string() + ".csv");
  EXPECT_EQ(csv.frame_count(), info.video_frames);
  EXPECT_EQ(csv.marker_count(), 18);
  const Eigen::VectorXd aperture = synth::LipAperture(csv);

  const auto stream = viaface::codex::ReadViaPointFile(stem.string() + ".vpt");
  EXPECT_NEAR(stream.header.duration_s, info.video_frames / 60.0, 1e-6);
  EXPECT_GT(stream.array_count(), 5);
  const corpus::MarkerTrack decoded = synth::DecodeViaPointMarkers(stream, 60.0, &Builtin(), "say.vpt");
  EXPECT_EQ(decoded.frame_count(), csv.frame_count());

  // Per phone: the smallest aperture in a bilabial, the largest in an open vowel.
  double worst_closure = 0, weakest_opening = 1e9;
  int closed_frame = -1, open_frame = -1, bilabials = 0, vowels = 0;
  double closed_min = 1e9, open_max = 0;
  for (const auto& label : phones->labels) {
    const int f0 = static_cast<int>(std::ceil(label.start_s * 60.0 - 1e-9));
    const int f1 = std::min(static_cast<int>(std::ceil(label.end_s * 60.0 - 1e-9)), static_cast<int>(aperture.size()));
    if (f1 <= f0) continue;
    int lo = f0, hi = f0;
    for (int f = f0; f < f1; ++f) {
      if (aperture[f] < aperture[lo]) lo = f;
      if (aperture[f] > aperture[hi]) hi = f;
    }
    if (IsBilabial(label.text)) {
      ++bilabials;
      worst_closure = std::max(worst_closure, aperture[lo]);
      if (aperture[lo] < closed_min) closed_min = aperture[lo], closed_frame = lo;
    }
    if (IsOpenVowel(label.text)) {
      ++vowels;
      weakest_opening = std::min(weakest_opening, aperture[hi]);
      if (aperture[hi] > open_max) open_max = aperture[hi], open_frame = hi;
    }
  }
  ASSERT_GT(bilabials, 0);
  ASSERT_GT(vowels, 0);
  const auto codex = viaface::codex::ReadCodexFile(codex_file);
  const auto& names = codex.channels().marker_names;
  const auto upper = std::find(names.begin(), names.end(), "LIP_UPPER") - names.begin();
  const auto lower = std::find(names.begin(), names.end(), "LIP_LOWER") - names.begin();
  const Eigen::VectorXd& neutral = codex.channels().neutral_markers;
  const double rest = (neutral.segment<3>(3 * upper) - neutral.segment<3>(3 * lower)).norm();
  EXPECT_GT(rest, 0.5);
  EXPECT_LT(rest, 5.0);
  const double closed_aperture = synth::CodexClosedLipAperture(codex);
  EXPECT_LT(closed_aperture, 1.5);
  EXPECT_LT(worst_closure, closed_aperture + 0.1) << "a bilabial whose lips stay apart (mm)";
  EXPECT_GT(weakest_opening, rest + 5.0) << "an open vowel whose lips barely part (mm; rest " << rest << " mm)";

  // Pixels: the mouth region shows the dark cavity at the widest open vowel and not at the
  // firmest bilabial closure, and looks different. (Its mean luminance is no test: in the head
  // framing the lit teeth and tongue fill as much of the opening as the shadow does, and the
  // opening between the inner lip markers is brighter than the lips that close it.)
  const Eigen::AlignedBox2f mouth = MouthBox(width, height);
  const render::Image open_image = render::DecodeMovieFrame(movie, open_frame);
  const render::Image closed_image = render::DecodeMovieFrame(movie, closed_frame);
  const RegionStats open = Stats(open_image, mouth), closed = Stats(closed_image, mouth);
  EXPECT_GT(open.dark_share, closed.dark_share + 0.03)
      << "open frame " << open_frame << ": " << open.dark_share << ", closed frame " << closed_frame << ": "
      << closed.dark_share;
  double change = 0;
  int n = 0;
  for (int y = std::max(0, int(mouth.min().y())); y < std::min(height, int(mouth.max().y())); ++y)
    for (int x = std::max(0, int(mouth.min().x())); x < std::min(width, int(mouth.max().x())); ++x, ++n)
      for (int c = 0; c < 3; ++c) change += std::abs(int(open_image.Pixel(x, y)[c]) - int(closed_image.Pixel(x, y)[c])) / 255.0;
  EXPECT_GT(change / (3 * std::max(n, 1)), 0.06) << "the mouth region barely changes between open and closed";
}

TEST_F(SayCliTest, EnglishSentenceGivesASyncedMovieWhoseMouthFollowsThePhones) {
  const fs::path movie = Dir() / "birch.mp4";
  const auto run = RunViaface("say --face builtin \"The birch canoe slid on the smooth planks.\" --codex " + Quote(EnglishCodex()) +
                              " --head fixed --also wav,csv,textgrid,vpt --explain -o " + Quote(movie));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  CheckSayOutputs(movie, 640, 480, EnglishCodex());
  // --explain: one line per phone of the TextGrid, naming the back-off level.
  const auto labels = corpus::ReadLabels(Dir() / "birch.TextGrid");
  EXPECT_EQ(Lines(run.output), static_cast<int>(labels.Find("phones")->labels.size())) << run.output;
  EXPECT_NE(run.output.find("triphone"), std::string::npos);
}

TEST_F(SayCliTest, JapaneseRomajiGivesASyncedMovieWhoseMouthFollowsThePhones) {
  const fs::path movie = Dir() / "mukashi.mp4";
  const auto run = RunViaface("say --face builtin --lang ja \"mukashi mukashi aru tokoro ni\" --codex " + Quote(JapaneseCodex()) +
                              " --head fixed --size 320x240 --also wav,csv,textgrid,vpt -o " + Quote(movie));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  CheckSayOutputs(movie, 320, 240, JapaneseCodex());
  // auto detects the romaji as Japanese.
  const auto automatic = RunViaface("say --face builtin \"mukashi mukashi aru tokoro ni\" --codex " + Quote(JapaneseCodex()) +
                                    " --audio none --size 160x120 -o " + Quote(Dir() / "mukashi-auto.mp4"));
  EXPECT_EQ(automatic.exit_code, 0) << automatic.output;
}

// The log RMS (natural log) of each 1/60 s frame of a recording.
std::vector<double> FrameLogRms(const corpus::Audio& audio, int frames) {
  std::vector<double> out(frames, -20.0);
  for (int f = 0; f < frames; ++f) {
    const auto a = static_cast<std::size_t>(std::llround(f * audio.rate_hz / 60.0));
    const auto b = std::min(audio.samples.size(), static_cast<std::size_t>(std::llround((f + 1) * audio.rate_hz / 60.0)));
    double energy = 0;
    for (std::size_t i = a; i < b; ++i) energy += double(audio.samples[i]) * audio.samples[i];
    if (b > a) out[f] = 0.5 * std::log(energy / double(b - a) + 1e-12);
  }
  return out;
}

// --audio face: the sound is made from the face motion itself, so it must be in the movie, as
// long as the video, audible, and louder where the lips are apart than where they meet.
TEST_F(SayCliTest, AudioFromTheFaceIsSyncedAndLoudestWhereTheMouthIsOpen) {
  const fs::path movie = Dir() / "face-audio.mp4";
  const auto run = RunViaface("say --face builtin \"Bob bought a big bag of bagels, and papa may buy a map.\" --audio face --codex " +
                              Quote(EnglishCodex()) + " --acoustic-model " + Quote(EnglishAcousticModel()) +
                              " --head fixed --size 160x120 --also wav,csv,textgrid -o " + Quote(movie));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const render::MovieInfo info = render::ProbeMovie(movie);
  ASSERT_TRUE(info.has_audio);
  EXPECT_EQ(info.audio_codec, "aac");
  EXPECT_NEAR(info.audio_duration_s, info.video_duration_s, 1.0 / 60.0) << "audio and video durations differ";
  const corpus::Audio wav = corpus::ReadAudio(Dir() / "face-audio.wav");
  EXPECT_EQ(wav.rate_hz, 16000);
  EXPECT_NEAR(wav.duration_s(), info.video_frames / 60.0, 1.0 / wav.rate_hz);
  float peak = 0;
  for (float x : wav.samples) {
    ASSERT_TRUE(std::isfinite(x));
    peak = std::max(peak, std::abs(x));
  }
  EXPECT_GT(peak, 0.05f) << "the speech from the face is silent";
  // Never at full scale: predictions are held inside the model's training range and the
  // synthesis soft-limits its peaks (a wide-open "pa" was extrapolated into clipping before).
  EXPECT_LT(peak, 0.995f) << "the speech from the face clips";

  // Loudness against the lips: frame log RMS correlates with the lip aperture of the CSV, and
  // open vowels are louder than bilabials by a wide margin.
  const corpus::MarkerTrack csv = corpus::ReadMarkerFile(Dir() / "face-audio.csv");
  const Eigen::VectorXd aperture = synth::LipAperture(csv);
  const std::vector<double> loudness = FrameLogRms(wav, csv.frame_count());
  double sa = 0, sl = 0, saa = 0, sll = 0, sal = 0;
  const int n = csv.frame_count();
  for (int f = 0; f < n; ++f) {
    sa += aperture[f], sl += loudness[f], saa += aperture[f] * aperture[f];
    sll += loudness[f] * loudness[f], sal += aperture[f] * loudness[f];
  }
  const double r = (n * sal - sa * sl) / std::sqrt((n * saa - sa * sa) * (n * sll - sl * sl));
  EXPECT_GT(r, 0.4) << "speech from the face barely follows the mouth";
  const corpus::Labels labels = corpus::ReadLabels(Dir() / "face-audio.TextGrid");  // named: Find points into it
  const corpus::LabelTier* phones = labels.Find("phones");
  ASSERT_NE(phones, nullptr);
  double open = 0, closed = 0;
  int open_n = 0, closed_n = 0;
  for (const auto& label : phones->labels) {
    for (int f = int(std::ceil(label.start_s * 60)); f < std::min(n, int(std::ceil(label.end_s * 60))); ++f) {
      if (IsOpenVowel(label.text)) open += loudness[f], ++open_n;
      if (IsBilabial(label.text)) closed += loudness[f], ++closed_n;
    }
  }
  ASSERT_GT(open_n, 0);
  ASSERT_GT(closed_n, 0);
  EXPECT_GT(open / open_n, closed / closed_n + std::log(3.0)) << "open vowels are not 10 dB louder than bilabials";
}

TEST_F(SayCliTest, TwoRunsGiveByteIdenticalFiles) {
  for (const std::string name : {"one", "two"}) {
    const auto run = RunViaface("say --face builtin \"Bob bought a big bag.\" --codex " + Quote(EnglishCodex()) +
                                " --size 160x120 --also wav,csv,textgrid,vpt -o " + Quote(Dir() / (name + ".mp4")));
    ASSERT_EQ(run.exit_code, 0) << run.output;
  }
  for (const std::string ext : {".mp4", ".wav", ".csv", ".TextGrid", ".vpt"})
    EXPECT_TRUE(Contents(Dir() / ("one" + ext)) == Contents(Dir() / ("two" + ext))) << ext << " differs";
  for (const std::string name : {"face-one", "face-two"}) {
    const auto run = RunViaface("say --face builtin \"Bob bought a big bag.\" --audio face --acoustic-model " +
                                Quote(EnglishAcousticModel()) + " --codex " + Quote(EnglishCodex()) +
                                " --size 160x120 --also wav -o " + Quote(Dir() / (name + ".mp4")));
    ASSERT_EQ(run.exit_code, 0) << run.output;
  }
  for (const std::string ext : {".mp4", ".wav"})
    EXPECT_TRUE(Contents(Dir() / ("face-one" + ext)) == Contents(Dir() / ("face-two" + ext))) << ext << " differs";
}

TEST_F(SayCliTest, ALongTextIsSpokenInChunksThatStayInSync) {
  std::string text;
  for (int i = 0; i < 6; ++i) text += "Bob bought a big bag of bagels, and papa may buy a map. ";
  std::ofstream(Dir() / "long.txt") << text;
  const fs::path movie = Dir() / "long.mkv";
  const auto run = RunViaface("say --face builtin --text-file " + Quote(Dir() / "long.txt") + " --codex " +
                              Quote(EnglishCodex()) + " --chunk-words 8 --size 64x48 --preset ultrafast -o " + Quote(movie));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const render::MovieInfo info = render::ProbeMovie(movie);
  EXPECT_GT(info.video_duration_s, 15.0);
  EXPECT_EQ(info.audio_codec, "pcm_s16le");
  EXPECT_NEAR(info.audio_duration_s, info.video_duration_s, 1.0 / 60.0);
}

TEST_F(SayCliTest, SilentMovieAndTheSummaryLine) {
  const fs::path movie = Dir() / "silent.mp4";
  // Without --quiet: the summary line.
  const auto run = viaface::testing::RunShell(std::string(VIAFACE_BINARY) +
                                              " say --face builtin \"Papa may buy a map.\" --audio none --codex " +
                                              Quote(EnglishCodex()) + " --size 160x120 -o " + Quote(movie));
  const std::string& output = run.output;
  ASSERT_EQ(run.exit_code, 0) << output;
  EXPECT_NE(output.find("viaface: wrote"), std::string::npos) << output;
  EXPECT_NE(output.find("back-off: triphone"), std::string::npos) << output;
  const render::MovieInfo info = render::ProbeMovie(movie);
  EXPECT_TRUE(info.has_video);
  EXPECT_FALSE(info.has_audio);
}

// The look of a talking face: --aspect picks the 16:9 size, the head moves with the voice by
// default and not with --head fixed, and a seed gives the same movie twice.
TEST_F(SayCliTest, AspectHeadMotionAndSeed) {
  const std::string say = "say --face builtin \"Papa may buy a map.\" --audio none --preset ultrafast --codex " + Quote(EnglishCodex());
  const auto wide = RunViaface(say + " --aspect 16:9 --framing shoulders -o " + Quote(Dir() / "wide.mp4"));
  ASSERT_EQ(wide.exit_code, 0) << wide.output;
  const render::MovieInfo info = render::ProbeMovie(Dir() / "wide.mp4");
  EXPECT_EQ(info.width, 1280);
  EXPECT_EQ(info.height, 720);

  auto movie = [&](const std::string& name, const std::string& options) {
    const auto run = RunViaface(say + " --size 160x120 " + options + " -o " + Quote(Dir() / (name + ".mp4")));
    EXPECT_EQ(run.exit_code, 0) << run.output;
    return Dir() / (name + ".mp4");
  };
  const fs::path natural = movie("natural", ""), again = movie("again", ""), fixed = movie("fixed", "--head fixed");
  const fs::path other = movie("other-seed", "--seed 8");
  EXPECT_TRUE(Contents(natural) == Contents(again)) << "the same seed gave another movie";
  auto difference = [](const render::Image& a, const render::Image& b) {
    double sum = 0;
    for (std::size_t i = 0; i < a.rgb.size(); ++i) sum += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
    return sum / a.rgb.size();
  };
  const int middle = render::ProbeMovie(natural).video_frames / 2;
  EXPECT_GT(difference(render::DecodeMovieFrame(natural, middle), render::DecodeMovieFrame(fixed, middle)), 0.3)
      << "the head does not move with --head natural";
  EXPECT_GT(difference(render::DecodeMovieFrame(natural, middle), render::DecodeMovieFrame(other, middle)), 0.05)
      << "another seed gave the same head drift";
}

TEST_F(SayCliTest, LookOptionsAreCheckedAndDocumented) {
  const fs::path dir = Dir() / "bad-look";
  fs::create_directories(dir);
  const std::string codex = " --codex " + Quote(EnglishCodex());
  for (const std::string bad : {"--framing torso", "--blink maybe", "--gaze sometimes", "--aspect 21:9",
                                "--aspect 16:9 --size 320x180"}) {
    const auto run = RunViaface("say --face builtin \"Bob.\" " + bad + codex + " -o " + Quote(dir / "x.mp4"));
    EXPECT_EQ(run.exit_code, 2) << bad << "\n" << run.output;
    EXPECT_NE(run.output.find(bad.substr(0, bad.find(' '))), std::string::npos) << bad << "\n" << run.output;
    EXPECT_FALSE(fs::exists(dir / "x.mp4"));
  }
  const auto help = RunViaface("say --help");
  for (const char* text : {"--framing", "--blink", "--gaze", "--seed", "--aspect", "16:9", "auto (the most complete face"})
    EXPECT_NE(help.output.find(text), std::string::npos) << text;
}

// One clear line, the exit code, and nothing left behind; an existing output survives.
void ExpectRefused(const std::string& args, int exit_code, const std::string& expected, const fs::path& dir) {
  const fs::path movie = dir / "refused.mp4";
  std::ofstream(movie) << "precious";
  const auto run = RunViaface("say --face builtin " + args + " --size 160x120 --also wav,csv,textgrid,vpt -o " + Quote(movie));
  EXPECT_EQ(run.exit_code, exit_code) << args << "\n" << run.output;
  EXPECT_EQ(Lines(run.output), 1) << args << "\n" << run.output;
  EXPECT_NE(run.output.find(expected), std::string::npos) << args << "\n" << run.output;
  EXPECT_EQ(Contents(movie), "precious") << "the existing movie was clobbered";
  for (const char* ext : {".wav", ".csv", ".TextGrid", ".vpt"})
    EXPECT_FALSE(fs::exists(fs::path(movie).replace_extension(ext))) << ext << " left behind: " << args;
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << "temporary left: " << entry.path();
  fs::remove(movie);
}

TEST_F(SayCliTest, BadTextIsRefusedWithOneLine) {
  const fs::path dir = Dir() / "bad-text";
  fs::create_directories(dir);
  const std::string codex = " --codex " + Quote(EnglishCodex());
  ExpectRefused("\"\"" + codex, 1, "nothing to say", dir);
  ExpectRefused("\" ?! ... ,\"" + codex, 1, "nothing to say", dir);
  ExpectRefused("\"東京へ行きます\"" + codex, 1, "viaface: error: text", dir);
  ExpectRefused("--lang ja \"東京へ\" --codex " + Quote(JapaneseCodex()), 1, "viaface: error:", dir);
  ExpectRefused(codex, 2, "say needs the text", dir);
}

TEST_F(SayCliTest, BadCodexesAndOptionsAreRefusedWithOneLine) {
  const fs::path dir = Dir() / "bad-codex";
  fs::create_directories(dir);
  // A codex lacking phones: named, with the phone it lacks.
  ExpectRefused("\"The birch canoe slid on the smooth planks.\" --codex " + Quote(TinyCodex()), 1,
                TinyCodex().string(), dir);
  // A truncated codex file: named, with the byte.
  const std::string bytes = Contents(EnglishCodex());
  std::ofstream(dir / "cut.codex", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  ExpectRefused("\"Bob.\" --codex " + Quote(dir / "cut.codex"), 1, "cut.codex", dir);
  ExpectRefused("\"Bob.\" --codex " + Quote(dir / "missing.codex"), 1, "missing.codex", dir);
  // A Japanese codex for English text: phones it cannot express.
  ExpectRefused("--lang en \"Bob thinks.\" --codex " + Quote(JapaneseCodex()), 1, "viaface: error:", dir);
  ExpectRefused("\"Bob.\" --audio none --codex " + Quote(EnglishCodex()), 2, "--also wav", dir);
  ExpectRefused("\"Bob.\" --also mp3 --codex " + Quote(EnglishCodex()), 2, "--also 'mp3'", dir);
  ExpectRefused("\"Bob.\" --head sideways --codex " + Quote(EnglishCodex()), 2, "--head", dir);
}

TEST_F(SayCliTest, AudioFromTheFaceIsRefusedClearlyWhenTheModelDoesNotFit) {
  const fs::path dir = Dir() / "bad-acoustics";
  fs::create_directories(dir);
  const std::string say = "\"Bob.\" --audio face --codex " + Quote(EnglishCodex());
  // A model of other inputs: named, with the markers it wants.
  ExpectRefused(say + " --acoustic-model " + Quote(OtherMarkersAcousticModel()), 1,
                OtherMarkersAcousticModel().string() + ": inputs", dir);
  ExpectRefused(say + " --acoustic-model " + Quote(OtherMarkersAcousticModel()), 1, "UL", dir);
  // A truncated model file and a missing one: named.
  const std::string bytes = Contents(EnglishAcousticModel());
  std::ofstream(dir / "cut.acm", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  ExpectRefused(say + " --acoustic-model " + Quote(dir / "cut.acm"), 1, "cut.acm", dir);
  ExpectRefused(say + " --acoustic-model " + Quote(dir / "missing.acm"), 1, "missing.acm", dir);
  // A model without --audio face is a usage error.
  ExpectRefused("\"Bob.\" --acoustic-model " + Quote(EnglishAcousticModel()) + " --codex " + Quote(EnglishCodex()), 2,
                "--acoustic-model", dir);
}

// The one test that uses the default codex: the first run builds the default English corpus and
// codex into $VIAFACE_CACHE (about a minute on 2 cores), later runs find them cached.

// --also visemes and glb: every file is made from the movie's own motion and phones, on the
// movie's clock (the viseme events within the movie, the glb's animation as long as the movie,
// the audio beside it the movie's audio).
TEST_F(SayCliTest, VisemeTracksAndGlbFollowTheMovie) {
  const fs::path movie = Dir() / "export.mp4";
  const auto run = RunViaface("say --face builtin \"Bob bought a big bag of apples.\" --head fixed --preset ultrafast "
                              "--size 160x120 --also visemes,glb,textgrid --codex " + Quote(EnglishCodex()) + " -o " +
                              Quote(movie));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const render::MovieInfo info = render::ProbeMovie(movie);
  const double duration = info.video_frames / 60.0;
  const std::string stem = (Dir() / "export").string();

  // Azure: one event per phone, IDs 0–21, offsets increasing inside the movie, the phones' own.
  const corpus::Labels labels = corpus::ReadLabels(stem + ".TextGrid");
  const auto& phones = labels.Find("phones")->labels;
  const nlohmann::json azure = nlohmann::json::parse(Contents(stem + ".azure.json"));
  ASSERT_EQ(azure.size(), phones.size());
  for (std::size_t i = 0; i < azure.size(); ++i) {
    const int id = azure[i]["visemeId"];
    EXPECT_TRUE(id >= 0 && id <= 21) << i;
    EXPECT_NEAR(azure[i]["audioOffsetMs"].get<double>(), 1000 * phones[i].start_s, 1.0) << i;
    if (phones[i].text == "b") {
      EXPECT_EQ(id, 21) << i;  // p b m
    }
    if (phones[i].text == "pau") {
      EXPECT_EQ(id, 0) << i;
    }
  }
  // Polly: JSON lines, viseme marks in ms.
  std::istringstream polly(Contents(stem + ".polly.jsonl"));
  int visemes = 0;
  for (std::string line; std::getline(polly, line);) {
    const nlohmann::json mark = nlohmann::json::parse(line);
    if (mark["type"] != "viseme") continue;
    ++visemes;
    EXPECT_LE(mark["time"].get<int>(), 1000 * duration);
  }
  EXPECT_EQ(visemes, static_cast<int>(phones.size()));
  // Rhubarb: the last line is the movie's end, X.
  const std::string tsv = Contents(stem + ".rhubarb.tsv");
  char end[32];
  std::snprintf(end, sizeof end, "%.2f\tX\n", std::floor(duration * 100) / 100);
  EXPECT_TRUE(tsv.ends_with(end)) << tsv;
  const nlohmann::json rhubarb = nlohmann::json::parse(Contents(stem + ".rhubarb.json"));
  EXPECT_EQ(rhubarb["metadata"]["soundFile"], "export.wav");
  // Oculus: a row a frame.
  EXPECT_EQ(Lines(Contents(stem + ".oculus.csv")), info.video_frames + 1);

  // glb: the 7 components and the blink as morph targets, the animation as long as the movie.
  const render::GltfSummary glb = render::ReadGlbSummary(stem + ".glb");
  EXPECT_EQ(glb.target_count, 8);
  EXPECT_EQ(glb.target_names.back(), "blink");
  EXPECT_NEAR(glb.animation_duration_s, duration, 1.0 / 60.0);
  EXPECT_EQ(glb.extras.at("audio"), "export.wav");
  const corpus::Audio beside = corpus::ReadAudio(stem + ".wav");
  EXPECT_NEAR(beside.duration_s(), info.audio_duration_s, 0.03);
}

// viaface ARGS (not quiet) with `environment` before it, e.g. "VIAFACE_WEB_BUNDLE=/nowhere".
viaface::testing::RunResult RunWithEnvironment(const std::string& environment, const std::string& args) {
  return viaface::testing::RunShell(environment + " " + std::string(VIAFACE_BINARY) + " " + args);
}

// An export name say does not know is a usage error before anything is made; an export that
// cannot be made (the web viewer not installed, the ARKit rig's data missing) is warned of before
// rendering and is an error after it (exit 1), and the movie and the other files are still written.
TEST_F(SayCliTest, ExportsThatCannotBeMadeAreErrorsButTheMovieStays) {
  const std::string say = "say --face builtin \"Papa may buy a map.\" --audio none --preset ultrafast --size 160x120 "
                          "--codex " + Quote(EnglishCodex());
  const auto unknown = RunViaface(say + " --also glb,fbx -o " + Quote(Dir() / "unknown.mp4"));
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("--also 'fbx'"), std::string::npos) << unknown.output;
  EXPECT_NE(unknown.output.find("arkit, visemes, glb, web"), std::string::npos) << unknown.output;
  EXPECT_FALSE(fs::exists(Dir() / "unknown.mp4"));

  const auto bad_rig = RunViaface(say + " --also arkit --arkit-rig blender -o " + Quote(Dir() / "rig.mp4"));
  EXPECT_EQ(bad_rig.exit_code, 2) << bad_rig.output;
  EXPECT_NE(bad_rig.output.find("expected makehuman or ict"), std::string::npos) << bad_rig.output;
  EXPECT_FALSE(fs::exists(Dir() / "rig.mp4"));

  const fs::path web = Dir() / "web.mp4";
  const auto no_viewer = RunWithEnvironment("VIAFACE_WEB_BUNDLE=" + Quote(Dir() / "no-bundle.js"),
                                            say + " --also glb,web -o " + Quote(web));
  EXPECT_EQ(no_viewer.exit_code, 1) << no_viewer.output;
  EXPECT_NE(no_viewer.output.find("viaface: warning: --also web:"), std::string::npos) << no_viewer.output;
  EXPECT_NE(no_viewer.output.find("viaface: error: --also web:"), std::string::npos) << no_viewer.output;
  EXPECT_NE(no_viewer.output.find("no-bundle.js"), std::string::npos) << no_viewer.output;
  EXPECT_TRUE(render::ProbeMovie(web).has_video);
  EXPECT_TRUE(fs::is_regular_file(Dir() / "web.glb"));
  EXPECT_FALSE(fs::exists(Dir() / "web.html"));

  const fs::path arkit = Dir() / "arkit.mp4";
  const auto no_rig = RunWithEnvironment("VIAFACE_ASSETS=", say + " --assets " + Quote(Dir() / "no-assets") +
                                                                " --also arkit,visemes -o " + Quote(arkit));
  EXPECT_EQ(no_rig.exit_code, 1) << no_rig.output;
  EXPECT_NE(no_rig.output.find("viaface: error: --also arkit:"), std::string::npos) << no_rig.output;
  EXPECT_NE(no_rig.output.find("no-assets"), std::string::npos) << no_rig.output;
  EXPECT_TRUE(render::ProbeMovie(arkit).has_video);
  EXPECT_TRUE(fs::is_regular_file(Dir() / "arkit.rhubarb.tsv"));
  EXPECT_FALSE(fs::exists(Dir() / "arkit.arkit.csv"));
}

// --also arkit on the person face: Live Link Face's CSV, a row a frame, every weight in [0, 1],
// the fit reported; and --morphs arkit puts the rig's 52 shapes in the glb with those weights.
class SayExportsDataTest : public SayCliTest {};
TEST_F(SayExportsDataTest, ArkitWeightsAndArkitMorphsForThePersonFace) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const fs::path movie = Dir() / "arkit.mp4";
  const auto run = RunWithEnvironment("VIAFACE_ASSETS=" + Quote(assets),
                                      "say --face person \"Bob bought a big bag of apples.\" --preset ultrafast "
                                      "--size 160x120 --also arkit,glb --morphs arkit --codex " +
                                          Quote(EnglishCodex()) + " -o " + Quote(movie));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("ARKit fit on rig 'makehuman': "), std::string::npos) << run.output;
  const render::MovieInfo info = render::ProbeMovie(movie);
  const std::string stem = (Dir() / "arkit").string();
  const synth::LiveLinkCsv csv = synth::ParseLiveLinkCsv(Contents(stem + ".arkit.csv"), 60.0, stem + ".arkit.csv");
  ASSERT_EQ(csv.track.weights.rows(), info.video_frames);
  EXPECT_GE(csv.track.weights.minCoeff(), 0.0);
  EXPECT_LE(csv.track.weights.maxCoeff(), 1.0);
  const int jaw = viaface::face::ArkitShapeIndex("jawOpen");
  EXPECT_GT(csv.track.weights.col(jaw).maxCoeff(), 0.2) << "the jaw never opens";
  const nlohmann::json json = nlohmann::json::parse(Contents(stem + ".arkit.json"));
  EXPECT_EQ(json["frames"], info.video_frames);
  const render::GltfSummary glb = render::ReadGlbSummary(stem + ".glb");
  EXPECT_EQ(glb.target_count, 52);
  EXPECT_EQ(glb.target_names.front(), "eyeBlinkLeft");
  EXPECT_NEAR(glb.animation_duration_s, info.video_frames / 60.0, 1.0 / 60.0);
  ASSERT_EQ(glb.weights.cols(), 52);
  EXPECT_GE(glb.weights.minCoeff(), 0.0f);
}

TEST(SayDefaultCodexCliTest, TheBirchCanoeSentenceOnAFreshMachine) {
  const fs::path dir = viaface::testing::ScratchDir("say-default");
  const fs::path movie = dir / "say.mp4";
  const auto run = RunViaface("say --face builtin \"The birch canoe slid on the smooth planks.\" --head fixed "
                              "--also wav,csv,textgrid,vpt -o " + Quote(movie));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  // The codex say used (built by the run above, now found in the cache).
  CheckSayOutputs(movie, 640, 480, synth::EnsureDefaultCodex(Builtin(), "en").path);
  fs::remove_all(dir);
}

}  // namespace
