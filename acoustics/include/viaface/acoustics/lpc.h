// Linear prediction: pre-emphasis, autocorrelation-method LPC (Levinson–Durbin), and the
// conversion to line spectral pairs and back, kept strictly increasing so the filter is stable.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

namespace viaface::acoustics {

/// y[n] = x[n] − k x[n−1] (first sample kept: y[0] = x[0] − k·previous, previous = 0 by default).
std::vector<float> PreEmphasise(std::span<const float> samples, double coefficient = 0.97, float previous = 0.0f);
/// The inverse, y[n] = x[n] + k y[n−1]; *state carries y[n−1] across calls (may be null).
void DeEmphasiseInPlace(std::span<float> samples, double coefficient = 0.97, double* state = nullptr);

/// a = [1, a1 … ap] of A(z) = 1 + Σ a_k z^−k by the autocorrelation method (Levinson–Durbin).
/// frame: the raw samples (any length; the function applies the Hann window itself). A
/// lag-0 white-noise correction (1 + 1e-9) and a Gaussian lag window (a spectral smoothing of
/// standard deviation lag_window_hz at a sample rate of rate_hz; 0 turns it off) keep it well
/// conditioned and the poles off the unit circle. A silent frame gives [1, 0 … 0]. The result
/// is always stable (IsStableLpc): the recursion stops at the last order with |k| < 1.
/// *error receives the prediction error energy per sample of the windowed frame when not null.
Eigen::VectorXd LpcAutocorrelation(std::span<const float> frame, int order, double* error = nullptr,
                                   double rate_hz = 10000.0, double lag_window_hz = 60.0);

/// Line spectral frequencies (rad, in (0, π), strictly increasing, p of them) of a stable
/// A(z) (all roots inside the unit circle), from the roots of the symmetric and antisymmetric
/// polynomials P(z) = A(z) + z^−(p+1) A(1/z), Q(z) = A(z) − z^−(p+1) A(1/z) (Itakura 1975;
/// Soong & Juang 1984), with the trivial zeros at z = ±1 divided out, found by a sign-change
/// search on a grid uniform in ω (refined fourfold until all p are found) and bisection in
/// x = cos ω to full double precision (ω within 1e-12 rad away from the ends). lpc[0] need not
/// be 1. Throws std::invalid_argument when A(z) is not stable (or the zeros do not interlace).
Eigen::VectorXd LpcToLsp(const Eigen::VectorXd& lpc);
/// A(z) (monic) from LSFs: the product of the P and Q factors. LpcToLsp then LspToLpc gives the
/// coefficients back within 1e-10 for orders up to 24 (tested on filters with |k| < 0.95).
Eigen::VectorXd LspToLpc(const Eigen::VectorXd& lsp);
/// Sorts, clamps to [min_gap, π − min_gap] and pushes neighbours at least min_gap apart, so
/// that LspToLpc gives a stable filter; NaN entries are replaced by an even spread (π i/(p+1),
/// the LSFs of A(z) = 1). A set so tightly clustered that rounding would still make the filter
/// unstable is blended towards that spread until IsStableLpc(LspToLpc(result)) holds: that is
/// guaranteed for any input. Requires min_gap > 0 and (p + 1) · min_gap < π (aborts otherwise).
Eigen::VectorXd StabiliseLsp(const Eigen::VectorXd& lsp, double min_gap = 0.01);
/// Whether every root of A(z) is inside the unit circle (step-down / reflection coefficients |k| < 1).
bool IsStableLpc(const Eigen::VectorXd& lpc);

}  // namespace viaface::acoustics
