// The rate–distortion sweep of `viaface viapoint sweep`: via points against raw floats,
// uniform decimation at the same bit budget and MPEG-4-FAP-style coding, errors in mm on the
// face markers after mapping back through the face model.
#include "viaface/codex/rate_distortion.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <stdexcept>

#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"
#include "viaface/codex/min_jerk_spline.h"
#include "viaface/codex/motion_baselines.h"
#include "viaface/codex/viapoint_encoder.h"

namespace viaface::codex {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Pooled error over markers × present frames × inputs.
struct ErrorSum {
  double squared = 0, max = 0;
  std::int64_t count = 0;
  void Add(const ErrorSum& other) {
    squared += other.squared;
    count += other.count;
    max = std::max(max, other.max);
  }
  double rms() const { return count > 0 ? std::sqrt(squared / static_cast<double>(count)) : kNaN; }
};

int OutputCount(const RateDistortionInput& input) {
  return input.output_map.size() != 0 ? static_cast<int>(input.output_map.rows()) : static_cast<int>(input.channels.cols());
}

void Validate(const std::vector<RateDistortionInput>& inputs) {
  if (inputs.empty()) throw std::invalid_argument("SweepRateDistortion: no inputs");
  for (const RateDistortionInput& in : inputs) {
    const std::string who = "SweepRateDistortion: input '" + in.name + "': ";
    if (in.header.basis != inputs.front().header.basis) throw std::invalid_argument(who + "all inputs must share one basis");
    if (in.channels.rows() < 2 || in.channels.cols() < 1) throw std::invalid_argument(who + "fewer than 2 frames");
    if (!(in.rate_hz > 0) || !std::isfinite(in.rate_hz)) throw std::invalid_argument(who + "rate must be positive");
    if (in.output_map.size() != 0 && in.output_map.cols() != in.channels.cols())
      throw std::invalid_argument(who + "the output map has a column count other than the channel count");
    const int outputs = OutputCount(in);
    if (outputs % 3 != 0) throw std::invalid_argument(who + "the markers are not x,y,z triples");
    if (in.output_offset.size() != 0 && in.output_offset.size() != outputs)
      throw std::invalid_argument(who + "the output offset's size differs from the map's rows");
    if (in.reference_markers.rows() != in.channels.rows() || in.reference_markers.cols() != outputs)
      throw std::invalid_argument(who + "reference markers must be F × 3M");
  }
}

/// Marker distances of decoded channels (F × C) against the reference: the decoded channels
/// are first masked where the input had gaps, so every method is measured on the same samples.
ErrorSum MarkerError(const RateDistortionInput& in, Eigen::MatrixXd decoded) {
  for (Eigen::Index f = 0; f < decoded.rows(); ++f)
    for (Eigen::Index c = 0; c < decoded.cols(); ++c)
      if (std::isnan(in.channels(f, c))) decoded(f, c) = kNaN;
  Eigen::MatrixXd markers = in.output_map.size() != 0 ? Eigen::MatrixXd(decoded * in.output_map.transpose()) : decoded;
  if (in.output_offset.size() != 0) markers.rowwise() += in.output_offset.transpose();
  ErrorSum sum;
  for (Eigen::Index f = 0; f < markers.rows(); ++f)
    for (Eigen::Index m = 0; m + 2 < markers.cols(); m += 3) {
      Eigen::Vector3d d = markers.row(f).segment<3>(m).transpose() - in.reference_markers.row(f).segment<3>(m).transpose();
      if (!d.allFinite()) continue;
      const double distance = d.norm();
      sum.squared += distance * distance;
      sum.max = std::max(sum.max, distance);
      ++sum.count;
    }
  return sum;
}

double Seconds(const RateDistortionInput& in) { return static_cast<double>(in.channels.rows()) / in.rate_hz; }

RateDistortionPoint MakePoint(const std::string& method, const std::string& basis, double parameter,
                              std::int64_t bits, std::int64_t samples, double seconds, const ErrorSum& error) {
  RateDistortionPoint p;
  p.method = method;
  p.basis = basis;
  p.parameter = parameter;
  p.bits = bits;
  p.seconds = seconds;
  p.bits_per_second = static_cast<double>(bits) / seconds;
  p.arrays_per_second = static_cast<double>(samples) / seconds;
  p.rms_error_mm = error.rms();
  p.max_error_mm = error.max;
  return p;
}

struct ViaPointRun {
  std::vector<Eigen::VectorXd> steps;  // per input, the quantiser steps the encoder chose
  std::int64_t bits = 0;
};

/// Uniform decimation of every input at one kept rate.
struct DecimationRun {
  std::int64_t bits = 0, samples = 0;
  ErrorSum error;
};

DecimationRun RunDecimation(const std::vector<RateDistortionInput>& inputs, const std::vector<Eigen::VectorXd>& steps,
                            double keep_rate_hz) {
  DecimationRun run;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const RateDistortionInput& in = inputs[i];
    BaselineCoding coding = CodeUniformDecimation(in.channels, in.rate_hz, keep_rate_hz, steps[i], in.output_map);
    run.bits += coding.bits;
    run.samples += coding.samples;
    run.error.Add(MarkerError(in, std::move(coding.decoded)));
  }
  return run;
}

