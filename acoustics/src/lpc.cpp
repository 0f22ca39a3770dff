#include "viaface/acoustics/lpc.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace viaface::acoustics {
namespace {

constexpr double kPi = std::numbers::pi;

/// Σ c_n T_n(x) by Clenshaw's recurrence (stable for |x| ≤ 1; Press et al., Numerical Recipes
/// §5.8). With x = cos ω, T_n(x) = cos nω: a cosine series evaluated without a cosine per term.
double ChebyshevSum(const std::vector<double>& c, double x) {
  double b1 = 0, b2 = 0;
  for (size_t n = c.size(); n-- > 1;) {
    const double b0 = 2 * x * b1 - b2 + c[n];
    b2 = b1;
    b1 = b0;
  }
  return x * b1 - b2 + c[0];
}

/// A symmetric polynomial g_0 + g_1 z^−1 + … + g_{2m} z^−2m (g_k = g_{2m−k}) on the unit circle
/// is e^{−jmω} (g_m + 2 Σ_{k<m} g_k cos((m−k)ω)) (Soong & Juang 1984): its zeros on the circle
/// are the zeros of that real cosine series, returned here as Chebyshev coefficients c_n of
/// T_n(cos ω), n = 0 … m.
std::vector<double> CosineSeries(const std::vector<double>& g) {
  assert(g.size() % 2 == 1);
  const size_t m = g.size() / 2;
  std::vector<double> c(m + 1);
  c[0] = g[m];
  for (size_t n = 1; n <= m; ++n) c[n] = 2 * g[m - n];
  return c;
}

/// The polynomial divided by (1 + s z^−1), s = ±1, by synthetic division; the division is exact
/// because the factor is a root of P or Q by construction (the remainder is dropped).
std::vector<double> DivideByFirstOrder(const std::vector<double>& p, double s) {
  std::vector<double> q(p.size() - 1);
  double carry = 0;
  for (size_t k = 0; k < q.size(); ++k) {
    q[k] = p[k] - s * carry;
    carry = q[k];
  }
  return q;
}

/// cos(π i / grid), i = 0 … grid: the search grid in x = cos ω.
std::vector<double> CosineGrid(int grid) {
  std::vector<double> x(grid + 1);
  for (int i = 0; i <= grid; ++i) x[i] = std::cos(kPi * i / grid);
  return x;
}

/// The zeros ω ∈ (0, π) of a cosine series (Chebyshev coefficients c), expected `count` of them,
/// increasing: sign changes on a grid uniform in ω (rather than in x = cos ω, so that zeros near
/// 0 and π are resolved as finely as the rest), each bracketed zero refined by bisection in x to
/// full double precision, which puts ω = acos x within 1e-12 rad for ω ∈ [1e-3, π − 1e-3]
/// (Kabal & Ramachandran 1986 search in x; the grid here is finer and is refined fourfold until
/// every expected zero is found, so that the close pairs of order ~24 filters are not missed).
/// Empty when they are not all found on the finest grid.
std::vector<double> CosineSeriesZeros(const std::vector<double>& c, int count) {
  if (count == 0) return {};
  constexpr int kFirstGrid = 512;
  static const std::vector<double> kFirstCosines = CosineGrid(kFirstGrid);
  for (int grid = kFirstGrid; grid <= (1 << 20); grid *= 4) {
    const std::vector<double> fine = grid == kFirstGrid ? std::vector<double>() : CosineGrid(grid);
    const std::vector<double>& x = grid == kFirstGrid ? kFirstCosines : fine;
    std::vector<double> zeros;
    zeros.reserve(count);
    double f_prev = ChebyshevSum(c, x[0]);
    for (int i = 1; i <= grid; ++i) {
      const double f_cur = ChebyshevSum(c, x[i]);
      // A zero landing exactly on a grid point counts as positive on both sides, so the next
      // interval brackets it and bisection converges onto that point.
      if ((f_prev < 0) != (f_cur < 0)) {
        double lo = x[i - 1], hi = x[i];  // f(lo) has the sign of f_prev
        const bool lo_negative = f_prev < 0;
        for (int step = 0; step < 80; ++step) {
          const double mid = 0.5 * (lo + hi);
          if (mid == lo || mid == hi) break;
          if ((ChebyshevSum(c, mid) < 0) == lo_negative) lo = mid; else hi = mid;
        }
        zeros.push_back(std::acos(std::clamp(0.5 * (lo + hi), -1.0, 1.0)));
      }
      f_prev = f_cur;
    }
    if (static_cast<int>(zeros.size()) == count) return zeros;
    if (static_cast<int>(zeros.size()) > count) return {};  // more sign changes than zeros: not a valid A(z)
  }
  return {};
}

/// Coefficients of Π (1 − 2 cos ω_i z^−1 + z^−2) over the given ω_i.
std::vector<double> ProductOfSecondOrder(const std::vector<double>& w) {
  std::vector<double> p{1.0};
  for (double wi : w) {
    const double b = -2 * std::cos(wi);
    std::vector<double> next(p.size() + 2, 0.0);
    for (size_t k = 0; k < p.size(); ++k) {
      next[k] += p[k];
      next[k + 1] += b * p[k];
      next[k + 2] += p[k];
    }
    p = std::move(next);
  }
  return p;
}

}  // namespace

