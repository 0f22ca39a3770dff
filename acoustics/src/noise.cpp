#include "viaface/acoustics/noise.h"

#include <unsupported/Eigen/FFT>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <string>

#include "viaface/acoustics/speech_level.h"
#include "viaface/base/error.h"

namespace viaface::acoustics {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr std::size_t kWelchFrame = 1024;
constexpr std::size_t kWelchHop = kWelchFrame / 2;

/// A uniform double in [0, 1) from the top 53 bits of one mt19937_64 draw: exact and portable.
double Uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

/// Standard normal samples by the Box–Muller transform (Box & Muller 1958):
/// z0 = √(−2 ln u1) cos 2πu2, z1 = √(−2 ln u1) sin 2πu2 for independent uniforms, u1 ∈ (0, 1].
std::vector<double> StandardNormal(std::size_t count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<double> z(count);
  for (std::size_t i = 0; i < count; i += 2) {
    const double u1 = 1.0 - Uniform(rng), u2 = Uniform(rng);
    const double r = std::sqrt(-2.0 * std::log(u1));
    z[i] = r * std::cos(2 * kPi * u2);
    if (i + 1 < count) z[i + 1] = r * std::sin(2 * kPi * u2);
  }
  return z;
}

void CheckFinite(std::span<const float> x, const std::string& place) {
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) throw InputError("", place, "sample " + std::to_string(i) + " is not finite");
  }
}

double MeanSquare(std::span<const float> x) {
  double sum = 0.0;
  for (float v : x) sum += static_cast<double>(v) * v;
  return x.empty() ? 0.0 : sum / static_cast<double>(x.size());
}

/// Welch's average of |X_k|², k = 0 … 512, over all frames of all signals (see SpeechShapedNoise).
std::vector<double> LongTermAverageSpectrum(const std::vector<std::vector<float>>& signals) {
  const std::string place = "speech-shaped noise";
  std::vector<double> window(kWelchFrame);
  for (std::size_t i = 0; i < kWelchFrame; ++i) window[i] = 0.5 - 0.5 * std::cos(2 * kPi * i / kWelchFrame);
  Eigen::FFT<double> fft;
  std::vector<double> frame(kWelchFrame);
  std::vector<std::complex<double>> spectrum;
  std::vector<double> power(kWelchFrame / 2 + 1, 0.0);
  std::size_t frames = 0;
  for (std::size_t s = 0; s < signals.size(); ++s) {
    const std::vector<float>& x = signals[s];
    CheckFinite(x, place + ": speech " + std::to_string(s));
    if (x.empty()) continue;
    for (std::size_t start = 0; start == 0 || start + kWelchFrame <= x.size(); start += kWelchHop) {
      for (std::size_t i = 0; i < kWelchFrame; ++i) {
        frame[i] = start + i < x.size() ? window[i] * x[start + i] : 0.0;
      }
      fft.fwd(spectrum, frame);
      for (std::size_t k = 0; k < power.size(); ++k) power[k] += std::norm(spectrum[k]);
      ++frames;
    }
  }
  if (frames == 0) throw InputError("", place, "no speech samples");
  double total = 0.0;
  for (double& p : power) {
    p /= static_cast<double>(frames);
    total += p;
  }
  if (!(total > 0)) throw InputError("", place, "the speech is silent");
  return power;
}

}  // namespace

std::vector<float> WhiteNoise(std::size_t samples, std::uint64_t seed) {
  const std::vector<double> z = StandardNormal(samples, seed);
  std::vector<float> out(samples);
  for (std::size_t i = 0; i < samples; ++i) out[i] = static_cast<float>(kNoiseRms * z[i]);
  return out;
}

std::vector<float> SpeechShapedNoise(const std::vector<std::vector<float>>& speech, std::size_t samples,
                                     std::uint64_t seed) {
  const std::vector<double> ltas = LongTermAverageSpectrum(speech);
  if (samples == 0) return {};
  std::size_t n = kWelchFrame;
  while (n < samples) n *= 2;
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> spectrum;
  fft.fwd(spectrum, StandardNormal(n, seed));
  // Bin m of the long FFT is at Welch bin m · 1024 / n; real gains on m and n − m keep the
  // spectrum Hermitian, so the inverse is real.
  const double ratio = static_cast<double>(kWelchFrame) / static_cast<double>(n);
  for (std::size_t m = 0; m <= n / 2; ++m) {
    const double position = static_cast<double>(m) * ratio;
    const auto k = std::min(static_cast<std::size_t>(position), ltas.size() - 2);
    const double t = position - static_cast<double>(k);
    const double gain = std::sqrt((1 - t) * ltas[k] + t * ltas[k + 1]);
    spectrum[m] *= gain;
    if (m != 0 && m != n / 2) spectrum[n - m] *= gain;
  }
  std::vector<double> noise;
  fft.inv(noise, spectrum);
  double sum = 0.0;
  for (std::size_t i = 0; i < samples; ++i) sum += noise[i] * noise[i];
  const double rms = std::sqrt(sum / static_cast<double>(samples));
  std::vector<float> out(samples);
  // rms is 0 only if every kept sample is 0, which a nonzero LTAS makes impossible in practice.
  const double gain = rms > 0 ? kNoiseRms / rms : 0.0;
  for (std::size_t i = 0; i < samples; ++i) out[i] = static_cast<float>(gain * noise[i]);
  return out;
}

