#include "viaface/synth/face_acoustics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <nlohmann/json.hpp>

#include "small_corpus.h"
#include "test_assets.h"
#include "viaface/base/error.h"
#include "viaface/corpus/audio.h"
#include "viaface/corpus/c3d.h"
#include "viaface/corpus/corpus_import.h"
#include "viaface/corpus/corpus_manifest.h"
#include "viaface/synth/corpus_simulation.h"
#include "viaface/synth/viapoint_coding.h"

namespace viaface::synth {
namespace {

namespace fs = std::filesystem;

const face::FaceModel& Model() { return testing::BuiltinFace(); }

SimulationScript Script() {
  return {{{"en_a", "en", "Bob bought a big bag of bagels."},
           {"en_b", "en", "The sea breeze feels cool."},
           {"en_c", "en", "Please bring me my blue umbrella."},
           {"en_d", "en", "A big map of the world hung by the window."},
           {"en_e", "en", "She sells fresh fish on Sunday mornings."},
           {"en_f", "en", "Open the window and let the warm air in."},
           {"en_g", "en", "My mother made a lemon pie for the party."},
           {"en_h", "en", "We watched the boats move slowly down the river."}}};
}

// One small simulated corpus for the suite (eight sentences, about 20 s), with frequent marker
// dropouts so that gaps are certain; a fixture.
std::unique_ptr<testing::SmallCorpus> NewCorpus() {
  SimulationOptions options = testing::SmallCorpusOptions(5);
  options.dropouts_per_minute = 30;
  return std::make_unique<testing::SmallCorpus>("face-acoustics", Script(), options);
}

// The clean corpora of the planted-answer suite (below): FOLDER/corpus with rigid head motion,
// FOLDER/still the same without; no noise, no dropouts.
std::unique_ptr<testing::SmallCorpus> NewPlantedCorpora() {
  SimulationOptions options = testing::SmallCorpusOptions(7);
  options.noise_mm = 0;
  options.dropouts_per_minute = 0;
  SimulationOptions still = options;
  still.head_rotation_deg = 0;
  still.head_translation_mm = 0;
  return std::make_unique<testing::SmallCorpus>("face-acoustics-planted", Script(), options, [still](const fs::path& folder) {
    SimulateCorpus(Model(), Script(), folder / "still", still);
  });
}

TEST(MakeFixtures, FaceAcousticsCorpora) {
  const auto made = NewCorpus(), planted = NewPlantedCorpora();
  EXPECT_EQ(made->Load().utterance_count(), 8);
  EXPECT_EQ(corpus::LoadCorpus(planted->FixtureDir() / "still").utterance_count(), 8);
}

class FaceAcousticsTest : public testing::SmallCorpusSuite<NewCorpus> {
 protected:
  static corpus::Corpus Corpus() { return Fixture().Load(); }
  static FaceAcousticCorpusOptions Options() {
    FaceAcousticCorpusOptions options = DefaultFaceAcousticOptions(Model());
    options.max_utterances = 0;
    options.holdout_fraction = 0.25;
    options.model.folds = 3;
    return options;
  }
  // A copy of the corpus whose utterance 0 has the given audio.
  static corpus::Corpus CorpusWithAudio(const std::string& name, const corpus::Audio& audio) {
    const fs::path copy = Dir() / name;
    fs::remove_all(copy);
    fs::copy(Fixture().CorpusDir(), copy, fs::copy_options::recursive);
    const corpus::Corpus c = corpus::LoadCorpus(copy);
    corpus::WriteWav(*c.AudioPath(0), audio);
    return c;
  }
};

TEST_F(FaceAcousticsTest, UtteranceInputsAndOutputsAreFrameAligned) {
  const auto corpus = Corpus();
  const auto u = LoadFaceAcousticUtterance(corpus, 1, Options());
  const corpus::Utterance raw = corpus.LoadUtterance(1);
  EXPECT_EQ(u.data.id, "en_b");
  EXPECT_EQ(u.data.inputs.rows(), raw.markers->frame_count());
  EXPECT_EQ(u.data.outputs.rows(), u.data.inputs.rows());
  EXPECT_EQ(u.data.inputs.cols(), 3 * 18);
  EXPECT_EQ(u.data.outputs.cols(), 13);
  EXPECT_EQ(u.input_names, FaceMarkerInputNames(Model()));
  EXPECT_EQ(u.output_names.back(), "log_rms");
  EXPECT_EQ(static_cast<int>(u.pitch.f0_hz.size()), u.data.inputs.rows());
  EXPECT_DOUBLE_EQ(u.frame_rate_hz, 60.0);
  // The speech is there: some frames voiced, log RMS well above the silence floor somewhere.
  EXPECT_GT(std::count(u.pitch.voiced.begin(), u.pitch.voiced.end(), true), 10);
  EXPECT_GT(u.data.outputs.col(12).maxCoeff(), -6.0);

  // The coefficient basis: one input per component of the face model.
  FaceAcousticCorpusOptions c = Options();
  c.inputs.basis = FaceAcousticBasis::kCoefficients;
  c.inputs.markers.clear();
  const auto k = LoadFaceAcousticUtterance(corpus, 1, c);
  EXPECT_EQ(k.data.inputs.cols(), Model().component_count());
  EXPECT_EQ(k.face_fingerprint, FaceModelFingerprint(Model()));
  EXPECT_EQ(k.data.outputs.rows(), u.data.outputs.rows());
}

TEST_F(FaceAcousticsTest, TrainEvalRoundTripExplainsLogRms) {
  const auto corpus = Corpus();
  const FaceAcousticTrainingResult result = TrainFaceAcoustics(corpus, Options());
  ASSERT_EQ(result.heldout_ids.size(), 2u);
  EXPECT_EQ(result.train_ids.size(), 6u);
  ASSERT_GT(result.heldout.frames, 100);
  // Log RMS follows the mouth opening in the simulated corpus (flite's speech and the
  // gestural model driven by the same phones): a real but partial linear relationship. Measured
  // 26.2 % here with the default options (±8 frames, no PCA; 6 training utterances, 780 frames
  // for 919 parameters per output, which the cross-validated ridge keeps in hand); 46 % with
  // the 610 training utterances of the default corpus (docs/acoustics.md). The bound leaves 8
  // points of margin and is well above what an unrelated input gives (≤ 0).
  const auto& names = result.heldout.names;
  const auto log_rms = std::find(names.begin(), names.end(), "log_rms") - names.begin();
  EXPECT_GT(result.heldout.percent(log_rms), 18.0) << result.heldout.percent.transpose();

  // The split is recorded and the saved model evaluates to the same figures.
  const nlohmann::json meta = nlohmann::json::parse(result.model.metadata_json);
  EXPECT_EQ(meta["heldout_ids"].get<std::vector<std::string>>(), result.heldout_ids);
  EXPECT_EQ(meta["seed"].get<int>(), 1);
  EXPECT_EQ(meta["basis"], "markers");
  EXPECT_EQ(meta["corpus"]["kind"], "simulated");
  const fs::path path = Dir() / "round.acm";
  result.model.Save(path);
  const auto loaded = acoustics::FaceAcousticModel::Load(path);
  int utterances = 0;
  const auto v = EvaluateFaceAcoustics(loaded, corpus, {}, false, &Model(), &utterances);
  EXPECT_EQ(utterances, 2);
  EXPECT_EQ(v.frames, result.heldout.frames);
  EXPECT_NEAR(v.percent(log_rms), result.heldout.percent(log_rms), 1e-6);

  // The same seed gives the same split; another seed another one.
  FaceAcousticCorpusOptions again = Options();
  again.max_utterances = 0;
  EXPECT_EQ(TrainFaceAcoustics(corpus, again).heldout_ids, result.heldout_ids);
  again.seed = 2;
  EXPECT_NE(TrainFaceAcoustics(corpus, again).heldout_ids, result.heldout_ids);
}

// Planted answers for the alignment of markers and audio analysis. A clean simulated corpus (no
// noise, no dropouts; head motion on or off) whose audio is rewritten as a two-tone carrier with
// log amplitude = −3 + 0.1 · lip opening (mm, LIP_UPPER–LIP_LOWER distance, which rigid head
// motion leaves unchanged), the opening interpolated between marker samples at their times
// start_time_s + f / rate. Analysis frame f must then measure the amplitude of marker sample f.
class FaceAcousticsPlantedTest : public testing::SmallCorpusSuite<NewPlantedCorpora> {
 protected:
  // "head" (with rigid head motion) or "still".
  static fs::path Source(const std::string& name) {
    return name == "head" ? Fixture().CorpusDir() : Fixture().FixtureDir() / name;
  }

