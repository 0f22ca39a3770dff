// Speech from [LSP, log RMS] frames: a source–filter (LPC vocoder) synthesis in the manner of
// Atal & Hanauer (1971) and Markel & Gray (1976, ch. 10), with LSP interpolation between frames
// (Itakura 1975; Soong & Juang 1984), and the Fujisaki (1984) F0 contour.
//
// Chain, at synthesis_rate_hz: excitation e[n] (zero-mean unit-power pulse train at F0, and
// Gaussian noise, mixed by the voicing) → × gain → 1/A(z) (re-derived every subframe) →
// de-emphasis 1/(1 − k z⁻¹) → 50 Hz high-pass → resampled to output_rate_hz → soft-limited.
#include "viaface/acoustics/speech_synthesis.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <string>

#include "viaface/acoustics/lpc.h"
#include "viaface/base/error.h"
#include "viaface/corpus/audio_resampling.h"

namespace viaface::acoustics {
namespace {

constexpr double kPi = std::numbers::pi;
/// Samples above kLimiterKnee in magnitude are compressed smoothly towards 1 (a rational knee,
/// knee + room · u / (1 + u), which meets the line at the knee with slope 1 and approaches 1
/// only asymptotically, unlike tanh, which is 1.0f from 9 rooms up), so
/// a loud frame never clips: a pulse-excited vowel has a higher crest factor than natural
/// speech, and at the loudest levels a corpus holds its peaks pass full scale (measured: 590 of
/// 39,733 samples at ±1 with a hard clip, for frames at the training speech's 99.9th percentile).
constexpr float kLimiterKnee = 0.9f;
float SoftLimit(float x) {
  const float m = std::abs(x);
  if (m <= kLimiterKnee) return x;
  const float room = 1.0f - kLimiterKnee;
  const float u = (m - kLimiterKnee) / room;
  return std::copysign(kLimiterKnee + room * (u / (1.0f + u)), x);
}
constexpr double kSilentLogRms = -12.0;                 // AnalysisOptions::log_rms_floor: a NaN gain is silence
constexpr double kMinLogRms = -30.0, kMaxLogRms = 0.0;  // 0: RMS at full scale
constexpr double kMinF0Hz = 30.0, kMaxF0Hz = 1000.0;
/// A filter state beyond this is not speech: only a numerically broken filter gets there (the
/// output is clipped to ±1 anyway); the state is then reset so it cannot grow to infinity.
constexpr double kStateLimit = 1e4;

/// Standard normal deviates from std::mt19937_64 by the Box–Muller transform (Box & Muller
/// 1958), written out so the noise is the same with every standard library
/// (std::normal_distribution's algorithm is implementation-defined).
class GaussianNoise {
 public:
  explicit GaussianNoise(std::uint64_t seed) : rng_(seed) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - static_cast<double>(rng_() >> 11) * 0x1.0p-53;  // (0, 1]
    const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;        // [0, 1)
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2 * kPi * u2);
    has_spare_ = true;
    return r * std::cos(2 * kPi * u2);
  }

 private:
  std::mt19937_64 rng_;
  double spare_ = 0;
  bool has_spare_ = false;
};

/// A biquad in direct form I, coefficients normalised by a0.
struct Biquad {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
  double corner_hz = 0;
  double x1 = 0, x2 = 0, y1 = 0, y2 = 0;

  /// 2nd-order Butterworth high-pass (Q = 1/√2) by the bilinear transform, as in
  /// Bristow-Johnson's "Audio EQ Cookbook".
  static Biquad HighPass(double corner_hz, double rate_hz) {
    const double w0 = 2 * kPi * corner_hz / rate_hz, alpha = std::sin(w0) / std::sqrt(2.0), c = std::cos(w0);
    const double a0 = 1 + alpha;
    Biquad q;
    q.b0 = (1 + c) / 2 / a0;
    q.b1 = -(1 + c) / a0;
    q.b2 = (1 + c) / 2 / a0;
    q.a1 = -2 * c / a0;
    q.a2 = (1 - alpha) / a0;
    q.corner_hz = corner_hz;
    return q;
  }
  double operator()(double x) {
    const double y = b0 * x + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
    x2 = x1, x1 = x, y2 = y1, y1 = y;
    return y;
  }
  /// |H(e^{jω})|².
  double PowerResponse(double w) const {
    const std::complex<double> z1 = std::polar(1.0, -w), z2 = z1 * z1;
    return std::norm(b0 + b1 * z1 + b2 * z2) / std::norm(1.0 + a1 * z1 + a2 * z2);
  }
};

