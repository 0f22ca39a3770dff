#include "viaface/codex/motion_baselines.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "viaface/codex/min_jerk_spline.h"

namespace viaface::codex {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

// F × C of smooth motion: a sum of two sines per channel, mm-sized.
Eigen::MatrixXd SmoothMotion(int frames, int channels, double rate_hz, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::MatrixXd x(frames, channels);
  for (int c = 0; c < channels; ++c) {
    const double a = 1 + 4 * u(rng), b = 0.5 + u(rng), f1 = 0.5 + 2 * u(rng), f2 = 3 + 3 * u(rng);
    const double phase = 6.28 * u(rng), offset = 20 * u(rng) - 10;
    for (int f = 0; f < frames; ++f) {
      const double t = f / rate_hz;
      x(f, c) = offset + a * std::sin(6.283185307 * f1 * t + phase) + b * std::sin(6.283185307 * f2 * t);
    }
  }
  return x;
}

double MaxAbsDifference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  double worst = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!std::isnan(b.data()[i])) worst = std::max(worst, std::abs(a.data()[i] - b.data()[i]));
  return worst;
}

TEST(MotionBaselinesTest, BridgeGapsInterpolatesInsideAndHoldsAtTheEnds) {
  Eigen::MatrixXd x(6, 2);
  x << kNaN, kNaN,  //
      1, kNaN,      //
      kNaN, kNaN,   //
      kNaN, kNaN,   //
      4, kNaN,      //
      kNaN, kNaN;
  Eigen::MatrixXd bridged = BridgeGaps(x);
  Eigen::VectorXd expected(6);
  expected << 1, 1, 2, 3, 4, 4;
  EXPECT_LT((bridged.col(0) - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(bridged.col(1).isZero());  // a channel with no sample at all
}

TEST(MotionBaselinesTest, RawFloatCosts32BitsPerChannelPerFrameAndLosesOnlyFloatPrecision) {
  Eigen::MatrixXd x = SmoothMotion(50, 6, 60, 1);
  x(7, 2) = kNaN;
  BaselineCoding coding = CodeRawFloat(x, 60);
  EXPECT_EQ(coding.bits, 32 * 6 * 50);
  EXPECT_EQ(coding.samples, 50);
  EXPECT_TRUE(std::isnan(coding.decoded(7, 2)));
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    if (std::isnan(x.data()[i])) continue;
    EXPECT_LE(std::abs(coding.decoded.data()[i] - x.data()[i]),
              std::abs(x.data()[i]) * std::numeric_limits<float>::epsilon());
  }
}

TEST(MotionBaselinesTest, UniformGridKeepsFirstAndLastFrameAtTheKeptRate) {
  std::vector<int> grid = UniformGridFrames(121, 60, 10);
  ASSERT_EQ(grid.size(), 21u);
  for (int i = 0; i < 21; ++i) EXPECT_EQ(grid[i], 6 * i);
  EXPECT_EQ(UniformGridFrames(121, 60, 60).size(), 121u);
  EXPECT_EQ(UniformGridFrames(121, 60, 500).size(), 121u);
  EXPECT_EQ(UniformGridFrames(121, 60, 1e-6), (std::vector<int>{0, 120}));
  // 7 Hz over 2 s: 14 intervals of 8.57 frames, rounded.
  std::vector<int> seven = UniformGridFrames(121, 60, 7);
  ASSERT_EQ(seven.size(), 15u);
  EXPECT_EQ(seven[1], 9);
  EXPECT_EQ(seven.back(), 120);
}

TEST(MotionBaselinesTest, DecimationAtTheInputRateReproducesTheInputWithinTheQuantiser) {
  const double step = 0.01;
  Eigen::MatrixXd x = SmoothMotion(60, 6, 60, 2);
  x(10, 4) = kNaN;
  BaselineCoding coding = CodeUniformDecimation(x, 60, 60, Eigen::VectorXd::Constant(6, step));
  EXPECT_EQ(coding.samples, 60);
  EXPECT_TRUE(std::isnan(coding.decoded(10, 4)));
  EXPECT_LE(MaxAbsDifference(coding.decoded, x), step / 2 + 1e-9);
  EXPECT_GT(coding.bits, 0);
}

TEST(MotionBaselinesTest, DecimationOfAMinJerkSplineWithViaPointsOnTheGridReproducesIt) {
  // Via points every 12 frames (5 Hz) over 2 s at 60 Hz.
  ViaPointArrays via;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  via.positions.resize(11, 6);
  for (int i = 0; i < 11; ++i) {
    via.times.push_back(i * 0.2);
    for (int c = 0; c < 6; ++c) via.positions(i, c) = u(rng);
  }
  const Eigen::MatrixXd x = MinJerkSpline(via).Sample(60, 0, 121);
  const double step = 1e-4;
  BaselineCoding on_grid = CodeUniformDecimation(x, 60, 5, Eigen::VectorXd::Constant(6, step));
  EXPECT_EQ(on_grid.samples, 11);
  EXPECT_LT(MaxAbsDifference(on_grid.decoded, x), 10 * step);
  // Off the grid (4 Hz, 9 arrays) the same trajectory is not reproduced: the test can fail.
  BaselineCoding off_grid = CodeUniformDecimation(x, 60, 4, Eigen::VectorXd::Constant(6, step));
  EXPECT_GT(MaxAbsDifference(off_grid.decoded, x), 100 * step);
}

TEST(MotionBaselinesTest, DecimationBitsGrowWithTheKeptRate) {
  Eigen::MatrixXd x = SmoothMotion(240, 6, 60, 4);
  const Eigen::VectorXd steps = Eigen::VectorXd::Constant(6, 0.05);
  std::int64_t previous = 0;
  for (double rate : {2.0, 5.0, 10.0, 20.0}) {
    BaselineCoding coding = CodeUniformDecimation(x, 60, rate, steps);
    EXPECT_GT(coding.bits, previous) << rate;
    previous = coding.bits;
  }
}

TEST(MotionBaselinesTest, FapClosedLoopErrorNeverAccumulatesOnALongRamp) {
  // 20 s at 100 Hz, so every 4th input frame is a 25-fps frame. Each 25-fps step of the ramp
  // (0.548 mm, 0.317 mm…) is not a multiple of the quantiser step: an open-loop coder (residual
  // against the previous *input* frame) would drift by ~0.05 mm per frame, metres by the end.
  const int frames = 2001;
  const double rate = 100, step = 0.5;
  Eigen::MatrixXd x(frames, 3);
  for (int f = 0; f < frames; ++f) {
    const double t = f / rate;
    x(f, 0) = 13.7 * t;
    x(f, 1) = -7.93 * t + 2;
    x(f, 2) = 5 * std::sin(1.3 * t);
  }
  BaselineCoding coding = CodeFapStyle(x, rate, 25, Eigen::VectorXd::Constant(3, step));
  EXPECT_EQ(coding.samples, 501);
  double worst = 0;
  for (int f = 0; f < frames; f += 4) worst = std::max(worst, (coding.decoded.row(f) - x.row(f)).cwiseAbs().maxCoeff());
  EXPECT_LE(worst, step / 2 + 1e-9);
  // Between the 25-fps frames the linear interpolation of a ramp adds nothing either.
  EXPECT_LE((coding.decoded.col(0) - x.col(0)).cwiseAbs().maxCoeff(), step / 2 + 1e-9);
}

TEST(MotionBaselinesTest, FapBitsFallAsTheStepGrows) {
  // At 50 Hz every other input frame is a 25-fps frame, where only quantisation errs.
  Eigen::MatrixXd x = SmoothMotion(250, 6, 50, 5);
  std::int64_t previous = std::numeric_limits<std::int64_t>::max();
  double previous_error = 0;
  for (double step : {0.02, 0.1, 0.5, 2.0}) {
    BaselineCoding coding = CodeFapStyle(x, 50, 25, Eigen::VectorXd::Constant(6, step));
    EXPECT_LT(coding.bits, previous) << step;
    double error = 0;
    for (int f = 0; f < 250; f += 2) error = std::max(error, (coding.decoded.row(f) - x.row(f)).cwiseAbs().maxCoeff());
    EXPECT_GT(error, previous_error) << step;
    EXPECT_LE(error, step / 2 + 1e-9) << step;
    previous = coding.bits;
    previous_error = error;
  }
}

TEST(MotionBaselinesTest, FapKeepsGapsAsGapsAndBridgesThemForCoding) {
  // At 50 Hz the even input frames are the 25-fps frames.
  Eigen::MatrixXd x = SmoothMotion(100, 3, 50, 6);
  const Eigen::MatrixXd complete = x;
  for (int f = 40; f < 55; ++f) x(f, 1) = kNaN;
  const double step = 0.01;
  const Eigen::VectorXd steps = Eigen::VectorXd::Constant(3, step);
  BaselineCoding coding = CodeFapStyle(x, 50, 25, steps);
  BaselineCoding reference = CodeFapStyle(complete, 50, 25, steps);
  const Eigen::MatrixXd bridged = BridgeGaps(x);
  for (int f = 0; f < 100; ++f) {
    EXPECT_EQ(std::isnan(coding.decoded(f, 1)), f >= 40 && f < 55) << f;
    // Channels are coded independently: a gap in one leaves the others untouched.
    EXPECT_EQ(coding.decoded(f, 0), reference.decoded(f, 0));
    EXPECT_EQ(coding.decoded(f, 2), reference.decoded(f, 2));
    // What is coded is the bridged channel, within half a step at the coded frames.
    if (f % 2 == 0 && !std::isnan(x(f, 1))) {
      EXPECT_LE(std::abs(coding.decoded(f, 1) - bridged(f, 1)), step / 2 + 1e-9) << f;
    }
  }
}

TEST(MotionBaselinesTest, CodingIsDeterministic) {
  Eigen::MatrixXd x = SmoothMotion(150, 6, 60, 7);
  x(20, 3) = kNaN;
  const Eigen::VectorXd steps = Eigen::VectorXd::Constant(6, 0.05);
  BaselineCoding a = CodeFapStyle(x, 60, 25, steps), b = CodeFapStyle(x, 60, 25, steps);
  EXPECT_EQ(a.bits, b.bits);
  EXPECT_EQ(MaxAbsDifference(a.decoded, b.decoded), 0.0);
  BaselineCoding c = CodeUniformDecimation(x, 60, 8, steps), d = CodeUniformDecimation(x, 60, 8, steps);
  EXPECT_EQ(c.bits, d.bits);
  EXPECT_EQ(MaxAbsDifference(c.decoded, d.decoded), 0.0);
}

TEST(MotionBaselinesTest, BadArgumentsAreRefused) {
  Eigen::MatrixXd x = SmoothMotion(30, 3, 60, 8);
  EXPECT_THROW(CodeFapStyle(x, 60, 25, Eigen::VectorXd::Constant(2, 0.1)), std::invalid_argument);
  EXPECT_THROW(CodeFapStyle(x, 60, 25, Eigen::VectorXd::Constant(3, 0.0)), std::invalid_argument);
  EXPECT_THROW(CodeFapStyle(x, 60, 0, Eigen::VectorXd::Constant(3, 0.1)), std::invalid_argument);
  EXPECT_THROW(CodeUniformDecimation(x, 0, 5, Eigen::VectorXd::Constant(3, 0.1)), std::invalid_argument);
  EXPECT_THROW(CodeRawFloat(x.topRows(1), 60), std::invalid_argument);
}

}  // namespace
}  // namespace viaface::codex