  // A copy of corpus `from` whose marker tracks start at start_time_s and whose audio is the
  // planted function of the lip opening, sampled `shift_frames` marker frames late (0: aligned).
  static corpus::Corpus Planted(const std::string& from, const std::string& name, double start_time_s,
                                double shift_frames = 0) {
    const fs::path copy = Dir() / name;
    fs::remove_all(copy);
    fs::copy(Source(from), copy, fs::copy_options::recursive);
    const corpus::Corpus c = corpus::LoadCorpus(copy);
    for (int i = 0; i < c.utterance_count(); ++i) {
      corpus::MarkerTrack track = *c.LoadUtterance(i).markers;
      track.start_time_s = start_time_s;
      corpus::WriteC3d(*c.MarkersPath(i), track);
      const int upper = track.IndexOf("LIP_UPPER"), lower = track.IndexOf("LIP_LOWER");
      const int frames = track.frame_count();
      std::vector<double> opening(frames);
      for (int f = 0; f < frames; ++f) opening[f] = (track.Position(f, upper) - track.Position(f, lower)).norm();
      corpus::Audio audio;
      audio.rate_hz = 16000;
      audio.samples.resize(static_cast<std::size_t>((start_time_s + frames / track.rate_hz + 0.2) * audio.rate_hz));
      for (std::size_t n = 0; n < audio.samples.size(); ++n) {
        const double t = static_cast<double>(n) / audio.rate_hz;
        const double x = std::clamp((t - start_time_s) * track.rate_hz - shift_frames, 0.0, frames - 1.0);
        const int a = static_cast<int>(x), b = std::min(a + 1, frames - 1);
        const double mm = opening[a] + (x - a) * (opening[b] - opening[a]);
        const double amplitude = std::exp(-3.0 + 0.1 * mm);
        audio.samples[n] = static_cast<float>(
            amplitude * (std::sin(2 * std::numbers::pi * 440 * t) + 0.5 * std::sin(2 * std::numbers::pi * 1234 * t)));
      }
      corpus::WriteWav(*c.AudioPath(i), audio);
    }
    return corpus::LoadCorpus(copy);
  }
  static double HeldOutLogRms(const corpus::Corpus& corpus, int context_frames) {
    FaceAcousticCorpusOptions options = DefaultFaceAcousticOptions(Model());
    options.max_utterances = 0;
    options.holdout_fraction = 0.25;
    options.model.folds = 3;
    options.model.context_frames = context_frames;
    options.model.input_components = 0;
    // One small λ, no cross-validation: the planted LSPs (of a two-tone carrier) are noise, and
    // the CV error averages over every output, so it would pick λ for them, not for log RMS.
    options.model.ridge_grid = {1e-4};
    const auto result = TrainFaceAcoustics(corpus, options);
    const auto& names = result.heldout.names;
    return result.heldout.percent(std::find(names.begin(), names.end(), "log_rms") - names.begin());
  }
};

TEST_F(FaceAcousticsPlantedTest, LogRmsOfLipOpeningIsRecoveredWhateverTheStartTime) {
  // Without context only an aligned frame can see the amplitude's cause. The lip opening is a
  // norm, not linear in the coordinates, so not quite 100 % (measured 98.8 and 98.9 %).
  for (double start : {0.0, 0.25}) {
    const corpus::Corpus c = Planted("head", "aligned-" + std::to_string(start), start);
    const auto u = LoadFaceAcousticUtterance(c, 0, DefaultFaceAcousticOptions(Model()));
    EXPECT_NEAR(u.start_time_s, start, 1e-9);
    const double ve = HeldOutLogRms(c, 0);
    EXPECT_GT(ve, 97.0) << "start " << start;
  }
  // The same audio two frames late (33 ms) loses much of it at context 0: the figure above is
  // a test of the alignment, not of the smoothness of the lips alone (measured 80.2 %).
  const double late = HeldOutLogRms(Planted("head", "late", 0.25, 2.0), 0);
  EXPECT_LT(late, 92.0);
  // Context frames bring the late case back (the model can look 2 frames back).
  EXPECT_GT(HeldOutLogRms(Planted("head", "late2", 0.25, 2.0), 2), 97.0);
}


TEST_F(FaceAcousticsPlantedTest, HeadMotionIsRemovedFromTheInputs) {
  // Same seed, same gestures; one corpus with rigid head motion, one without (no noise in
  // either): after registration into the face model's frame the inputs agree (measured: to
  // rounding). Registered by role to each track's first frame instead (the default options' list
  // of markers did that before), the error was 0.6–2.3 mm RMS, as large as the motion itself.
  const corpus::Corpus head = corpus::LoadCorpus(Source("head")), still = corpus::LoadCorpus(Source("still"));
  const FaceAcousticCorpusOptions options = DefaultFaceAcousticOptions(Model());
  for (int i = 0; i < head.utterance_count(); ++i) {
    const auto a = LoadFaceAcousticUtterance(head, i, options), b = LoadFaceAcousticUtterance(still, i, options);
    ASSERT_EQ(a.data.inputs.rows(), b.data.inputs.rows());
    const Eigen::MatrixXd centred = b.data.inputs.rowwise() - b.data.inputs.colwise().mean();
    const double motion = std::sqrt(centred.array().square().mean());
    const double error = std::sqrt((a.data.inputs - b.data.inputs).array().square().mean());
    EXPECT_LT(error, 0.01 * motion) << "utterance " << i << ": " << error << " mm against " << motion << " mm";
    // The raw tracks do differ by the head motion (so the check above is not vacuous).
    const auto ra = *head.LoadUtterance(i).markers, rb = *still.LoadUtterance(i).markers;
    EXPECT_GT(std::sqrt((ra.positions - rb.positions).array().square().mean()), 0.3);
    // The analysis frames are the marker frames, at the marker rate and start.
    EXPECT_EQ(a.data.outputs.rows(), a.data.inputs.rows());
  }
}

TEST_F(FaceAcousticsTest, GapsAreDroppedWithACount) {
  const auto corpus = Corpus();
  FaceAcousticCorpusOptions options = Options();
  options.holdout_fraction = 0;
  int gaps = 0;
  for (int i = 0; i < corpus.utterance_count(); ++i) gaps += LoadFaceAcousticUtterance(corpus, i, options).gap_frames;
  ASSERT_GT(gaps, 0) << "the simulated corpus should have dropouts";
  const auto result = TrainFaceAcoustics(corpus, options);
  // Every gap frame is dropped, and with it the frames whose context window reaches it.
  EXPECT_GE(result.dropped_frames, gaps);
  EXPECT_EQ(result.model.training_summary().frames_dropped, result.dropped_frames);
  EXPECT_TRUE(result.heldout_ids.empty());
}

TEST_F(FaceAcousticsTest, ModelOfAnotherMarkerSetIsRefused) {
  const auto corpus = Corpus();
  FaceAcousticCorpusOptions options = Options();
  options.inputs.markers = {"LIP_UPPER", "LIP_LOWER", "CHIN"};
  options.model.input_components = 0;
  const auto result = TrainFaceAcoustics(corpus, options);
  EXPECT_EQ(result.model.input_names().size(), 9u);
  EXPECT_NO_THROW(CheckModelInputs(result.model, result.model.input_names(), "lips.acm"));
  try {
    CheckModelInputs(result.model, FaceMarkerInputNames(Model()), "lips.acm");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("lips.acm"), std::string::npos) << what;
    EXPECT_NE(what.find("another marker set"), std::string::npos) << what;
    EXPECT_NE(what.find("LIP_UPPER,LIP_LOWER,CHIN"), std::string::npos) << what;
  }
  // A coefficient model of another face: refused by fingerprint.
  FaceAcousticCorpusOptions c = Options();
  c.inputs.basis = FaceAcousticBasis::kCoefficients;
  c.inputs.markers.clear();
  c.model.input_components = 0;
  const auto coefficients = TrainFaceAcoustics(corpus, c);
  EXPECT_THROW(CheckModelInputs(coefficients.model, coefficients.model.input_names(), "c.acm", "0123abcd"), InputError);
}

TEST_F(FaceAcousticsTest, BadAudioSurfacesWithTheFileName) {
  const corpus::Audio original = corpus::ReadAudio(*Corpus().AudioPath(0));
  auto expect_error = [&](const std::string& name, const corpus::Audio& audio, const std::string& words) {
    const corpus::Corpus c = CorpusWithAudio(name, audio);
    try {
      LoadFaceAcousticUtterance(c, 0, Options());
      FAIL() << name << ": expected an InputError";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(c.AudioPath(0)->filename().string()), std::string::npos) << what;
      EXPECT_NE(what.find(words), std::string::npos) << what;
    }
  };
  corpus::Audio short_audio = original;
  short_audio.samples.resize(short_audio.samples.size() / 3);
  expect_error("short", short_audio, "short");
  corpus::Audio silent = original;
  std::fill(silent.samples.begin(), silent.samples.end(), 0.0f);
  expect_error("silent", silent, "silent");
  corpus::Audio clipped = original;
  for (float& s : clipped.samples) s = std::clamp(s * 50.0f, -1.0f, 1.0f);
  expect_error("clipped", clipped, "clipped");
  // Training skips the bad utterance with a note instead of failing.
  const corpus::Corpus c = CorpusWithAudio("short-train", short_audio);
  FaceAcousticCorpusOptions options = Options();
  options.holdout_fraction = 0;
  const auto result = TrainFaceAcoustics(c, options);
  EXPECT_EQ(result.skipped_utterances, 1);
  EXPECT_EQ(result.train_ids.size(), 7u);
}

