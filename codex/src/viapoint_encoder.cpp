// Encoding with a guarantee: extract, round the times to ticks, refit, quantise, decode and
// measure; when quantisation pushed the error over the bound, extract again more tightly.
#include "viaface/codex/viapoint_encoder.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "viaface/codex/min_jerk_spline.h"

namespace viaface::codex {
namespace {

constexpr double kRmsShare = 0.3;   // quantisation RMS distance per point, share of the bound
constexpr double kMaxShare = 0.25;  // combined half-step error per point, share of the bound
constexpr double kTighten = 0.85;   // extraction bound factor per retry
// Smallest via-point interval unless the caller sets one. Close via points make the spline
// ill-conditioned: the largest weight of one position on the curve (max |B|) was 74 at a
// one-frame gap, 16 at two, 5 at four frames (60 Hz) and 1.2 at six, on simulated utterances,
// so quantisation errors were amplified ×40 at one frame. Four frames at 60 Hz cost no via
// points at 1 mm there; speech via points come about every 100 ms anyway.
constexpr double kDefaultMinIntervalS = 1.0 / 15.0;

/// Closed-loop quantisation: round the via points one at a time, each time re-solving the
/// positions not yet rounded so that they absorb the rounding error already made. Rounding
/// all at once lets the spline amplify the errors where via points are close together (a
/// one-frame gap turns ±q/2 into a large velocity); feeding them forward keeps the decoded
/// error near that of the unquantised fit. Per channel, missing samples ignored (least squares
/// on the normal equations of the frames where the channel is present). Returns n × C
/// positions that are exact multiples of the steps.
Eigen::MatrixXd QuantiseClosedLoop(const Eigen::MatrixXd& samples, double rate_hz, double start_time_s,
                                   const std::vector<double>& times, const Eigen::MatrixXd& positions,
                                   const Eigen::VectorXd& steps) {
  const int n = static_cast<int>(times.size());
  const int channels = static_cast<int>(samples.cols());
  Eigen::VectorXd frame_times(samples.rows());
  for (Eigen::Index f = 0; f < samples.rows(); ++f) frame_times[f] = start_time_s + static_cast<double>(f) / rate_hz;
  const Eigen::MatrixXd basis = MinJerkBasis(times, frame_times);  // F × n
  Eigen::MatrixXd out = positions;
  for (int c = 0; c < channels; ++c) {
    Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
    for (Eigen::Index f = 0; f < samples.rows(); ++f) {
      if (!std::isfinite(samples(f, c))) continue;
      normal.noalias() += basis.row(f).transpose() * basis.row(f);
      rhs += basis.row(f).transpose() * samples(f, c);
    }
    const double ridge = 1e-10 * (normal.diagonal().sum() / n + 1e-300);
    normal.diagonal().array() += ridge;
    Eigen::VectorXd p = positions.col(c);
    for (int i = 0; i < n; ++i) {
      p[i] = steps[c] * std::round(p[i] / steps[c]);
      const int free = n - i - 1;
      if (free == 0) break;
      // N_ff p_f = b_f − N_f,fixed p_fixed: the free positions given the rounded ones.
      const Eigen::VectorXd target =
          rhs.tail(free) - normal.bottomLeftCorner(free, i + 1) * p.head(i + 1) + ridge * positions.col(c).tail(free);
      p.tail(free) = normal.bottomRightCorner(free, free).llt().solve(target);
    }
    out.col(c) = p;
  }
  return out;
}

}  // namespace

Eigen::VectorXd DefaultQuantiserSteps(const ExtractionOptions& extraction, int channel_count) {
  const ErrorSpec& spec = extraction.error;
  const bool identity = spec.output_map.size() == 0;
  if (!identity && spec.output_map.cols() != channel_count)
    throw std::invalid_argument("DefaultQuantiserSteps: output map does not have one column per channel");
  const int outputs = identity ? channel_count : static_cast<int>(spec.output_map.rows());
  const int per_point = std::max(1, spec.channels_per_point);
  if (outputs % per_point != 0) throw std::invalid_argument("DefaultQuantiserSteps: outputs are not whole points");
  const int points = outputs / per_point;
  // gain(p, c): how far one unit of channel c moves point p.
  Eigen::MatrixXd gain = Eigen::MatrixXd::Zero(points, channel_count);
  for (int p = 0; p < points; ++p)
    for (int c = 0; c < channel_count; ++c) {
      double sum = 0.0;
      for (int o = p * per_point; o < (p + 1) * per_point; ++o) {
        const double w = identity ? (o == c ? 1.0 : 0.0) : spec.output_map(o, c);
        sum += w * w;
      }
      gain(p, c) = std::sqrt(sum);
    }
  int channels_per_point = 1;  // the most channels any one point depends on
  for (int p = 0; p < points; ++p)
    channels_per_point = std::max(channels_per_point, static_cast<int>((gain.row(p).array() > 0).count()));
  // With steps q_c = s / g_c, a point's squared error is Σ_c (g_pc q_c)² / 12 ≤ k s² / 12 for
  // uniform rounding errors (RMS), or its half-step errors combine to √k s / 2 (max).
  const double bound = extraction.error_bound;
  const double k = channels_per_point;
  const double s = spec.measure == ErrorMeasure::kRms ? kRmsShare * bound * std::sqrt(12.0 / k)
                                                      : 2.0 * kMaxShare * bound / std::sqrt(k);
  Eigen::VectorXd steps(channel_count);
  for (int c = 0; c < channel_count; ++c) {
    const double g = channel_count > 0 && points > 0 ? gain.col(c).maxCoeff() : 0.0;
    steps[c] = g > 0 ? s / g : s;  // a channel no output sees: any step does
  }
  return steps;
}

EncodeResult EncodeTrajectory(const Eigen::MatrixXd& samples, double rate_hz, double start_time_s,
                              const EncoderOptions& options) {
  const int frames = static_cast<int>(samples.rows());
  const int channels = static_cast<int>(samples.cols());
  if (!(rate_hz > 0)) throw std::invalid_argument("EncodeTrajectory: rate must be positive");
  if (options.max_attempts < 1) throw std::invalid_argument("EncodeTrajectory: max_attempts must be at least 1");
  ViaPointStreamHeader header = options.header;
  if (!(header.tick_rate_hz > 0)) throw std::invalid_argument("EncodeTrajectory: tick rate must be positive");
  header.start_time_s = start_time_s;
  header.duration_s = frames / rate_hz;
  if (header.channel_names.empty())
    for (int c = 0; c < channels; ++c) {
      std::string name = "c";
      name += std::to_string(c + 1);
      header.channel_names.push_back(std::move(name));
    }
  if (header.quantiser_steps.size() == 0) {
    header.quantiser_steps = DefaultQuantiserSteps(options.extraction, channels);
  } else if (header.quantiser_steps.size() != channels || !(header.quantiser_steps.array() > 0).all()) {
    throw std::invalid_argument("EncodeTrajectory: quantiser steps must be " + std::to_string(channels) +
                                " positive values");
  }
  const double bound = options.extraction.error_bound;
  const double tick_s = 1.0 / header.tick_rate_hz;
  ExtractionOptions extraction = options.extraction;
  // Via points at least one tick apart round to distinct ticks.
  const double smallest_interval = std::max(1.0 / rate_hz, tick_s);
  extraction.min_interval_s = std::max(extraction.min_interval_s > 0 ? extraction.min_interval_s : kDefaultMinIntervalS,
                                       tick_s);
  if (options.extraction.min_interval_s > 0) extraction.min_interval_s = std::max(options.extraction.min_interval_s, tick_s);

  // The budget is split: quantisation takes its share (kRmsShare of the bound, adding in
  // quadrature for RMS; kMaxShare, adding linearly, for max) and extraction gets the rest. When
  // the decoded stream still misses the bound, the cause decides the retry: if the unquantised
  // fit already misses it (tick rounding), extraction is tightened; if quantisation does (the
  // spline amplifies rounding errors where via points are a frame or two apart), the default
  // steps are halved, which converges to the unquantised fit. Explicit steps are never changed.
  const bool default_steps = options.header.quantiser_steps.size() == 0;
  const double first_bound = options.extraction.error.measure == ErrorMeasure::kRms
                                 ? bound * std::sqrt(1.0 - kRmsShare * kRmsShare)
                                 : bound * (1.0 - kMaxShare);
  double extraction_bound = first_bound;
  EncodeResult best;
  bool have = false;
  int attempts_made = 0;
  for (int attempt = 1; attempt <= options.max_attempts; ++attempt) {
    extraction.error_bound = extraction_bound;
    ExtractionResult extracted = ExtractViaPoints(samples, rate_hz, start_time_s, extraction);
    // Motion too fast for the default interval: allow closer via points (down to one frame or
    // tick) rather than miss the bound; their amplified rounding is then met by finer steps.
    while (!extracted.within_bound && options.extraction.min_interval_s <= 0 &&
           extraction.min_interval_s > smallest_interval) {
      extraction.min_interval_s = std::max(smallest_interval, extraction.min_interval_s / 2.0);
      extracted = ExtractViaPoints(samples, rate_hz, start_time_s, extraction);
    }
    // Times to ticks; two that meet (only possible through rounding) keep the first, but the
    // last via point stays the last.
    std::vector<double> times;
    std::int64_t previous = 0;
    for (size_t i = 0; i < extracted.via.times.size(); ++i) {
      const auto tick = static_cast<std::int64_t>(std::llround((extracted.via.times[i] - start_time_s) / tick_s));
      const double time = start_time_s + static_cast<double>(tick) * tick_s;
      if (!times.empty() && tick <= previous) {
        if (i + 1 == extracted.via.times.size()) times.back() = time;
        continue;
      }
      times.push_back(time);
      previous = tick;
    }
    const Eigen::MatrixXd positions = FitViaPointPositions(samples, rate_hz, start_time_s, times, extraction.error);
    const double unquantised_error =
        MeasureTrackError(MinJerkSpline(ViaPointArrays{times, positions}).Sample(rate_hz, start_time_s, frames),
                          samples, options.extraction.error)
            .worst;
    ViaPointArrays via{times, QuantiseClosedLoop(samples, rate_hz, start_time_s, times, positions,
                                                  header.quantiser_steps)};
    EncodeResult result;
    result.stream = Quantise(via, header);
    const ViaPointArrays decoded = Dequantise(result.stream);
    const Eigen::MatrixXd fit = MinJerkSpline(decoded).Sample(rate_hz, start_time_s, frames);
    result.decoded_error = MeasureTrackError(fit, samples, options.extraction.error);
    result.within_bound = result.decoded_error.worst <= bound;
    result.extraction_bound_used = extraction.error_bound;
    if (options.progress) options.progress(attempt, result.stream.array_count(), result.decoded_error.worst);
    // Keep the first that meets the bound, else the closest; attempts counts all made.
    attempts_made = attempt;
    if (!have || result.within_bound || result.decoded_error.worst < best.decoded_error.worst) {
      best = std::move(result);
      have = true;
    }
    if (best.within_bound) break;
    if (unquantised_error > first_bound || !default_steps)
      extraction_bound *= kTighten;
    else
      header.quantiser_steps *= 0.5;
  }
  best.attempts = attempts_made;
  return best;
}

}  // namespace viaface::codex
