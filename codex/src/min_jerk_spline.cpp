// Minimum-jerk spline through via points: quintic Hermite segments whose interior velocities
// and accelerations make jerk and snap continuous (Flash & Hogan 1985).
//
// Segment k runs from t_k to t_{k+1}, h = t_{k+1} − t_k, s = (t − t_k)/h ∈ [0, 1]. With
// position p, velocity v and acceleration a given at both ends, the quintic is the Hermite
// interpolant (e.g. Farin, "Curves and Surfaces for CAGD", quintic Hermite basis):
//   x(s) = p0 (1 − 10s³ + 15s⁴ − 6s⁵) + h v0 (s − 6s³ + 8s⁴ − 3s⁵) + h² a0/2 (s² − 3s³ + 3s⁴ − s⁵)
//        + h² a1/2 (s³ − 2s⁴ + s⁵)     + h v1 (−4s³ + 7s⁴ − 3s⁵) + p1 (10s³ − 15s⁴ + 6s⁵).
// Differentiating three and four times (D = p1 − p0):
//   jerk(0) = (60D − (36v0 + 24v1)h − (9a0 − 3a1)h²)/h³   jerk(h) = (60D − (24v0 + 36v1)h + (9a1 − 3a0)h²)/h³
//   snap(0) = (−360D + (192v0 + 168v1)h + (36a0 − 24a1)h²)/h⁴
//   snap(h) = (360D − (168v0 + 192v1)h + (36a1 − 24a0)h²)/h⁴
// At an interior via point i (left segment length hL, right hR) the two rows are
//   snap_R(0) − snap_L(hL) = 0   (row of v_i)      jerk_L(hL) − jerk_R(0) = 0   (row of a_i).
// Flash & Hogan's minimiser of ∫ jerk² through the via points satisfies exactly these: the
// Euler–Lagrange equation x⁽⁶⁾ = 0 makes each piece quintic, and the boundary terms of the first
// variation, Σ [x''' δx'' − x'''' δx']ₖ, vanish for free δv_i, δa_i only when snap and jerk are
// continuous. The rows, with those signs, are half the gradient of ∫ jerk² with respect to
// (v_i, a_i), so the matrix is half its Hessian: symmetric positive definite (the energy is
// strictly convex once the positions and end conditions are fixed). Unknowns ordered
// v_1, a_1, v_2, a_2, … give a band of half-width 3. That is why a hand-written banded
// Cholesky factorisation is used rather than a general sparse LU: no pivoting is needed for an
// SPD matrix, it costs O(n) to factor and O(n·C) to solve for all C channels at once, and it
// allocates nothing per channel (MinJerkBasis and the extraction build thousands of these).
#include "viaface/codex/min_jerk_spline.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace viaface::codex {
namespace {

constexpr int kHalfBand = 3;

/// Cholesky factor of a symmetric positive definite band matrix of half-width kHalfBand,
/// stored by rows: band(i, k) = A(i, i − k), k = 0…kHalfBand (lower triangle).
class BandCholesky {
 public:
  explicit BandCholesky(Eigen::Matrix<double, Eigen::Dynamic, kHalfBand + 1> band) : l_(std::move(band)) {
    const int n = static_cast<int>(l_.rows());
    for (int j = 0; j < n; ++j) {
      double d = l_(j, 0);
      for (int k = 1; k <= kHalfBand && j - k >= 0; ++k) d -= l_(j, k) * l_(j, k);
      if (!(d > 0.0)) throw std::invalid_argument("MinJerkSpline: via-point system is not positive definite");
      const double root = std::sqrt(d);
      l_(j, 0) = root;
      for (int i = j + 1; i <= std::min(n - 1, j + kHalfBand); ++i) {
        // L(i, j) = (A(i, j) − Σ_k<j L(i, k) L(j, k)) / L(j, j)
        double value = l_(i, i - j);
        for (int k = std::max(0, i - kHalfBand); k < j; ++k) value -= l_(i, i - k) * l_(j, j - k);
        l_(i, i - j) = value / root;
      }
    }
  }

