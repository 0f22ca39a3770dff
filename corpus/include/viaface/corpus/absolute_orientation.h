// Absolute orientation: the rigid motion that best maps one set of corresponding 3D points
// onto another — here, the head appliance's markers in a reference frame onto the same markers later.
#pragma once

#include <Eigen/Core>

#include "viaface/corpus/rigid_transform.h"

namespace viaface::corpus {

/// A point set whose second-largest singular value (of the centred 3 × N points) is at most this
/// fraction of the largest is treated as collinear, or as coincident when the largest is zero.
/// At 1e-3 a 100 mm appliance would need its markers more than 0.1 mm off one line: below that
/// the rotation about the line is fixed by measurement noise, not by the geometry.
inline constexpr double kMinRelativeSpread = 1e-3;

struct AbsoluteOrientationOptions {
  double min_relative_spread = kMinRelativeSpread;  // see kMinRelativeSpread; in [0, 1)
};

/// The principal axes of a point set (3 × N) about its mean.
struct PrincipalAxes {
  Eigen::Vector3d singular_values = Eigen::Vector3d::Zero();  // of the centred points, descending
  Eigen::Matrix3d directions = Eigen::Matrix3d::Identity();   // column k: the axis of value k
};

/// From the eigen decomposition of the 3 × 3 scatter matrix of the centred points (its
/// eigenvalues are the squared singular values): far cheaper to compile and run than an SVD of
/// the 3 × N matrix, and exact to about 1e-8 in σ2 / σ1, well past what the tests of degeneracy
/// here need. Zero spread and the identity for fewer than 2 points.
PrincipalAxes PrincipalAxesOf(const Eigen::Matrix3Xd& points);

/// σ2 / σ1 of the centred points (3 × N): 0 for coincident or collinear, up to 1 for an isotropic
/// spread. Returns 0 for fewer than 2 points.
double RelativeSpread(const Eigen::Matrix3Xd& points);

/// The rotation R and translation t minimising Σ |R from_i + t − to_i|² (from, to: 3 × N,
/// column i of each the same point), by Horn (1987), "Closed-form solution of absolute orientation
/// using unit quaternions", JOSA A 4(4):629–642: centre both sets, form the cross-covariance
/// M = Σ from'_i to'_iᵀ, the 4 × 4 symmetric N (Horn §4.A), take the unit eigenvector of its
/// largest eigenvalue as the quaternion of R, and t = mean(to) − R mean(from). A quaternion
/// always gives a proper rotation, so the result is never a reflection (det R = +1), even when
/// `to` is a mirror image of `from` (then it is the best proper rotation).
/// Throws InputError when N < 3, or when either set is degenerate (RelativeSpread below
/// options.min_relative_spread): the rotation would not be unique. Aborts if the sizes differ.
RigidTransform AbsoluteOrientation(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to,
                                   const AbsoluteOrientationOptions& options = {});

}  // namespace viaface::corpus