std::vector<float> PreEmphasise(std::span<const float> samples, double coefficient, float previous) {
  std::vector<float> out(samples.size());
  double prev = previous;
  for (size_t n = 0; n < samples.size(); ++n) {
    out[n] = static_cast<float>(samples[n] - coefficient * prev);
    prev = samples[n];
  }
  return out;
}

void DeEmphasiseInPlace(std::span<float> samples, double coefficient, double* state) {
  double y = state ? *state : 0.0;
  for (float& s : samples) {
    y = s + coefficient * y;
    s = static_cast<float>(y);
  }
  if (state) *state = y;
}

Eigen::VectorXd LpcAutocorrelation(std::span<const float> frame, int order, double* error, double rate_hz,
                                   double lag_window_hz) {
  assert(order >= 1 && "LpcAutocorrelation: order must be positive");
  const int n = static_cast<int>(frame.size());
  Eigen::VectorXd a = Eigen::VectorXd::Zero(order + 1);
  a[0] = 1.0;
  if (error) *error = 0.0;
  if (n == 0) return a;

  // Hann window sampled at the sample midpoints (symmetric, no zero end samples); the taper
  // keeps the frame edges from adding broadband error to the autocorrelation (Rabiner &
  // Schafer 1978 §8.1).
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) {
    const double w = n == 1 ? 1.0 : 0.5 - 0.5 * std::cos(2 * kPi * (i + 0.5) / n);
    x[i] = w * frame[i];
  }
  std::vector<double> r(order + 1, 0.0);
  for (int k = 0; k <= order && k < n; ++k) {
    double s = 0;
    for (int i = k; i < n; ++i) s += x[i] * x[i - k];
    r[k] = s;
  }
  if (!(r[0] > 0) || !std::isfinite(r[0])) return a;  // silent (or non-finite) frame: A(z) = 1
  // Lag window: a Gaussian in lag is a smoothing of the power spectrum by a Gaussian of standard
  // deviation lag_window_hz, which widens sharp resonances so no pole comes too near the unit
  // circle (Tohkura, Itakura & Hashimoto 1978; ITU-T G.729 §3.2.1 uses 60 Hz at 8 kHz). The
  // lag-0 white-noise correction (a −90 dB floor) keeps the normal equations positive definite.
  r[0] *= 1.0 + 1e-9;
  if (lag_window_hz > 0 && rate_hz > 0) {
    for (int k = 1; k <= order; ++k) {
      const double t = 2 * kPi * lag_window_hz * k / rate_hz;
      r[k] *= std::exp(-0.5 * t * t);
    }
  }
  // Levinson–Durbin recursion (Markel & Gray 1976 §3.3; Rabiner & Schafer 1978 eqs. 8.67–8.72),
  // for A(z) = 1 + Σ a_k z^−k: k_i = −(r_i + Σ_{j<i} a_j r_{i−j}) / E_{i−1}, E_i = (1 − k_i²) E_{i−1}.
  double e = r[0];
  std::vector<double> prev(order + 1);
  for (int i = 1; i <= order; ++i) {
    double acc = r[i];
    for (int j = 1; j < i; ++j) acc += a[j] * r[i - j];
    const double k = -acc / e;
    if (!(std::abs(k) < 1.0)) break;  // numerically singular: keep the stable lower-order fit
    for (int j = 0; j < i; ++j) prev[j] = a[j];
    for (int j = 1; j < i; ++j) a[j] = prev[j] + k * prev[i - j];
    a[i] = k;
    e *= 1.0 - k * k;
  }
  if (error) *error = e / n;
  return a;
}

