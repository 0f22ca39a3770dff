#include "viaface/acoustics/face_acoustic_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "test_assets.h"
#include "viaface/base/checksum.h"
#include "viaface/base/error.h"

namespace viaface::acoustics {
namespace {

namespace fs = std::filesystem;

/// "stem" + the number, built with append: GCC 12 warns falsely (-Wrestrict, its bug 105329) on
/// a literal + std::to_string(…) temporary when it inlines the concatenation.
std::string Numbered(const char* stem, int number) {
  std::string s = stem;
  s += std::to_string(number);
  return s;
}

std::vector<std::string> Names(const std::string& stem, int count) {
  std::vector<std::string> names;
  for (int i = 0; i < count; ++i) names.push_back(stem + std::to_string(i + 1));
  return names;
}

/// Utterances whose outputs are a planted affine map of the inputs plus white noise:
/// y = x A + c + σ e, x with marker-like offsets (~100 mm) and spreads.
struct Planted {
  Eigen::MatrixXd map;  // D × P
  Eigen::RowVectorXd offset;
  Eigen::RowVectorXd input_sd;
  std::vector<FaceAcousticUtterance> utterances;
};

Planted MakePlanted(int d, int p, int utterances, int frames, double noise_sd, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Planted planted;
  planted.map.resize(d, p);
  for (int i = 0; i < d; ++i) {
    for (int j = 0; j < p; ++j) planted.map(i, j) = normal(rng);
  }
  planted.offset = Eigen::RowVectorXd::LinSpaced(p, -1.0, 2.0);
  planted.input_sd = Eigen::RowVectorXd::LinSpaced(d, 0.5, 3.0);
  // Each column of the map scaled so that every output's signal variance is exactly 1.
  for (int j = 0; j < p; ++j) {
    double var = 0;
    for (int i = 0; i < d; ++i) var += std::pow(planted.map(i, j) * planted.input_sd(i), 2);
    planted.map.col(j) /= std::sqrt(var);
  }
  for (int u = 0; u < utterances; ++u) {
    FaceAcousticUtterance utt;
    utt.id = Numbered("u", u);
    utt.inputs.resize(frames, d);
    for (int t = 0; t < frames; ++t) {
      for (int i = 0; i < d; ++i) utt.inputs(t, i) = 100.0 + 10.0 * i + planted.input_sd(i) * normal(rng);
    }
    utt.outputs = utt.inputs * planted.map;
    utt.outputs.rowwise() += planted.offset;
    for (int t = 0; t < frames; ++t) {
      for (int j = 0; j < p; ++j) utt.outputs(t, j) += noise_sd * normal(rng);
    }
    planted.utterances.push_back(std::move(utt));
  }
  return planted;
}

VarianceExplained Evaluate(const FaceAcousticModel& model, const std::vector<FaceAcousticUtterance>& test) {
  std::vector<Eigen::MatrixXd> predicted, actual;
  for (const auto& u : test) {
    predicted.push_back(model.Predict(u.inputs));
    actual.push_back(u.outputs);
  }
  return EvaluatePrediction(predicted, actual, model.output_names());
}

TEST(FaceAcousticModel, RecoversAPlantedLinearMapUnderNoise) {
  constexpr int kD = 6, kP = 3;
  constexpr double kNoise = 0.5;  // signal variance 1: the best possible is 1 − 0.25/1.25 = 80 %
  Planted train = MakePlanted(kD, kP, 10, 300, kNoise, 1);
  Planted test = MakePlanted(kD, kP, 5, 400, kNoise, 2);
  test.map = train.map;  // same map on new inputs and noise
  for (auto& u : test.utterances) {
    u.outputs = u.inputs * train.map;
    u.outputs.rowwise() += train.offset;
  }
  std::mt19937_64 rng(9);
  std::normal_distribution<double> normal(0.0, kNoise);
  for (auto& u : test.utterances) u.outputs = u.outputs.unaryExpr([&](double v) { return v + normal(rng); });

  FaceAcousticOptions options;
  options.context_frames = 0;
  const auto model = FaceAcousticModel::Train(train.utterances, Names("m", kD), Names("y", kP), options);
  const VarianceExplained ve = Evaluate(model, test.utterances);
  const double expected = 100.0 * (1.0 - kNoise * kNoise / (1.0 + kNoise * kNoise));
  for (int j = 0; j < kP; ++j) {
    EXPECT_NEAR(ve.percent(j), expected, 2.0) << "output " << j;
    EXPECT_NEAR(ve.correlation(j), std::sqrt(expected / 100.0), 0.015) << "output " << j;
  }
  EXPECT_NEAR(ve.overall_percent, expected, 1.5);
  EXPECT_EQ(ve.frames, 5 * 400);

  // The map itself: noise-free predictions agree with the planted affine map to a few % of
  // the signal (3000 frames, 7 parameters per output, noise sd 0.5).
  const Eigen::MatrixXd x = test.utterances[0].inputs;
  Eigen::MatrixXd truth = x * train.map;
  truth.rowwise() += train.offset;
  const double rms = std::sqrt((model.Predict(x) - truth).array().square().mean());
  EXPECT_LT(rms, 0.05);
  EXPECT_EQ(model.training_summary().frames_used, 3000);
  EXPECT_EQ(model.training_summary().frames_dropped, 0);
  EXPECT_TRUE(model.training_summary().folds_by_utterance);
  EXPECT_EQ(model.training_summary().cv_error.size(), options.ridge_grid.size());
  // Cross-validated error ≈ the noise share of the variance (0.2) at the chosen λ.
  const auto& cv = model.training_summary().cv_error;
  EXPECT_NEAR(*std::min_element(cv.begin(), cv.end()), 0.2, 0.02);
}

TEST(FaceAcousticModel, ContextFramesRecoverAPlantedLaggedMap) {
  // y_t = 2 x_{t−2} − x_{t+1} (indices clamped at the edges, the model's own convention): no
  // information in x_t itself, so only a model with context sees it.
  constexpr int kFrames = 400;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<FaceAcousticUtterance> utts;
  for (int u = 0; u < 6; ++u) {
    FaceAcousticUtterance utt;
    utt.id = Numbered("lag", u);
    utt.inputs.resize(kFrames, 2);
    utt.outputs.resize(kFrames, 1);
    for (int t = 0; t < kFrames; ++t) utt.inputs.row(t) << 50 + normal(rng), -20 + normal(rng);
    for (int t = 0; t < kFrames; ++t) {
      const int back = std::max(t - 2, 0), ahead = std::min(t + 1, kFrames - 1);
      utt.outputs(t, 0) = 2 * utt.inputs(back, 0) - utt.inputs(ahead, 1) + 0.05 * normal(rng);
    }
    utts.push_back(std::move(utt));
  }
  const std::vector<FaceAcousticUtterance> train(utts.begin(), utts.begin() + 4), test(utts.begin() + 4, utts.end());
  FaceAcousticOptions with_context;
  with_context.context_frames = 2;
  FaceAcousticOptions without = with_context;
  without.context_frames = 0;
  const auto lagged = FaceAcousticModel::Train(train, {"a", "b"}, {"y"}, with_context);
  const auto plain = FaceAcousticModel::Train(train, {"a", "b"}, {"y"}, without);
  EXPECT_GT(Evaluate(lagged, test).percent(0), 99.0);
  EXPECT_LT(Evaluate(plain, test).percent(0), 5.0);
  EXPECT_EQ(lagged.training_summary().stacked_inputs, 10);
}

TEST(FaceAcousticModel, CrossValidationPicksALargerRidgeForFewNoisyFrames) {
  constexpr int kD = 30;
  const Planted plenty = MakePlanted(kD, 2, 20, 200, 0.05, 11);
  const Planted scarce = MakePlanted(kD, 2, 8, 8, 3.0, 12);  // 64 frames for 31 parameters, SNR 1/9
  FaceAcousticOptions options;
  options.context_frames = 0;
  const auto a = FaceAcousticModel::Train(plenty.utterances, Names("m", kD), Names("y", 2), options);
  const auto b = FaceAcousticModel::Train(scarce.utterances, Names("m", kD), Names("y", 2), options);
  EXPECT_LE(a.ridge_lambda(), 1e-2);
  EXPECT_GE(b.ridge_lambda(), 1.0);
  EXPECT_GT(b.ridge_lambda(), 100 * a.ridge_lambda());
}

TEST(FaceAcousticModel, FramesWithNaNInTheContextWindowAreDroppedAndCounted) {
  Planted planted = MakePlanted(4, 2, 5, 100, 0.01, 21);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  planted.utterances[1].inputs(50, 2) = nan;   // frames 48 … 52 see it with ±2 context
  planted.utterances[2].inputs(0, 0) = nan;    // frames 0 … 2 (frame 0 repeated at the edge)
  planted.utterances[3].outputs(10, 1) = nan;  // frame 10 only
  FaceAcousticOptions options;
  options.context_frames = 2;
  int dropped = -1;
  const auto model = FaceAcousticModel::Train(planted.utterances, Names("m", 4), Names("y", 2), options, &dropped);
  EXPECT_EQ(dropped, 5 + 3 + 1);
  EXPECT_EQ(model.training_summary().frames_dropped, 9);
  EXPECT_EQ(model.training_summary().frames_used, 500 - 9);
  // The NaNs did not poison the fit.
  const Planted clean = MakePlanted(4, 2, 1, 100, 0.01, 22);
  FaceAcousticUtterance test = clean.utterances[0];
  test.outputs = test.inputs * planted.map;
  test.outputs.rowwise() += planted.offset;
  EXPECT_GT(Evaluate(model, {test}).overall_percent, 99.9);
}

TEST(FaceAcousticModel, PredictOnExtremeInputsIsFinite) {
  const Planted planted = MakePlanted(3, 2, 5, 60, 0.1, 31);
  const auto model = FaceAcousticModel::Train(planted.utterances, Names("m", 3), Names("y", 2));
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  Eigen::MatrixXd x(6, 3);
  x << 1e6, -1e6, 1e6,  //
      nan, nan, nan,    //
      inf, -inf, 0,     //
      1e300, -1e300, 1e-300, std::numeric_limits<double>::max(), 0, nan, 100, 110, 120;
  const Eigen::MatrixXd y = model.Predict(x);
  ASSERT_EQ(y.rows(), 6);
  ASSERT_EQ(y.cols(), 2);
  EXPECT_TRUE(y.allFinite()) << y;
  // A frame of NaNs is the training mean, and its context is the neighbouring frames.
  const Eigen::MatrixXd all_nan = Eigen::MatrixXd::Constant(3, 3, nan);
  const Eigen::MatrixXd at_mean = model.Predict(all_nan);
  EXPECT_TRUE(at_mean.allFinite());
  EXPECT_EQ(model.Predict(Eigen::MatrixXd(0, 3)).rows(), 0);
  EXPECT_THROW(model.Predict(Eigen::MatrixXd::Zero(4, 5)), InputError);
}

TEST(FaceAcousticModel, PcaKeepsTheLatentComponentsOfLowRankInputs) {
  // 12 inputs driven by 3 latent factors (plus a little sensor noise), outputs from the
  // factors: 3 components explain the inputs and predict as well as all 12.
  std::mt19937_64 rng(41);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd mixing(3, 12), readout(3, 2);
  for (int i = 0; i < mixing.size(); ++i) mixing(i) = normal(rng);
  for (int i = 0; i < readout.size(); ++i) readout(i) = normal(rng);
  std::vector<FaceAcousticUtterance> utts;
  for (int u = 0; u < 8; ++u) {
    Eigen::MatrixXd latent(150, 3);
    for (int i = 0; i < latent.size(); ++i) latent(i) = normal(rng);
    FaceAcousticUtterance utt{Numbered("r", u), latent * mixing, latent * readout};
    utt.inputs = utt.inputs.unaryExpr([&](double v) { return v + 0.01 * normal(rng); });
    utts.push_back(std::move(utt));
  }
  FaceAcousticOptions options;
  options.context_frames = 0;
  options.input_components = 3;
  const std::vector<FaceAcousticUtterance> train(utts.begin(), utts.begin() + 6), test(utts.begin() + 6, utts.end());
  const auto model = FaceAcousticModel::Train(train, Names("m", 12), Names("y", 2), options);
  EXPECT_GT(model.training_summary().input_variance_kept, 0.999);
  EXPECT_EQ(model.training_summary().components, 3);
  EXPECT_GT(Evaluate(model, test).overall_percent, 99.5);
  // Two components cannot carry three factors.
  options.input_components = 2;
  const auto too_few = FaceAcousticModel::Train(train, Names("m", 12), Names("y", 2), options);
  EXPECT_LT(too_few.training_summary().input_variance_kept, 0.99);
  EXPECT_LT(Evaluate(too_few, test).overall_percent, 95.0);
}

TEST(FaceAcousticModel, TrainingIsDeterministic) {
  const Planted planted = MakePlanted(5, 3, 7, 80, 0.3, 51);
  FaceAcousticOptions options;
  options.input_components = 6;
  const auto a = FaceAcousticModel::Train(planted.utterances, Names("m", 5), Names("y", 3), options);
  const auto b = FaceAcousticModel::Train(planted.utterances, Names("m", 5), Names("y", 3), options);
  const Eigen::MatrixXd pa = a.Predict(planted.utterances[0].inputs), pb = b.Predict(planted.utterances[0].inputs);
  EXPECT_EQ(std::memcmp(pa.data(), pb.data(), sizeof(double) * pa.size()), 0);
}

TEST(FaceAcousticModel, OneUtteranceIsCrossValidatedInContiguousBlocks) {
  const Planted planted = MakePlanted(3, 1, 1, 500, 0.2, 61);
  const auto model = FaceAcousticModel::Train(planted.utterances, Names("m", 3), {"y"});
  EXPECT_FALSE(model.training_summary().folds_by_utterance);
  EXPECT_EQ(model.training_summary().folds, 5);
  const auto& cv = model.training_summary().cv_error;
  // Noise share of the variance 0.04 / 1.04.
  EXPECT_NEAR(*std::min_element(cv.begin(), cv.end()), 0.04 / 1.04, 0.01);
}

TEST(FaceAcousticModel, BadTrainingDataIsRefused) {
  const Planted planted = MakePlanted(3, 2, 3, 20, 0.1, 71);
  EXPECT_THROW(FaceAcousticModel::Train({}, Names("m", 3), Names("y", 2)), InputError);
  EXPECT_THROW(FaceAcousticModel::Train(planted.utterances, Names("m", 4), Names("y", 2)), InputError);
  EXPECT_THROW(FaceAcousticModel::Train(planted.utterances, Names("m", 3), Names("y", 1)), InputError);
  auto short_outputs = planted.utterances;
  short_outputs[1].outputs.conservativeResize(10, 2);
  try {
    FaceAcousticModel::Train(short_outputs, Names("m", 3), Names("y", 2));
    FAIL() << "mismatched frame counts accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("utterance 'u1'"), std::string::npos) << e.what();
  }
  // 60 frames for 3 · 41 + 1 stacked parameters with 20 frames of context: ridge makes that a
  // well-posed fit (finite weights), but a single usable frame is refused.
  FaceAcousticOptions options;
  options.context_frames = 20;
  const FaceAcousticModel wide = FaceAcousticModel::Train(planted.utterances, Names("m", 3), Names("y", 2), options);
  EXPECT_TRUE(wide.Predict(planted.utterances[0].inputs).allFinite());
  auto one_frame = planted.utterances;
  one_frame.resize(1);
  one_frame[0].inputs.conservativeResize(1, Eigen::NoChange);
  one_frame[0].outputs.conservativeResize(1, Eigen::NoChange);
  options = {};
  options.ridge_grid = {1.0};
  try {
    FaceAcousticModel::Train(one_frame, Names("m", 3), Names("y", 2), options);
    FAIL() << "one frame accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("usable frames"), std::string::npos) << e.what();
  }
  options = {};
  options.ridge_grid = {};
  EXPECT_THROW(FaceAcousticModel::Train(planted.utterances, Names("m", 3), Names("y", 2), options), InputError);
  options = {};
  options.input_components = 16;  // > 3 · 5 stacked inputs
  EXPECT_THROW(FaceAcousticModel::Train(planted.utterances, Names("m", 3), Names("y", 2), options), InputError);
}

TEST(EvaluatePrediction, GivesKnownPercentagesAndCorrelations) {
  Eigen::MatrixXd actual(4, 3), predicted(4, 3);
  // Column 0: residual 1 against variance sum 5 → 80 %; column 1: exact → 100 %; column 2
  // constant → NaN, left out of the overall figures.
  actual << 1, 10, 7,  //
      2, 20, 7,        //
      3, 30, 7,        //
      4, 40, 7;
  predicted << 1, 10, 7,  //
      2, 20, 7,           //
      3, 30, 7,           //
      5, 40, 8;
  const VarianceExplained ve = EvaluatePrediction({predicted}, {actual}, {"a", "b", "c"});
  EXPECT_EQ(ve.frames, 4);
  EXPECT_NEAR(ve.percent(0), 80.0, 1e-12);
  EXPECT_NEAR(ve.percent(1), 100.0, 1e-12);
  EXPECT_TRUE(std::isnan(ve.percent(2)));
  EXPECT_NEAR(ve.overall_percent, 90.0, 1e-12);
  // Pooled in raw units: 1 − 1 / (5 + 500).
  EXPECT_NEAR(ve.pooled_raw_percent, 100.0 * (1.0 - 1.0 / 505.0), 1e-12);
  // Pearson r of (1,2,3,4) with (1,2,3,5): Σ cross products 6.5 / sqrt(5 · 8.75).
  EXPECT_NEAR(ve.correlation(0), 6.5 / std::sqrt(5 * 8.75), 1e-12);
  EXPECT_NEAR(ve.correlation(1), 1.0, 1e-12);

  // Frames are pooled across utterances, and a frame with NaN is skipped.
  Eigen::MatrixXd tail(2, 3), tail_predicted(2, 3);
  tail << 4, 40, 7, std::nan(""), 0, 0;
  tail_predicted << 5, 40, 8, 0, 0, 0;
  const VarianceExplained split =
      EvaluatePrediction({predicted.topRows(3), tail_predicted}, {actual.topRows(3), tail}, {"a", "b", "c"});
  EXPECT_EQ(split.frames, 4);
  EXPECT_NEAR(split.percent(0), 80.0, 1e-12);
  EXPECT_THROW(EvaluatePrediction({predicted}, {actual, actual}, {"a", "b", "c"}), InputError);
  EXPECT_THROW(EvaluatePrediction({predicted}, {actual}, {"a", "b"}), InputError);
}

// ------------------------------------------------------------------------------------------
// The .acm file.

class FaceAcousticModelFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::ScratchDir("acm");
    const Planted planted = MakePlanted(4, 3, 6, 50, 0.2, 81);
    probe_ = planted.utterances[0].inputs;
    FaceAcousticOptions options;
    options.context_frames = 1;
    options.input_components = 5;
    model_ = FaceAcousticModel::Train(planted.utterances, Names("m", 4), {"lsp1", "lsp2", "log_rms"}, options);
    model_.metadata_json = R"({"corpus": "planted", "seed": 81, "held_out": ["u5"], "note": "ünïcode"})";
    path_ = dir_ / "model.acm";
    model_.Save(path_);
    std::ifstream in(path_, std::ios::binary);
    bytes_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path Write(const std::string& name, const std::vector<char>& bytes) const {
    const fs::path p = dir_ / name;
    std::ofstream out(p, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return p;
  }
  /// The error message of loading `bytes`, or "" if it loads.
  std::string LoadError(const std::vector<char>& bytes) const {
    const fs::path p = Write("bad.acm", bytes);
    try {
      FaceAcousticModel::Load(p);
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), p.string());
      return e.what();
    }
    return "";
  }

