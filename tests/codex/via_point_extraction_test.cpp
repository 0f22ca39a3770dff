#include "viaface/codex/via_point_extraction.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "viaface/codex/min_jerk_spline.h"

namespace viaface::codex {
namespace {

constexpr double kRate = 60.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Speech-like motion: every channel a sum of 4–8 Hz movements with a slow drift, in mm.
Eigen::MatrixXd SpeechLike(int frames, int channels, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> freq(4.0, 8.0), phase(0.0, 6.283), amp(0.5, 3.0), offset(-40.0, 40.0);
  Eigen::MatrixXd s(frames, channels);
  for (int c = 0; c < channels; ++c) {
    const double base = offset(rng);
    double f[3], p[3], a[3];
    for (int k = 0; k < 3; ++k) f[k] = freq(rng), p[k] = phase(rng), a[k] = amp(rng);
    const double drift = amp(rng);
    for (int i = 0; i < frames; ++i) {
      const double t = i / kRate;
      double v = base + drift * std::sin(0.7 * t);
      for (int k = 0; k < 3; ++k) v += a[k] * std::sin(6.283 * f[k] * t + p[k]) * std::sin(3.0 * t + k);
      s(i, c) = v;
    }
  }
  return s;
}

Eigen::MatrixXd Resample(const ViaPointArrays& via, int frames, double start = 0.0) {
  return MinJerkSpline(via).Sample(kRate, start, frames);
}

ErrorSpec Spec(ErrorMeasure measure, int per_point = 3) {
  ErrorSpec spec;
  spec.measure = measure;
  spec.channels_per_point = per_point;
  return spec;
}

TEST(MeasureTrackError, KnownDistancesPerMarkerAndMissingFramesIgnored) {
  Eigen::MatrixXd samples = Eigen::MatrixXd::Zero(4, 6);
  Eigen::MatrixXd fit = samples;
  fit.block(0, 0, 4, 3).rowwise() = Eigen::RowVector3d(3.0, 4.0, 0.0);  // marker 1: 5 mm off
  fit(1, 3) = 2.0;                                                        // marker 2: 2 mm at frame 1
  samples(2, 4) = kNaN;  // marker 2 not measurable at frames 2 and 3; marker 1 still is
  samples(3, 4) = kNaN;
  fit(3, 4) = kNaN;      // a NaN fit where the sample is missing does not matter
  const TrackError e = MeasureTrackError(fit, samples, Spec(ErrorMeasure::kRms));
  EXPECT_DOUBLE_EQ(e.per_point_rms[0], 5.0);
  EXPECT_DOUBLE_EQ(e.per_point_max[0], 5.0);
  EXPECT_DOUBLE_EQ(e.per_point_rms[1], std::sqrt(4.0 / 2));  // frames 0 and 1 only
  EXPECT_DOUBLE_EQ(e.per_point_max[1], 2.0);
  EXPECT_DOUBLE_EQ(e.worst, 5.0);
  EXPECT_DOUBLE_EQ(e.max, 5.0);
  EXPECT_DOUBLE_EQ(e.rms, std::sqrt((4 * 25.0 + 4.0) / 6));
  EXPECT_EQ(e.frames_used, 4);
  // A NaN fit where a sample is present is an infinite error, not a skipped one.
  fit(0, 0) = kNaN;
  EXPECT_TRUE(std::isinf(MeasureTrackError(fit, samples, Spec(ErrorMeasure::kMax)).worst));
}

TEST(MeasureTrackError, OutputMapMeasuresInOutputUnits) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd map(6, 2);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 2; ++j) map(i, j) = normal(rng);
  Eigen::MatrixXd samples = Eigen::MatrixXd::Zero(3, 2), fit = samples;
  fit.col(0).setConstant(0.5);
  ErrorSpec spec = Spec(ErrorMeasure::kMax);
  spec.output_map = map;
  const double expected = 0.5 * map.block(3, 0, 3, 1).norm() > 0.5 * map.block(0, 0, 3, 1).norm()
                              ? 0.5 * map.block(3, 0, 3, 1).norm()
                              : 0.5 * map.block(0, 0, 3, 1).norm();
  EXPECT_NEAR(MeasureTrackError(fit, samples, spec).worst, expected, 1e-12);
  spec.output_map *= 10;
  EXPECT_NEAR(MeasureTrackError(fit, samples, spec).worst, 10 * expected, 1e-11);
}

