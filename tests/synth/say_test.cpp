#include "viaface/synth/say.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

#include "small_corpus.h"
#include "viaface/base/error.h"
#include "viaface/codex/codex_file.h"
#include "viaface/codex/viapoint_stream.h"
#include "viaface/corpus/audio.h"
#include "viaface/corpus/corpus_manifest.h"
#include "viaface/corpus/labels.h"
#include "viaface/corpus/marker_file.h"
#include "viaface/face/builtin_head.h"
#include "viaface/render/movie_writer.h"
#include "viaface/synth/codex_training.h"
#include "viaface/synth/corpus_simulation.h"
#include "viaface/synth/gestural_model.h"
#include "viaface/synth/viapoint_coding.h"

namespace viaface::synth {
namespace {

namespace fs = std::filesystem;

const face::FaceModel& Model() { return testing::BuiltinFace(); }

// Sentences rich in bilabials and open vowels, and covering every viseme class of flite's
// inventory, so the phone-mapping check passes for English text.
SimulationScript Script() {
  return {{{"en_a", "en", "Bob bought a big bag of bagels."},
           {"en_b", "en", "Papa may buy a pair of purple boots."},
           {"en_c", "en", "The quick brown fox jumps over the lazy dog."},
           {"en_d", "en", "Thank you for the measure of joy and the usual vision."},
           {"en_e", "en", "Oil boils in the choice pot, and the cow ate hay."},
           {"en_f", "en", "Who would push the wool hook with a thin thumb?"}}};
}

// One small simulated corpus and its codex (FOLDER/say.codex) for the whole suite (six
// sentences, about 15 s), a fixture.
std::unique_ptr<testing::SmallCorpus> NewCorpus() {
  return std::make_unique<testing::SmallCorpus>("say", Script(), testing::SmallCorpusOptions(5), [](const fs::path& folder) {
    CodexTrainingOptions training = DefaultCodexTrainingOptions(Model());
    training.build.threads = 2;
    codex::WriteCodexFile(folder / "say.codex", BuildCodexFromCorpus(corpus::LoadCorpus(folder / "corpus"), training));
  });
}

TEST(MakeFixtures, SayCorpusAndCodex) {
  const auto made = NewCorpus();
  EXPECT_EQ(made->Load().utterance_count(), 6);
  EXPECT_GT(codex::ReadCodexFile(made->FixtureDir() / "say.codex").tokens().size(), 100u);
}

class SayTest : public testing::SmallCorpusSuite<NewCorpus> {
 protected:
  static const codex::Codex& Codex() {
    static const codex::Codex codex = codex::ReadCodexFile(Fixture().FixtureDir() / "say.codex");
    return codex;
  }
};

// Phones with durations (s), laid end to end from `start`.
std::vector<codex::TargetPhone> Timed(const std::vector<std::pair<std::string, double>>& phones, double start = 0) {
  std::vector<codex::TargetPhone> out;
  for (const auto& [phone, duration] : phones) {
    out.push_back({phone, start, start + duration});
    start += duration;
  }
  return out;
}

// The smallest and largest lip aperture (mm) over the frames of a target phone.
std::pair<double, double> ApertureRange(const corpus::MarkerTrack& track, const codex::TargetPhone& phone) {
  const Eigen::VectorXd aperture = LipAperture(track);
  double lo = 1e9, hi = -1e9;
  for (int f = 0; f < aperture.size(); ++f) {
    const double t = track.time_of_frame(f);
    if (t < phone.start_s || t >= phone.end_s) continue;
    lo = std::min(lo, aperture[f]);
    hi = std::max(hi, aperture[f]);
  }
  return {lo, hi};
}

TEST_F(SayTest, LipsCloseAtBilabialsAndOpenAtOpenVowels) {
  // "bob, pa, ma": a sequence the corpus never said as a whole.
  const auto phones = Timed({{"pau", 0.25},
                             {"b", 0.08},
                             {"aa", 0.18},
                             {"b", 0.09},
                             {"pau", 0.15},
                             {"p", 0.09},
                             {"aa", 0.2},
                             {"m", 0.1},
                             {"aa", 0.22},
                             {"pau", 0.3}});
  const PhoneTrajectory t = SynthesiseTrajectory(Codex(), phones, 60.0);
  // The lips close during every bilabial (the simulated speaker's rest aperture is about
  // 2.8 mm) and open by more than 15 mm in every open vowel.
  for (std::size_t i : {1u, 3u, 5u, 7u})
    EXPECT_LT(ApertureRange(t.markers, phones[i]).first, 1.5) << "bilabial " << phones[i].phone << " at " << phones[i].start_s;
  for (std::size_t i : {2u, 6u, 8u})
    EXPECT_GT(ApertureRange(t.markers, phones[i]).second, 15.0) << "open vowel at " << phones[i].start_s;
  ASSERT_EQ(t.selection.units.size(), phones.size());
}

TEST_F(SayTest, EveryBilabialClosesToTheCodexClosedAperture) {
  const double closed = CodexClosedLipAperture(Codex());
  EXPECT_GE(closed, 0.0);
  EXPECT_LT(closed, 1.5);  // the simulated closures reach 0.3–0.6 mm
  // Fast speech: short bilabials between open vowels, where the spline rounds closures off.
  const auto phones = Timed({{"pau", 0.2}, {"aa", 0.12}, {"b", 0.05}, {"aa", 0.1}, {"m", 0.05}, {"ae", 0.1},
                             {"p", 0.05}, {"ay", 0.12}, {"b", 0.05}, {"aa", 0.1}, {"pau", 0.2}});
  const PhoneTrajectory loose = SynthesiseTrajectory(Codex(), phones, 240.0, {}, nullptr, false);
  const PhoneTrajectory tight = SynthesiseTrajectory(Codex(), phones, 240.0);
  EXPECT_EQ(tight.closures.bilabials, 4);
  EXPECT_EQ(loose.closures.enforced, 0);
  double loosest = 0;
  for (std::size_t i : {2u, 4u, 6u, 8u}) {
    loosest = std::max(loosest, ApertureRange(loose.markers, phones[i]).first);
    EXPECT_LT(ApertureRange(tight.markers, phones[i]).first, closed + 0.1) << phones[i].phone << " at " << phones[i].start_s;
    EXPECT_GT(ApertureRange(tight.markers, phones[i + 1]).second, 8.0) << "the vowel after it still opens";
  }
  EXPECT_GT(loosest, closed + 0.5) << "the planted sequence should need the constraint";
  EXPECT_GE(tight.closures.enforced, 1);
  // Away from the bilabials the trajectory is what unit selection made.
  const auto pause = ApertureRange(tight.markers, phones.front()), pause_loose = ApertureRange(loose.markers, phones.front());
  EXPECT_NEAR(pause.first, pause_loose.first, 0.05);
}

TEST_F(SayTest, FrameCountIsTheRoundedDurationAtAnyRate) {
  const auto phones = Timed({{"pau", 0.2}, {"m", 0.1}, {"iy", 0.234}, {"pau", 0.2}}, 1.5);  // 0.734 s from 1.5 s
  for (const double fps : {60.0, 25.0, 29.97}) {
    const PhoneTrajectory t = SynthesiseTrajectory(Codex(), phones, fps);
    EXPECT_EQ(t.markers.frame_count(), std::lround(0.734 * fps)) << fps;
    EXPECT_EQ(t.channels.rows(), t.markers.frame_count());
    EXPECT_EQ(t.channels.cols(), Codex().channel_count());
    EXPECT_DOUBLE_EQ(t.markers.rate_hz, fps);
    EXPECT_DOUBLE_EQ(t.markers.start_time_s, 1.5);
    EXPECT_TRUE(t.markers.positions.allFinite());
    for (const auto& m : t.markers.markers) EXPECT_EQ(m.role, corpus::MarkerRole::kFace);
  }
  // The markers are the output map of the channels (coefficient basis): μp + B c.
  const PhoneTrajectory t = SynthesiseTrajectory(Codex(), phones, 60.0);
  const auto& ch = Codex().channels();
  const Eigen::VectorXd expected = ch.output_offset + ch.output_map * t.channels.row(10).transpose();
  EXPECT_LT((t.markers.positions.row(10).transpose() - expected).norm(), 1e-9);
}

TEST_F(SayTest, UnknownPhoneIsAnInputError) {
  EXPECT_THROW(SynthesiseTrajectory(Codex(), Timed({{"pau", 0.2}, {"xx", 0.1}, {"pau", 0.2}}), 60.0), InputError);
  EXPECT_THROW(SynthesiseTrajectory(Codex(), {}, 60.0), InputError);
}

TEST_F(SayTest, RetargetingToTheCodexOwnModelChangesNothing) {
  const auto phones = Timed({{"pau", 0.2}, {"b", 0.1}, {"aa", 0.2}, {"pau", 0.2}});
  const PhoneTrajectory plain = SynthesiseTrajectory(Codex(), phones, 60.0);
  const PhoneTrajectory same = SynthesiseTrajectory(Codex(), phones, 60.0, {}, &Model());
  ASSERT_EQ(same.markers.marker_count(), plain.markers.marker_count());
  for (int m = 0; m < same.markers.marker_count(); ++m) {
    const int p = plain.markers.IndexOf(same.markers.markers[m].name);
    ASSERT_GE(p, 0);
    EXPECT_LT((same.markers.positions.middleCols(3 * m, 3) - plain.markers.positions.middleCols(3 * p, 3)).norm(), 1e-12);
  }
  EXPECT_TRUE(RetargetToModel(Codex(), Model()).identity);
}

TEST_F(SayTest, RetargetingAddsTheDisplacementFromTheNeutralFaceToTheOtherFacesRest) {
  // Another face: the built-in one moved 5 mm to its left and 3 mm down, so its rest differs
  // (and so does its fingerprint).
  face::FaceModelSource source = face::MakeBuiltinHeadSource();
  source.name = "builtin-moved";
  for (Eigen::Index v = 0; v < source.postures.rows() / 3; ++v) {
    source.postures.row(3 * v).array() += 5.0;
    source.postures.row(3 * v + 1).array() -= 3.0;
  }
  const face::FaceModel other = face::FaceModel::Build(source);
  const MarkerRetarget retarget = RetargetToModel(Codex(), other);
  EXPECT_FALSE(retarget.identity);
  EXPECT_EQ(retarget.rest, "relaxed posture");

  const auto phones = Timed({{"pau", 0.2}, {"m", 0.1}, {"aa", 0.2}, {"pau", 0.2}});
  const PhoneTrajectory plain = SynthesiseTrajectory(Codex(), phones, 60.0);
  const PhoneTrajectory moved = SynthesiseTrajectory(Codex(), phones, 60.0, {}, &other);
  const auto& names = Codex().channels().marker_names;
  const Eigen::VectorXd& neutral = Codex().channels().neutral_markers;
  const auto& postures = other.posture_names();
  const int relaxed = static_cast<int>(std::find(postures.begin(), postures.end(), "relaxed") - postures.begin());
  ASSERT_LT(relaxed, other.posture_count());
  const Eigen::VectorXd rest = other.face_marker_mean() + other.marker_basis() * other.posture_coefficients().col(relaxed);
  const std::vector<std::string> model_names = FaceMarkerNames(other);
  for (int m = 0; m < moved.markers.marker_count(); ++m) {
    EXPECT_EQ(moved.markers.markers[m].name, model_names[m]);
    const int c = static_cast<int>(std::find(names.begin(), names.end(), model_names[m]) - names.begin());
    ASSERT_LT(c, static_cast<int>(names.size()));
    for (int f = 0; f < moved.markers.frame_count(); f += 7) {
      const Eigen::Vector3d expected = rest.segment<3>(3 * m) + plain.markers.Position(f, c) - neutral.segment<3>(3 * c);
      EXPECT_LT((moved.markers.Position(f, m) - expected).norm(), 1e-9) << model_names[m] << " frame " << f;
    }
  }
  // The moved face's rest is 5 mm to the left: the synthesised pause follows it.
  const int lip = moved.markers.IndexOf("LIP_UPPER");
  EXPECT_NEAR(moved.markers.Position(0, lip).x() - plain.markers.Position(0, plain.markers.IndexOf("LIP_UPPER")).x(),
              5.0, 1.0);
}

TEST_F(SayTest, AFaceLackingACodexMarkerIsRefusedNamingBoth) {
  face::FaceModelSource source = face::MakeBuiltinHeadSource();
  source.name = "builtin-no-cheek";
  std::erase_if(source.markers, [](const face::MarkerBinding& b) { return b.name == "CHEEK_L"; });
  const face::FaceModel other = face::FaceModel::Build(source);
  try {
    SynthesiseTrajectory(Codex(), Timed({{"pau", 0.2}, {"m", 0.1}, {"pau", 0.2}}), 60.0, {}, &other);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("CHEEK_L"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("builtin-no-cheek"), std::string::npos) << e.what();
  }
}

std::string Bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

SayOptions SmallMovie() {
  SayOptions options;
  options.render.width = 96;
  options.render.height = 72;
  options.x264_preset = "ultrafast";
  return options;
}

TEST_F(SayTest, ChunksJoinOnFrameBoundariesAndAudioStaysInSync) {
  const fs::path dir = Dir() / "chunks";
  fs::create_directories(dir);
  SayOptions options = SmallMovie();
  options.chunk_words = 3;  // "Bob bought a | big bag. | ..." several chunks
  options.also = {dir / "a.wav", dir / "a.csv", dir / "a.TextGrid", dir / "a.vpt"};
  long last_done = 0;
  int calls = 0;
  options.progress = [&](const SayProgress& p) {
    EXPECT_EQ(p.frames_done, last_done + 1);
    EXPECT_LE(p.frames_done, p.frames_total);
    last_done = p.frames_done;
    ++calls;
  };
  const SaySummary s = SayToMovie(Model(), Codex(), "test codex", "Bob bought a big bag. Papa may buy a pair of boots!",
                                  dir / "a.mp4", options);
  EXPECT_GE(s.chunks, 3);
  EXPECT_EQ(calls, s.frames);
  EXPECT_DOUBLE_EQ(s.duration_s, s.frames / 60.0);
  int units = 0;
  for (int n : s.backoff_counts) units += n;
  EXPECT_EQ(units, s.phones);

  const corpus::Audio wav = corpus::ReadAudio(dir / "a.wav");
  EXPECT_EQ(static_cast<long>(wav.samples.size()), std::lround(s.frames * wav.rate_hz / 60.0));
  EXPECT_NEAR(s.audio_duration_s, s.duration_s, 0.5 / wav.rate_hz);

  const render::MovieInfo info = render::ProbeMovie(dir / "a.mp4");
  EXPECT_EQ(info.video_frames, s.frames);
  EXPECT_NEAR(info.audio_duration_s, info.video_duration_s, 1.0 / 60.0);

  const corpus::Labels labels = corpus::ReadLabels(dir / "a.TextGrid");
  const corpus::LabelTier* phones = labels.Find("phones");
  ASSERT_NE(phones, nullptr);
  ASSERT_NE(labels.Find("words"), nullptr);
  EXPECT_EQ(static_cast<int>(phones->labels.size()), s.phones);
  EXPECT_DOUBLE_EQ(phones->labels.front().start_s, 0.0);
  EXPECT_NEAR(phones->labels.back().end_s, s.duration_s, 1e-9);
  for (std::size_t i = 1; i < phones->labels.size(); ++i)
    EXPECT_NEAR(phones->labels[i].start_s, phones->labels[i - 1].end_s, 1e-9) << "phone " << i;
  std::set<std::string> words;
  for (const auto& w : labels.Find("words")->labels) words.insert(w.text);
  EXPECT_TRUE(words.count("bob") && words.count("boots")) << "words tier";

  const corpus::MarkerTrack csv = corpus::ReadMarkerFile(dir / "a.csv");
  EXPECT_EQ(csv.frame_count(), s.frames);
  EXPECT_EQ(csv.marker_count(), static_cast<int>(FaceMarkerNames(Model()).size()));
  EXPECT_DOUBLE_EQ(csv.rate_hz, 60.0);
  // The face rests between chunks: at every chunk boundary the lips are near the pause aperture.
  const codex::ViaPointStream vpt = codex::ReadViaPointFile(dir / "a.vpt");
  EXPECT_EQ(vpt.header.model_fingerprint, FaceModelFingerprint(Model()));
  EXPECT_NEAR(vpt.header.duration_s, s.duration_s, 1e-9);
  const corpus::MarkerTrack decoded = DecodeViaPointMarkers(vpt, 60.0, &Model(), "a.vpt");
  ASSERT_EQ(decoded.frame_count(), csv.frame_count());
  // The stream decodes to the movie's motion up to its quantisation: values to steps worth
  // 0.15 mm RMS per marker, times to ticks (a via point moves by up to half a tick, 2 ms at 240 Hz).
  double worst = 0, sum = 0;
  int n = 0;
  for (int f = 0; f < csv.frame_count(); ++f)
    for (int m = 0; m < csv.marker_count(); ++m) {
      const double d = (csv.Position(f, m) - decoded.Position(f, decoded.IndexOf(csv.markers[m].name))).norm();
      worst = std::max(worst, d);
      sum += d * d;
      ++n;
    }
  EXPECT_LT(std::sqrt(sum / n), 0.2);
  EXPECT_LT(worst, 1.0);
}

// Silent: flite's unvoiced excitation draws on the C library's rand(), so its waveform repeats
// from one process to the next but not between two calls in one process (say_cli_test compares
// two runs of the binary, audio included).
TEST_F(SayTest, SameInputGivesByteIdenticalFiles) {
  const fs::path dir = Dir() / "determinism";
  fs::create_directories(dir);
  for (const std::string name : {"one", "two"}) {
    SayOptions options = SmallMovie();
    options.audio = SayAudio::kNone;
    options.also = {{}, dir / (name + ".csv"), dir / (name + ".TextGrid"), dir / (name + ".vpt")};
    SayToMovie(Model(), Codex(), "test codex", "Bob bought a big bag.", dir / (name + ".mp4"), options);
  }
  for (const std::string ext : {".mp4", ".csv", ".TextGrid", ".vpt"})
    EXPECT_TRUE(Bytes(dir / ("one" + ext)) == Bytes(dir / ("two" + ext))) << ext;
}

TEST_F(SayTest, NothingToSayAndAudioFaceAreRefusedBeforeAnyOutput) {
  const fs::path dir = Dir() / "refused";
  fs::create_directories(dir);
  SayOptions options = SmallMovie();
  options.also.csv = dir / "x.csv";
  EXPECT_THROW(SayToMovie(Model(), Codex(), "test codex", "", dir / "x.mp4", options), InputError);
  EXPECT_THROW(SayToMovie(Model(), Codex(), "test codex", " ... !? ", dir / "x.mp4", options), InputError);
  options.audio = SayAudio::kFace;
  EXPECT_THROW(SayToMovie(Model(), Codex(), "test codex", "Bob.", dir / "x.mp4", options), UsageError);
  options.audio = SayAudio::kNone;
  options.also.wav = dir / "x.wav";
  EXPECT_THROW(SayToMovie(Model(), Codex(), "test codex", "Bob.", dir / "x.mp4", options), UsageError);
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST_F(SayTest, PunctuationOnlyChunksAreSkippedAndASilentMovieHasNoAudio) {
  const fs::path dir = Dir() / "silent";
  fs::create_directories(dir);
  SayOptions options = SmallMovie();
  options.audio = SayAudio::kNone;
  const SaySummary s = SayToMovie(Model(), Codex(), "test codex", "Bob bought a bag. ... !!! Papa may buy a map.",
                                  dir / "s.mp4", options);
  EXPECT_EQ(s.audio_duration_s, 0.0);
  EXPECT_GE(s.chunks, 2);
  const render::MovieInfo info = render::ProbeMovie(dir / "s.mp4");
  EXPECT_FALSE(info.has_audio);
  EXPECT_EQ(info.video_frames, s.frames);
}

TEST(SayAudio, ParsesTheThreeModes) {
  EXPECT_EQ(SayAudioFromString("tts"), SayAudio::kTts);
  EXPECT_EQ(SayAudioFromString("face"), SayAudio::kFace);
  EXPECT_EQ(SayAudioFromString("none"), SayAudio::kNone);
  EXPECT_THROW(SayAudioFromString("flite"), UsageError);
}

}  // namespace
}  // namespace viaface::synth
