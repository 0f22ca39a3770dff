#include "viaface/corpus/marker_track.h"

#include <gtest/gtest.h>

#include <limits>

#include "viaface/base/error.h"

namespace viaface::corpus {
namespace {

TEST(InputErrorTest, MessageJoinsFilePlaceAndCauseSkippingEmptyParts) {
  EXPECT_STREQ(InputError("take1.csv", "line 12", "column 'LLIP.x' is not a number").what(),
               "take1.csv: line 12: column 'LLIP.x' is not a number");
  EXPECT_STREQ(InputError("take1.csv", "", "no such file").what(), "take1.csv: no such file");
  EXPECT_STREQ(InputError("", "frame 3", "bad").what(), "frame 3: bad");
  const InputError error("just the cause");
  EXPECT_STREQ(error.what(), "just the cause");
  EXPECT_EQ(error.cause(), "just the cause");
  EXPECT_TRUE(error.file().empty());
}

TEST(MarkerTrackTest, LooksUpMarkersRolesAndGaps) {
  MarkerTrack track;
  track.rate_hz = 50.0;
  track.start_time_s = 1.0;
  track.markers = {{"A", MarkerRole::kFace}, {"H1", MarkerRole::kHead}, {"B", MarkerRole::kFace}};
  track.positions = Eigen::MatrixXd::Zero(4, 9);
  track.SetPosition(2, 1, Eigen::Vector3d(1, 2, 3));
  track.SetPosition(3, 2, Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_EQ(track.IndexOf("B"), 2);
  EXPECT_EQ(track.IndexOf("C"), -1);
  EXPECT_EQ(track.IndicesWithRole(MarkerRole::kHead), std::vector<int>{1});
  EXPECT_EQ(track.IndicesWithRole(MarkerRole::kFace), (std::vector<int>{0, 2}));
  EXPECT_TRUE(track.IsPresent(3, 1));
  EXPECT_FALSE(track.IsPresent(3, 2));
  EXPECT_DOUBLE_EQ(track.time_of_frame(2), 1.04);
  EXPECT_DOUBLE_EQ(track.duration_s(), 0.08);

  const MarkerTrack selected = track.Select({1, 0});
  ASSERT_EQ(selected.marker_count(), 2);
  EXPECT_EQ(selected.markers[0].name, "H1");
  EXPECT_EQ(selected.Position(2, 0), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(selected.rate_hz, 50.0);
}

TEST(MarkerTrackTest, RolesConvertToAndFromText) {
  EXPECT_EQ(ToString(MarkerRole::kHead), "head");
  EXPECT_EQ(MarkerRoleFromString("face"), MarkerRole::kFace);
  EXPECT_EQ(MarkerRoleFromString(ToString(MarkerRole::kHead)), MarkerRole::kHead);
  EXPECT_THROW(MarkerRoleFromString("Head"), InputError);
}

}  // namespace
}  // namespace viaface::corpus