/// The kept rate whose pooled bits come nearest the target: bisection (geometric, since bits
/// grow roughly linearly with the rate over decades) on the rate, evaluations cached by the
/// grid sizes they produce. Stops within 0.5 % of the target, or when the bracket has closed
/// on one change of grid; the nearest of all evaluated points is taken (the nearest
/// achievable when no grid comes within 2 %).
std::pair<double, DecimationRun> MatchDecimationBits(const std::vector<RateDistortionInput>& inputs,
                                                     const std::vector<Eigen::VectorXd>& steps, std::int64_t target) {
  std::map<std::vector<int>, DecimationRun> cache;
  auto grid = [&](double rate) {
    std::vector<int> sizes;
    for (const RateDistortionInput& in : inputs)
      sizes.push_back(static_cast<int>(UniformGridFrames(static_cast<int>(in.channels.rows()), in.rate_hz, rate).size()));
    return sizes;
  };
  auto evaluate = [&](double rate) -> const DecimationRun& {
    auto key = grid(rate);
    auto it = cache.find(key);
    if (it == cache.end()) it = cache.emplace(key, RunDecimation(inputs, steps, rate)).first;
    return it->second;
  };
  double best_rate = 0;
  const DecimationRun* best = nullptr;
  auto consider = [&](double rate, const DecimationRun& run) {
    if (best == nullptr || std::abs(run.bits - target) < std::abs(best->bits - target)) {
      best = &run;
      best_rate = rate;
    }
  };
  double lo = 1e-6, hi = 0;
  for (const RateDistortionInput& in : inputs) hi = std::max(hi, in.rate_hz);
  const DecimationRun& at_lo = evaluate(lo);
  consider(lo, at_lo);
  if (at_lo.bits < target) {
    const DecimationRun& at_hi = evaluate(hi);
    consider(hi, at_hi);
    if (at_hi.bits > target) {
      // Every grid change is found before the bracket shrinks below a relative 1e-9.
      for (int iteration = 0; iteration < 80 && hi / lo > 1 + 1e-9; ++iteration) {
        if (std::abs(best->bits - target) <= 0.005 * static_cast<double>(target)) break;
        const double mid = std::sqrt(lo * hi);
        const DecimationRun& run = evaluate(mid);
        consider(mid, run);
        (run.bits < target ? lo : hi) = mid;
      }
    }
  }
  // Report the rate as the realised mean grid rate, (n − 1) / span pooled over inputs.
  double gaps = 0, span_s = 0;
  const std::vector<int> sizes = grid(best_rate);
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    gaps += sizes[i] - 1;
    span_s += static_cast<double>(inputs[i].channels.rows() - 1) / inputs[i].rate_hz;
  }
  return {gaps / span_s, *best};
}

std::string Format(double v) {
  if (std::isnan(v)) return "nan";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.10g", v);
  return buffer;
}

}  // namespace

