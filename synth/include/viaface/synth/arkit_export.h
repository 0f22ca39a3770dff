// A movie's motion as ARKit blendshape weights (solved on an ARKit rig from the face markers),
// with head and eye rotations, written as Live Link Face CSV (Unreal, Unity) and as JSON.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "viaface/face/arkit_solver.h"
#include "viaface/face/face_model.h"
#include "viaface/synth/face_motion.h"

namespace viaface::synth {

/// Rotations are in radians with Live Link Face's signs (see HeadRotationLiveLink).
struct ArkitTrack {
  std::string rig;                      // the ARKit rig's name
  double fps = 60.0;
  std::vector<std::string> solved;      // the shapes solved from markers (ArkitSolver::SolvedShapes)
  Eigen::MatrixXd weights;              // F × 52, face::ArkitShapeNames order, in [0, 1]
  Eigen::MatrixXd head;                 // F × 3: HeadYaw, HeadPitch, HeadRoll
  Eigen::MatrixXd left_eye, right_eye;  // F × 3: yaw, pitch, roll
  Eigen::VectorXd fit_rms_mm, fit_max_mm;  // F: marker fit error (NaN: frame without markers)

  int frames() const { return static_cast<int>(weights.rows()); }
};

/// Yaw, pitch, roll (rad) of a head pose's rotation R in Live Link Face's convention. With
/// R = Ry(a) Rx(b) Rz(c) about the model's axes (x the subject's left, y up, z out of the face,
/// the axes of ARKit's face anchor), Live Link's values are (−a, b, −c): Unreal's FRotator
/// (yaw about up, then pitch, then roll; AppleARKit converts ARKit's right-handed frame to
/// Unreal's left-handed one) — yaw > 0 turns the face towards the subject's right, pitch > 0
/// nods down, roll > 0 tilts the top of the head towards the subject's left. The eye columns of
/// real takes follow the same signs (alexdjulin/LiveLinkFace-CSV-Retarget-For-Motionbuilder,
/// csv/facial.csv: eyeLookDown rows have LeftEyePitch > 0, eyes looking to the subject's left
/// have LeftEyeYaw < 0). The takes found have HeadYaw/Pitch/Roll all 0 (head rotation off), so
/// the head's signs rest on that convention, not on a recorded head.
Eigen::Vector3d HeadRotationLiveLink(const Eigen::Matrix3d& rotation);

/// An eye's (yaw, pitch, roll) in rad for Live Link from a frame's gaze: (−yaw, −pitch, 0) of
/// RenderExtras' degrees (there yaw > 0 is towards the subject's left, pitch > 0 up). Both eyes
/// get the same angles: viaface's gaze has no vergence.
Eigen::Vector3d EyeRotationLiveLink(const face::RenderExtras& extras);

/// Solves a motion's ARKit weights on `rig`: the face markers (NaN gaps allowed) retargeted by
/// displacement from the model's rest — its "relaxed" posture's markers when it has one, else
/// its face-marker mean (the rule of RetargetToModel in say.cpp); the eye weights from the
/// blinks and gaze (face::SetArkitEyeWeights); head rotation from motion.head_pose.
/// Throws InputError (marker names or sizes that disagree with the model, see ArkitSolver).
ArkitTrack SolveArkitTrack(const face::ArkitRig& rig, const face::FaceModel& model, const FaceMotion& motion,
                           const face::ArkitSolveOptions& options = {});

/// Live Link Face's timecode of frame f: HH:MM:SS:FF.sss, FF the frame within the second at the
/// nominal rate round(fps), .sss the sub-frame (thousandths of a frame; 000 on exact frames).
/// The app writes e.g. "12:27:47:47.169" (the take above), the sub-frame drifting by a
/// thousandth over seconds, so it counts frames, not milliseconds.
std::string LiveLinkTimecode(int frame, double fps);

/// The Live Link Face CSV of a track: the header `Timecode,BlendShapeCount,EyeBlinkLeft,…,
/// TongueOut,HeadYaw,HeadPitch,HeadRoll,LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,
/// RightEyePitch,RightEyeRoll`, then per frame its timecode (the movie's clock from 0), 61 and
/// the 61 values with 10 decimals, lines ending in "\n" — the app's layout.
std::string FormatLiveLinkCsv(const ArkitTrack& track);

/// The CSV header line (no newline).
std::string LiveLinkCsvHeader();

/// A Live Link Face CSV read back: the values and each row's time (s, from its timecode at the
/// nominal rate round(fps)). Throws InputError naming `file` and the line (a header other than
/// LiveLinkCsvHeader(), a count other than 61, a bad number or timecode).
struct LiveLinkCsv {
  ArkitTrack track;            // rig empty, fps as given, fit errors empty
  std::vector<double> times_s;
};
LiveLinkCsv ParseLiveLinkCsv(std::string_view text, double fps, const std::string& file = "");

/// The track as JSON, one object, compact (numbers rounded to 1e-4, rotations to 1e-5 rad):
/// { "format": "viaface-arkit", "version": 1, "rig": "makehuman", "fps": 60, "frames": F,
///   "names": [52 ARKit names], "solved": [names solved from markers],
///   "weights": [[52 numbers] × F], "head": [[yaw, pitch, roll] × F] (rad, Live Link's signs),
///   "left_eye": [[yaw, pitch, roll] × F], "right_eye": [...],
///   "fit_rms_mm": [F numbers or null], "fit_max_mm": [F numbers or null],
///   "fit_summary": { "rms_mm_mean": x, "max_mm": x } }
std::string FormatArkitJson(const ArkitTrack& track);

}  // namespace viaface::synth
