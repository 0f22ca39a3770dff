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

/// a = [1, a1 … ap] of A(z) = 1 + Σ a_k z^−k by the autocorrelation method (Levinson–Durbin) on
/// the Hann-windowed frame; lag-0 white-noise correction (1 + 1e-9) and a 60 Hz-bandwidth-ish
/// lag window keep it well conditioned. A silent frame gives [1, 0 … 0]. *error receives the
/// prediction error energy (per sample) when not null.
Eigen::VectorXd LpcAutocorrelation(std::span<const float> frame, int order, double* error = nullptr);

/// Line spectral frequencies (rad, in (0, π), strictly increasing, p of them) of a stable
/// A(z) (all roots inside the unit circle), from the roots of the symmetric and antisymmetric
/// polynomials P(z) = A(z) + z^−(p+1) A(1/z), Q(z) = A(z) − z^−(p+1) A(1/z) (Itakura 1975;
/// Soong & Juang 1984), found by a Chebyshev-domain sign-change search refined by bisection to
/// 1e-12. Throws std::invalid_argument when A(z) is not stable (roots not interlaced).
Eigen::VectorXd LpcToLsp(const Eigen::VectorXd& lpc);
/// A(z) from LSFs (the product of the P and Q factors). Exact inverse of LpcToLsp to ~1e-12.
Eigen::VectorXd LspToLpc(const Eigen::VectorXd& lsp);
/// Sorts, clamps to [min_gap, π − min_gap] and pushes neighbours at least min_gap apart, so
/// that LspToLpc gives a stable filter; NaN entries are replaced by an even spread.
Eigen::VectorXd StabiliseLsp(const Eigen::VectorXd& lsp, double min_gap = 0.01);
/// Whether every root of A(z) is inside the unit circle (step-down / reflection coefficients |k| < 1).
bool IsStableLpc(const Eigen::VectorXd& lpc);

}  // namespace viaface::acoustics
