#include "viaface/corpus/gap_filling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace viaface::corpus {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

MarkerTrack Track(int frames, double (*x_of_frame)(int)) {
  MarkerTrack track;
  track.rate_hz = 60;
  track.markers = {{"A", MarkerRole::kFace}, {"B", MarkerRole::kFace}};
  track.positions.resize(frames, 6);
  for (int f = 0; f < frames; ++f) {
    track.SetPosition(f, 0, Eigen::Vector3d(x_of_frame(f), 2.0 * x_of_frame(f), -1.0));
    track.SetPosition(f, 1, Eigen::Vector3d(5, 5, 5));
  }
  return track;
}

void Blank(MarkerTrack& track, int marker, int begin, int end) {
  for (int f = begin; f < end; ++f) track.SetPosition(f, marker, Eigen::Vector3d::Constant(kNaN));
}

TEST(GapFilling, ShortGapInALinearTrajectoryIsFilledExactlyAndMarked) {
  MarkerTrack track = Track(40, [](int f) { return 3.0 + 0.5 * f; });
  const MarkerTrack truth = track;
  Blank(track, 0, 10, 15);  // 5 frames = 83 ms
  const GapFillingResult result = FillShortGaps(track, 0.1);
  EXPECT_EQ(result.filled_samples, 5);
  EXPECT_EQ(result.remaining_gaps, 0);
  for (int f = 0; f < 40; ++f) {
    EXPECT_EQ(result.filled(f, 0), f >= 10 && f < 15) << f;
    EXPECT_FALSE(result.filled(f, 1));
    EXPECT_TRUE(result.usable[f]);
    EXPECT_NEAR((result.track.Position(f, 0) - truth.Position(f, 0)).norm(), 0.0, 1e-9) << f;
  }
}

TEST(GapFilling, SmoothTrajectoryIsRecoveredFarBetterThanByLinearInterpolation) {
  MarkerTrack track = Track(120, [](int f) { return 20.0 * std::sin(f / 60.0 * 2 * M_PI * 1.5); });
  const MarkerTrack truth = track;
  Blank(track, 0, 50, 56);  // 100 ms of a 1.5 Hz, 20 mm movement
  const GapFillingResult result = FillShortGaps(track, 0.1);
  double max_error_mm = 0, max_linear_error_mm = 0;
  for (int f = 50; f < 56; ++f) {
    const Eigen::Vector3d linear = track.Position(49, 0) + (f - 49) / 7.0 * (track.Position(56, 0) - track.Position(49, 0));
    max_error_mm = std::max(max_error_mm, (result.track.Position(f, 0) - truth.Position(f, 0)).norm());
    max_linear_error_mm = std::max(max_linear_error_mm, (linear - truth.Position(f, 0)).norm());
  }
  EXPECT_GT(max_linear_error_mm, 3.0);
  EXPECT_LT(max_error_mm, 0.1 * max_linear_error_mm) << max_error_mm << " vs linear " << max_linear_error_mm;
  // A quadratic is reproduced exactly (second-order end tangents).
  MarkerTrack quadratic = Track(30, [](int f) { return 0.3 * f * f - 2.0 * f; });
  const MarkerTrack quadratic_truth = quadratic;
  Blank(quadratic, 0, 10, 14);
  const GapFillingResult filled = FillShortGaps(quadratic, 0.1);
  for (int f = 10; f < 14; ++f) EXPECT_NEAR((filled.track.Position(f, 0) - quadratic_truth.Position(f, 0)).norm(), 0.0, 1e-9);
}

TEST(GapFilling, LongGapsAndGapsAtTheEndsStayGapsAndMakeFramesUnusable) {
  MarkerTrack track = Track(60, [](int f) { return 1.0 * f; });
  Blank(track, 0, 0, 3);     // at the start: never extrapolated
  Blank(track, 0, 20, 30);   // 10 frames = 167 ms > 100 ms
  Blank(track, 1, 57, 60);   // at the end
  const GapFillingResult result = FillShortGaps(track, 0.1);
  EXPECT_EQ(result.filled_samples, 0);
  EXPECT_EQ(result.remaining_gaps, 3);
  for (int f = 0; f < 60; ++f) {
    const bool gap = f < 3 || (f >= 20 && f < 30) || f >= 57;
    EXPECT_EQ(result.usable[f], !gap) << f;
    EXPECT_EQ(result.track.IsPresent(f, 0), !(f < 3 || (f >= 20 && f < 30))) << f;
  }
  // The limit is an option: 0.2 s fills the 10-frame gap.
  EXPECT_EQ(FillShortGaps(track, 0.2).filled_samples, 10);
}

TEST(GapFilling, UsableFramesIgnoresHeadMarkers) {
  MarkerTrack track = Track(10, [](int f) { return 1.0 * f; });
  track.markers[1].role = MarkerRole::kHead;
  Blank(track, 1, 0, 10);
  Blank(track, 0, 4, 5);
  const std::vector<bool> usable = UsableFrames(track);
  for (int f = 0; f < 10; ++f) EXPECT_EQ(usable[f], f != 4) << f;
}

}  // namespace
}  // namespace viaface::corpus
