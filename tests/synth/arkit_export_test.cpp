#include "viaface/synth/arkit_export.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>

#include "test_assets.h"
#include "viaface/base/error.h"
#include "viaface/base/project_data.h"
#include "viaface/face/blendshape_rig.h"

namespace viaface::synth {
namespace {

ArkitTrack RandomTrack(int frames, double fps) {
  std::mt19937 random(21);
  std::uniform_real_distribution<double> unit(0.0, 1.0), angle(-0.5, 0.5);
  ArkitTrack track;
  track.rig = "makehuman";
  track.fps = fps;
  track.solved = {"jawOpen", "mouthClose"};
  track.weights.resize(frames, 52);
  track.head.resize(frames, 3);
  track.left_eye.resize(frames, 3);
  track.right_eye.resize(frames, 3);
  track.fit_rms_mm.resize(frames);
  track.fit_max_mm.resize(frames);
  for (int f = 0; f < frames; ++f) {
    for (int s = 0; s < 52; ++s) track.weights(f, s) = unit(random);
    for (int k = 0; k < 3; ++k) track.head(f, k) = angle(random), track.left_eye(f, k) = angle(random), track.right_eye(f, k) = angle(random);
    track.fit_rms_mm(f) = unit(random);
    track.fit_max_mm(f) = 2 * unit(random);
  }
  track.fit_rms_mm(1) = track.fit_max_mm(1) = std::nan("");  // a frame without markers
  return track;
}

TEST(ArkitExport, CsvHeaderIsLiveLinkFacesOwn) {
  // The first line of a real take (alexdjulin/LiveLinkFace-CSV-Retarget-For-Motionbuilder, anim/S07-001.csv).
  EXPECT_EQ(LiveLinkCsvHeader(),
            "Timecode,BlendShapeCount,EyeBlinkLeft,EyeLookDownLeft,EyeLookInLeft,EyeLookOutLeft,EyeLookUpLeft,"
            "EyeSquintLeft,EyeWideLeft,EyeBlinkRight,EyeLookDownRight,EyeLookInRight,EyeLookOutRight,EyeLookUpRight,"
            "EyeSquintRight,EyeWideRight,JawForward,JawRight,JawLeft,JawOpen,MouthClose,MouthFunnel,MouthPucker,"
            "MouthRight,MouthLeft,MouthSmileLeft,MouthSmileRight,MouthFrownLeft,MouthFrownRight,MouthDimpleLeft,"
            "MouthDimpleRight,MouthStretchLeft,MouthStretchRight,MouthRollLower,MouthRollUpper,MouthShrugLower,"
            "MouthShrugUpper,MouthPressLeft,MouthPressRight,MouthLowerDownLeft,MouthLowerDownRight,MouthUpperUpLeft,"
            "MouthUpperUpRight,BrowDownLeft,BrowDownRight,BrowInnerUp,BrowOuterUpLeft,BrowOuterUpRight,CheekPuff,"
            "CheekSquintLeft,CheekSquintRight,NoseSneerLeft,NoseSneerRight,TongueOut,HeadYaw,HeadPitch,HeadRoll,"
            "LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,RightEyePitch,RightEyeRoll");
}

TEST(ArkitExport, TimecodesCountFramesWithinTheSecond) {
  EXPECT_EQ(LiveLinkTimecode(0, 60.0), "00:00:00:00.000");
  EXPECT_EQ(LiveLinkTimecode(59, 60.0), "00:00:00:59.000");
  EXPECT_EQ(LiveLinkTimecode(61, 60.0), "00:00:01:01.000");
  EXPECT_EQ(LiveLinkTimecode(60 * 3723 + 7, 60.0), "01:02:03:07.000");
  EXPECT_EQ(LiveLinkTimecode(31, 30.0), "00:00:01:01.000");
  // 29.97 fps on a nominal 30: frame 1 lies 1.001 nominal frames in.
  EXPECT_EQ(LiveLinkTimecode(1, 29.97), "00:00:00:01.001");
  EXPECT_EQ(LiveLinkTimecode(120, 120.0), "00:00:01:000.000");
}

TEST(ArkitExport, CsvRoundTripsWithOneRowPerFrame) {
  const ArkitTrack track = RandomTrack(150, 60.0);
  const std::string csv = FormatLiveLinkCsv(track);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 151);
  EXPECT_EQ(csv.substr(csv.find('\n') + 1, 19), "00:00:00:00.000,61,");
  const LiveLinkCsv back = ParseLiveLinkCsv(csv, 60.0, "take.csv");
  ASSERT_EQ(back.track.frames(), 150);
  EXPECT_LT((back.track.weights - track.weights).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((back.track.head - track.head).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((back.track.left_eye - track.left_eye).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((back.track.right_eye - track.right_eye).cwiseAbs().maxCoeff(), 1e-10);
  for (int f = 0; f < 150; ++f) EXPECT_NEAR(back.times_s[f], f / 60.0, 1e-9) << f;
}

TEST(ArkitExport, ABrokenCsvIsAnInputErrorNamingTheLine) {
  std::string csv = FormatLiveLinkCsv(RandomTrack(3, 60.0));
  const std::size_t third = csv.find('\n', csv.find('\n') + 1) + 1;
  std::string bad = csv;
  bad.replace(bad.find(",61,", third), 4, ",52,");
  try {
    ParseLiveLinkCsv(bad, 60.0, "take.csv");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "take.csv: line 3: BlendShapeCount is not 61");
  }
  EXPECT_THROW(ParseLiveLinkCsv("Timecode,Whatever\n", 60.0), InputError);
  bad = csv;
  bad.replace(third, 2, "xx");
  EXPECT_THROW(ParseLiveLinkCsv(bad, 60.0), InputError);
}

TEST(ArkitExport, JsonParsesWithTheDocumentedFields) {
  const ArkitTrack track = RandomTrack(20, 30.0);
  const nlohmann::json j = nlohmann::json::parse(FormatArkitJson(track));
  EXPECT_EQ(j["format"], "viaface-arkit");
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j["rig"], "makehuman");
  EXPECT_EQ(j["fps"], 30);
  EXPECT_EQ(j["frames"], 20);
  ASSERT_EQ(j["names"].size(), 52u);
  EXPECT_EQ(j["names"][17], "jawOpen");
  EXPECT_EQ(j["solved"], (nlohmann::json{"jawOpen", "mouthClose"}));
  ASSERT_EQ(j["weights"].size(), 20u);
  ASSERT_EQ(j["weights"][0].size(), 52u);
  EXPECT_NEAR(j["weights"][4][9].get<double>(), track.weights(4, 9), 0.5e-4 + 1e-12);
  ASSERT_EQ(j["head"].size(), 20u);
  EXPECT_NEAR(j["head"][7][2].get<double>(), track.head(7, 2), 0.5e-5 + 1e-12);
  EXPECT_NEAR(j["left_eye"][3][0].get<double>(), track.left_eye(3, 0), 0.5e-5 + 1e-12);
  EXPECT_NEAR(j["right_eye"][3][1].get<double>(), track.right_eye(3, 1), 0.5e-5 + 1e-12);
  EXPECT_TRUE(j["fit_rms_mm"][1].is_null());
  EXPECT_NEAR(j["fit_max_mm"][0].get<double>(), track.fit_max_mm(0), 0.5e-4 + 1e-12);
  double mean = 0.0;
  for (int f = 0; f < 20; ++f)
    if (f != 1) mean += track.fit_rms_mm(f) / 19;
  EXPECT_NEAR(j["fit_summary"]["rms_mm_mean"].get<double>(), mean, 1e-4);
}

TEST(ArkitExport, HeadRotationFollowsLiveLinksSigns) {
  using Eigen::AngleAxisd, Eigen::Vector3d;
  const double a = 0.3, b = -0.2, c = 0.1;
  const Eigen::Matrix3d r = (AngleAxisd(a, Vector3d::UnitY()) * AngleAxisd(b, Vector3d::UnitX()) * AngleAxisd(c, Vector3d::UnitZ())).toRotationMatrix();
  EXPECT_TRUE(HeadRotationLiveLink(r).isApprox(Vector3d(-a, b, -c), 1e-12)) << HeadRotationLiveLink(r).transpose();
  // Turning towards the subject's left (+x) is a negative yaw, nodding down a positive pitch.
  EXPECT_LT(HeadRotationLiveLink(AngleAxisd(0.2, Vector3d::UnitY()).toRotationMatrix())(0), 0.0);
  const Eigen::Matrix3d down = AngleAxisd(0.2, Vector3d::UnitX()).toRotationMatrix();
  EXPECT_LT((down * Vector3d::UnitZ()).y(), 0.0);  // the face's forward tips down
  EXPECT_GT(HeadRotationLiveLink(down)(1), 0.0);
  const Vector3d eye = EyeRotationLiveLink({.gaze_yaw_deg = 10.0, .gaze_pitch_deg = -5.0});
  EXPECT_NEAR(eye(0), -10.0 * M_PI / 180, 1e-12);
  EXPECT_NEAR(eye(1), 5.0 * M_PI / 180, 1e-12);
}

/// The makehuman face model (the catalog's recipe, built here) and a motion through its
/// postures: 10 frames from relaxed to each posture and back, with gaze and head turns.
struct PostureDrive {
  face::FaceModel model;
  FaceMotion motion;
  std::vector<std::string> posture_of_frame;  // the posture a frame peaks at, or ""
};

PostureDrive MakeHumanPostureDrive(const std::filesystem::path& assets) {
  face::FaceModelSource source = face::BuildRigFace(face::ReadPostureRecipe(base::ProjectDataDir() / "faces/makehuman/recipe.json"), assets);
  PostureDrive drive{face::FaceModel::Build(std::move(source)), {}, {}};
  const face::FaceModel& model = drive.model;
  FaceMotion& motion = drive.motion;
  motion.fps = 60.0;
  motion.face = model.name();
  for (int i : model.FaceMarkerIndices()) motion.marker_names.push_back(model.markers()[i].name);
  const auto& names = model.posture_names();
  const int relaxed = static_cast<int>(std::find(names.begin(), names.end(), "relaxed") - names.begin());
  std::vector<Eigen::VectorXd> frames;
  for (int k = 0; k < model.posture_count(); ++k) {
    for (int step = 0; step <= 10; ++step) {
      const double t = step <= 5 ? step / 5.0 : (10 - step) / 5.0;
      const Eigen::VectorXd coeffs = (1 - t) * model.posture_coefficients().col(relaxed) + t * model.posture_coefficients().col(k);
      frames.push_back(model.FaceMarkersOfShape(model.ShapeFromCoefficients(coeffs)));
      drive.posture_of_frame.push_back(step == 5 ? names[k] : "");
      const double s = static_cast<double>(frames.size());
      motion.extras.push_back({.blink = step == 3 ? 1.0 : 0.0, .gaze_yaw_deg = 10.0 * std::sin(s / 9), .gaze_pitch_deg = -4.0});
      Eigen::Matrix4f pose = Eigen::Matrix4f::Identity();
      pose.topLeftCorner<3, 3>() = Eigen::AngleAxisf(0.1f * std::sin(float(s) / 13), Eigen::Vector3f::UnitY()).toRotationMatrix();
      motion.head_pose.push_back(pose);
    }
  }
  motion.face_markers.resize(static_cast<Eigen::Index>(frames.size()), frames[0].size());
  for (std::size_t f = 0; f < frames.size(); ++f) motion.face_markers.row(Eigen::Index(f)) = frames[f].transpose();
  motion.coefficients = Eigen::MatrixXd::Zero(motion.frames(), model.component_count());
  return drive;
}

TEST(ArkitExportDataTest, MakeHumanPosturesSolveOnTheirOwnRigWithSmallFitErrors) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const PostureDrive drive = MakeHumanPostureDrive(assets);
  const face::ArkitRig rig = face::LoadArkitRig("makehuman", assets);
  const ArkitTrack track = SolveArkitTrack(rig, drive.model, drive.motion);
  ASSERT_EQ(track.frames(), drive.motion.frames());
  EXPECT_EQ(track.solved.size(), 34u);
  EXPECT_GE(track.weights.minCoeff(), 0.0);
  EXPECT_LE(track.weights.maxCoeff(), 1.0);
  const int jaw = face::ArkitShapeIndex("jawOpen");
  // Without smoothing (which lags a ramp by a little), "open" — the rig's own jawOpen at 1 — and
  // "relaxed" — its base — fit exactly.
  const ArkitTrack exact = SolveArkitTrack(rig, drive.model, drive.motion, {.smoothness = 0.0});
  for (int f = 0; f < track.frames(); ++f) {
    const std::string& posture = drive.posture_of_frame[f];
    if (posture.empty()) continue;
    std::printf("[ makehuman ] %-9s fit rms %.3f mm, max %.3f mm (without smoothing %.3f, %.3f), jawOpen %.3f\n",
                posture.c_str(), track.fit_rms_mm(f), track.fit_max_mm(f), exact.fit_rms_mm(f), exact.fit_max_mm(f),
                track.weights(f, jaw));
    if (posture == "open" || posture == "relaxed") {
      EXPECT_LT(exact.fit_max_mm(f), 0.1) << posture;
      EXPECT_NEAR(exact.weights(f, jaw), posture == "open" ? 1.0 : 0.0, 0.02) << posture;
      for (int s = 0; s < 52; ++s) {
        if (s != jaw && !face::IsArkitEyeOrTongueShape(face::ArkitShapeNames()[s])) {
          EXPECT_LT(exact.weights(f, s), 0.02) << posture << " " << face::ArkitShapeNames()[s];
        }
      }
    }
    // The TalkingHead visemes are sculpted apart from the ARKit shapes: measured 0.3–2.0 mm RMS.
    EXPECT_LT(track.fit_rms_mm(f), 2.5) << posture;
  }
  RecordProperty("arkit_fit_rms_mm_mean", std::to_string(track.fit_rms_mm.mean()));
  std::printf("[ makehuman ] %d frames: mean fit rms %.3f mm, worst max %.3f mm\n", track.frames(), track.fit_rms_mm.mean(),
              track.fit_max_mm.maxCoeff());
  // Blinks and gaze become the eye weights; head turns the head columns.
  EXPECT_DOUBLE_EQ(track.weights(3, face::ArkitShapeIndex("eyeBlinkLeft")), 1.0);
  EXPECT_DOUBLE_EQ(track.weights(4, face::ArkitShapeIndex("eyeBlinkRight")), 0.0);
  EXPECT_NEAR(track.weights(20, face::ArkitShapeIndex("eyeLookDownLeft")), 4.0 / face::kArkitEyeLookDegPerUnit, 1e-12);
  EXPECT_NEAR(track.left_eye(20, 1), 4.0 * M_PI / 180, 1e-12);
  EXPECT_NEAR(track.head(20, 0), -0.1 * std::sin(21.0 / 13), 1e-6);
  // The CSV of a real solve reads back.
  const LiveLinkCsv back = ParseLiveLinkCsv(FormatLiveLinkCsv(track), track.fps);
  EXPECT_LT((back.track.weights - track.weights).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(ArkitExportDataTest, TheIctRigTakesTheMakeHumanMotionByDisplacement) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const PostureDrive drive = MakeHumanPostureDrive(assets);
  const face::ArkitRig rig = face::LoadArkitRig("ict", assets);
  const ArkitTrack track = SolveArkitTrack(rig, drive.model, drive.motion);
  const int jaw = face::ArkitShapeIndex("jawOpen");
  for (int f = 0; f < track.frames(); ++f) {
    if (drive.posture_of_frame[f].empty()) continue;
    std::printf("[ ict ] %-9s fit rms %.3f mm, max %.3f mm, jawOpen %.3f\n", drive.posture_of_frame[f].c_str(),
                track.fit_rms_mm(f), track.fit_max_mm(f), track.weights(f, jaw));
    if (drive.posture_of_frame[f] == "relaxed") {
      for (const auto& shape : track.solved) EXPECT_LT(track.weights(f, face::ArkitShapeIndex(shape)), 0.02) << shape;
    }
    if (drive.posture_of_frame[f] == "open") {
      EXPECT_GT(track.weights(f, jaw), 0.6);
    }
  }
  EXPECT_GE(track.weights.minCoeff(), 0.0);
  EXPECT_LE(track.weights.maxCoeff(), 1.0);
  // Shapes ICT lacks stay at zero.
  EXPECT_EQ(track.weights.col(face::ArkitShapeIndex("noseSneerLeft")).cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
}  // namespace viaface::synth