bool IsStableLpc(const Eigen::VectorXd& lpc) {
  if (lpc.size() < 1 || !lpc.allFinite() || lpc[0] == 0.0) return false;
  // Step-down (backward Levinson) recursion (Markel & Gray 1976 §5.3): A(z) is minimum phase iff
  // every reflection coefficient k_i = a_i^{(i)} has |k_i| < 1.
  std::vector<double> a(lpc.data(), lpc.data() + lpc.size());
  for (double& v : a) v /= lpc[0];
  for (int i = static_cast<int>(a.size()) - 1; i >= 1; --i) {
    const double k = a[i];
    if (!(std::abs(k) < 1.0)) return false;
    const double d = 1.0 - k * k;
    std::vector<double> next(i);
    next[0] = 1.0;
    for (int j = 1; j < i; ++j) next[j] = (a[j] - k * a[i - j]) / d;
    a.assign(next.begin(), next.end());
  }
  return true;
}

Eigen::VectorXd LpcToLsp(const Eigen::VectorXd& lpc) {
  const int p = static_cast<int>(lpc.size()) - 1;
  if (p < 1) throw std::invalid_argument("LpcToLsp: order must be at least 1");
  if (!IsStableLpc(lpc)) throw std::invalid_argument("LpcToLsp: A(z) is not stable (a root on or outside the unit circle)");
  // P(z) = A(z) + z^−(p+1) A(1/z), Q(z) = A(z) − z^−(p+1) A(1/z): p_k = a_k + a_{p+1−k},
  // q_k = a_k − a_{p+1−k}, k = 0 … p+1 (Soong & Juang 1984, eqs. 3–4).
  std::vector<double> a(p + 2, 0.0);
  for (int k = 0; k <= p; ++k) a[k] = lpc[k] / lpc[0];
  std::vector<double> P(p + 2), Q(p + 2);
  for (int k = 0; k <= p + 1; ++k) {
    P[k] = a[k] + a[p + 1 - k];
    Q[k] = a[k] - a[p + 1 - k];
  }
  // Trivial zeros: p even → P has z = −1, Q has z = +1; p odd → Q has both. Removing them leaves
  // symmetric polynomials of even degree whose zeros are the LSFs.
  if (p % 2 == 0) {
    P = DivideByFirstOrder(P, +1.0);  // ÷ (1 + z^−1)
    Q = DivideByFirstOrder(Q, -1.0);  // ÷ (1 − z^−1)
  } else {
    Q = DivideByFirstOrder(DivideByFirstOrder(Q, -1.0), +1.0);  // ÷ (1 − z^−2)
  }
  const int p_count = (p + 1) / 2, q_count = p / 2;
  const std::vector<double> wp = CosineSeriesZeros(CosineSeries(P), p_count);
  const std::vector<double> wq = CosineSeriesZeros(CosineSeries(Q), q_count);
  if (static_cast<int>(wp.size()) != p_count || static_cast<int>(wq.size()) != q_count) {
    throw std::invalid_argument("LpcToLsp: the zeros of P and Q were not all found on the unit circle");
  }
  // For a minimum-phase A(z) the zeros interlace, P's first (0 < ωP1 < ωQ1 < ωP2 < … < π).
  Eigen::VectorXd lsp(p);
  for (int i = 0; i < p; ++i) lsp[i] = i % 2 == 0 ? wp[i / 2] : wq[i / 2];
  for (int i = 1; i < p; ++i) {
    if (!(lsp[i] > lsp[i - 1])) throw std::invalid_argument("LpcToLsp: the zeros of P and Q do not interlace");
  }
  return lsp;
}

