#include "viaface/corpus/head_motion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include "test_assets.h"
#include "viaface/base/error.h"

namespace viaface::corpus {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kHeadCount = 5;
constexpr int kFaceCount = 18;
constexpr int kFrames = 120;

// The known head pose at frame f: head-local coordinates → lab.
RigidTransform TruePose(int f) {
  const double t = f / 60.0;
  return RigidTransform::FromRotationVector(
      Eigen::Vector3d(0.2 * std::sin(2.1 * t), 0.15 * std::cos(1.3 * t) + 0.05, 0.3 * std::sin(0.7 * t + 0.4)),
      Eigen::Vector3d(12.0 * std::sin(1.1 * t), -5.0 + 3.0 * t, 20.0 * std::cos(0.9 * t)));
}

// A rigid appliance on the head, and a face whose markers move on their own (speech), both in
// head-local mm.
struct SyntheticSession {
  Eigen::Matrix3Xd appliance{3, kHeadCount};
  std::vector<Eigen::Matrix3Xd> face_local;  // per frame, 3 × kFaceCount
  MarkerTrack track;                         // lab coordinates
};

SyntheticSession MakeSession(const std::function<RigidTransform(int)>& pose = TruePose) {
  SyntheticSession session;
  session.appliance << -70, 70, 0, 0, 10,
                        40, 40, 60, 110, 90,
                        -20, -20, 80, 30, -40;
  std::mt19937 rng(98);
  std::uniform_real_distribution<double> uniform(-50.0, 50.0);
  Eigen::Matrix3Xd face_rest(3, kFaceCount);
  for (int m = 0; m < kFaceCount; ++m) face_rest.col(m) = Eigen::Vector3d(uniform(rng), uniform(rng) - 60, uniform(rng) + 80);
  session.track.rate_hz = 60.0;
  for (int h = 0; h < kHeadCount; ++h) session.track.markers.push_back({"HEAD_" + std::to_string(h), MarkerRole::kHead});
  for (int m = 0; m < kFaceCount; ++m) session.track.markers.push_back({"FACE_" + std::to_string(m), MarkerRole::kFace});
  session.track.positions.resize(kFrames, 3 * (kHeadCount + kFaceCount));
  for (int f = 0; f < kFrames; ++f) {
    Eigen::Matrix3Xd face = face_rest;
    for (int m = 0; m < kFaceCount; ++m) face.col(m).y() += 8.0 * std::sin(0.3 * f + m);  // jaw-like motion
    session.face_local.push_back(face);
    const RigidTransform p = pose(f);
    for (int h = 0; h < kHeadCount; ++h) session.track.SetPosition(f, h, p.Apply(session.appliance.col(h)));
    for (int m = 0; m < kFaceCount; ++m) session.track.SetPosition(f, kHeadCount + m, p.Apply(face.col(m)));
  }
  return session;
}

double MaxDifference(const RigidTransform& a, const RigidTransform& b) {
  return std::max((a.rotation - b.rotation).cwiseAbs().maxCoeff(), (a.translation - b.translation).cwiseAbs().maxCoeff());
}

TEST(HeadMotionTest, RemovingHeadMotionRecoversTheFaceAndThePoses) {
  SyntheticSession session = MakeSession();
  session.track.SetPosition(30, kHeadCount + 4, Eigen::Vector3d::Constant(kNaN));  // a face gap
  const HeadMotion motion = EstimateHeadMotion(session.track);
  ASSERT_EQ(motion.frame_count(), kFrames);
  EXPECT_EQ(motion.reference_frame, 0);
  const RigidTransform reference_inverse = TruePose(0).Inverse();
  for (int f = 0; f < kFrames; ++f) {
    EXPECT_TRUE(motion.valid[f]);
    // The pose maps the reference frame's head onto frame f's: P_f ∘ P_0⁻¹.
    EXPECT_LT(MaxDifference(motion.pose[f], TruePose(f).Compose(reference_inverse)), 1e-9) << "frame " << f;
  }
  const MarkerTrack fixed = RemoveHeadMotion(session.track, motion);
  for (int f = 0; f < kFrames; ++f) {
    for (int m = 0; m < kFaceCount; ++m) {
      if (f == 30 && m == 4) {
        EXPECT_FALSE(fixed.IsPresent(f, kHeadCount + m));
        continue;
      }
      // In the reference head frame, the face is the head-local face seen through P_0.
      const Eigen::Vector3d expected = TruePose(0).Apply(session.face_local[f].col(m));
      EXPECT_LT((fixed.Position(f, kHeadCount + m) - expected).cwiseAbs().maxCoeff(), 1e-9) << f << " " << m;
    }
    for (int h = 0; h < kHeadCount; ++h) {
      EXPECT_LT((fixed.Position(f, h) - motion.reference_head_markers.col(h)).norm(), 1e-9);
    }
  }
  // Restoring the motion gives back the measured track.
  const MarkerTrack restored = ApplyHeadMotion(fixed, motion);
  for (int f = 0; f < kFrames; ++f) {
    for (int m = 0; m < restored.marker_count(); ++m) {
      if (!session.track.IsPresent(f, m)) continue;
      EXPECT_LT((restored.Position(f, m) - session.track.Position(f, m)).norm(), 1e-9);
    }
  }
}

TEST(HeadMotionTest, FramesWithTooFewHeadMarkersAreInterpolatedAndMarkedInvalid) {
  // Relative to the reference frame (4, where this is the identity): constant angular velocity
  // about a fixed axis and linear translation, so slerp and linear blending are exact.
  const auto steady = [](int f) {
    return RigidTransform::FromRotationVector(Eigen::Vector3d(0.3, -0.2, 0.6).normalized() * (0.01 * (f - 4)),
                                              Eigen::Vector3d(0.5, -0.25, 0.1) * (f - 4));
  };
  SyntheticSession session = MakeSession(steady);
  const auto occlude = [&](int f, std::vector<int> heads) {
    for (int h : heads) session.track.SetPosition(f, h, Eigen::Vector3d::Constant(kNaN));
  };
  for (int f = 0; f < 4; ++f) occlude(f, {0, 1, 2});    // start: only 2 head markers → held
  for (int f = 50; f < 60; ++f) occlude(f, {1, 3, 4});  // middle: interpolated
  for (int f = 20; f < 25; ++f) occlude(f, {0, 4});     // 3 left: still measured
  for (int f = 115; f < kFrames; ++f) occlude(f, {0, 1, 2, 3});  // end: held
  const HeadMotion motion = EstimateHeadMotion(session.track);
  EXPECT_EQ(motion.reference_frame, 4);  // the first frame with all head markers
  const RigidTransform reference_inverse = steady(4).Inverse();
  for (int f = 0; f < kFrames; ++f) {
    const bool expected_valid = !(f < 4 || (f >= 50 && f < 60) || f >= 115);
    EXPECT_EQ(motion.valid[f], expected_valid) << "frame " << f;
    const int truth_frame = f < 4 ? 4 : (f >= 115 ? 114 : f);
    EXPECT_LT(MaxDifference(motion.pose[f], steady(truth_frame).Compose(reference_inverse)), 1e-9) << "frame " << f;
  }
}

TEST(HeadMotionTest, ExplicitReferenceFrameHasTheIdentityPose) {
  const SyntheticSession session = MakeSession();
  HeadMotionOptions options;
  options.reference_frame = 77;
  const HeadMotion motion = EstimateHeadMotion(session.track, options);
  EXPECT_EQ(motion.reference_frame, 77);
  EXPECT_LT(MaxDifference(motion.pose[77], RigidTransform{}), 1e-15);
  EXPECT_LT(MaxDifference(motion.pose[10], TruePose(10).Compose(TruePose(77).Inverse())), 1e-9);
  options.reference_frame = kFrames;
  EXPECT_THROW(EstimateHeadMotion(session.track, options), InputError);
}

TEST(HeadMotionTest, RefusesFewerThanThreeHeadMarkersNamingThem) {
  SyntheticSession session = MakeSession();
  for (int h = 2; h < kHeadCount; ++h) session.track.markers[h].role = MarkerRole::kFace;
  try {
    EstimateHeadMotion(session.track);
    FAIL() << "no error";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("at least 3 head markers"), std::string::npos) << message;
    EXPECT_NE(message.find("HEAD_0, HEAD_1"), std::string::npos) << message;
  }
}

