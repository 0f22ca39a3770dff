// A rigid motion of 3D space (rotation then translation) and its rotation-vector form,
// used for head poses: the 6-DOF head track is a rotation vector (rad) plus a translation (mm).
#pragma once

#include <Eigen/Core>

namespace viaface::corpus {

/// p ↦ R p + t. rotation is a proper rotation (orthonormal, det +1); translation in mm.
struct RigidTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d Apply(const Eigen::Vector3d& p) const { return rotation * p + translation; }
  /// points: 3 × N; returns 3 × N.
  Eigen::Matrix3Xd ApplyToPoints(const Eigen::Matrix3Xd& points) const;
  /// p ↦ Rᵀ (p − t).
  RigidTransform Inverse() const;
  /// This after `first`: p ↦ this(first(p)).
  RigidTransform Compose(const RigidTransform& first) const;

  /// Rotation vector (axis × angle, rad, angle in [0, π]) of `rotation`.
  Eigen::Vector3d RotationVector() const;
  static RigidTransform FromRotationVector(const Eigen::Vector3d& rotation_vector_rad,
                                           const Eigen::Vector3d& translation_mm);
};

/// Rotation matrix of a rotation vector (axis × angle in rad; zero → identity).
Eigen::Matrix3d RotationFromVector(const Eigen::Vector3d& rotation_vector_rad);
/// Rotation vector of a proper rotation matrix; angle in [0, π] (robust near 0 and π: via a quaternion).
Eigen::Vector3d RotationVectorFromMatrix(const Eigen::Matrix3d& rotation);

/// Interpolates between two poses: rotation by quaternion slerp, translation linearly.
/// s = 0 gives a, s = 1 gives b.
RigidTransform InterpolatePose(const RigidTransform& a, const RigidTransform& b, double s);

}  // namespace viaface::corpus
