#include "viaface/corpus/rigid_transform.h"

#include <Eigen/Geometry>

namespace viaface::corpus {

Eigen::Matrix3Xd RigidTransform::ApplyToPoints(const Eigen::Matrix3Xd& points) const {
  return (rotation * points).colwise() + translation;
}

RigidTransform RigidTransform::Inverse() const {
  RigidTransform inverse;
  inverse.rotation = rotation.transpose();
  inverse.translation = -(rotation.transpose() * translation);
  return inverse;
}

RigidTransform RigidTransform::Compose(const RigidTransform& first) const {
  RigidTransform out;
  out.rotation = rotation * first.rotation;
  out.translation = rotation * first.translation + translation;
  return out;
}

Eigen::Vector3d RigidTransform::RotationVector() const { return RotationVectorFromMatrix(rotation); }

RigidTransform RigidTransform::FromRotationVector(const Eigen::Vector3d& rotation_vector_rad,
                                                  const Eigen::Vector3d& translation_mm) {
  RigidTransform out;
  out.rotation = RotationFromVector(rotation_vector_rad);
  out.translation = translation_mm;
  return out;
}

Eigen::Matrix3d RotationFromVector(const Eigen::Vector3d& rotation_vector_rad) {
  const double angle_rad = rotation_vector_rad.norm();
  if (angle_rad == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle_rad, rotation_vector_rad / angle_rad).toRotationMatrix();
}

Eigen::Vector3d RotationVectorFromMatrix(const Eigen::Matrix3d& rotation) {
  // Through a unit quaternion with w ≥ 0, so the angle is in [0, π] and small angles keep
  // full precision (the matrix trace loses it near 0; the antisymmetric part near π).
  Eigen::Quaterniond q(rotation);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double sin_half = q.vec().norm();
  if (sin_half == 0.0) return Eigen::Vector3d::Zero();
  const double angle_rad = 2.0 * std::atan2(sin_half, q.w());
  return q.vec() / sin_half * angle_rad;
}

RigidTransform InterpolatePose(const RigidTransform& a, const RigidTransform& b, double s) {
  const Eigen::Quaterniond qa(a.rotation), qb(b.rotation);
  RigidTransform out;
  out.rotation = qa.slerp(s, qb).normalized().toRotationMatrix();  // Eigen's slerp takes the shorter arc
  out.translation = (1.0 - s) * a.translation + s * b.translation;
  return out;
}

}  // namespace viaface::corpus
