// From a sampled trajectory to a .vpt stream that provably decodes within the error bound:
// extraction, rounding of the times to ticks, quantisation, then a check of the decoded
// spline, tightening and retrying when quantisation pushed the error over the bound.
#pragma once

#include <Eigen/Core>
#include <functional>

#include "viaface/codex/via_point_extraction.h"
#include "viaface/codex/viapoint_stream.h"

namespace viaface::codex {

struct EncoderOptions {
  /// error_bound, measure, output map, … Here min_interval_s = 0 means 1/15 s (four frames at
  /// 60 Hz), not one frame: closer via points amplify quantisation errors (see the .cpp).
  ExtractionOptions extraction;
  /// header: basis, model name/fingerprint, channel names, tick rate, start, duration. Its
  /// quantiser_steps, when empty, are chosen from the bound (and the output map) so that
  /// quantisation uses a small share of the error budget.
  ViaPointStreamHeader header;
  int max_attempts = 8;
  std::function<void(int attempt, int via_points, double error)> progress;
};

struct EncodeResult {
  ViaPointStream stream;
  TrackError decoded_error;  // of the decoded stream against the samples, per options
  bool within_bound = false;
  int attempts = 0;
  double extraction_bound_used = 0.0;  // the (possibly tightened) bound given to extraction
};

/// Quantiser steps (C, channel units) used when the header gives none: quantisation takes a
/// fixed share of the error budget — an RMS distance of 0.3 × bound per point (kRms; uniform
/// rounding errors add in quadrature to the fit's, so about 5 % of the bound at the limit) or
/// half-step errors combining to 0.25 × bound (kMax, where errors add more directly). Through
/// an output map a channel's step is divided by its largest gain into one point (the norm of
/// its column restricted to that point's outputs), so every channel costs the same in mm.
Eigen::VectorXd DefaultQuantiserSteps(const ExtractionOptions& extraction, int channel_count);

/// samples: F × C at rate_hz (NaN gaps). The stream's duration is F / rate_hz.
EncodeResult EncodeTrajectory(const Eigen::MatrixXd& samples, double rate_hz, double start_time_s,
                              const EncoderOptions& options);

}  // namespace viaface::codex
