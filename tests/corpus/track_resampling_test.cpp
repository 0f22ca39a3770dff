#include "viaface/corpus/track_resampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace viaface::corpus {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Two markers whose coordinates are slow sines (speech-like motion, 1–3 Hz, 10 mm) at 60 Hz.
double Signal(int channel, double t_s) { return 10.0 * std::sin(2 * M_PI * (1.0 + 0.4 * channel) * t_s + channel); }

MarkerTrack SineTrack(double rate_hz, int frames) {
  MarkerTrack track;
  track.rate_hz = rate_hz;
  track.start_time_s = 0.25;
  track.markers = {{"A", MarkerRole::kFace}, {"B", MarkerRole::kHead}};
  track.positions.resize(frames, 6);
  for (int f = 0; f < frames; ++f) {
    for (int c = 0; c < 6; ++c) track.positions(f, c) = Signal(c, f / rate_hz);
  }
  return track;
}

// Max error against the true signal over frames whose time lies at least `margin_s` inside the
// original samples' span (natural end conditions are only second-order accurate at the ends).
double MaxError(const MarkerTrack& track, double span_s, double margin_s) {
  double error = 0.0;
  for (int f = 0; f < track.frame_count(); ++f) {
    const double t = f / track.rate_hz;
    if (t < margin_s || t > span_s - margin_s) continue;
    for (int c = 0; c < 6; ++c) error = std::max(error, std::abs(track.positions(f, c) - Signal(c, t)));
  }
  return error;
}

TEST(TrackResamplingTest, SineAt60HzResamplesTo25And100HzAccurately) {
  const MarkerTrack track = SineTrack(60.0, 120);  // 2 s
  const double span_s = 119 / 60.0;
  for (double rate_hz : {25.0, 100.0, 30.0}) {
    const MarkerTrack out = ResampleTrack(track, rate_hz);
    EXPECT_EQ(out.rate_hz, rate_hz);
    EXPECT_EQ(out.start_time_s, 0.25);
    EXPECT_EQ(out.frame_count(), static_cast<int>(std::lround(2.0 * rate_hz)));
    EXPECT_EQ(out.markers[1].role, MarkerRole::kHead);
    // 10 mm amplitude up to 3 Hz: the interior error is the spline's A (ωh)⁴ / 384 ≈ 2.5e-4 mm;
    // the natural end condition (zero curvature) costs up to ≈ 0.04 mm in the first and last frames.
    EXPECT_LT(MaxError(out, span_s, 0.1), 3e-4) << rate_hz << " Hz, interior";
    EXPECT_LT(MaxError(out, span_s, 0.0), 5e-2) << rate_hz << " Hz, with the ends";
  }
}

TEST(TrackResamplingTest, SameRateReproducesTheTrackExactly) {
  const MarkerTrack track = SineTrack(60.0, 50);
  const MarkerTrack out = ResampleTrack(track, 60.0);
  ASSERT_EQ(out.frame_count(), 50);
  EXPECT_EQ(out.positions, track.positions);
  // Halving the rate picks every other sample.
  const MarkerTrack half = ResampleTrack(track, 30.0);
  ASSERT_EQ(half.frame_count(), 25);
  for (int f = 0; f < 25; ++f) EXPECT_EQ(half.positions.row(f), track.positions.row(2 * f));
}

TEST(TrackResamplingTest, CubicPolynomialIsReproducedInsideARun) {
  // A natural spline is exact for a straight line and follows a cubic closely away from the ends.
  MarkerTrack track;
  track.rate_hz = 10.0;
  track.markers = {{"A", MarkerRole::kFace}};
  track.positions.resize(21, 3);
  for (int f = 0; f < 21; ++f) {
    const double t = f / 10.0;
    track.positions.row(f) << 3.0 * t - 1.0, -2.0 * t, 5.0;
  }
  const MarkerTrack out = ResampleTrack(track, 37.0);
  for (int f = 0; f < out.frame_count(); ++f) {
    const double t = std::min(f / 37.0, 2.0);
    EXPECT_NEAR(out.positions(f, 0), 3.0 * t - 1.0, 1e-12);
    EXPECT_NEAR(out.positions(f, 1), -2.0 * t, 1e-12);
    EXPECT_NEAR(out.positions(f, 2), 5.0, 1e-12);
  }
}

TEST(TrackResamplingTest, GapsStayGapsAndDoNotBendNeighbouringRuns) {
  MarkerTrack track = SineTrack(60.0, 120);
  for (int f = 40; f < 46; ++f) track.SetPosition(f, 0, Eigen::Vector3d::Constant(kNaN));  // A occluded
  track.SetPosition(90, 1, Eigen::Vector3d::Constant(kNaN));                            // B, one frame
  const MarkerTrack out = ResampleTrack(track, 100.0);
  for (int f = 0; f < out.frame_count(); ++f) {
    const double u = f * 0.6;  // position in old frames
    const bool a_gap = u > 39.0 + 1e-9 && u < 46.0 - 1e-9;
    const bool b_gap = u > 89.0 + 1e-9 && u < 91.0 - 1e-9;
    EXPECT_EQ(out.IsPresent(f, 0), !a_gap) << "frame " << f << " (old " << u << ")";
    EXPECT_EQ(out.IsPresent(f, 1), !b_gap) << "frame " << f << " (old " << u << ")";
    if (a_gap) {
      EXPECT_TRUE(out.Position(f, 0).array().isNaN().all());
    }
  }
  // Each run is splined on its own: blanking everything before the gap leaves the run after it
  // unchanged, and that run still follows the signal (to the end-condition accuracy near its start).
  MarkerTrack later_only = track;
  for (int f = 0; f < 46; ++f) later_only.SetPosition(f, 0, Eigen::Vector3d::Constant(kNaN));
  const MarkerTrack later_out = ResampleTrack(later_only, 100.0);
  for (int f = 77; f < out.frame_count(); ++f) {
    EXPECT_EQ(out.Position(f, 0), later_out.Position(f, 0)) << "frame " << f;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(out.positions(f, c), Signal(c, std::min(f / 100.0, 119 / 60.0)), 5e-2);
  }
}

TEST(TrackResamplingTest, OneFrameAndEmptyTracksAreHandled) {
  const MarkerTrack one = SineTrack(60.0, 1);
  const MarkerTrack out = ResampleTrack(one, 25.0);
  ASSERT_EQ(out.frame_count(), 1);
  EXPECT_EQ(out.positions, one.positions);
  EXPECT_EQ(ResampleTrack(SineTrack(60.0, 0), 25.0).frame_count(), 0);
}

}  // namespace
}  // namespace viaface::corpus
