// Minimum-jerk trajectories through via points: piecewise quintic, continuous through the 4th
// derivative (snap) at interior via points, with given end velocity and acceleration.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "viaface/codex/via_points.h"

namespace viaface::codex {

/// Velocity and acceleration at the two ends, one value per channel; an empty vector means zero.
struct SplineEndConditions {
  Eigen::VectorXd start_velocity, start_acceleration, end_velocity, end_acceleration;
};

/// The spline through all channels at once. The interior velocities and accelerations are the
/// solution of one banded linear system (jerk and snap continuous at each interior via point)
/// shared by every channel. One via point gives a constant.
class MinJerkSpline {
 public:
  /// Throws std::invalid_argument when times are not strictly increasing or sizes disagree.
  explicit MinJerkSpline(const ViaPointArrays& via, const SplineEndConditions& ends = {});

  int channel_count() const;
  int via_point_count() const;
  double start_time() const;
  double end_time() const;

  /// Value (derivative 0) or derivative 1…5 at time t; before the first / after the last via
  /// point the trajectory holds still at the end position (derivatives zero).
  Eigen::VectorXd Evaluate(double t, int derivative = 0) const;
  /// T × C: one row per time.
  Eigen::MatrixXd Evaluate(const Eigen::VectorXd& times, int derivative = 0) const;
  /// frame_count rows at start_time_s + f / rate_hz.
  Eigen::MatrixXd Sample(double rate_hz, double start_time_s, int frame_count, int derivative = 0) const;

  const ViaPointArrays& via_points() const;
  const Eigen::MatrixXd& velocities() const;     // n × C at the via points
  const Eigen::MatrixXd& accelerations() const;  // n × C at the via points

 private:
  using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  ViaPointArrays via_;
  Eigen::MatrixXd velocity_, acceleration_;
  // Row-major copies: evaluation combines whole rows (all channels of one via point).
  RowMajorMatrix position_rows_, velocity_rows_, acceleration_rows_;
};

/// The spline as a linear map of the via-point positions, with zero end velocity and
/// acceleration: row i holds the weights of the n positions at sample_times[i], so that the
/// spline's values are B · positions for every channel. This is what makes best positions for
/// fixed times one linear least-squares solve (DESIGN.md, "Via points and minimum jerk").
Eigen::MatrixXd MinJerkBasis(const std::vector<double>& via_times, const Eigen::VectorXd& sample_times);

}  // namespace viaface::codex
