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
  ExtractionOptions extraction;   // error_bound, measure, output map, …
  /// header: basis, model name/fingerprint, channel names, tick rate, start, duration. Its
  /// quantiser_steps, when empty, are chosen from the bound (and the output map) so that
  /// quantisation uses a small share of the error budget.
  ViaPointStreamHeader header;
  int max_attempts = 6;
  std::function<void(int attempt, int via_points, double error)> progress;
};

struct EncodeResult {
  ViaPointStream stream;
  TrackError decoded_error;  // of the decoded stream against the samples, per options
  bool within_bound = false;
  int attempts = 0;
  double extraction_bound_used = 0.0;  // the (possibly tightened) bound given to extraction
};

/// samples: F × C at rate_hz (NaN gaps). The stream's duration is F / rate_hz.
EncodeResult EncodeTrajectory(const Eigen::MatrixXd& samples, double rate_hz, double start_time_s,
                              const EncoderOptions& options);

}  // namespace viaface::codex