/// |A(e^{jω})|² for a = [1, a1 … ap], step = e^{−jω}.
double PolynomialPower(const Eigen::VectorXd& a, std::complex<double> step) {
  std::complex<double> z = 1.0, sum = 0.0;
  for (Eigen::Index k = 0; k < a.size(); ++k) {
    sum += a(k) * z;
    z *= step;
  }
  return std::norm(sum);
}

/// Power of the all-pole process 1/B(z) driven by unit-variance white noise, r(0) = 1 / Π(1 − k_i²)
/// with k_i the reflection coefficients of B found by the step-down recursion (Markel & Gray
/// 1976, §5.3; Makhoul 1975, eq. 42). NaN when B is not minimum phase.
double AllPoleNoisePower(std::vector<double> b) {
  double product = 1;
  for (int i = static_cast<int>(b.size()) - 1; i >= 1; --i) {
    const double k = b[i] / b[0];
    if (!(std::abs(k) < 1.0)) return std::numeric_limits<double>::quiet_NaN();
    product *= 1.0 - k * k;
    std::vector<double> next(i);
    for (int j = 0; j < i; ++j) next[j] = (b[j] / b[0] - k * b[i - j] / b[0]) / (1.0 - k * k);
    b = std::move(next);
  }
  return 1.0 / product;
}

/// Output power of the chain 1/A(z) · de-emphasis · high-pass per unit of excitation power.
/// White noise: the exact power of the all-pole part 1/(A(z)(1 − k z⁻¹)), less what the
/// high-pass removes — an integral over the few hundred Hz where the high-pass acts, on a fine
/// grid (a resonance a few Hz wide would slip between the points of a coarse grid over the
/// whole band). Zero-mean pulse train at F0: its power sits in equal lines at the harmonics
/// h·F0, h ≥ 1, so the output power is the mean of |H|² there — exact in the steady state, by
/// Parseval.
class ChainPower {
 public:
  ChainPower(double rate_hz, double pre_emphasis, const Biquad* high_pass) : rate_hz_(rate_hz), k_(pre_emphasis) {
    if (!high_pass) return;
    high_pass_ = *high_pass;
    has_high_pass_ = true;
    // Above 8 corners the high-pass passes all but 1/(1 + 8⁴) ≈ 0.02 % of the power.
    band_ = std::min(kPi, 2 * kPi * 8 * high_pass->corner_hz / rate_hz);
    for (int i = 0; i < kBandGrid; ++i) {
      const double w = band_ * (i + 0.5) / kBandGrid;
      removed_weight_[i] = DeEmphasisPower(w) * (1.0 - high_pass_.PowerResponse(w));
      band_step_[i] = std::polar(1.0, -w);
    }
  }
  double Noise(const Eigen::VectorXd& a) const {
    std::vector<double> b(a.size() + 1, 0.0);  // A(z) (1 − k z⁻¹)
    for (Eigen::Index i = 0; i < a.size(); ++i) {
      b[i] += a(i);
      b[i + 1] -= k_ * a(i);
    }
    double total = AllPoleNoisePower(std::move(b));
    if (!std::isfinite(total)) return GridNoise(a);
    if (has_high_pass_) {
      double removed = 0;
      for (int i = 0; i < kBandGrid; ++i) removed += removed_weight_[i] / PolynomialPower(a, band_step_[i]);
      total -= removed * band_ / kBandGrid / kPi;  // the mean over (0, π) of |H|² (1 − |HP|²)
    }
    return std::max(total, 1e-30);
  }
  double Pulses(const Eigen::VectorXd& a, double f0_hz) const {
    const double w0 = 2 * kPi * f0_hz / rate_hz_;
    const int harmonics = std::max(1, static_cast<int>(std::floor((kPi - 1e-9) / w0)));
    const std::complex<double> step = std::polar(1.0, -w0);
    std::complex<double> harmonic = 1.0;
    double sum = 0;
    for (int h = 1; h <= harmonics; ++h) {
      harmonic *= step;  // e^{−j h ω0}
      sum += Fixed(h * w0) / PolynomialPower(a, harmonic);
    }
    return sum / harmonics;
  }