TEST(FitViaPointPositions, RecoversPlantedPositionsWithAndWithoutMissingSamples) {
  ViaPointArrays via;
  via.times = {0.0, 0.4, 0.9, 1.1, 1.6, 2.0};
  via.positions = Eigen::MatrixXd::Random(6, 6) * 10;
  Eigen::MatrixXd samples = Resample(via, 121);
  EXPECT_LT((FitViaPointPositions(samples, kRate, 0.0, via.times) - via.positions).cwiseAbs().maxCoeff(), 1e-6);
  samples.block(30, 0, 20, 3).setConstant(kNaN);  // one marker missing for a while
  samples.row(70).setConstant(kNaN);              // a whole frame
  EXPECT_LT((FitViaPointPositions(samples, kRate, 0.0, via.times) - via.positions).cwiseAbs().maxCoeff(), 1e-6);
  // Through an output map with frames partly missing (channels coupled by the map).
  ViaPointArrays coeffs{via.times, Eigen::MatrixXd::Random(6, 4)};
  Eigen::MatrixXd c_samples = Resample(coeffs, 121);
  c_samples.block(10, 1, 15, 1).setConstant(kNaN);
  ErrorSpec spec = Spec(ErrorMeasure::kRms);
  spec.output_map = Eigen::MatrixXd::Random(9, 4);
  spec.output_map(0, 1) = 0;  // marker 1 does not depend on channel 1: measurable in the gap
  spec.output_map(1, 1) = 0;
  spec.output_map(2, 1) = 0;
  EXPECT_LT((FitViaPointPositions(c_samples, kRate, 0.0, coeffs.times, spec) - coeffs.positions).cwiseAbs().maxCoeff(),
            1e-6);
}

