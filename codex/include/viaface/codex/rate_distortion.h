// Rate–distortion experiments: bits per second against RMS error in mm on the face markers,
// for via points and the baselines, over a set of recordings (`viaface viapoint sweep`).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "viaface/codex/via_point_extraction.h"
#include "viaface/codex/viapoint_stream.h"

namespace viaface::codex {

/// One recording, already in the channels to code. Face markers in mm are recovered from the
/// channels as output_offset + output_map · channel vector (empty map: the channels are the
/// markers); the error is measured against reference_markers (the measured face markers,
/// F × 3M, NaN gaps) — so for the coefficient basis it includes the face model's own error.
struct RateDistortionInput {
  std::string name;
  Eigen::MatrixXd channels;        // F × C
  double rate_hz = 60.0;
  Eigen::MatrixXd output_map;      // 3M × C, or empty
  Eigen::VectorXd output_offset;   // 3M, or empty (zero)
  Eigen::MatrixXd reference_markers;  // F × 3M
  ViaPointStreamHeader header;     // basis, names, fingerprint for the via-point coder
};

struct RateDistortionPoint {
  std::string method;     // "viapoints", "raw-float", "decimation", "fap"
  std::string basis;      // "markers" | "coefficients"
  double parameter = 0;   // viapoints: error bound (mm); decimation: kept rate (Hz); fap: step (mm); raw: 0
  double bits_per_second = 0;   // payload bits / seconds, over all inputs
  double rms_error_mm = 0;      // RMS marker distance over all markers, present frames, inputs
  double max_error_mm = 0;
  double arrays_per_second = 0; // viapoints and decimation: via-point arrays (samples) per second
};

struct SweepOptions {
  std::vector<double> error_bounds = {0.25, 0.5, 1.0, 1.5, 2.0, 3.0};  // mm, via points
  ErrorMeasure measure = ErrorMeasure::kRms;
  std::vector<double> fap_steps = {0.05, 0.1, 0.2, 0.4, 0.8, 1.6};      // mm-equivalent steps
  double fap_rate_hz = 25.0;
  bool refine_times = true;
  /// Called after each (method, parameter) point; may be empty.
  std::function<void(const RateDistortionPoint&)> progress;
};

/// Via points at every bound; raw floats; uniform decimation at the via-point bit budget of
/// each bound (rate found by bisection); FAP-style at every step. Deterministic.
std::vector<RateDistortionPoint> SweepRateDistortion(const std::vector<RateDistortionInput>& inputs,
                                                     const SweepOptions& options = {});

/// CSV with a header row, one row per point (atomic write).
void WriteRateDistortionCsv(const std::filesystem::path& path, const std::vector<RateDistortionPoint>& points);

}  // namespace viaface::codex
