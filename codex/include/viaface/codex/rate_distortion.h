// Rate–distortion experiments: bits per second against RMS error in mm on the face markers,
// for via points and the baselines, over a set of recordings (`viaface viapoint sweep`).
#pragma once

#include <Eigen/Core>
#include <cstdint>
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
  double arrays_per_second = 0; // coded sample vectors per second: via-point arrays, kept
                                // samples, 25-fps frames, or input frames (raw)
  std::int64_t bits = 0;        // payload bits over all inputs
  double seconds = 0;           // duration of all inputs (Σ F / rate_hz)
  /// viapoints: every input's decoded stream met the bound (EncodeResult::within_bound);
  /// always true for the baselines, which have no bound.
  bool within_bound = true;
};

struct SweepOptions {
  std::vector<double> error_bounds = {0.25, 0.5, 1.0, 1.5, 2.0, 3.0};  // mm, via points
  ErrorMeasure measure = ErrorMeasure::kRms;
  /// mm-equivalent steps. Coefficient channels get step / ‖column c of output_map‖ (a one-step
  /// change of channel c then moves the markers by `step` mm in the norm over all of them).
  std::vector<double> fap_steps = {0.05, 0.1, 0.2, 0.4, 0.8, 1.6, 3.2};
  double fap_rate_hz = 25.0;
  bool refine_times = true;
  /// Called after each (method, parameter) point; may be empty.
  std::function<void(const RateDistortionPoint&)> progress;
};

/// Via points at every bound; raw floats; uniform decimation at the via-point bit budget of
/// each bound (rate found by bisection, within 2 % of the via-point bits or the nearest
/// achievable, with the via-point streams' quantiser steps); FAP-style at every step.
/// Bits, seconds and squared errors are pooled over the inputs (not averaged per input);
/// errors are Euclidean marker distances on frames where the reference marker is present.
/// All inputs must share one basis. Deterministic. Throws std::invalid_argument on inputs
/// whose shapes disagree.
std::vector<RateDistortionPoint> SweepRateDistortion(const std::vector<RateDistortionInput>& inputs,
                                                     const SweepOptions& options = {});

/// Bits per second of `method` in `basis` at an RMS error of rms_error_mm: log(bits/s)
/// interpolated linearly in RMS error between the two measured points that bracket it; NaN
/// when the error lies outside the measured range (or fewer than one point matches).
double BitRateAtError(const std::vector<RateDistortionPoint>& points, const std::string& method,
                      const std::string& basis, double rms_error_mm);

/// CSV with a header row (method,basis,parameter,bits_per_second,rms_error_mm,max_error_mm,
/// arrays_per_second,bits,seconds,within_bound), one row per point, numbers with 10 significant digits (atomic write;
/// InputError naming the path on failure).
void WriteRateDistortionCsv(const std::filesystem::path& path, const std::vector<RateDistortionPoint>& points);

}  // namespace viaface::codex
