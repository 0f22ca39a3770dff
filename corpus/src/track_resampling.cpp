#include "viaface/corpus/track_resampling.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <vector>

namespace viaface::corpus {
namespace {

// New times closer than this to an old sample (in old frames) take the sample itself, so a
// rate ratio like 60 → 30 reproduces every other frame exactly despite rounding.
constexpr double kOnSampleTolerance = 1e-9;

// Second derivatives (per unit index step) of the natural cubic spline through y (n × 3, n ≥ 1),
// by the tridiagonal system M[i-1] + 4 M[i] + M[i+1] = 6 (y[i+1] − 2 y[i] + y[i-1]), M[0] = M[n-1] = 0
// (e.g. Press et al., Numerical Recipes, 3rd ed., §3.3), solved by the Thomas algorithm.
Eigen::MatrixX3d NaturalSplineSecondDerivatives(const Eigen::MatrixX3d& y) {
  const Eigen::Index n = y.rows();
  Eigen::MatrixX3d m = Eigen::MatrixX3d::Zero(n, 3);
  if (n < 3) return m;
  const Eigen::Index interior = n - 2;
  std::vector<double> c_prime(interior);
  Eigen::MatrixX3d d_prime(interior, 3);
  for (Eigen::Index k = 0; k < interior; ++k) {
    const Eigen::Index i = k + 1;
    const Eigen::RowVector3d rhs = 6.0 * (y.row(i + 1) - 2.0 * y.row(i) + y.row(i - 1));
    const double denominator = 4.0 - (k > 0 ? c_prime[k - 1] : 0.0);
    c_prime[k] = 1.0 / denominator;
    d_prime.row(k) = (rhs - (k > 0 ? d_prime.row(k - 1) : Eigen::RowVector3d::Zero().eval())) / denominator;
  }
  m.row(interior) = d_prime.row(interior - 1);
  for (Eigen::Index k = interior - 2; k >= 0; --k) m.row(k + 1) = d_prime.row(k) - c_prime[k] * m.row(k + 2);
  return m;
}

}  // namespace

MarkerTrack ResampleTrack(const MarkerTrack& track, double rate_hz) {
  assert(rate_hz > 0 && track.rate_hz > 0 && "ResampleTrack: rates must be positive");
  const int old_frames = track.frame_count();
  MarkerTrack out;
  out.rate_hz = rate_hz;
  out.start_time_s = track.start_time_s;
  out.markers = track.markers;
  const int new_frames = old_frames == 0 ? 0 : std::max(1, static_cast<int>(std::lround(old_frames * rate_hz / track.rate_hz)));
  out.positions.setConstant(new_frames, track.positions.cols(), std::numeric_limits<double>::quiet_NaN());
  if (old_frames == 0) return out;

  const double step_old_frames = track.rate_hz / rate_hz;  // old frames per new frame
  for (int m = 0; m < track.marker_count(); ++m) {
    // Second derivatives, run by run of present samples; NaN where absent.
    Eigen::MatrixX3d second = Eigen::MatrixX3d::Constant(old_frames, 3, std::numeric_limits<double>::quiet_NaN());
    for (int begin = 0; begin < old_frames;) {
      if (!track.IsPresent(begin, m)) {
        ++begin;
        continue;
      }
      int end = begin;
      while (end < old_frames && track.IsPresent(end, m)) ++end;
      const Eigen::MatrixX3d y = track.positions.block(begin, 3 * m, end - begin, 3);
      second.middleRows(begin, end - begin) = NaturalSplineSecondDerivatives(y);
      begin = end;
    }
    for (int f = 0; f < new_frames; ++f) {
      const double u = std::min(f * step_old_frames, static_cast<double>(old_frames - 1));  // hold after the end
      const double nearest = std::round(u);
      if (std::abs(u - nearest) <= kOnSampleTolerance) {
        const int k = static_cast<int>(nearest);
        if (track.IsPresent(k, m)) out.SetPosition(f, m, track.Position(k, m));
        continue;
      }
      const int i = static_cast<int>(std::floor(u));
      if (!track.IsPresent(i, m) || !track.IsPresent(i + 1, m)) continue;  // inside a gap
      const double s = u - i, r = 1.0 - s;
      const Eigen::Vector3d value = r * track.Position(i, m) + s * track.Position(i + 1, m) +
                                    ((r * r * r - r) * second.row(i).transpose() + (s * s * s - s) * second.row(i + 1).transpose()) / 6.0;
      out.SetPosition(f, m, value);
    }
  }
  return out;
}

}  // namespace viaface::corpus