TEST_F(FaceAcousticsTest, SpeechFromFaceMarkersLastsAsLongAsTheMarkers) {
  const auto corpus = Corpus();
  FaceAcousticCorpusOptions options = Options();
  options.holdout_fraction = 0;
  const auto result = TrainFaceAcoustics(corpus, options);
  const auto u = LoadFaceAcousticUtterance(corpus, 2, options);
  const Eigen::MatrixXd markers = u.data.inputs;
  const int frames = static_cast<int>(markers.rows());
  const corpus::Audio audio = SpeechFromFaceMarkers(result.model, markers, 60.0, ExcitationFromPitch(u.pitch), 16000);
  EXPECT_EQ(audio.rate_hz, 16000);
  EXPECT_NEAR(audio.duration_s(), frames / 60.0, 1.0 / 60);
  double energy = 0;
  for (float s : audio.samples) {
    ASSERT_TRUE(std::isfinite(s));
    energy += s * s;
  }
  EXPECT_GT(energy / audio.samples.size(), 1e-6);
  // At another frame rate (30 fps markers): resampled, same duration.
  Eigen::MatrixXd half(frames / 2, markers.cols());
  for (int f = 0; f < half.rows(); ++f) half.row(f) = markers.row(2 * f);
  acoustics::ExcitationTrack e = ExcitationFromLogRms(Eigen::VectorXd::Constant(half.rows(), -3.0), 30.0);
  const corpus::Audio slow = SpeechFromFaceMarkers(result.model, half, 30.0, e, 16000);
  EXPECT_NEAR(slow.duration_s(), half.rows() / 30.0, 1.0 / 30);
  // Wrong sizes are refused.
  EXPECT_THROW(SpeechFromFaceMarkers(result.model, markers.leftCols(9), 60.0, ExcitationFromPitch(u.pitch), 16000),
               InputError);
  EXPECT_THROW(SpeechFromFaceMarkers(result.model, half, 60.0, ExcitationFromPitch(u.pitch), 16000), InputError);
}