TEST(HeadMotionTest, RefusesCollinearHeadMarkersNamingThem) {
  SyntheticSession session = MakeSession();
  for (int f = 0; f < kFrames; ++f) {
    for (int h = 0; h < kHeadCount; ++h) session.track.SetPosition(f, h, Eigen::Vector3d(10.0 * h, 5.0 * h, 100.0 - h));
  }
  try {
    EstimateHeadMotion(session.track);
    FAIL() << "no error";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("collinear"), std::string::npos) << message;
    EXPECT_NE(message.find("HEAD_0, HEAD_1, HEAD_2, HEAD_3, HEAD_4"), std::string::npos) << message;
    EXPECT_NE(message.find("frame 0"), std::string::npos) << message;
  }
}

TEST(HeadMotionTest, ScaleHeadPoseZeroIsIdentityOneIsThePoseHalfHalvesAngleAndShift) {
  const RigidTransform pose = RigidTransform::FromRotationVector(Eigen::Vector3d(0.3, -0.4, 1.2), Eigen::Vector3d(8, -6, 4));
  EXPECT_LT(MaxDifference(ScaleHeadPose(pose, 0.0), RigidTransform{}), 1e-15);
  EXPECT_LT(MaxDifference(ScaleHeadPose(pose, 1.0), pose), 1e-12);
  const RigidTransform half = ScaleHeadPose(pose, 0.5);
  EXPECT_LT((half.RotationVector() - Eigen::Vector3d(0.15, -0.2, 0.6)).norm(), 1e-12);
  EXPECT_LT((half.translation - Eigen::Vector3d(4, -3, 2)).norm(), 1e-12);
  // Twice the half rotation is the whole rotation (same axis).
  EXPECT_LT((half.rotation * half.rotation - pose.rotation).norm(), 1e-12);
}