 private:
  static constexpr int kBandGrid = 512;
  double DeEmphasisPower(double w) const { return 1.0 / (1.0 - 2.0 * k_ * std::cos(w) + k_ * k_); }
  /// |de-emphasis · high-pass|² at ω.
  double Fixed(double w) const { return DeEmphasisPower(w) * (has_high_pass_ ? high_pass_.PowerResponse(w) : 1.0); }
  /// The mean of |H|² over a 4096-point grid: the fallback should A(z)(1 − k z⁻¹) fail the
  /// step-down test in rounding.
  double GridNoise(const Eigen::VectorXd& a) const {
    constexpr int kGrid = 4096;
    double sum = 0;
    for (int i = 0; i < kGrid; ++i) {
      const double w = kPi * (i + 0.5) / kGrid;
      sum += Fixed(w) / PolynomialPower(a, std::polar(1.0, -w));
    }
    return sum / kGrid;
  }

  double rate_hz_, k_;
  Biquad high_pass_;
  bool has_high_pass_ = false;
  double band_ = 0;
  std::array<double, kBandGrid> removed_weight_{};
  std::array<std::complex<double>, kBandGrid> band_step_{};
};

/// Adds amplitude · (a unit-energy band-limited impulse at fractional sample `instant`) to x:
/// sinc(n − instant) under a raised-cosine window of half-width kPulseHalfWidth, scaled to unit
/// energy (the window takes a little of the energy near Nyquist).
constexpr int kPulseHalfWidth = 8;
void AddSincPulse(std::vector<double>& x, double instant, double amplitude) {
  const auto first = static_cast<long>(std::ceil(instant - kPulseHalfWidth));
  const auto last = static_cast<long>(std::floor(instant + kPulseHalfWidth));
  double taps[2 * kPulseHalfWidth + 1];
  double energy = 0;
  int count = 0;
  for (long n = first; n <= last && count < 2 * kPulseHalfWidth + 1; ++n, ++count) {
    const double d = static_cast<double>(n) - instant;
    const double sinc = std::abs(d) < 1e-12 ? 1.0 : std::sin(kPi * d) / (kPi * d);
    const double window = 0.5 * (1.0 + std::cos(kPi * d / kPulseHalfWidth));
    taps[count] = sinc * window;
    energy += taps[count] * taps[count];
  }
  const double scale = amplitude / std::sqrt(energy);
  for (int i = 0; i < count; ++i) {
    const long n = first + i;
    if (n >= 0 && n < static_cast<long>(x.size())) x[n] += scale * taps[i];
  }
}

/// Linear interpolation of per-frame values at fractional frame position u (clamped to the ends).
struct FramePosition {
  Eigen::Index i0 = 0, i1 = 0;
  double w = 0;
  FramePosition(double u, Eigen::Index frames) {
    u = std::clamp(u, 0.0, static_cast<double>(frames - 1));
    i0 = static_cast<Eigen::Index>(std::floor(u));
    i1 = std::min(i0 + 1, frames - 1);
    w = u - static_cast<double>(i0);
  }
  double operator()(const std::vector<double>& v) const { return (1 - w) * v[i0] + w * v[i1]; }
};