TEST_F(FaceAcousticsTest, AMouthOpenedWiderThanAnyInTrainingIsNoLouderThanTheTrainingSpeech) {
  const auto corpus = Corpus();
  FaceAcousticCorpusOptions options = Options();
  options.holdout_fraction = 0;
  const auto result = TrainFaceAcoustics(corpus, options);
  const nlohmann::json meta = nlohmann::json::parse(result.model.metadata_json);
  ASSERT_TRUE(meta.contains("output_high"));
  const auto high = meta["output_high"].get<std::vector<double>>(), low = meta["output_low"].get<std::vector<double>>();
  ASSERT_EQ(high.size(), result.model.output_names().size());
  ASSERT_EQ(low.size(), high.size());
  for (std::size_t j = 0; j < low.size(); ++j) EXPECT_LT(low[j], high[j]) << result.model.output_names()[j];
  const double ceiling = high.back();
  // The ceiling is the loudest the training speech was (its 99.9th percentile frame).
  const auto u = LoadFaceAcousticUtterance(corpus, 3, options);
  const Eigen::VectorXd recorded = u.data.outputs.col(u.data.outputs.cols() - 1);
  EXPECT_LE(ceiling, recorded.maxCoeff() + 1.0);
  EXPECT_GT(ceiling, -6.0) << "speech is louder than -52 dB re full scale";
  // The motion of an utterance exaggerated fourfold about its mean: the linear map predicts
  // far past the ceiling, and the synthesis must hold it there.
  Eigen::MatrixXd wide = u.data.inputs;
  const Eigen::RowVectorXd mean = wide.colwise().mean();
  wide = ((wide.rowwise() - mean) * 4.0).rowwise() + mean;
  const Eigen::MatrixXd predicted = result.model.Predict(wide);
  ASSERT_GT(predicted.col(predicted.cols() - 1).maxCoeff(), ceiling + 0.5) << "the planted overshoot did not happen";
  const corpus::Audio audio = SpeechFromFaceMarkers(result.model, wide, 60.0, ExcitationFromPitch(u.pitch), 16000);
  // Frame by frame (1/60 s) the output's log RMS stays within 0.35 (3 dB: window edges, pulse
  // phase) of the ceiling; unbounded, it would be as loud as clipping allows (log RMS near 0).
  const std::size_t frame = 16000 / 60;
  double loudest = -100;
  for (std::size_t a = 0; a + frame <= audio.samples.size(); a += frame) {
    double sum = 0;
    for (std::size_t i = a; i < a + frame; ++i) sum += double(audio.samples[i]) * audio.samples[i];
    loudest = std::max(loudest, 0.5 * std::log(sum / frame + 1e-30));
  }
  std::printf("ceiling %.2f, predicted at most %.2f, synthesised at most %.2f\n", ceiling,
              predicted.col(predicted.cols() - 1).maxCoeff(), loudest);
  EXPECT_LT(loudest, ceiling + 0.35) << "ceiling " << ceiling;
  // And no sample reaches full scale: peaks past 0.9 are soft-limited (590 samples of this
  // audio were at ±1 with the former hard clip), and few are pressed near it.
  float peak = 0;
  for (float s : audio.samples) peak = std::max(peak, std::abs(s));
  EXPECT_LT(peak, 1.0f);
  const auto near_full = std::count_if(audio.samples.begin(), audio.samples.end(), [](float s) { return std::abs(s) >= 0.98f; });
  std::printf("peak %.4f; %ld of %zu samples at 0.98 or more\n", peak, long(near_full), audio.samples.size());
  EXPECT_LT(near_full, static_cast<long>(audio.samples.size() / 200));
}

