// Baseline coders of face motion that via points are compared against in rate–distortion
// experiments: raw floats, uniform decimation, and MPEG-4-FAP-style predictive coding.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace viaface::codex {

/// A coded trajectory: what the decoder reconstructs (F × C at the input rate, NaN where the
/// input had gaps) and what it cost (payload bits, no session header).
struct BaselineCoding {
  Eigen::MatrixXd decoded;
  std::int64_t bits = 0;
};

/// 32-bit floats per channel per frame at the input rate (60 Hz: 18 × 3 × 32 × 60 ≈ 104 kbps).
BaselineCoding CodeRawFloat(const Eigen::MatrixXd& channels, double rate_hz);

/// Keeps samples on a uniform grid at keep_rate_hz (first and last frame included), quantised
/// with `steps` and entropy-coded exactly as the .vpt payload codes via-point arrays; decoded
/// by the minimum-jerk spline through them. Gaps are bridged before coding.
BaselineCoding CodeUniformDecimation(const Eigen::MatrixXd& channels, double rate_hz, double keep_rate_hz,
                                     const Eigen::VectorXd& steps);

/// MPEG-4-FAP-style: resampled to frame_rate_hz (25 fps), closed-loop frame-to-frame
/// prediction with residuals quantised by `steps`, adaptive arithmetic coding; decoded by
/// linear interpolation back to the input rate.
BaselineCoding CodeFapStyle(const Eigen::MatrixXd& channels, double rate_hz, double frame_rate_hz,
                            const Eigen::VectorXd& steps);

}  // namespace viaface::codex
