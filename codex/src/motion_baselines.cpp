// Baselines for the rate–distortion comparison (issue 4): raw floats, uniform decimation
// coded exactly like via points, and MPEG-4-FAP-style closed-loop DPCM with arithmetic coding.
#include "viaface/codex/motion_baselines.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "viaface/codex/arithmetic_coder.h"
#include "viaface/codex/min_jerk_spline.h"
#include "viaface/codex/via_point_extraction.h"
#include "viaface/codex/viapoint_stream.h"

namespace viaface::codex {
namespace {

void CheckInput(const Eigen::MatrixXd& channels, double rate_hz, const char* who) {
  if (channels.rows() < 2 || channels.cols() < 1)
    throw std::invalid_argument(std::string(who) + ": need at least 2 frames and 1 channel");
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) throw std::invalid_argument(std::string(who) + ": rate must be positive");
}

void CheckSteps(const Eigen::VectorXd& steps, Eigen::Index channels, const char* who) {
  if (steps.size() != channels)
    throw std::invalid_argument(std::string(who) + ": one quantiser step per channel is needed");
  for (Eigen::Index c = 0; c < steps.size(); ++c)
    if (!(steps[c] > 0) || !std::isfinite(steps[c]))
      throw std::invalid_argument(std::string(who) + ": quantiser steps must be positive and finite");
}

// The decoder reconstructs every frame; gaps of the input stay gaps so that errors are only
// ever measured where there was something to measure.
void RestoreGaps(Eigen::MatrixXd& decoded, const Eigen::MatrixXd& channels) {
  for (Eigen::Index f = 0; f < channels.rows(); ++f)
    for (Eigen::Index c = 0; c < channels.cols(); ++c)
      if (std::isnan(channels(f, c))) decoded(f, c) = std::numeric_limits<double>::quiet_NaN();
}

// Linear interpolation of the rows of `frames` (sampled at times k · period) at time t,
// holding the end values outside.
Eigen::RowVectorXd Interpolate(const Eigen::MatrixXd& frames, double period_s, double t) {
  const Eigen::Index last = frames.rows() - 1;
  double position = t / period_s;
  if (position <= 0) return frames.row(0);
  if (position >= static_cast<double>(last)) return frames.row(last);
  const auto k = static_cast<Eigen::Index>(std::floor(position));
  const double w = position - static_cast<double>(k);
  if (k >= last) return frames.row(last);
  return (1 - w) * frames.row(k) + w * frames.row(k + 1);
}

}  // namespace

Eigen::MatrixXd BridgeGaps(const Eigen::MatrixXd& channels) {
  Eigen::MatrixXd out = channels;
  const Eigen::Index frames = channels.rows();
  for (Eigen::Index c = 0; c < channels.cols(); ++c) {
    Eigen::Index previous = -1;  // last present frame
    for (Eigen::Index f = 0; f <= frames; ++f) {
      if (f < frames && std::isnan(channels(f, c))) continue;
      if (f == frames && previous == frames - 1) break;
      // Fill (previous, f): hold at the ends, interpolate between two present samples.
      for (Eigen::Index g = previous + 1; g < f; ++g) {
        if (previous < 0 && f == frames) out(g, c) = 0.0;
        else if (previous < 0) out(g, c) = channels(f, c);
        else if (f == frames) out(g, c) = channels(previous, c);
        else {
          const double w = static_cast<double>(g - previous) / static_cast<double>(f - previous);
          out(g, c) = (1 - w) * channels(previous, c) + w * channels(f, c);
        }
      }
      previous = f;
    }
  }
  return out;
}

BaselineCoding CodeRawFloat(const Eigen::MatrixXd& channels, double rate_hz) {
  CheckInput(channels, rate_hz, "CodeRawFloat");
  BaselineCoding coding;
  coding.decoded = channels.cast<float>().cast<double>();
  coding.bits = 32 * static_cast<std::int64_t>(channels.rows()) * channels.cols();
  coding.samples = static_cast<int>(channels.rows());
  return coding;
}

std::vector<int> UniformGridFrames(int frame_count, double rate_hz, double keep_rate_hz) {
  if (frame_count < 2) throw std::invalid_argument("UniformGridFrames: need at least 2 frames");
  if (!(rate_hz > 0) || !(keep_rate_hz > 0)) throw std::invalid_argument("UniformGridFrames: rates must be positive");
  const double span = frame_count - 1;
  const double wanted = std::round(span * std::min(keep_rate_hz / rate_hz, 1.0)) + 1;
  const int n = static_cast<int>(std::clamp(wanted, 2.0, static_cast<double>(frame_count)));
  std::vector<int> frames(n);
  // Spacing (F − 1)/(n − 1) ≥ 1, so the rounded indices are strictly increasing.
  for (int i = 0; i < n; ++i) frames[i] = static_cast<int>(std::lround(i * span / (n - 1)));
  return frames;
}