TEST(FaceAcousticsExcitation, PhoneVoicingTable) {
  EXPECT_EQ(PhoneVoicing("aa", "en"), 1.0);
  EXPECT_EQ(PhoneVoicing("iy1", "en"), 1.0);  // stress digits ignored
  EXPECT_EQ(PhoneVoicing("m", "en"), 1.0);
  EXPECT_EQ(PhoneVoicing("b", "en"), 1.0);
  EXPECT_EQ(PhoneVoicing("z", "en"), 0.5);
  EXPECT_EQ(PhoneVoicing("dh", "en"), 0.5);
  EXPECT_EQ(PhoneVoicing("jh", "en"), 0.5);
  EXPECT_EQ(PhoneVoicing("s", "en"), 0.0);
  EXPECT_EQ(PhoneVoicing("p", "en"), 0.0);
  EXPECT_EQ(PhoneVoicing("hh", "en"), 0.0);
  EXPECT_EQ(PhoneVoicing("pau", "en"), 0.0);
  EXPECT_EQ(PhoneVoicing("a:", "ja"), 1.0);
  EXPECT_EQ(PhoneVoicing("N", "ja"), 1.0);
  EXPECT_EQ(PhoneVoicing("j", "ja"), 0.5);
  EXPECT_EQ(PhoneVoicing("ky", "ja"), 0.0);
  EXPECT_EQ(PhoneVoicing("Q", "ja"), 0.0);
  EXPECT_EQ(PhoneVoicing("r", "ja"), 1.0);
  EXPECT_EQ(PhoneVoicing("z", "en", 0.3), 0.3);
}

