#include "viaface/face/arkit_rig.h"

#include <gtest/gtest.h>

#include <chrono>
#include <set>

#include "test_assets.h"
#include "viaface/base/error.h"

namespace viaface::face {
namespace {

int MarkerIndex(const ArkitRig& rig, const std::string& name) {
  for (std::size_t m = 0; m < rig.marker_names.size(); ++m)
    if (rig.marker_names[m] == name) return static_cast<int>(m);
  ADD_FAILURE() << "no marker " << name;
  return 0;
}

Eigen::Vector3d Delta(const ArkitRig& rig, const std::string& shape, const std::string& marker) {
  return rig.marker_deltas.col(ArkitShapeIndex(shape)).segment<3>(3 * MarkerIndex(rig, marker));
}

TEST(ArkitRig, NamesAreAppleOnesInLiveLinkFaceColumnOrder) {
  const auto& names = ArkitShapeNames();
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), 52u);
  // The header of a real Live Link Face take (alexdjulin/LiveLinkFace-CSV-Retarget-For-
  // Motionbuilder, anim/S07-001.csv), its 52 shape columns.
  const std::string take =
      "EyeBlinkLeft,EyeLookDownLeft,EyeLookInLeft,EyeLookOutLeft,EyeLookUpLeft,EyeSquintLeft,EyeWideLeft,EyeBlinkRight,"
      "EyeLookDownRight,EyeLookInRight,EyeLookOutRight,EyeLookUpRight,EyeSquintRight,EyeWideRight,JawForward,JawRight,"
      "JawLeft,JawOpen,MouthClose,MouthFunnel,MouthPucker,MouthRight,MouthLeft,MouthSmileLeft,MouthSmileRight,"
      "MouthFrownLeft,MouthFrownRight,MouthDimpleLeft,MouthDimpleRight,MouthStretchLeft,MouthStretchRight,"
      "MouthRollLower,MouthRollUpper,MouthShrugLower,MouthShrugUpper,MouthPressLeft,MouthPressRight,"
      "MouthLowerDownLeft,MouthLowerDownRight,MouthUpperUpLeft,MouthUpperUpRight,BrowDownLeft,BrowDownRight,"
      "BrowInnerUp,BrowOuterUpLeft,BrowOuterUpRight,CheekPuff,CheekSquintLeft,CheekSquintRight,NoseSneerLeft,"
      "NoseSneerRight,TongueOut";
  std::string ours;
  for (const auto& name : names) ours.append(ours.empty() ? "" : ",").append(LiveLinkColumnName(name));
  EXPECT_EQ(ours, take);
  EXPECT_EQ(names.front(), "eyeBlinkLeft");
  EXPECT_EQ(ArkitShapeIndex("tongueOut"), 51);
  EXPECT_EQ(ArkitShapeIndex("TongueOut"), -1);
  EXPECT_TRUE(IsArkitEyeOrTongueShape("eyeLookUpRight"));
  EXPECT_FALSE(IsArkitEyeOrTongueShape("eyeSquintLeft"));
}

TEST(ArkitRig, GazeAndBlinkGiveTheEyeWeights) {
  Eigen::VectorXd w = Eigen::VectorXd::Constant(52, 0.25);
  SetArkitEyeWeights({.blink = 0.8, .gaze_yaw_deg = 15.0, .gaze_pitch_deg = -60.0}, w);
  auto at = [&](const char* name) { return w(ArkitShapeIndex(name)); };
  EXPECT_DOUBLE_EQ(at("eyeBlinkLeft"), 0.8);
  EXPECT_DOUBLE_EQ(at("eyeBlinkRight"), 0.8);
  EXPECT_DOUBLE_EQ(at("eyeLookOutLeft"), 15.0 / kArkitEyeLookDegPerUnit);
  EXPECT_DOUBLE_EQ(at("eyeLookInRight"), 15.0 / kArkitEyeLookDegPerUnit);
  EXPECT_DOUBLE_EQ(at("eyeLookInLeft"), 0.0);
  EXPECT_DOUBLE_EQ(at("eyeLookOutRight"), 0.0);
  EXPECT_DOUBLE_EQ(at("eyeLookDownLeft"), 1.0);  // 60° is past the range: clamped
  EXPECT_DOUBLE_EQ(at("eyeLookUpRight"), 0.0);
  EXPECT_DOUBLE_EQ(at("jawOpen"), 0.25);  // untouched
}

TEST(ArkitRig, UnknownRigIsAnInputErrorNamingIt) {
  try {
    LoadArkitRig("gandalf", "/nonexistent");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gandalf"), std::string::npos) << e.what();
  }
}

