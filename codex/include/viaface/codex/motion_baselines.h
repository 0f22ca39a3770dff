// Baseline coders of face motion that via points are compared against in rate–distortion
// experiments: raw floats, uniform decimation, and MPEG-4-FAP-style predictive coding.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace viaface::codex {

/// A coded trajectory: what the decoder reconstructs (F × C at the input rate, NaN where the
/// input had gaps) and what it cost (payload bits, no session header).
struct BaselineCoding {
  Eigen::MatrixXd decoded;
  std::int64_t bits = 0;
  int samples = 0;  // coded sample vectors (frames or via-point arrays)
};

/// Gaps filled for coding: each channel linearly interpolated in time between its present
/// samples and held at its first / last present value before / after them (a channel with no
/// sample at all becomes 0). F × C → F × C.
Eigen::MatrixXd BridgeGaps(const Eigen::MatrixXd& channels);

/// 32-bit floats per channel per frame at the input rate (60 Hz: 18 × 3 × 32 × 60 ≈ 104 kbps).
BaselineCoding CodeRawFloat(const Eigen::MatrixXd& channels, double rate_hz);

/// Frame indices of a uniform grid at keep_rate_hz over F frames at rate_hz: first and last
/// frame included, n = round((F − 1) · keep_rate_hz / rate_hz) + 1 (2 ≤ n ≤ F), frame i at
/// round(i (F − 1) / (n − 1)).
std::vector<int> UniformGridFrames(int frame_count, double rate_hz, double keep_rate_hz);

/// Keeps via-point arrays on a uniform grid at keep_rate_hz (UniformGridFrames) with positions
/// fitted by least squares exactly as via points are (FitViaPointPositions, weighted through
/// output_map when given, 3 outputs per point), quantised with `steps` (C) and entropy-coded
/// by EncodeViaPointStream at ticks of 1 / rate_hz; `bits` is its payload. Decoded by the
/// minimum-jerk spline through the dequantised arrays. So the only difference from via
/// points is where the arrays sit in time. Gaps are bridged before fitting.
BaselineCoding CodeUniformDecimation(const Eigen::MatrixXd& channels, double rate_hz, double keep_rate_hz,
                                     const Eigen::VectorXd& steps, const Eigen::MatrixXd& output_map = {});

/// MPEG-4-FAP-style: resampled to frame_rate_hz (25 fps), closed-loop frame-to-frame
/// prediction with residuals quantised by `steps`, adaptive arithmetic coding; decoded by
/// linear interpolation back to the input rate. See motion_baselines.cpp for what is
/// simplified relative to MPEG-4 FBA.
BaselineCoding CodeFapStyle(const Eigen::MatrixXd& channels, double rate_hz, double frame_rate_hz,
                            const Eigen::VectorXd& steps);

}  // namespace viaface::codex