std::vector<RateDistortionPoint> SweepRateDistortion(const std::vector<RateDistortionInput>& inputs,
                                                     const SweepOptions& options) {
  Validate(inputs);
  const std::string basis(ToString(inputs.front().header.basis));
  double seconds = 0;
  for (const RateDistortionInput& in : inputs) seconds += Seconds(in);
  std::vector<RateDistortionPoint> points;
  auto emit = [&](RateDistortionPoint p) {
    points.push_back(std::move(p));
    if (options.progress) options.progress(points.back());
  };

  // Via points at every bound.
  std::vector<ViaPointRun> via_runs;
  for (double bound : options.error_bounds) {
    ViaPointRun run;
    std::int64_t arrays = 0;
    ErrorSum error;
    bool within_bound = true;
    for (const RateDistortionInput& in : inputs) {
      EncoderOptions encoder;
      encoder.extraction.error_bound = bound;
      encoder.extraction.refine_times = options.refine_times;
      encoder.extraction.error.measure = options.measure;
      encoder.extraction.error.channels_per_point = 3;
      encoder.extraction.error.output_map = in.output_map;
      encoder.header = in.header;
      if (encoder.header.channel_names.empty())
        for (Eigen::Index c = 0; c < in.channels.cols(); ++c)
          encoder.header.channel_names.push_back(std::string("c").append(std::to_string(c + 1)));
      encoder.header.duration_s = Seconds(in);
      const double start_s = in.header.start_time_s;
      const EncodeResult result = EncodeTrajectory(in.channels, in.rate_hz, start_s, encoder);
      StreamSize size;
      EncodeViaPointStream(result.stream, &size);
      const Eigen::MatrixXd decoded =
          MinJerkSpline(Dequantise(result.stream)).Sample(in.rate_hz, start_s, static_cast<int>(in.channels.rows()));
      run.bits += size.payload_bits;
      run.steps.push_back(result.stream.header.quantiser_steps);
      arrays += result.stream.array_count();
      within_bound = within_bound && result.within_bound;
      error.Add(MarkerError(in, decoded));
    }
    RateDistortionPoint point = MakePoint("viapoints", basis, bound, run.bits, arrays, seconds, error);
    point.within_bound = within_bound;
    emit(std::move(point));
    via_runs.push_back(std::move(run));
  }

  // Raw floats, once.
  {
    std::int64_t bits = 0, samples = 0;
    ErrorSum error;
    for (const RateDistortionInput& in : inputs) {
      BaselineCoding coding = CodeRawFloat(in.channels, in.rate_hz);
      bits += coding.bits;
      samples += coding.samples;
      error.Add(MarkerError(in, std::move(coding.decoded)));
    }
    emit(MakePoint("raw-float", basis, 0.0, bits, samples, seconds, error));
  }

  // Uniform decimation at each via-point bit budget, with the same quantiser steps.
  for (const ViaPointRun& via : via_runs) {
    const auto [keep_rate_hz, run] = MatchDecimationBits(inputs, via.steps, via.bits);
    emit(MakePoint("decimation", basis, keep_rate_hz, run.bits, run.samples, seconds, run.error));
  }

  // FAP-style at every step (mm; coefficient channels through the map's column norms).
  for (double step_mm : options.fap_steps) {
    std::int64_t bits = 0, samples = 0;
    ErrorSum error;
    for (const RateDistortionInput& in : inputs) {
      Eigen::VectorXd steps = Eigen::VectorXd::Constant(in.channels.cols(), step_mm);
      if (in.output_map.size() != 0)
        for (Eigen::Index c = 0; c < steps.size(); ++c) {
          const double norm = in.output_map.col(c).norm();
          if (norm > 0) steps[c] = step_mm / norm;
        }
      BaselineCoding coding = CodeFapStyle(in.channels, in.rate_hz, options.fap_rate_hz, steps);
      bits += coding.bits;
      samples += coding.samples;
      error.Add(MarkerError(in, std::move(coding.decoded)));
    }
    emit(MakePoint("fap", basis, step_mm, bits, samples, seconds, error));
  }
  return points;
}

double BitRateAtError(const std::vector<RateDistortionPoint>& points, const std::string& method,
                      const std::string& basis, double rms_error_mm) {
  std::vector<std::pair<double, double>> curve;  // (rms error, bits per second)
  for (const RateDistortionPoint& p : points)
    if (p.method == method && p.basis == basis && std::isfinite(p.rms_error_mm) && p.bits_per_second > 0 &&
        std::isfinite(p.bits_per_second))
      curve.emplace_back(p.rms_error_mm, p.bits_per_second);
  if (curve.empty() || !std::isfinite(rms_error_mm)) return kNaN;
  std::sort(curve.begin(), curve.end());
  if (rms_error_mm < curve.front().first || rms_error_mm > curve.back().first) return kNaN;
  for (std::size_t i = 0; i + 1 < curve.size(); ++i) {
    const auto [e0, b0] = curve[i];
    const auto [e1, b1] = curve[i + 1];
    if (rms_error_mm > e1) continue;
    const double w = e1 > e0 ? (rms_error_mm - e0) / (e1 - e0) : 0.0;
    return std::exp((1 - w) * std::log(b0) + w * std::log(b1));
  }
  return curve.back().second;  // a single point, exactly at the error asked for
}

void WriteRateDistortionCsv(const std::filesystem::path& path, const std::vector<RateDistortionPoint>& points) {
  base::AtomicOutputFile out(path);
  {
    std::ofstream stream(out.temp_path(), std::ios::binary);
    if (!stream) throw InputError(path.string(), "", "cannot create the file");
    stream << "method,basis,parameter,bits_per_second,rms_error_mm,max_error_mm,arrays_per_second,bits,seconds,"
              "within_bound\n";
    for (const RateDistortionPoint& p : points)
      stream << p.method << ',' << p.basis << ',' << Format(p.parameter) << ',' << Format(p.bits_per_second) << ','
             << Format(p.rms_error_mm) << ',' << Format(p.max_error_mm) << ',' << Format(p.arrays_per_second) << ','
             << p.bits << ',' << Format(p.seconds) << ',' << (p.within_bound ? 1 : 0) << '\n';
    stream.close();
    if (!stream) throw InputError(path.string(), "", "cannot write the file");
  }
  out.Commit();
}

}  // namespace viaface::codex