TEST(ArkitRig, MissingAssetsAreAnInputErrorNamingTheRigAndTheFile) {
  const auto empty = testing::ScratchDir("arkit-empty");
  for (const char* name : {"makehuman", "ict"}) {
    try {
      LoadArkitRig(name, empty);
      ADD_FAILURE() << "no error for " << name;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(name), std::string::npos) << what;
      EXPECT_NE(what.find(empty.string()), std::string::npos) << what;
    }
  }
  std::filesystem::remove_all(empty);
}

TEST(ArkitRigDataTest, MakeHumanHasAll52ShapesAndTheirMarkerMotionIsPlausible) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const auto start = std::chrono::steady_clock::now();
  const ArkitRig rig = LoadArkitRig("makehuman", assets);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("makehuman_arkit_load_seconds", std::to_string(seconds));
  EXPECT_LT(seconds, 1.0);
  EXPECT_EQ(rig.shape_count(), 52);
  ASSERT_EQ(rig.mesh.shapes.size(), 52u);
  for (int s = 0; s < 52; ++s) EXPECT_EQ(rig.mesh.shapes[s].name, ArkitShapeNames()[s]);
  EXPECT_EQ(rig.marker_names.size(), 18u);  // face markers only
  EXPECT_EQ(rig.rest_markers.size(), 54);
  EXPECT_EQ(rig.marker_deltas.rows(), 54);
  EXPECT_EQ(rig.marker_deltas.cols(), 52);
  // markers.json: "jawOpen moves LIP_LOWER 34 mm down"; the marker is vertex 509's position.
  EXPECT_NEAR(Delta(rig, "jawOpen", "LIP_LOWER").y(), -34.0, 1.0);
  EXPECT_EQ(rig.rest_markers.segment<3>(3 * MarkerIndex(rig, "LIP_UPPER")), rig.mesh.base.positions.col(509));
  // "Left" is the subject's left (+x): the left smile pulls the left corner outwards and up.
  EXPECT_GT(Delta(rig, "mouthSmileLeft", "MOUTH_CORNER_L").x(), 3.0);
  EXPECT_GT(Delta(rig, "mouthSmileLeft", "MOUTH_CORNER_L").y(), 3.0);
  EXPECT_LT(Delta(rig, "mouthSmileLeft", "MOUTH_CORNER_R").norm(), 1.0);
  EXPECT_GT(Delta(rig, "jawLeft", "CHIN").x(), 3.0);
  // The eyes move no face marker.
  EXPECT_EQ(rig.marker_deltas.col(ArkitShapeIndex("eyeBlinkLeft")).norm(), 0.0);
}

TEST(ArkitRigDataTest, IctHas31ShapesWithTheHalvesOfBrowInnerUpAndCheekPuffAdded) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const auto start = std::chrono::steady_clock::now();
  const ArkitRig rig = LoadArkitRig("ict", assets);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("ict_arkit_load_seconds", std::to_string(seconds));
  EXPECT_LT(seconds, 1.0);
  EXPECT_EQ(rig.shape_count(), 31);
  EXPECT_EQ(rig.mesh.shapes.size(), 31u);
  for (const char* absent : {"eyeLookUpLeft", "browDownLeft", "tongueOut", "noseSneerRight", "cheekSquintLeft"})
    EXPECT_FALSE(rig.has_shape[ArkitShapeIndex(absent)]) << absent;
  for (const char* present : {"browInnerUp", "cheekPuff", "eyeBlinkRight", "mouthLeft", "jawRight"})
    EXPECT_TRUE(rig.has_shape[ArkitShapeIndex(present)]) << present;
  EXPECT_EQ(rig.marker_deltas.col(ArkitShapeIndex("browDownLeft")).norm(), 0.0);
  // cheekPuff is the sum of ICT's halves: it puffs both cheeks alike.
  const Eigen::Vector3d l = Delta(rig, "cheekPuff", "CHEEK_L"), r = Delta(rig, "cheekPuff", "CHEEK_R");
  EXPECT_GT(l.norm(), 1.0);
  EXPECT_NEAR(l.x(), -r.x(), 0.1 * l.norm());
  EXPECT_GT(Delta(rig, "mouthSmileLeft", "MOUTH_CORNER_L").x(), 3.0);
  EXPECT_LT(Delta(rig, "mouthSmileLeft", "MOUTH_CORNER_R").norm(), 1.0);
  EXPECT_NEAR(Delta(rig, "jawOpen", "LIP_LOWER").y(), -35.0, 3.0);
}

}  // namespace
}  // namespace viaface::face