  /// Solves A X = B in place for all columns of B (row-major: each step updates one row).
  void Solve(Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>& b) const {
    const int n = static_cast<int>(l_.rows());
    for (int i = 0; i < n; ++i) {
      for (int k = 1; k <= kHalfBand && i - k >= 0; ++k) b.row(i) -= l_(i, k) * b.row(i - k);
      b.row(i) /= l_(i, 0);
    }
    for (int i = n - 1; i >= 0; --i) {
      for (int k = 1; k <= kHalfBand && i + k < n; ++k) b.row(i) -= l_(i + k, k) * b.row(i + k);
      b.row(i) /= l_(i, 0);
    }
  }

 private:
  Eigen::Matrix<double, Eigen::Dynamic, kHalfBand + 1> l_;
};

/// Weights of (p0, v0, a0, p1, v1, a1) in derivative `derivative` of the segment at s, for a
/// segment of length h: the quintic Hermite basis above, differentiated in t.
std::array<double, 6> HermiteWeights(double s, double h, int derivative) {
  // Coefficients of s⁰…s⁵ of each basis function (in s), before the h factors.
  static constexpr double kBasis[6][6] = {
      {1, 0, 0, -10, 15, -6},     // p0
      {0, 1, 0, -6, 8, -3},       // h v0
      {0, 0, 0.5, -1.5, 1.5, -0.5},  // h² a0
      {0, 0, 0, 10, -15, 6},      // p1
      {0, 0, 0, -4, 7, -3},       // h v1
      {0, 0, 0, 0.5, -1, 0.5},    // h² a1
  };
  static constexpr int kPower[6] = {0, 1, 2, 0, 1, 2};  // the h factor of each basis function
  const double inverse = 1.0 / h;
  double scale[6];  // h^(power − derivative) for power 0, 1, 2
  for (int power = 0; power < 3; ++power) {
    double x = 1.0;
    const int e = power - derivative;
    for (int q = 0; q < std::abs(e); ++q) x *= e > 0 ? h : inverse;
    scale[power] = x;
  }
  std::array<double, 6> w{};
  for (int b = 0; b < 6; ++b) {
    // d^derivative/ds^derivative of Σ c_j s^j, by Horner on the differentiated coefficients.
    double value = 0.0;
    for (int j = 5; j >= derivative; --j) {
      double c = kBasis[b][j];
      for (int q = 0; q < derivative; ++q) c *= (j - q);
      value = value * s + c;
    }
    w[b] = value * scale[kPower[b]];
  }
  return w;
}

Eigen::VectorXd EndValue(const Eigen::VectorXd& given, int channels, const char* what) {
  if (given.size() == 0) return Eigen::VectorXd::Zero(channels);
  if (given.size() != channels)
    throw std::invalid_argument(std::string("MinJerkSpline: ") + what + " has " + std::to_string(given.size()) +
                                " values for " + std::to_string(channels) + " channels");
  return given;
}

}  // namespace