BaselineCoding CodeUniformDecimation(const Eigen::MatrixXd& channels, double rate_hz, double keep_rate_hz,
                                     const Eigen::VectorXd& steps, const Eigen::MatrixXd& output_map) {
  CheckInput(channels, rate_hz, "CodeUniformDecimation");
  CheckSteps(steps, channels.cols(), "CodeUniformDecimation");
  if (output_map.size() != 0 && (output_map.cols() != channels.cols() || output_map.rows() % 3 != 0))
    throw std::invalid_argument("CodeUniformDecimation: the output map must be 3M × C");
  const int frame_count = static_cast<int>(channels.rows());
  const Eigen::MatrixXd bridged = BridgeGaps(channels);
  std::vector<double> times;
  for (int f : UniformGridFrames(frame_count, rate_hz, keep_rate_hz)) times.push_back(f / rate_hz);

  ErrorSpec spec;
  spec.channels_per_point = 3;
  spec.output_map = output_map;
  if (output_map.size() == 0 && channels.cols() % 3 != 0) spec.channels_per_point = 1;
  ViaPointArrays via;
  via.times = times;
  via.positions = FitViaPointPositions(bridged, rate_hz, 0.0, times, spec);

  ViaPointStreamHeader header;
  header.tick_rate_hz = rate_hz;
  header.duration_s = frame_count / rate_hz;
  header.quantiser_steps = steps;
  for (Eigen::Index c = 0; c < channels.cols(); ++c) header.channel_names.push_back(std::string("c").append(std::to_string(c + 1)));
  const ViaPointStream stream = Quantise(via, header);
  StreamSize size;
  EncodeViaPointStream(stream, &size);

  BaselineCoding coding;
  coding.decoded = MinJerkSpline(Dequantise(stream)).Sample(rate_hz, 0.0, frame_count);
  RestoreGaps(coding.decoded, channels);
  coding.bits = size.payload_bits;
  coding.samples = stream.array_count();
  return coding;
}

// MPEG-4 Face and Body Animation codes facial animation parameters (FAPs) frame by frame:
// each FAP is predicted from its previous *decoded* value, the residual quantised with a
// per-FAP step and coded by an adaptive arithmetic coder (ISO/IEC 14496-2, FBA "P frames";
// Lavagetto & Pockaj 2001, "An efficient use of MPEG-4 FAP interpolation for facial animation
// at 70 bits/frame", IEEE TCSVT 11(10), who report ≈ 70 bits/frame, 1–2 kbps at 25 fps).
// Simplified here: our channels (marker coordinates in mm or face coefficients) stand in for
// the 68 FAPs and are not normalised by FAP units (FAPU); one fixed step per channel (no
// quantisation scale per frame); no intra frames after the first (which is predicted from 0,
// i.e. coded as an intra frame), no FAP masks or interpolation tables, no DCT mode, and no
// frame headers or start codes are counted — so these bits are a lower bound on a real FBA
// stream of the same samples.
BaselineCoding CodeFapStyle(const Eigen::MatrixXd& channels, double rate_hz, double frame_rate_hz,
                            const Eigen::VectorXd& steps) {
  CheckInput(channels, rate_hz, "CodeFapStyle");
  CheckSteps(steps, channels.cols(), "CodeFapStyle");
  if (!(frame_rate_hz > 0) || !std::isfinite(frame_rate_hz))
    throw std::invalid_argument("CodeFapStyle: frame rate must be positive");
  const Eigen::Index frames_in = channels.rows(), channel_count = channels.cols();
  const Eigen::MatrixXd bridged = BridgeGaps(channels);
  const double input_period = 1.0 / rate_hz, period = 1.0 / frame_rate_hz;
  const double span_s = static_cast<double>(frames_in - 1) * input_period;
  // Frames at k / frame_rate_hz up to the first one at or past the last input sample, so the
  // decoder can interpolate every input frame (a tolerance keeps k / 25 == span exact).
  const auto coded_frames = static_cast<Eigen::Index>(std::ceil(span_s / period - 1e-9)) + 1;

  ArithmeticEncoder encoder;
  std::vector<AdaptiveIntegerModel> models(channel_count);
  Eigen::MatrixXd decoded_frames(coded_frames, channel_count);
  Eigen::RowVectorXd previous = Eigen::RowVectorXd::Zero(channel_count);
  for (Eigen::Index k = 0; k < coded_frames; ++k) {
    const Eigen::RowVectorXd target = Interpolate(bridged, input_period, static_cast<double>(k) * period);
    for (Eigen::Index c = 0; c < channel_count; ++c) {
      // Closed loop: the residual is taken against what the decoder has, so quantisation
      // errors never accumulate (each decoded frame is within step / 2 of its target).
      const double q = std::round((target[c] - previous[c]) / steps[c]);
      if (!(std::abs(q) < static_cast<double>(1 << 30)))
        throw std::invalid_argument("CodeFapStyle: a residual exceeds 2^30 quantiser steps");
      models[c].Encode(encoder, static_cast<std::int64_t>(q));
      previous[c] += q * steps[c];
    }
    decoded_frames.row(k) = previous;
  }
  const std::vector<std::uint8_t> bytes = encoder.Finish();

  BaselineCoding coding;
  coding.decoded.resize(frames_in, channel_count);
  for (Eigen::Index f = 0; f < frames_in; ++f)
    coding.decoded.row(f) = Interpolate(decoded_frames, period, static_cast<double>(f) * input_period);
  RestoreGaps(coding.decoded, channels);
  coding.bits = 8 * static_cast<std::int64_t>(bytes.size());
  coding.samples = static_cast<int>(coded_frames);
  return coding;
}

}  // namespace viaface::codex