Eigen::VectorXd LspToLpc(const Eigen::VectorXd& lsp) {
  const int p = static_cast<int>(lsp.size());
  assert(p >= 1 && "LspToLpc: at least one LSF");
  std::vector<double> wp, wq;
  for (int i = 0; i < p; ++i) (i % 2 == 0 ? wp : wq).push_back(lsp[i]);
  std::vector<double> P = ProductOfSecondOrder(wp), Q = ProductOfSecondOrder(wq);
  // Restore the trivial zeros, then A = (P + Q) / 2 (its z^−(p+1) term cancels).
  auto multiply = [](const std::vector<double>& x, const std::vector<double>& f) {
    std::vector<double> y(x.size() + f.size() - 1, 0.0);
    for (size_t i = 0; i < x.size(); ++i)
      for (size_t j = 0; j < f.size(); ++j) y[i + j] += x[i] * f[j];
    return y;
  };
  if (p % 2 == 0) {
    P = multiply(P, {1.0, 1.0});
    Q = multiply(Q, {1.0, -1.0});
  } else {
    Q = multiply(Q, {1.0, 0.0, -1.0});
  }
  assert(static_cast<int>(P.size()) == p + 2 && static_cast<int>(Q.size()) == p + 2);
  Eigen::VectorXd a(p + 1);
  for (int k = 0; k <= p; ++k) a[k] = 0.5 * (P[k] + Q[k]);
  return a;
}

Eigen::VectorXd StabiliseLsp(const Eigen::VectorXd& lsp, double min_gap) {
  const int p = static_cast<int>(lsp.size());
  assert(min_gap > 0 && (p + 1) * min_gap < kPi && "StabiliseLsp: min_gap must fit p + 1 times in (0, π)");
  // An even spread ω_i = π i / (p + 1) is the LSF set of A(z) = 1 (no spectral shaping): the
  // neutral stand-in for a value that is not a number.
  Eigen::VectorXd w(p);
  for (int i = 0; i < p; ++i) w[i] = std::isnan(lsp[i]) ? kPi * (i + 1) / (p + 1) : lsp[i];
  std::sort(w.data(), w.data() + p);
  const double lo = min_gap, hi = kPi - min_gap;
  for (int i = 0; i < p; ++i) w[i] = std::clamp(w[i], lo, hi);
  // Push apart upwards, then bring the top back under π − gap pushing downwards; since
  // (p + 1) · gap < π the second pass cannot break the lower bound. Strictly increasing LSFs in
  // (0, π) interlace, which makes A(z) minimum phase (Soong & Juang 1984).
  for (int i = 1; i < p; ++i) w[i] = std::max(w[i], w[i - 1] + min_gap);
  if (p > 0) w[p - 1] = std::min(w[p - 1], hi);
  for (int i = p - 2; i >= 0; --i) w[i] = std::min(w[i], w[i + 1] - min_gap);
  // In exact arithmetic that is enough; in floating point a tight cluster of LSFs (say twelve at
  // 0.01 spacing next to ω = 0) is a cluster of nearly coincident poles next to the unit circle,
  // whose positions are so ill-conditioned in the coefficients that rounding puts one outside.
  // Blending towards the even spread keeps the order and the gaps (a convex combination of two
  // sequences with gaps ≥ min_gap) and reaches A(z) = 1 at worst.
  if (p > 0 && !IsStableLpc(LspToLpc(w))) {
    Eigen::VectorXd spread(p);
    for (int i = 0; i < p; ++i) spread[i] = kPi * (i + 1) / (p + 1);
    for (int step = 1; step <= 10; ++step) {
      const double t = step / 10.0;
      Eigen::VectorXd blend = (1 - t) * w + t * spread;
      if (step == 10 || IsStableLpc(LspToLpc(blend))) return blend;
    }
  }
  return w;
}

}  // namespace viaface::acoustics
