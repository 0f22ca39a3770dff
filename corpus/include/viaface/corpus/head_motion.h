// Rigid head motion measured from the head-appliance markers, its removal from a track (so the
// face markers move only with the face), and the 6-DOF head track as a file.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <vector>

#include "viaface/corpus/marker_track.h"
#include "viaface/corpus/rigid_transform.h"

namespace viaface::corpus {

struct HeadMotionOptions {
  /// The frame whose head pose is the identity. -1: the first frame where all head markers are
  /// present (or, if there is none, the first frame with the most of them, at least 3).
  int reference_frame = -1;
};

struct HeadMotion {
  double rate_hz = 60.0;
  double start_time_s = 0.0;
  /// Per frame: the reference head frame → lab at that frame (identity at the reference frame).
  std::vector<RigidTransform> pose;
  /// Per frame: true where the pose was measured from at least 3 head markers; false where it was
  /// interpolated from neighbouring valid frames (slerp, linear translation) or held at the ends.
  std::vector<bool> valid;
  int reference_frame = 0;
  /// 3 × H: the head markers (track order of the kHead markers) at the reference frame, in mm;
  /// a column is NaN if that marker was absent there (it is then not used).
  Eigen::Matrix3Xd reference_head_markers;

  int frame_count() const { return static_cast<int>(pose.size()); }
};

/// Head pose per frame from the kHead markers, by absolute orientation (Horn 1987) of the
/// markers present both in the frame and in the reference frame onto the reference frame's.
/// Throws InputError naming the marker set when the track has fewer than 3 head markers, when
/// they are collinear (or coincide) in the reference frame, or when the reference frame is out of
/// range or has fewer than 3 of them. A frame whose present head markers are fewer than 3 or
/// collinear is not valid (see HeadMotion::valid).
HeadMotion EstimateHeadMotion(const MarkerTrack& track, const HeadMotionOptions& options = {});

/// Every marker expressed in the reference head frame, p_ref = Rᵀ (p − t) with (R, t) the frame's
/// pose; gaps stay gaps. Aborts if the frame counts differ.
MarkerTrack RemoveHeadMotion(const MarkerTrack& track, const HeadMotion& motion);

/// The inverse of RemoveHeadMotion: p = R p_ref + t per frame (to restore natural or replaced motion).
MarkerTrack ApplyHeadMotion(const MarkerTrack& head_fixed_track, const HeadMotion& motion);

/// The pose with its rotation angle and its translation multiplied by k, about the reference:
/// k = 0 gives the identity (head fixed), k = 1 the pose itself, 0 < k < 1 damped motion.
RigidTransform ScaleHeadPose(const RigidTransform& pose, double k);

/// Writes the 6-DOF head track:
///
///   # viaface-head-motion 1
///   # units: rad mm
///   # rate_hz: 60
///   # reference_frame: 0
///   time_s,rx,ry,rz,tx,ty,tz,valid
///   0.000000,0.000000000,0.000000000,0.000000000,0.0000,0.0000,0.0000,1
///
/// (rx, ry, rz) is the rotation vector in rad (%.9f), (tx, ty, tz) the translation in mm (%.4f),
/// valid is 1 or 0. Atomic, like every writer here.
void WriteHeadMotionCsv(const std::filesystem::path& path, const HeadMotion& motion);

/// Reads the layout above. The `valid` column is optional (all valid when absent); the rate comes
/// from `# rate_hz:` or else the time column. reference_head_markers is left empty (3 × 0).
/// Throws InputError naming the file and line for any malformed content.
HeadMotion ReadHeadMotionCsv(const std::filesystem::path& path);

}  // namespace viaface::corpus
