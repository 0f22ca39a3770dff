// Marker trajectories: named 3D points sampled at a fixed rate, with gaps as NaN.
// Every reader (CSV now; C3D, TSV later) produces this type and every consumer takes it.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace viaface::corpus {

/// Face markers drive the face; head markers sit on a rigid appliance and measure head motion.
enum class MarkerRole { kFace, kHead };

std::string_view ToString(MarkerRole role);               // "face" | "head"
MarkerRole MarkerRoleFromString(std::string_view text);   // throws InputError on anything else

struct MarkerInfo {
  std::string name;
  MarkerRole role = MarkerRole::kFace;
};

/// positions: F × 3M, row f holds x,y,z of marker 0, then marker 1, …, in mm.
/// A missing (occluded) sample is NaN in all three coordinates — never zero.
struct MarkerTrack {
  double rate_hz = 60.0;
  double start_time_s = 0.0;
  std::vector<MarkerInfo> markers;
  Eigen::MatrixXd positions;

  int frame_count() const { return static_cast<int>(positions.rows()); }
  int marker_count() const { return static_cast<int>(markers.size()); }
  double duration_s() const { return frame_count() / rate_hz; }
  double time_of_frame(int frame) const { return start_time_s + frame / rate_hz; }

  /// Index of the marker named `name`, or -1.
  int IndexOf(std::string_view name) const;
  /// Indices of all markers with this role, in track order.
  std::vector<int> IndicesWithRole(MarkerRole role) const;

  Eigen::Vector3d Position(int frame, int marker) const {
    return positions.row(frame).segment<3>(3 * marker).transpose();
  }
  void SetPosition(int frame, int marker, const Eigen::Vector3d& p) {
    positions.row(frame).segment<3>(3 * marker) = p.transpose();
  }
  bool IsPresent(int frame, int marker) const;

  /// The sub-track of the given markers (in the given order), same frames.
  MarkerTrack Select(const std::vector<int>& marker_indices) const;
};

}  // namespace viaface::corpus
