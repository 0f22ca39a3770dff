// Via-point arrays: the sparse description of motion that minimum-jerk splines pass through.
// All channels (markers or face-model coefficients) share the via-point times (DESIGN.md).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace viaface::codex {

/// n via points over C channels: times[i] (s, strictly increasing) and positions.row(i).
struct ViaPointArrays {
  std::vector<double> times;
  Eigen::MatrixXd positions;  // n × C, channel units (mm for markers)

  int via_point_count() const { return static_cast<int>(times.size()); }
  int channel_count() const { return static_cast<int>(positions.cols()); }
};

}  // namespace viaface::codex
