// Via-point extraction: the fewest shared via-point times (and best positions) whose
// minimum-jerk spline stays within an error bound of a sampled trajectory.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "viaface/codex/via_points.h"

namespace viaface::codex {

enum class ErrorMeasure { kRms, kMax };

/// How the error of a fit is measured. The trajectory is in C channels; the error is taken
/// on outputs W · (fit − samples) (W = output_map, O × C; empty = identity, O = C), grouped
/// into points of channels_per_point consecutive outputs (3: a marker, Euclidean distance in
/// mm; 1: each output alone). The error of a fit is the worst point's RMS over frames (kRms)
/// or the worst single distance (kMax): the bound holds on every marker, not on average.
struct ErrorSpec {
  ErrorMeasure measure = ErrorMeasure::kRms;
  int channels_per_point = 3;
  Eigen::MatrixXd output_map;
};

struct TrackError {
  double worst = 0.0;             // the figure compared with the bound (see ErrorSpec)
  double rms = 0.0;               // RMS distance over all points and present frames
  double max = 0.0;               // largest distance of any point at any frame
  Eigen::VectorXd per_point_rms;  // one per point
  Eigen::VectorXd per_point_max;
  int frames_used = 0;            // frames with at least one present sample
};

/// Error of `fit` (F × C) against `samples` (F × C, NaN = missing, ignored). A point counts
/// at a frame only when all the channels it depends on are present.
TrackError MeasureTrackError(const Eigen::MatrixXd& fit, const Eigen::MatrixXd& samples, const ErrorSpec& spec);

struct ExtractionOptions {
  double error_bound = 1.0;   // in output units (mm for markers)
  ErrorSpec error;
  bool refine_times = true;   // Ceres refinement of the times (durations ≥ min_interval_s)
  bool prune = true;          // then remove every via point that the bound does not need
  double min_interval_s = 0;  // smallest gap between via points; 0 = one frame
  int max_via_points = 0;     // 0 = no limit (stops early, within_bound false, when reached)
  /// Optional progress: called with the current via-point count and error.
  std::function<void(int via_points, double error)> progress;
};

struct ExtractionResult {
  ViaPointArrays via;
  TrackError error;
  bool within_bound = false;
  int inserted = 0;  // via points added by the greedy pass
  int removed = 0;   // removed by the pruning pass
};

/// samples: F × C at rate_hz, frame f at start_time_s + f / rate_hz, NaN gaps (frames with no
/// sample at all are skipped). The first and last frames are always via points. Deterministic.
/// Throws std::invalid_argument on F < 2 or a non-positive rate or bound.
ExtractionResult ExtractViaPoints(const Eigen::MatrixXd& samples, double rate_hz, double start_time_s,
                                  const ExtractionOptions& options = {});

/// Best positions (n × C) for fixed times: linear least squares through MinJerkBasis, missing
/// samples ignored, weighted through the output map when there is one.
Eigen::MatrixXd FitViaPointPositions(const Eigen::MatrixXd& samples, double rate_hz, double start_time_s,
                                     const std::vector<double>& times, const ErrorSpec& spec = {});

}  // namespace viaface::codex
