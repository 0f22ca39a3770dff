// Internal to synth: random numbers with a fully specified sequence, so a seed gives the same
// corpus, blinks and head motion on every platform: std::mt19937_64's output is fixed by the
// standard, while std::normal_distribution is not, so the transforms are done here.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace viaface::synth::detail {

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  double Normal() {  // Box–Muller
    const double u1 = 1.0 - Uniform(), u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  int Index(int count) { return std::min(count - 1, static_cast<int>(Uniform() * count)); }

 private:
  std::mt19937_64 engine_;
};

/// SplitMix64 finaliser: independent streams from one seed (Mix(Mix(seed) ^ stream)).
inline std::uint64_t Mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace viaface::synth::detail
