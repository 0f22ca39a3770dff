#include "viaface/codex/viapoint_encoder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "viaface/codex/min_jerk_spline.h"

namespace viaface::codex {
namespace {

constexpr double kRate = 60.0;

Eigen::MatrixXd Motion(int frames, int channels, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> freq(4.0, 7.0), phase(0.0, 6.283), amp(0.5, 3.0), offset(-30.0, 30.0);
  Eigen::MatrixXd s(frames, channels);
  for (int c = 0; c < channels; ++c) {
    const double base = offset(rng), f = freq(rng), p = phase(rng), a = amp(rng), b = amp(rng);
    for (int i = 0; i < frames; ++i) {
      const double t = i / kRate;
      s(i, c) = base + a * std::sin(6.283 * f * t + p) * std::sin(2.0 * t + c) + b * std::sin(1.3 * t + p);
    }
  }
  return s;
}

EncoderOptions Options(double bound, ErrorMeasure measure) {
  EncoderOptions options;
  options.extraction.error_bound = bound;
  options.extraction.error.measure = measure;
  options.extraction.refine_times = false;  // keeps the test fast; encoding does not depend on it
  options.header.tick_rate_hz = kRate;
  return options;
}

TEST(EncodeTrajectory, DecodedStreamStaysWithinTheBoundOnEveryMarker) {
  const Eigen::MatrixXd samples = Motion(120, 9, 3);
  for (ErrorMeasure measure : {ErrorMeasure::kRms, ErrorMeasure::kMax}) {
    for (double bound : {2.0, 1.0, 0.4}) {
      const EncoderOptions options = Options(bound, measure);
      const EncodeResult r = EncodeTrajectory(samples, kRate, 0.5, options);
      ASSERT_TRUE(r.within_bound) << "bound " << bound << ", error " << r.decoded_error.worst;
      // Decode independently of the encoder's own check.
      const ViaPointArrays decoded = Dequantise(r.stream);
      const Eigen::MatrixXd fit = MinJerkSpline(decoded).Sample(kRate, 0.5, 120);
      const TrackError e = MeasureTrackError(fit, samples, options.extraction.error);
      const Eigen::VectorXd& per_point = measure == ErrorMeasure::kRms ? e.per_point_rms : e.per_point_max;
      EXPECT_LE(per_point.maxCoeff(), bound);
      EXPECT_NEAR(e.worst, r.decoded_error.worst, 1e-9);
      EXPECT_DOUBLE_EQ(r.stream.header.duration_s, 2.0);
      EXPECT_DOUBLE_EQ(r.stream.header.start_time_s, 0.5);
      EXPECT_EQ(r.stream.header.channel_names.size(), 9u);
      EXPECT_GE(r.attempts, 1);
      EXPECT_LE(r.extraction_bound_used, bound);
    }
  }
}

TEST(EncodeTrajectory, TightensTheExtractionWhenCoarseStepsBreakTheBound) {
  const Eigen::MatrixXd samples = Motion(120, 6, 5);
  EncoderOptions options = Options(0.5, ErrorMeasure::kRms);
  // Rounding alone costs about 0.6·√(3/12) = 0.3 mm RMS per marker: too much at the bound.
  options.header.quantiser_steps = Eigen::VectorXd::Constant(6, 0.6);
  const EncodeResult r = EncodeTrajectory(samples, kRate, 0.0, options);
  EXPECT_TRUE(r.within_bound) << r.decoded_error.worst;
  EXPECT_GT(r.attempts, 1);
  EXPECT_LT(r.extraction_bound_used, 0.5);
  // Steps given explicitly are kept.
  EXPECT_EQ(r.stream.header.quantiser_steps, options.header.quantiser_steps);
}

// Lips pressed together: a clamped movement has corners, where greedy insertion used to put
// via points one frame apart; the spline then amplified rounding errors about 40-fold and the
// 1 mm bound was missed after every retry. The encoder keeps via points 1/15 s apart by default.
TEST(EncodeTrajectory, ClampedMotionWithCornersMeetsTheBoundWithoutCloseViaPoints) {
  const int frames = 180;
  Eigen::MatrixXd samples(frames, 6);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (int i = 0; i < frames; ++i) {
    const double t = i / kRate;
    const double opening = std::max(0.0, 8.0 * std::sin(6.283 * 2.5 * t));  // closed half the time
    for (int c = 0; c < 6; ++c) samples(i, c) = (c % 3 == 1 ? opening * (c < 3 ? 1.0 : -0.6) : 0.3 * c) + noise(rng);
  }
  const EncodeResult r = EncodeTrajectory(samples, kRate, 0.0, Options(1.0, ErrorMeasure::kRms));
  ASSERT_TRUE(r.within_bound) << r.decoded_error.worst;
  EXPECT_LE(r.attempts, 2);
  for (int i = 1; i < r.stream.array_count(); ++i)
    EXPECT_GE(r.stream.ticks[i] - r.stream.ticks[i - 1], 4) << "via points " << i - 1 << " and " << i;
}

TEST(EncodeTrajectory, IsDeterministic) {
  const Eigen::MatrixXd samples = Motion(90, 6, 7);
  EncoderOptions options = Options(0.5, ErrorMeasure::kRms);
  options.extraction.refine_times = true;
  const EncodeResult a = EncodeTrajectory(samples, kRate, 0.0, options);
  const EncodeResult b = EncodeTrajectory(samples, kRate, 0.0, options);
  EXPECT_EQ(a.stream.ticks, b.stream.ticks);
  EXPECT_EQ(a.stream.values, b.stream.values);
  EXPECT_EQ(a.stream.header.quantiser_steps, b.stream.header.quantiser_steps);
}

TEST(DefaultQuantiserSteps, TakeAShareOfTheBoundAndFollowTheOutputMap) {
  ExtractionOptions extraction;
  extraction.error_bound = 1.0;
  // Markers, RMS: three channels per point, RMS distance of the rounding q·√(3/12) = 0.3 mm.
  const Eigen::VectorXd steps = DefaultQuantiserSteps(extraction, 6);
  ASSERT_EQ(steps.size(), 6);
  EXPECT_NEAR(steps[0] * std::sqrt(3.0 / 12.0), 0.3, 1e-12);
  EXPECT_EQ(steps.minCoeff(), steps.maxCoeff());
  // Through a map, a channel that moves the markers twice as far gets half the step.
  extraction.error.output_map = Eigen::MatrixXd::Zero(6, 2);
  extraction.error.output_map.col(0).setConstant(1.0);
  extraction.error.output_map.col(1).setConstant(2.0);
  const Eigen::VectorXd mapped = DefaultQuantiserSteps(extraction, 2);
  EXPECT_NEAR(mapped[0] / mapped[1], 2.0, 1e-12);
}

}  // namespace
}  // namespace viaface::codex