BabbleNoise Babble(const std::vector<std::vector<float>>& talkers, double rate_hz, std::size_t samples,
                   std::uint64_t seed) {
  if (talkers.empty()) throw InputError("", "babble", "no talkers");
  std::mt19937_64 rng(seed);
  BabbleNoise babble;
  std::vector<double> sum(samples, 0.0);
  std::vector<float> excerpt(samples);
  for (std::size_t t = 0; t < talkers.size(); ++t) {
    const std::vector<float>& x = talkers[t];
    const std::string place = "babble: talker " + std::to_string(t);
    if (x.empty()) throw InputError("", place, "no samples");
    CheckFinite(x, place);
    const auto offset = std::min(static_cast<std::size_t>(Uniform(rng) * static_cast<double>(x.size())), x.size() - 1);
    for (std::size_t i = 0; i < samples; ++i) excerpt[i] = x[(offset + i) % x.size()];
    double gain = 0.0;
    if (samples > 0) {
      try {
        gain = std::pow(10.0, (kBabbleTalkerLevelDb - ActiveSpeechLevel(excerpt, rate_hz).active_level_db) / 20);
      } catch (const InputError& e) {
        throw InputError("", place, e.cause());
      }
    }
    for (std::size_t i = 0; i < samples; ++i) sum[i] += gain * excerpt[i];
    babble.offsets.push_back(offset);
    babble.gains.push_back(gain);
  }
  babble.samples.assign(sum.begin(), sum.end());
  return babble;
}

SpeechInNoise MixAtSnr(std::span<const float> speech, std::span<const float> noise, double rate_hz, double snr_db) {
  const std::string place = "speech in noise";
  if (!std::isfinite(snr_db)) throw InputError("", place, "the SNR is not finite");
  if (noise.size() < speech.size()) {
    throw InputError("", place,
                     "the noise has " + std::to_string(noise.size()) + " samples, fewer than the speech's " +
                         std::to_string(speech.size()));
  }
  CheckFinite(speech, place + ": speech");
  const std::span<const float> span = noise.first(speech.size());
  CheckFinite(span, place + ": noise");
  SpeechLevel level;
  try {
    level = ActiveSpeechLevel(speech, rate_hz);
  } catch (const InputError& e) {
    throw InputError("", place + ": speech", e.cause());
  }
  const double noise_ms = MeanSquare(span);
  if (!(noise_ms > 0)) throw InputError("", place, "the noise is silent over the speech's span");

  SpeechInNoise out;
  out.noise_gain = std::pow(10.0, (level.active_level_db - snr_db - 10 * std::log10(noise_ms)) / 20);
  double peak = 0.0;
  for (std::size_t i = 0; i < speech.size(); ++i) {
    peak = std::max(peak, std::abs(speech[i] + out.noise_gain * span[i]));
  }
  if (peak > 1.0) {
    out.scale = 1.0 / peak;
    out.scaled = true;
  }
  // The two parts as they are in the mixture, each rounded to float like the mixture itself.
  std::vector<float> scaled_speech(speech.size()), scaled_noise(speech.size());
  out.mixed.resize(speech.size());
  for (std::size_t i = 0; i < speech.size(); ++i) {
    scaled_speech[i] = static_cast<float>(out.scale * speech[i]);
    scaled_noise[i] = static_cast<float>(out.scale * out.noise_gain * span[i]);
    out.mixed[i] = static_cast<float>(out.scale * (speech[i] + out.noise_gain * span[i]));
  }
  out.achieved_snr_db =
      ActiveSpeechLevel(scaled_speech, rate_hz).active_level_db - 10 * std::log10(MeanSquare(scaled_noise));
  return out;
}

}  // namespace viaface::acoustics
