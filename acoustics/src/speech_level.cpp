#include "viaface/acoustics/speech_level.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "viaface/base/error.h"

namespace viaface::acoustics {
namespace {

constexpr double kTimeConstantS = 0.03;  // P.56 envelope time constant
constexpr double kHangoverS = 0.2;       // P.56 hangover
constexpr double kMarginDb = 15.9;       // P.56 margin M
constexpr int kLowestExponent = -15;     // c_0 = 2^−15: the lowest threshold of a 16-bit meter

[[noreturn]] void Fail(const std::string& cause) { throw InputError("", "active speech level", cause); }

}  // namespace

SpeechLevel ActiveSpeechLevel(std::span<const float> samples, double rate_hz) {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) {
    Fail("the sample rate must be positive and finite, not " + std::to_string(rate_hz));
  }
  if (samples.empty()) Fail("no samples");
  double peak = 0.0;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (!std::isfinite(samples[i])) Fail("sample " + std::to_string(i) + " is not finite");
    peak = std::max(peak, static_cast<double>(std::abs(samples[i])));
  }
  if (peak == 0.0) Fail("no active speech (the signal is silent)");

  // Thresholds 2^j from 2^−15 up to 2^0, or to the first power of two ≥ the peak when it is
  // above 1, so that an input over full scale is still measured.
  const int highest = std::max(0, static_cast<int>(std::ceil(std::log2(peak))));
  const int count = highest - kLowestExponent + 1;
  std::vector<double> threshold(count);
  for (int j = 0; j < count; ++j) threshold[j] = std::ldexp(1.0, kLowestExponent + j);

  const double g = std::exp(-1.0 / (rate_hz * kTimeConstantS));
  const auto hangover = static_cast<std::int64_t>(std::floor(kHangoverS * rate_hz + 0.5));
  std::vector<std::int64_t> active(count, 0);
  // Samples since the envelope was last ≥ c_j; starting at the hangover means no hangover is
  // credited before the first crossing (as sv56 initialises it).
  std::vector<std::int64_t> since(count, hangover);
  double p = 0.0, q = 0.0, energy = 0.0;
  for (float sample : samples) {
    const double x = sample;
    energy += x * x;
    // Two cascaded one-pole smoothers of the rectified signal (P.56 Annex B, "envelope").
    p = g * p + (1 - g) * std::abs(x);
    q = g * q + (1 - g) * p;
    for (int j = 0; j < count; ++j) {
      if (q >= threshold[j]) {
        ++active[j];
        since[j] = 0;
      } else if (since[j] < hangover) {
        ++active[j];
        ++since[j];
      }
    }
  }

  const auto n = static_cast<double>(samples.size());
  const double long_term_db = 10 * std::log10(energy / n);
  const auto level_at = [&](int j) { return 10 * std::log10(energy / static_cast<double>(active[j])); };
  const auto excess_at = [&](int j) { return level_at(j) - 20 * std::log10(threshold[j]); };  // A_j − C_j
  if (active[0] == 0 || excess_at(0) < kMarginDb) {
    Fail("no active speech (the level is below P.56's lowest threshold, 2^-15 of full scale)");
  }
  // The first threshold at which A_j − C_j is at or below M; a_j falls with j, so a_{j−1} > 0.
  for (int j = 1; j < count; ++j) {
    if (active[j] == 0) break;
    const double excess = excess_at(j);
    if (excess > kMarginDb) continue;
    const double above = excess_at(j - 1);
    const double s = above == excess ? 0.0 : (above - kMarginDb) / (above - excess);
    const double active_db = (1 - s) * level_at(j - 1) + s * level_at(j);
    return {active_db, long_term_db, std::pow(10.0, (long_term_db - active_db) / 10)};
  }
  Fail("no active speech (A − C never falls to the 15.9 dB margin: an impulsive signal?)");
}

}  // namespace viaface::acoustics