TEST(HeadMotionTest, HeadTrackCsvRoundTrips) {
  SyntheticSession session = MakeSession();
  for (int f = 40; f < 44; ++f) {
    for (int h = 0; h < 3; ++h) session.track.SetPosition(f, h, Eigen::Vector3d::Constant(kNaN));
  }
  session.track.start_time_s = 2.0;
  const HeadMotion motion = EstimateHeadMotion(session.track);
  const fs::path dir = viaface::testing::ScratchDir("head-motion");
  const fs::path path = dir / "take1.head.csv";
  WriteHeadMotionCsv(path, motion);
  const HeadMotion back = ReadHeadMotionCsv(path);
  ASSERT_EQ(back.frame_count(), motion.frame_count());
  EXPECT_EQ(back.rate_hz, 60.0);
  EXPECT_NEAR(back.start_time_s, 2.0, 1e-9);
  EXPECT_EQ(back.reference_frame, motion.reference_frame);
  EXPECT_EQ(back.valid, motion.valid);
  for (int f = 0; f < motion.frame_count(); ++f) {
    EXPECT_LT((back.pose[f].rotation - motion.pose[f].rotation).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_LT((back.pose[f].translation - motion.pose[f].translation).cwiseAbs().maxCoeff(), 1e-4);
  }
  {
    std::ofstream bad(dir / "bad.csv");
    bad << "time_s,rx,ry,rz,tx,ty,tz\n0,0,0,0,0,0,0\n0.1,0,0,nan,0,0,0\n";
  }
  try {
    ReadHeadMotionCsv(dir / "bad.csv");
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("bad.csv: line 3, column 4"), std::string::npos) << error.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace viaface::corpus