void CheckSynthesisInputs(const Eigen::MatrixXd& frames, const ExcitationTrack& ex, const SynthesisOptions& o) {
  const auto fail = [](const std::string& cause) { throw InputError("", "speech synthesis", cause); };
  if (frames.cols() < 2) fail("the parameter frames need at least one LSP and the log RMS");
  const Eigen::Index f = frames.rows();
  if (static_cast<Eigen::Index>(ex.f0_hz.size()) != f || static_cast<Eigen::Index>(ex.voicing.size()) != f) {
    fail(std::to_string(f) + " parameter frames but " + std::to_string(ex.f0_hz.size()) + " F0 and " +
         std::to_string(ex.voicing.size()) + " voicing values");
  }
  if (!(ex.frame_rate_hz > 0) || !std::isfinite(ex.frame_rate_hz)) fail("the frame rate must be > 0");
  if (o.synthesis_rate_hz < 8000 || o.output_rate_hz <= 0) {
    fail("the synthesis rate must be ≥ 8000 Hz and the output rate > 0");
  }
  if (!(o.subframe_s > 0) || !(o.pre_emphasis >= 0 && o.pre_emphasis < 1)) {
    fail("subframe_s must be > 0 and pre_emphasis in [0, 1)");
  }
  if (!(o.min_lsp_gap > 0) || static_cast<double>(frames.cols()) * o.min_lsp_gap >= kPi) {
    fail("min_lsp_gap must be > 0 and fit p + 1 times in (0, π)");
  }
  if (!(o.high_pass_hz >= 0) || o.high_pass_hz >= 0.25 * o.synthesis_rate_hz) {
    fail("high_pass_hz must be in [0, synthesis rate / 4)");
  }
}

}  // namespace

void AllPoleFilter(const Eigen::VectorXd& lpc, double gain, const float* input, float* output, int count,
                   std::vector<double>* memory) {
  const int p = std::max(0, static_cast<int>(lpc.size()) - 1);  // an empty lpc: gain only
  std::vector<double> local;
  std::vector<double>& m = memory ? *memory : local;
  if (static_cast<int>(m.size()) != p) m.resize(p, 0.0);
  const double a0 = lpc.size() > 0 ? lpc(0) : 1.0;
  for (int n = 0; n < count; ++n) {
    double y = gain * input[n];
    for (int k = 1; k <= p; ++k) y -= lpc(k) * m[k - 1];
    y /= a0;
    for (int k = p - 1; k > 0; --k) m[k] = m[k - 1];
    if (p > 0) m[0] = y;
    output[n] = static_cast<float>(y);
  }
}

