// Test helper shared by the marker-format tests: two tracks agree in rate, start, markers,
// roles, gaps and positions.
#pragma once

#include <gtest/gtest.h>

#include "viaface/corpus/marker_track.h"

namespace viaface::corpus::testing {

struct TrackTolerance {
  double position_mm = 0.0;
  double rate_hz = 0.0;       // 0: the rates must be equal to the last bit
  double start_s = 1e-9;
};

inline void ExpectSameTrack(const MarkerTrack& expected, const MarkerTrack& actual, const TrackTolerance& tolerance) {
  ASSERT_EQ(actual.marker_count(), expected.marker_count());
  ASSERT_EQ(actual.frame_count(), expected.frame_count());
  if (tolerance.rate_hz == 0.0) EXPECT_DOUBLE_EQ(actual.rate_hz, expected.rate_hz);
  else EXPECT_NEAR(actual.rate_hz, expected.rate_hz, tolerance.rate_hz);
  EXPECT_NEAR(actual.start_time_s, expected.start_time_s, tolerance.start_s);
  for (int m = 0; m < expected.marker_count(); ++m) {
    EXPECT_EQ(actual.markers[m].name, expected.markers[m].name);
    EXPECT_EQ(actual.markers[m].role, expected.markers[m].role) << expected.markers[m].name;
  }
  for (int f = 0; f < expected.frame_count(); ++f) {
    for (int m = 0; m < expected.marker_count(); ++m) {
      ASSERT_EQ(actual.IsPresent(f, m), expected.IsPresent(f, m)) << "frame " << f << " marker " << m;
      if (!expected.IsPresent(f, m)) {
        EXPECT_TRUE(actual.Position(f, m).array().isNaN().all());
        continue;
      }
      EXPECT_LE((actual.Position(f, m) - expected.Position(f, m)).cwiseAbs().maxCoeff(), tolerance.position_mm)
          << "frame " << f << " marker " << m;
    }
  }
}

}  // namespace viaface::corpus::testing