MinJerkSpline::MinJerkSpline(const ViaPointArrays& via, const SplineEndConditions& ends) : via_(via) {
  const int n = via_.via_point_count();
  const int channels = via_.channel_count();
  if (n < 1) throw std::invalid_argument("MinJerkSpline: no via points");
  if (via_.positions.rows() != n)
    throw std::invalid_argument("MinJerkSpline: " + std::to_string(n) + " times but " +
                                std::to_string(via_.positions.rows()) + " position rows");
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(via_.times[i])) throw std::invalid_argument("MinJerkSpline: a via-point time is not finite");
    if (i > 0 && !(via_.times[i] > via_.times[i - 1]))
      throw std::invalid_argument("MinJerkSpline: via-point times are not strictly increasing");
  }
  velocity_ = Eigen::MatrixXd::Zero(n, channels);
  acceleration_ = Eigen::MatrixXd::Zero(n, channels);
  position_rows_ = via_.positions;
  velocity_rows_ = velocity_;
  acceleration_rows_ = acceleration_;
  if (n == 1) return;  // a constant
  velocity_.row(0) = EndValue(ends.start_velocity, channels, "start velocity").transpose();
  acceleration_.row(0) = EndValue(ends.start_acceleration, channels, "start acceleration").transpose();
  velocity_.row(n - 1) = EndValue(ends.end_velocity, channels, "end velocity").transpose();
  acceleration_.row(n - 1) = EndValue(ends.end_acceleration, channels, "end acceleration").transpose();
  velocity_rows_ = velocity_;
  acceleration_rows_ = acceleration_;
  if (n == 2) return;

  const int interior = n - 2;
  const int unknowns = 2 * interior;
  Eigen::Matrix<double, Eigen::Dynamic, kHalfBand + 1> band =
      Eigen::Matrix<double, Eigen::Dynamic, kHalfBand + 1>::Zero(unknowns, kHalfBand + 1);
  RowMajorMatrix rhs = RowMajorMatrix::Zero(unknowns, channels);
  const auto& t = via_.times;
  const RowMajorMatrix& p = position_rows_;
  // Unknown index of v_i and a_i (interior i = 1…n−2); −1 for the given end values.
  auto v_index = [&](int i) { return (i >= 1 && i <= n - 2) ? 2 * (i - 1) : -1; };
  auto a_index = [&](int i) { return (i >= 1 && i <= n - 2) ? 2 * (i - 1) + 1 : -1; };
  for (int i = 1; i <= n - 2; ++i) {
    const double hl = t[i] - t[i - 1], hr = t[i + 1] - t[i];
    const double il = 1 / hl, ir = 1 / hr;
    const double il2 = il * il, ir2 = ir * ir, il3 = il2 * il, ir3 = ir2 * ir;
    const int rv = v_index(i), ra = a_index(i);
    // Row of v_i: snap_R(0) − snap_L(hL) = 0. Terms: (column variable, coefficient).
    const std::array<std::pair<int, double>, 6> snap_row = {{
        {0, 192 * (il3 + ir3)}, {1, 36 * (ir2 - il2)},  // v_i, a_i
        {2, 168 * ir3}, {3, -24 * ir2},                 // v_{i+1}, a_{i+1}
        {4, 168 * il3}, {5, 24 * il2},                  // v_{i−1}, a_{i−1}
    }};
    // Row of a_i: jerk_L(hL) − jerk_R(0) = 0.
    const std::array<std::pair<int, double>, 6> jerk_row = {{
        {0, 36 * (ir2 - il2)}, {1, 9 * (il + ir)},
        {2, 24 * ir2}, {3, -3 * ir},
        {4, -24 * il2}, {5, -3 * il},
    }};
    rhs.row(rv) = 360 * ((p.row(i + 1) - p.row(i)) * ir2 * ir2 + (p.row(i) - p.row(i - 1)) * il2 * il2);
    rhs.row(ra) = 60 * ((p.row(i + 1) - p.row(i)) * ir3 - (p.row(i) - p.row(i - 1)) * il3);
    for (int r = 0; r < 2; ++r) {
      const int row = r == 0 ? rv : ra;
      const auto& terms = r == 0 ? snap_row : jerk_row;
      for (const auto& [which, coefficient] : terms) {
        const int knot = which < 2 ? i : which < 4 ? i + 1 : i - 1;
        const bool is_velocity = which % 2 == 0;
        const int column = is_velocity ? v_index(knot) : a_index(knot);
        if (column < 0) {  // a given end value: to the right-hand side
          rhs.row(row) -= coefficient * (is_velocity ? velocity_rows_.row(knot) : acceleration_rows_.row(knot));
        } else if (column <= row) {  // lower triangle only (the matrix is symmetric)
          band(row, row - column) = coefficient;
        }
      }
    }
  }
  BandCholesky(std::move(band)).Solve(rhs);
  for (int i = 1; i <= n - 2; ++i) {
    velocity_rows_.row(i) = rhs.row(v_index(i));
    acceleration_rows_.row(i) = rhs.row(a_index(i));
  }
  velocity_ = velocity_rows_;
  acceleration_ = acceleration_rows_;
}