corpus::Audio SynthesiseSpeech(const Eigen::MatrixXd& frames, const ExcitationTrack& excitation,
                               const SynthesisOptions& options) {
  CheckSynthesisInputs(frames, excitation, options);
  const Eigen::Index frame_count = frames.rows();
  const int p = static_cast<int>(frames.cols()) - 1;
  const double fs = options.synthesis_rate_hz, frame_rate = excitation.frame_rate_hz;
  const double duration_s = static_cast<double>(frame_count) / frame_rate;
  corpus::Audio out;
  out.rate_hz = options.output_rate_hz;
  const auto output_samples = static_cast<std::size_t>(std::llround(duration_s * options.output_rate_hz));
  if (frame_count == 0) return out;

  // Per-frame parameters made safe: stable LSPs, bounded gains, F0 only where voiced.
  std::vector<Eigen::VectorXd> lsp(frame_count);
  std::vector<double> log_rms(frame_count), voicing(frame_count), f0(frame_count);
  for (Eigen::Index f = 0; f < frame_count; ++f) {
    lsp[f] = StabiliseLsp(frames.row(f).head(p).transpose(), options.min_lsp_gap);
    const double g = frames(f, p);
    log_rms[f] = std::isnan(g) ? kSilentLogRms : std::clamp(g, kMinLogRms, kMaxLogRms);
    const double v = excitation.voicing[f], pitch = excitation.f0_hz[f];
    const bool has_pitch = std::isfinite(pitch) && pitch > 0;
    voicing[f] = has_pitch && !std::isnan(v) ? std::clamp(v, 0.0, 1.0) : 0.0;
    f0[f] = has_pitch ? std::clamp(pitch, kMinF0Hz, std::min(kMaxF0Hz, fs / 4)) : 0.0;
  }
  // Unvoiced frames take the F0 of the nearest voiced frame, so F0 does not glide through zero
  // at voicing onsets and offsets (the pulses' weight is fading there anyway).
  {
    std::vector<Eigen::Index> previous(frame_count), next(frame_count);
    Eigen::Index last = -1;
    for (Eigen::Index f = 0; f < frame_count; ++f) previous[f] = last = voicing[f] > 0 ? f : last;
    last = -1;
    for (Eigen::Index f = frame_count - 1; f >= 0; --f) next[f] = last = voicing[f] > 0 ? f : last;
    std::vector<double> filled(frame_count);
    for (Eigen::Index f = 0; f < frame_count; ++f) {
      const Eigen::Index a = previous[f], b = next[f];
      if (voicing[f] > 0)
        filled[f] = f0[f];
      else if (a >= 0 && (b < 0 || f - a <= b - f))
        filled[f] = f0[a];
      else if (b >= 0)
        filled[f] = f0[b];
      else
        filled[f] = f0[f] > 0 ? f0[f] : 100.0;  // nothing voiced: irrelevant, but finite
    }
    f0 = std::move(filled);
  }

  const auto n_samples = static_cast<std::size_t>(std::llround(duration_s * fs));
  if (n_samples == 0) {
    out.samples.assign(output_samples, 0.0f);
    return out;
  }
  std::vector<float> signal(n_samples);

  // Excitation, per sample: F0 and voicing interpolated linearly between frame centres.
  std::vector<double> increment(n_samples), voiced(n_samples);  // F0 / fs (cycles per sample), voicing
  for (std::size_t n = 0; n < n_samples; ++n) {
    const FramePosition at(static_cast<double>(n) * frame_rate / fs, frame_count);
    increment[n] = at(f0) / fs;
    voiced[n] = at(voicing);
  }
  // Pulses of energy T0 = fs / F0 (so the train has unit power) at the exact, fractional
  // instants where the phase ∫F0 dt completes a cycle, each a windowed sinc so that its
  // position is not rounded to a sample: rounding would jitter the period by up to a sample
  // (2 % at 200 Hz), which blurs the harmonics and the period.
  std::vector<double> pulses(n_samples, 0.0);
  double phase = 0.0;
  for (std::size_t n = 1; n < n_samples; ++n) {
    const double step = 0.5 * (increment[n - 1] + increment[n]);
    phase += step;
    if (phase < 1.0) continue;
    phase -= std::floor(phase);
    const double instant = static_cast<double>(n) - phase / step;  // samples
    AddSincPulse(pulses, instant, std::sqrt(1.0 / increment[n]));
  }
  GaussianNoise noise(options.noise_seed);
  for (std::size_t n = 0; n < n_samples; ++n) {
    // The train's mean (1/√T0) removed, since de-emphasis would multiply its DC line by ~1100 in
    // power, and rescaled by 1/√(1 − 1/T0) to keep unit power in the harmonics.
    const double pulse = (pulses[n] - std::sqrt(increment[n])) / std::sqrt(1.0 - increment[n]);
    const double white = noise();
    // Amplitude weights √v and √(1 − v) keep the excitation at unit power for every mix, which
    // the gain below assumes (v·pulses + (1 − v)·noise would lose up to 3 dB at v = ½).
    signal[n] = static_cast<float>(std::sqrt(voiced[n]) * pulse + std::sqrt(1.0 - voiced[n]) * white);
  }

  // The filter, re-derived every subframe from LSPs interpolated at the subframe's centre.
  std::optional<Biquad> high_pass;
  if (options.high_pass_hz > 0) high_pass = Biquad::HighPass(options.high_pass_hz, fs);
  const ChainPower power(fs, options.pre_emphasis, high_pass ? &*high_pass : nullptr);
  const auto subframe = static_cast<std::size_t>(std::max(1L, std::lround(options.subframe_s * fs)));
  std::vector<double> memory(p, 0.0);
  Eigen::VectorXd last_stable = Eigen::VectorXd::Zero(p + 1);
  last_stable(0) = 1.0;
  for (std::size_t start = 0; start < n_samples; start += subframe) {
    const std::size_t count = std::min(subframe, n_samples - start);
    const double centre = static_cast<double>(start) + 0.5 * static_cast<double>(count);
    const FramePosition at(centre * frame_rate / fs, frame_count);
    const Eigen::VectorXd mixed = StabiliseLsp((1 - at.w) * lsp[at.i0] + at.w * lsp[at.i1], options.min_lsp_gap);
    Eigen::VectorXd a = LspToLpc(mixed);
    if (IsStableLpc(a))
      last_stable = a;
    else
      a = last_stable;
    const double v = at(voicing);
    double chain = 0;
    if (v < 1) chain += (1 - v) * power.Noise(a);
    if (v > 0) chain += v * power.Pulses(a, at(f0));
    const double gain = std::exp(at(log_rms)) / std::sqrt(std::max(chain, 1e-300));
    AllPoleFilter(a, gain, signal.data() + start, signal.data() + start, static_cast<int>(count), &memory);
    const bool runaway = std::any_of(memory.begin(), memory.end(),
                                     [](double y) { return !std::isfinite(y) || std::abs(y) > kStateLimit; });
    if (runaway) std::fill(memory.begin(), memory.end(), 0.0);
  }
  const auto limit = static_cast<float>(kStateLimit);
  for (float& s : signal) s = std::isfinite(s) ? std::clamp(s, -limit, limit) : 0.0f;

  if (options.pre_emphasis > 0) DeEmphasiseInPlace(signal, options.pre_emphasis);
  if (high_pass) {
    for (float& s : signal) s = static_cast<float>((*high_pass)(s));
  }

  corpus::Audio synthesised{options.synthesis_rate_hz, std::move(signal)};
  out = options.output_rate_hz == options.synthesis_rate_hz
            ? std::move(synthesised)
            : corpus::ResampleAudio(synthesised, options.output_rate_hz);
  out.samples.resize(output_samples, 0.0f);
  for (float& s : out.samples) s = std::isfinite(s) ? SoftLimit(s) : 0.0f;
  return out;
}