  fs::path dir_, path_;
  FaceAcousticModel model_;
  Eigen::MatrixXd probe_;
  std::vector<char> bytes_;
};

TEST_F(FaceAcousticModelFileTest, SaveLoadRoundTripGivesIdenticalPredictions) {
  const FaceAcousticModel loaded = FaceAcousticModel::Load(path_);
  const Eigen::MatrixXd a = model_.Predict(probe_), b = loaded.Predict(probe_);
  ASSERT_EQ(a.rows(), b.rows());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(double) * a.size()), 0);
  EXPECT_EQ(loaded.input_names(), model_.input_names());
  EXPECT_EQ(loaded.output_names(), model_.output_names());
  EXPECT_EQ(loaded.metadata_json, model_.metadata_json);
  EXPECT_EQ(loaded.ridge_lambda(), model_.ridge_lambda());
  EXPECT_EQ(loaded.options().context_frames, 1);
  EXPECT_EQ(loaded.options().input_components, 5);
  EXPECT_EQ(loaded.options().ridge_grid, model_.options().ridge_grid);
  EXPECT_EQ(loaded.training_summary().cv_error, model_.training_summary().cv_error);
  EXPECT_EQ(loaded.training_summary().frames_used, 300);
  EXPECT_EQ(loaded.training_summary().input_variance_kept, model_.training_summary().input_variance_kept);
  // Saving the loaded model gives the same bytes.
  loaded.Save(dir_ / "again.acm");
  std::ifstream in(dir_ / "again.acm", std::ios::binary);
  const std::vector<char> again((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(again, bytes_);
  ASSERT_GE(bytes_.size(), 36u);
  EXPECT_EQ(std::string(bytes_.data(), 16), std::string("VIAFACE\0ACOUSTIC", 16));
  EXPECT_EQ(bytes_[16], static_cast<char>(kFaceAcousticModelFileVersion));
}

TEST_F(FaceAcousticModelFileTest, TruncatedFilesAreRefusedAtEveryLength) {
  for (std::size_t n = 0; n < bytes_.size(); n += (n < 64 ? 1 : 97)) {
    const std::string error = LoadError({bytes_.begin(), bytes_.begin() + static_cast<std::ptrdiff_t>(n)});
    ASSERT_FALSE(error.empty()) << "a file cut to " << n << " bytes loaded";
    EXPECT_NE(error.find("byte offset"), std::string::npos) << error;
  }
  const std::string error = LoadError({bytes_.begin(), bytes_.end() - 1});
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;
}

TEST_F(FaceAcousticModelFileTest, CorruptFilesAreRefused) {
  // A flipped bit in the arrays: the CRC-32 catches it (stored in the last 4 bytes).
  std::vector<char> corrupt = bytes_;
  corrupt[corrupt.size() - 100] ^= 0x10;
  std::string error = LoadError(corrupt);
  EXPECT_NE(error.find("checksum mismatch"), std::string::npos) << error;
  EXPECT_NE(error.find(Numbered("byte offset ", static_cast<int>(bytes_.size() - 4))), std::string::npos) << error;
  // Trailing bytes.
  std::vector<char> longer = bytes_;
  longer.push_back(0);
  error = LoadError(longer);
  EXPECT_NE(error.find("unexpected bytes"), std::string::npos) << error;
  // Not a model at all.
  std::vector<char> other = bytes_;
  other[0] = 'X';
  error = LoadError(other);
  EXPECT_NE(error.find("not a viaface face-acoustic model"), std::string::npos) << error;
  EXPECT_NE(error.find("byte offset 0"), std::string::npos) << error;
}

TEST_F(FaceAcousticModelFileTest, AnotherFormatVersionIsRefusedByName) {
  std::vector<char> newer = bytes_;
  newer[16] = 3;  // u32 little-endian version at byte 16
  std::string error = LoadError(newer);
  EXPECT_NE(error.find("byte offset 16: was written by a newer viaface (format 3); this build reads format 2"),
            std::string::npos)
      << error;
  newer[16] = 0;
  error = LoadError(newer);
  EXPECT_NE(error.find("format version 0"), std::string::npos) << error;
}

// Format 1 (magic VIAFACM1, FNV-1a checksum) is refused with how to get a model this build reads.
TEST_F(FaceAcousticModelFileTest, AFormat1ModelIsRefusedWithHowToRetrainIt) {
  std::vector<char> format1 = {'V', 'I', 'A', 'F', 'A', 'C', 'M', '1', 1, 0, 0, 0, 0, 0, 0, 0};
  format1.resize(64, 0);
  const std::string error = LoadError(format1);
  EXPECT_NE(error.find("byte offset 0: an older viaface face-acoustic model (format 1); retrain it with `viaface "
                       "acoustics train CORPUS -o FILE`; the default acoustic model rebuilds itself"),
            std::string::npos)
      << error;
}

TEST_F(FaceAcousticModelFileTest, AFieldTheLoaderDoesNotKnowIsRefused) {
  // The header's "metadata" is the last field; add one after the summary instead.
  const std::string text(bytes_.begin(), bytes_.end());
  const std::size_t at = text.find("\"summary\":{");
  ASSERT_NE(at, std::string::npos);
  std::vector<char> extra = bytes_;
  const std::string field = "\"smoothing\":0.5,";
  extra.insert(extra.begin() + static_cast<std::ptrdiff_t>(at), field.begin(), field.end());
  std::uint64_t length = 0;
  std::memcpy(&length, extra.data() + 24, 8);
  length += field.size();
  std::memcpy(extra.data() + 24, &length, 8);
  const std::uint32_t crc =
      base::Crc32(std::string_view(extra.data(), extra.size() - 4));
  std::memcpy(extra.data() + extra.size() - 4, &crc, 4);
  const std::string error = LoadError(extra);
  EXPECT_NE(error.find("header field 'smoothing': is not a field of a format-2 face-acoustic model"), std::string::npos)
      << error;
}

TEST_F(FaceAcousticModelFileTest, AMissingFileIsNamed) {
  try {
    FaceAcousticModel::Load(dir_ / "absent.acm");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("absent.acm"), std::string::npos);
  }
}

}  // namespace
}  // namespace viaface::acoustics