int MinJerkSpline::channel_count() const { return via_.channel_count(); }
int MinJerkSpline::via_point_count() const { return via_.via_point_count(); }
double MinJerkSpline::start_time() const { return via_.times.front(); }
double MinJerkSpline::end_time() const { return via_.times.back(); }
const ViaPointArrays& MinJerkSpline::via_points() const { return via_; }
const Eigen::MatrixXd& MinJerkSpline::velocities() const { return velocity_; }
const Eigen::MatrixXd& MinJerkSpline::accelerations() const { return acceleration_; }

Eigen::VectorXd MinJerkSpline::Evaluate(double t, int derivative) const {
  Eigen::VectorXd times(1);
  times[0] = t;
  return Evaluate(times, derivative).row(0).transpose();
}

Eigen::MatrixXd MinJerkSpline::Evaluate(const Eigen::VectorXd& times, int derivative) const {
  if (derivative < 0 || derivative > 5)
    throw std::invalid_argument("MinJerkSpline: derivative " + std::to_string(derivative) + " is not in 0…5");
  const int n = via_point_count();
  const auto& knots = via_.times;
  RowMajorMatrix out(times.size(), channel_count());
  for (Eigen::Index r = 0; r < times.size(); ++r) {
    const double t = times[r];
    if (std::isnan(t)) {  // NaN in, NaN out, rather than a silently held value
      out.row(r).setConstant(std::nan(""));
      continue;
    }
    if (n == 1 || t < knots.front() || t > knots.back()) {  // outside: hold still at the end
      if (derivative > 0) out.row(r).setZero();
      else out.row(r) = position_rows_.row(t > knots.back() ? n - 1 : 0);
      continue;
    }
    // Segment k with knots[k] ≤ t < knots[k+1]; the last knot belongs to the last segment.
    int k = static_cast<int>(std::upper_bound(knots.begin(), knots.end(), t) - knots.begin()) - 1;
    k = std::clamp(k, 0, n - 2);
    const double h = knots[k + 1] - knots[k];
    const double s = (t - knots[k]) / h;
    const auto w = HermiteWeights(s, h, derivative);
    out.row(r) = w[0] * position_rows_.row(k) + w[1] * velocity_rows_.row(k) + w[2] * acceleration_rows_.row(k) +
                 w[3] * position_rows_.row(k + 1) + w[4] * velocity_rows_.row(k + 1) +
                 w[5] * acceleration_rows_.row(k + 1);
  }
  return Eigen::MatrixXd(out);
}

Eigen::MatrixXd MinJerkSpline::Sample(double rate_hz, double start_time_s, int frame_count, int derivative) const {
  if (!(rate_hz > 0)) throw std::invalid_argument("MinJerkSpline::Sample: rate must be positive");
  if (frame_count < 0) throw std::invalid_argument("MinJerkSpline::Sample: negative frame count");
  Eigen::VectorXd times(frame_count);
  for (int f = 0; f < frame_count; ++f) times[f] = start_time_s + f / rate_hz;
  return Evaluate(times, derivative);
}

Eigen::MatrixXd MinJerkBasis(const std::vector<double>& via_times, const Eigen::VectorXd& sample_times) {
  // The spline is linear in the positions and, with zero end conditions, the velocities and
  // accelerations are too; so the spline of the n unit position vectors (n channels: the
  // identity) evaluated at the sample times is the map itself. One factorisation, n
  // right-hand sides, O(n²) — computed once per set of times.
  const int n = static_cast<int>(via_times.size());
  ViaPointArrays unit{via_times, Eigen::MatrixXd::Identity(n, n)};
  return MinJerkSpline(unit).Evaluate(sample_times);
}

}  // namespace viaface::codex