std::vector<double> FujisakiContour(int frame_count, double frame_rate_hz, double start_time_s,
                                    const std::vector<double>& phrase_starts_s,
                                    const std::vector<AccentCommand>& accents, const ContourOptions& o) {
  if (!(o.base_f0_hz > 0) || !std::isfinite(o.base_f0_hz)) {
    throw InputError("", "F0 contour", "base_f0_hz must be finite and > 0");
  }
  if (!(frame_rate_hz > 0) || !std::isfinite(frame_rate_hz)) {
    throw InputError("", "F0 contour", "frame_rate_hz must be finite and > 0");
  }
  // Phrase control: the impulse response of a critically damped 2nd-order system; accent
  // control: the step response of another, clipped at γ (Fujisaki & Hirose 1984, eqs. 1–3).
  const auto phrase = [&](double t) { return t >= 0 ? o.alpha * o.alpha * t * std::exp(-o.alpha * t) : 0.0; };
  const auto accent = [&](double t) {
    return t >= 0 ? std::min(1.0 - (1.0 + o.beta * t) * std::exp(-o.beta * t), o.accent_ceiling) : 0.0;
  };
  std::vector<double> f0(std::max(frame_count, 0));
  const double log_base = std::log(o.base_f0_hz);
  for (int f = 0; f < frame_count; ++f) {
    const double t = start_time_s + f / frame_rate_hz;
    double log_f0 = log_base;
    for (double t0 : phrase_starts_s) {
      if (std::isfinite(t0)) log_f0 += o.phrase_amplitude * phrase(t - t0);
    }
    for (const AccentCommand& a : accents) {
      if (!std::isfinite(a.start_s) || !std::isfinite(a.end_s)) continue;
      const double t1 = std::min(a.start_s, a.end_s), t2 = std::max(a.start_s, a.end_s);
      log_f0 += o.accent_amplitude * (accent(t - t1) - accent(t - t2));
    }
    f0[f] = std::exp(log_f0);
  }
  return f0;
}

}  // namespace viaface::acoustics