TEST(FitViaPointPositions, IsTheLeastSquaresSolutionOfNoisySamples) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.3);
  const Eigen::MatrixXd clean = SpeechLike(90, 3, 9);
  Eigen::MatrixXd samples = clean;
  for (int i = 0; i < 90; ++i)
    for (int c = 0; c < 3; ++c) samples(i, c) += noise(rng);
  const std::vector<double> times = {0.0, 0.3, 0.7, 1.0, 1.4833};
  const Eigen::MatrixXd p = FitViaPointPositions(samples, kRate, 0.0, times);
  const Eigen::MatrixXd basis = MinJerkBasis(times, Eigen::VectorXd::LinSpaced(90, 0.0, 89 / kRate));
  const Eigen::MatrixXd reference = basis.colPivHouseholderQr().solve(samples);
  EXPECT_LT((p - reference).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(ExtractViaPoints, RecoversTheViaPointsOfATrajectorySynthesisedFromThem) {
  ViaPointArrays truth;
  truth.times = {0.0, 0.31, 0.62, 0.98, 1.27, 1.71, 2.05, 2.5};
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> value(-8.0, 8.0);
  truth.positions.resize(8, 6);
  for (int i = 0; i < 8; ++i)
    for (int c = 0; c < 6; ++c) truth.positions(i, c) = value(rng);
  const Eigen::MatrixXd samples = Resample(truth, 151);
  ExtractionOptions options;
  options.error_bound = 0.02;
  options.error = Spec(ErrorMeasure::kRms);
  const ExtractionResult r = ExtractViaPoints(samples, kRate, 0.0, options);
  ASSERT_TRUE(r.within_bound) << r.error.worst;
  EXPECT_GE(r.via.via_point_count(), 8);
  EXPECT_LE(r.via.via_point_count(), 9);
  for (int i = 0; i < 8; ++i) {
    int nearest = 0;
    for (int j = 0; j < r.via.via_point_count(); ++j)
      if (std::abs(r.via.times[j] - truth.times[i]) < std::abs(r.via.times[nearest] - truth.times[i])) nearest = j;
    EXPECT_LE(std::abs(r.via.times[nearest] - truth.times[i]), 1.0 / kRate) << "via point " << i;
    for (int m = 0; m < 2; ++m)
      EXPECT_LE((r.via.positions.block(nearest, 3 * m, 1, 3) - truth.positions.block(i, 3 * m, 1, 3)).norm(),
                options.error_bound * 10)
          << "via point " << i << ", marker " << m;
  }
}

TEST(ExtractViaPoints, MeetsTheBoundOnEveryMarkerForBothMeasures) {
  const Eigen::MatrixXd samples = SpeechLike(150, 9, 21);
  for (ErrorMeasure measure : {ErrorMeasure::kRms, ErrorMeasure::kMax}) {
    for (double bound : {1.0, 0.3}) {
      ExtractionOptions options;
      options.error_bound = bound;
      options.error = Spec(measure);
      options.refine_times = bound == 1.0;  // the bound holds either way; refinement is slow
      const ExtractionResult r = ExtractViaPoints(samples, kRate, 0.0, options);
      ASSERT_TRUE(r.within_bound) << bound;
      const TrackError e = MeasureTrackError(Resample(r.via, 150), samples, options.error);
      const Eigen::VectorXd& per_point = measure == ErrorMeasure::kRms ? e.per_point_rms : e.per_point_max;
      EXPECT_LE(per_point.maxCoeff(), bound) << "bound " << bound;
      EXPECT_NEAR(e.worst, r.error.worst, 1e-9);
      EXPECT_EQ(r.via.times.front(), 0.0);
      EXPECT_DOUBLE_EQ(r.via.times.back(), 149 / kRate);
      for (int i = 1; i < r.via.via_point_count(); ++i)
        EXPECT_GE(r.via.times[i] - r.via.times[i - 1], 1.0 / kRate - 1e-9);
    }
  }
}

TEST(ExtractViaPoints, IgnoresGapsOfMissingSamples) {
  Eigen::MatrixXd samples = SpeechLike(150, 6, 5);
  samples.block(40, 0, 20, 6).setConstant(kNaN);  // every channel
  samples.block(90, 3, 15, 3).setConstant(kNaN);  // one marker
  samples.row(0).setConstant(kNaN);               // the first frame: the track starts at frame 1
  ExtractionOptions options;
  options.error_bound = 0.5;
  options.error = Spec(ErrorMeasure::kMax);
  const ExtractionResult r = ExtractViaPoints(samples, kRate, 0.0, options);
  ASSERT_TRUE(r.within_bound);
  EXPECT_DOUBLE_EQ(r.via.times.front(), 1 / kRate);
  EXPECT_TRUE(r.via.positions.allFinite());
  const Eigen::MatrixXd fit = Resample(r.via, 150);
  EXPECT_TRUE(fit.allFinite());
  EXPECT_LE(MeasureTrackError(fit, samples, options.error).worst, 0.5);
  EXPECT_EQ(r.error.frames_used, 150 - 21);
}

TEST(ExtractViaPoints, ConstantInputGivesTwoViaPoints) {
  Eigen::MatrixXd samples(100, 6);
  samples.rowwise() = Eigen::RowVectorXd::LinSpaced(6, -3.0, 12.0);
  const ExtractionResult r = ExtractViaPoints(samples, kRate, 2.0, {});
  ASSERT_EQ(r.via.via_point_count(), 2);
  EXPECT_DOUBLE_EQ(r.via.times[0], 2.0);
  EXPECT_DOUBLE_EQ(r.via.times[1], 2.0 + 99 / kRate);
  EXPECT_LT((r.via.positions.row(0) - samples.row(0)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(r.error.worst, 1e-9);
}

TEST(ExtractViaPoints, ASmallerBoundNeverGivesFewerViaPoints) {
  const Eigen::MatrixXd samples = SpeechLike(180, 12, 8);
  int previous = 0;
  for (double bound : {2.0, 1.0, 0.5, 0.25, 0.1}) {
    ExtractionOptions options;
    options.error_bound = bound;
    options.refine_times = false;  // keeps the test fast; the greedy pass and pruning decide the count
    const ExtractionResult r = ExtractViaPoints(samples, kRate, 0.0, options);
    EXPECT_TRUE(r.within_bound);
    EXPECT_GE(r.via.via_point_count(), previous) << "bound " << bound;
    previous = r.via.via_point_count();
  }
  EXPECT_GT(previous, 10);
}

TEST(ExtractViaPoints, MeasuresTheErrorThroughTheOutputMap) {
  // Seven coefficient channels mapped to 18 markers (54 outputs, mm).
  std::mt19937 rng(19);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd map(54, 7);
  for (int i = 0; i < 54; ++i)
    for (int j = 0; j < 7; ++j) map(i, j) = normal(rng) * (j == 0 ? 3.0 : 1.0);
  const Eigen::MatrixXd coefficients = SpeechLike(180, 7, 4) / 10.0;
  ExtractionOptions options;
  options.error_bound = 0.5;
  options.error = Spec(ErrorMeasure::kRms);
  options.error.output_map = map;
  options.refine_times = false;
  const ExtractionResult r = ExtractViaPoints(coefficients, kRate, 0.0, options);
  ASSERT_TRUE(r.within_bound);
  // The reported error is the marker error, computed here by hand.
  const Eigen::MatrixXd markers_fit = Resample(r.via, 180) * map.transpose();
  const Eigen::MatrixXd markers = coefficients * map.transpose();
  double worst = 0.0;
  for (int m = 0; m < 18; ++m) {
    double sum = 0.0;
    for (int f = 0; f < 180; ++f) sum += (markers_fit.block(f, 3 * m, 1, 3) - markers.block(f, 3 * m, 1, 3)).squaredNorm();
    worst = std::max(worst, std::sqrt(sum / 180));
  }
  EXPECT_NEAR(r.error.worst, worst, 1e-9);
  EXPECT_LE(worst, 0.5);
  // The same bound in coefficient units (no map) is a different, looser problem here.
  ExtractionOptions plain = options;
  plain.error = Spec(ErrorMeasure::kRms, 1);
  EXPECT_LT(ExtractViaPoints(coefficients, kRate, 0.0, plain).via.via_point_count(), r.via.via_point_count());
}

TEST(ExtractViaPoints, IsDeterministicAndHonoursOptions) {
  const Eigen::MatrixXd samples = SpeechLike(120, 6, 2);
  ExtractionOptions options;
  options.error_bound = 0.3;
  options.min_interval_s = 0.05;
  int calls = 0;
  options.progress = [&](int, double) { ++calls; };
  const ExtractionResult a = ExtractViaPoints(samples, kRate, 0.0, options);
  const ExtractionResult b = ExtractViaPoints(samples, kRate, 0.0, options);
  EXPECT_EQ(a.via.times, b.via.times);
  EXPECT_EQ(a.via.positions, b.via.positions);
  EXPECT_GT(calls, 0);
  for (int i = 1; i < a.via.via_point_count(); ++i) EXPECT_GE(a.via.times[i] - a.via.times[i - 1], 0.05 - 1e-9);
  EXPECT_EQ(a.via.via_point_count(), 2 + a.inserted - a.removed);

  ExtractionOptions capped = options;
  capped.max_via_points = 4;
  capped.error_bound = 0.01;
  const ExtractionResult c = ExtractViaPoints(samples, kRate, 0.0, capped);
  EXPECT_FALSE(c.within_bound);
  EXPECT_LE(c.via.via_point_count(), 4);

  EXPECT_THROW(ExtractViaPoints(samples.topRows(1), kRate, 0.0, options), std::invalid_argument);
  ExtractionOptions bad = options;
  bad.error_bound = 0;
  EXPECT_THROW(ExtractViaPoints(samples, kRate, 0.0, bad), std::invalid_argument);
  EXPECT_THROW(ExtractViaPoints(samples, 0.0, 0.0, options), std::invalid_argument);
}

}  // namespace
}  // namespace viaface::codex
