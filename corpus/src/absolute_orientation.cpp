#include "viaface/corpus/absolute_orientation.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <string>

#include "viaface/base/error.h"

namespace viaface::corpus {

PrincipalAxes PrincipalAxesOf(const Eigen::Matrix3Xd& points) {
  PrincipalAxes axes;
  if (points.cols() < 2) return axes;
  const Eigen::Matrix3Xd centred = points.colwise() - points.rowwise().mean();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(centred * centred.transpose());
  for (int k = 0; k < 3; ++k) {  // eigenvalues ascend; rounding may leave a tiny negative one
    axes.singular_values(k) = std::sqrt(std::max(0.0, eigen.eigenvalues()(2 - k)));
    axes.directions.col(k) = eigen.eigenvectors().col(2 - k);
  }
  return axes;
}

double RelativeSpread(const Eigen::Matrix3Xd& points) {
  const Eigen::Vector3d sigma = PrincipalAxesOf(points).singular_values;
  if (!(sigma(0) > 0.0)) return 0.0;
  return sigma(1) / sigma(0);
}

namespace {

void RequireNonDegenerate(const Eigen::Matrix3Xd& points, const char* which, double min_relative_spread) {
  const double spread = RelativeSpread(points);
  if (spread > min_relative_spread) return;
  char cause[200];
  if (spread == 0.0 && (points.colwise() - points.col(0)).isZero(0.0)) {
    std::snprintf(cause, sizeof cause, "absolute orientation: the %s points all coincide", which);
  } else {
    std::snprintf(cause, sizeof cause,
                  "absolute orientation: the %s points are collinear (second singular value %.3g of the first, "
                  "at most %.3g allowed), so the rotation about their line is undetermined",
                  which, spread, min_relative_spread);
  }
  throw InputError(cause);
}

}  // namespace

RigidTransform AbsoluteOrientation(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to,
                                   const AbsoluteOrientationOptions& options) {
  assert(from.cols() == to.cols() && "AbsoluteOrientation: point sets differ in size");
  if (from.cols() < 3) {
    throw InputError("absolute orientation needs at least 3 corresponding points, got " + std::to_string(from.cols()));
  }
  if (!from.allFinite() || !to.allFinite()) throw InputError("absolute orientation: a point is NaN or infinite");
  RequireNonDegenerate(from, "source", options.min_relative_spread);
  RequireNonDegenerate(to, "target", options.min_relative_spread);

  const Eigen::Vector3d from_mean = from.rowwise().mean();
  const Eigen::Vector3d to_mean = to.rowwise().mean();
  // Horn §4.A: M = Σ r'_l r'_rᵀ with S_ab = Σ a'_l b'_r; N built from its sums and differences.
  const Eigen::Matrix3d m = (from.colwise() - from_mean) * (to.colwise() - to_mean).transpose();
  const double sxx = m(0, 0), sxy = m(0, 1), sxz = m(0, 2);
  const double syx = m(1, 0), syy = m(1, 1), syz = m(1, 2);
  const double szx = m(2, 0), szy = m(2, 1), szz = m(2, 2);
  Eigen::Matrix4d n;
  n << sxx + syy + szz, syz - szy,        szx - sxz,        sxy - syx,
       syz - szy,       sxx - syy - szz,  sxy + syx,        szx + sxz,
       szx - sxz,       sxy + syx,       -sxx + syy - szz,  syz + szy,
       sxy - syx,       szx + sxz,        syz + szy,       -sxx - syy + szz;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eigen(n);
  assert(eigen.info() == Eigen::Success && "AbsoluteOrientation: eigen decomposition failed");
  const Eigen::Vector4d q = eigen.eigenvectors().col(3);  // eigenvalues ascend: the last is the largest
  const Eigen::Quaterniond rotation(q(0), q(1), q(2), q(3));

  RigidTransform out;
  out.rotation = rotation.normalized().toRotationMatrix();
  out.translation = to_mean - out.rotation * from_mean;
  return out;
}

}  // namespace viaface::corpus