TEST(FaceAcousticsExcitation, VoicingFromPhonesAndAFujisakiContour) {
  // pau | s aa t (content word "sat") | long pause | dh ax (function word) | m ae t ("mat") | pau
  const std::vector<frontend::PhoneSegment> phones = {{"pau", 0.0, 0.2}, {"s", 0.2, 0.3},  {"aa", 0.3, 0.5}, {"t", 0.5, 0.6},
                                            {"pau", 0.6, 1.0}, {"dh", 1.0, 1.1}, {"ax", 1.1, 1.2}, {"m", 1.2, 1.3},
                                            {"ae", 1.3, 1.5},  {"t", 1.5, 1.6},  {"pau", 1.6, 2.0}};
  const std::vector<frontend::PhoneSegment> words = {{"sat", 0.2, 0.6}, {"the", 1.0, 1.2}, {"mat", 1.2, 1.6}};
  ExcitationOptions options;
  options.contour.base_f0_hz = 120;
  const auto e = ExcitationFromPhones(phones, "en", words, 200, 100.0, options);
  ASSERT_EQ(e.voicing.size(), 200u);
  ASSERT_EQ(e.f0_hz.size(), 200u);
  EXPECT_EQ(e.voicing[10], 0.0);   // pau
  EXPECT_EQ(e.voicing[25], 0.0);   // s
  EXPECT_EQ(e.voicing[40], 1.0);   // aa
  EXPECT_EQ(e.voicing[105], 0.5);  // dh
  EXPECT_EQ(e.voicing[125], 1.0);  // m
  EXPECT_EQ(e.voicing[199], 0.0);
  for (double f : e.f0_hz) ASSERT_GT(f, 0);
  // Base F0 before the first phrase command; the accents raise F0 on "sat" and "mat" above the
  // function word "the" between them (its accent command is not there).
  EXPECT_NEAR(e.f0_hz[0], 120.0, 1e-9);
  EXPECT_GT(e.f0_hz[45], e.f0_hz[115]);
  EXPECT_GT(e.f0_hz[145], e.f0_hz[115]);
  // The long pause starts a new phrase: F0 at 1.3 s is above what one declining phrase gives.
  std::vector<frontend::PhoneSegment> one_phrase = phones;
  one_phrase[4].end_s = 0.7;  // a 0.1 s pause: no new phrase
  one_phrase[5].start_s = 0.7;
  const auto f = ExcitationFromPhones(one_phrase, "en", words, 200, 100.0, options);
  EXPECT_GT(e.f0_hz[125], f.f0_hz[125]);
  // Lacking words, every 3rd vowel is accented: aa (the 1st) is.
  const auto g = ExcitationFromPhones(phones, "en", {}, 200, 100.0, options);
  EXPECT_GT(g.f0_hz[45], ExcitationFromPhones(phones, "en", {{"the", 0.2, 0.6}}, 200, 100.0, options).f0_hz[45]);
}

