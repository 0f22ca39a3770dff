#include "viaface/acoustics/speech_analysis.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "viaface/acoustics/lpc.h"
#include "viaface/base/error.h"
#include "viaface/corpus/audio_resampling.h"

namespace viaface::acoustics {
namespace {

/// 16-bit full scale is −32768/32768 … 32767/32768: anything this close to ±1 is at the rail.
constexpr float kFullScale = 0.9999f;

std::string Format(const char* format, double a, double b = 0, double c = 0) {
  char text[160];
  std::snprintf(text, sizeof text, format, a, b, c);
  return text;
}

/// LSFs of an autocorrelation-method fit. That fit is minimum phase in exact arithmetic, but a
/// nearly singular frame (a pure tone, a digital square wave) can leave a pole so close to the
/// circle that the zero search misses a pair: then the poles are pulled inwards by bandwidth
/// expansion, a_k ← γ^k a_k (which scales every pole radius by γ), until the search succeeds.
Eigen::VectorXd RobustLsp(Eigen::VectorXd a, double min_gap) {
  for (int attempt = 0; attempt < 8; ++attempt) {
    try {
      return StabiliseLsp(LpcToLsp(a), min_gap);
    } catch (const std::invalid_argument&) {
      double g = 1;
      for (int k = 1; k < a.size(); ++k) a[k] *= (g *= 0.98);
    }
  }
  Eigen::VectorXd spread(a.size() - 1);
  for (int i = 0; i < spread.size(); ++i) spread[i] = std::numbers::pi * (i + 1) / (spread.size() + 1);
  return StabiliseLsp(spread, min_gap);
}

}  // namespace

std::vector<std::string> SpeechParameterNames(int lpc_order) {
  std::vector<std::string> names;
  for (int i = 1; i <= lpc_order; ++i) names.push_back("lsp" + std::to_string(i));
  names.push_back("log_rms");
  return names;
}

SpeechParameters AnalyseSpeech(const corpus::Audio& audio, int frame_count, const std::string& name,
                               const AnalysisOptions& options) {
  assert(options.lpc_order >= 1 && options.analysis_rate_hz > 0 && options.frame_rate_hz > 0 &&
         options.window_s > 0 && options.lag_window_hz >= 0 && frame_count >= 0 &&
         "AnalyseSpeech: options out of range");
  assert(options.min_lsp_gap > 0 && (options.lpc_order + 1) * options.min_lsp_gap < std::numbers::pi);
  if (audio.samples.empty()) throw InputError(name, "", "the audio is empty");
  if (audio.rate_hz <= 0) throw InputError(name, "", "the audio has no sample rate");
  if (audio.duration_s() < options.window_s) {
    throw InputError(name, "", Format("the audio lasts %.4g s, shorter than one analysis window (%.4g s)",
                                      audio.duration_s(), options.window_s));
  }
  size_t clipped = 0;
  for (size_t i = 0; i < audio.samples.size(); ++i) {
    const float s = audio.samples[i];
    if (!std::isfinite(s)) {
      throw InputError(name, Format("sample %.0f (%.4f s)", static_cast<double>(i), i / double(audio.rate_hz)),
                       "the sample is not a number");
    }
    if (std::abs(s) >= kFullScale) ++clipped;
  }
  if (clipped * 100 > audio.samples.size()) {
    throw InputError(name, "",
                     Format("%.0f of %.0f samples (%.2g %%) are at full scale: the speech is clipped, and "
                            "LPC of clipped speech gives wrong spectra (record or normalise at a lower level)",
                            static_cast<double>(clipped), static_cast<double>(audio.samples.size()),
                            100.0 * clipped / audio.samples.size()));
  }

  const corpus::Audio resampled = corpus::ResampleAudio(audio, options.analysis_rate_hz);
  const double fs = resampled.rate_hz;
  const long long n = static_cast<long long>(resampled.samples.size());
  // Pre-emphasis lifts the high frequencies by about 6 dB/octave, offsetting the glottal source's
  // spectral tilt so the all-pole fit spends its poles on the formants (Markel & Gray 1976 §6.2).
  const std::vector<float> emphasised = PreEmphasise(resampled.samples, options.pre_emphasis);

  const int p = options.lpc_order;
  const int window = std::max(p + 1, static_cast<int>(std::lround(options.window_s * fs)));
  // The window LpcAutocorrelation applies, for the RMS: Hann sampled at the sample midpoints.
  std::vector<double> hann(window);
  double hann_power = 0;
  for (int i = 0; i < window; ++i) {
    hann[i] = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * (i + 0.5) / window);
    hann_power += hann[i] * hann[i];
  }

  SpeechParameters out;
  out.frame_rate_hz = options.frame_rate_hz;
  out.start_time_s = options.start_time_s;
  out.lpc_order = p;
  out.frames.resize(frame_count, p + 1);
  std::vector<float> raw(window), emph(window);
  bool any_sound = false;
  for (int f = 0; f < frame_count; ++f) {
    const double centre = (options.start_time_s + f / options.frame_rate_hz) * fs;
    const long long first = std::llround(centre - 0.5 * (window - 1));
    for (int j = 0; j < window; ++j) {
      const long long i = first + j;
      const bool inside = i >= 0 && i < n;
      raw[j] = inside ? resampled.samples[i] : 0.0f;
      emph[j] = inside ? emphasised[i] : 0.0f;
    }
    // RMS of the un-emphasised frame under the window, normalised by the window's own power so
    // that a steady signal gives its true RMS (a sinusoid of amplitude A: A/√2).
    double power = 0;
    for (int j = 0; j < window; ++j) power += (hann[j] * raw[j]) * (hann[j] * raw[j]);
    const double rms = std::sqrt(power / hann_power);
    const double log_rms = rms > 0 ? std::max(std::log(rms), options.log_rms_floor) : options.log_rms_floor;
    if (log_rms > options.log_rms_floor) any_sound = true;
    out.frames(f, p) = log_rms;
    const Eigen::VectorXd a = LpcAutocorrelation(emph, p, nullptr, fs, options.lag_window_hz);
    out.frames.row(f).head(p) = RobustLsp(a, options.min_lsp_gap).transpose();
  }
  if (frame_count > 0 && !any_sound) {
    throw InputError(name, "",
                     Format("the audio is silent: every one of the %.0f frames is below the log RMS floor (%.3g, "
                            "%.3g dBFS)",
                            frame_count, options.log_rms_floor, 20 * options.log_rms_floor / std::log(10.0)));
  }

  PitchOptions pitch = options.pitch;
  pitch.frame_rate_hz = options.frame_rate_hz;
  pitch.start_time_s = options.start_time_s;
  // 10 kHz is ample for F0 (parabolic interpolation resolves well below a sample) and cheaper
  // than the original rate; the tracker needs at least 8 kHz.
  if (resampled.rate_hz >= 8000) {
    out.pitch = TrackPitch(resampled, frame_count, pitch);
  } else {
    out.pitch = TrackPitch(audio.rate_hz >= 8000 ? audio : corpus::ResampleAudio(audio, 8000), frame_count, pitch);
  }
  return out;
}

}  // namespace viaface::acoustics