TEST(FaceAcousticsExcitation, FromPitchAndFromLogRms) {
  acoustics::PitchTrack pitch;
  pitch.frame_rate_hz = 100;
  pitch.f0_hz = {0, 110, 120, 0};
  pitch.voiced = {false, true, true, false};
  const auto e = ExcitationFromPitch(pitch);
  EXPECT_EQ(e.voicing, (std::vector<double>{0, 1, 1, 0}));
  EXPECT_EQ(e.f0_hz, (std::vector<double>{0, 110, 120, 0}));
  EXPECT_EQ(e.frame_rate_hz, 100);

  Eigen::VectorXd log_rms(6);
  log_rms << -12, -3, -2, -4.5, -8, std::nan("");
  const auto r = ExcitationFromLogRms(log_rms, 60.0);
  // 95th percentile of the five finite values (index ⌊0.95 · 4⌋ = 3 of the sorted ones): −3;
  // voiced down to −5.3; NaN unvoiced.
  EXPECT_EQ(r.voicing, (std::vector<double>{0, 1, 1, 1, 0, 0}));
  for (double f : r.f0_hz) EXPECT_GT(f, 0);
}

// The one real recording: MOCHA-TIMIT fsew0_001 (EMA at 500 Hz and speech), lip and jaw coils
// (UL, LL, LI) as the face, markers resampled to 60 Hz, trained on the first half of the frames
// and tested on the second: about 57 frames (under a second) each way.
TEST(FaceAcousticsDataTest, MochaLipAndJawCoilsTimeSplit) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const fs::path dir = testing::ScratchDir("face-acoustics-mocha");
  const fs::path source = dir / "source";
  fs::create_directories(source);
  for (const char* ext : {".ema", ".wav", ".lab"})
    fs::create_symlink(assets / "mocha-timit-sample" / (std::string("fsew0_001") + ext), source / (std::string("fsew0_001") + ext));
  corpus::CorpusImportOptions import;
  import.source_dir = source;
  import.out_dir = dir / "corpus";
  import.speaker = "fsew0";
  corpus::ImportCorpus(import);
  const corpus::Corpus mocha = corpus::LoadCorpus(import.out_dir);

  FaceAcousticCorpusOptions options;
  options.inputs.markers = {"UL", "LL", "LI"};
  options.frame_rate_hz = 60;
  options.split = FaceAcousticSplit::kTime;
  options.holdout_fraction = 0.5;
  options.model.context_frames = 0;
  const auto result = TrainFaceAcoustics(mocha, options);
  ASSERT_EQ(result.train_ids.size(), 1u);
  ASSERT_EQ(result.heldout_ids.size(), 1u);
  EXPECT_EQ(result.model.input_names().size(), 9u);
  EXPECT_EQ(result.model.input_names().front(), "UL.x");
  EXPECT_GT(result.heldout.frames, 40);
  EXPECT_LT(result.heldout.frames, 70);
  for (Eigen::Index i = 0; i < result.heldout.percent.size(); ++i)
    if (std::isfinite(result.heldout.percent(i))) {
      EXPECT_LE(result.heldout.percent(i), 100.0);
    }
  // The recorded split evaluates to the same figures.
  const auto v = EvaluateFaceAcoustics(result.model, mocha, {}, false, nullptr);
  EXPECT_EQ(v.frames, result.heldout.frames);
  EXPECT_NEAR(v.overall_percent, result.heldout.overall_percent, 1e-9);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace viaface::synth
