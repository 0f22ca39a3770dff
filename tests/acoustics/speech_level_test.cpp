// P.56 active speech level: a continuous sine measures its RMS, the same sine with pauses keeps
// its active level while its long-term level falls, the level follows the gain, bad input is refused.
#include "viaface/acoustics/speech_level.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "viaface/base/error.h"

namespace viaface::acoustics {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kRate = 16000;

/// A 1 kHz sine of amplitude `amplitude`, `duration_s` long, switched on for on_s and off for
/// off_s in turn (off_s = 0: continuous).
std::vector<float> Tone(double amplitude, double duration_s, double on_s = 1.0, double off_s = 0.0) {
  const auto n = static_cast<size_t>(duration_s * kRate);
  std::vector<float> x(n);
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / kRate;
    const bool on = off_s == 0.0 || std::fmod(t, on_s + off_s) < on_s;
    x[i] = on ? static_cast<float>(amplitude * std::sin(2 * kPi * 1000.0 * t)) : 0.0f;
  }
  return x;
}

TEST(SpeechLevel, ContinuousSineMeasuresItsRmsAndIsFullyActive) {
  for (double amplitude : {1.0, 0.5, 0.1, 0.01}) {
    const SpeechLevel level = ActiveSpeechLevel(Tone(amplitude, 4.0), kRate);
    const double rms_db = 20 * std::log10(amplitude / std::sqrt(2.0));
    EXPECT_NEAR(level.active_level_db, rms_db, 0.1) << "amplitude " << amplitude;
    EXPECT_NEAR(level.long_term_level_db, rms_db, 0.01) << "amplitude " << amplitude;
    EXPECT_GT(level.activity, 0.97) << "amplitude " << amplitude;
    EXPECT_LE(level.activity, 1.0 + 1e-9) << "amplitude " << amplitude;
  }
}

// A tone in bursts: P.56 counts as active the bursts, the ~0.1 s the envelope takes to decay
// below the threshold that decides, and the 0.2 s hangover after that, so the activity is
// (on + ~0.3 s) / period and the active level is the tone's less 10 log10(activity / on fraction);
// the long-term level is 10 log10(on fraction) below the tone's. Measured at amplitude 0.5
// (tone −9.03 dB; continuous, 32 s: −9.03 dB):
//   4 s on, 4 s off: active −9.32 dB, long-term −12.04 dB, activity 0.534;
//   1 s on, 1 s off: active −10.09 dB, long-term −12.04 dB, activity 0.638.
TEST(SpeechLevel, PausesLowerTheLongTermLevelButHardlyTheActiveLevel) {
  const double amplitude = 0.5;
  const double rms_db = 20 * std::log10(amplitude / std::sqrt(2.0));
  const SpeechLevel continuous = ActiveSpeechLevel(Tone(amplitude, 32.0), kRate);
  struct Case {
    double on_s, off_s, min_activity, max_activity, max_drop_db;
  };
  for (const Case& c : {Case{4.0, 4.0, 0.52, 0.56, 0.5}, Case{1.0, 1.0, 0.62, 0.67, 1.3}}) {
    const SpeechLevel gapped = ActiveSpeechLevel(Tone(amplitude, 32.0, c.on_s, c.off_s), kRate);
    const double on_fraction = c.on_s / (c.on_s + c.off_s);
    std::printf("%.0f s on, %.0f s off: active %.3f dB (continuous %.3f), long-term %.3f dB, activity %.4f\n",
                c.on_s, c.off_s, gapped.active_level_db, continuous.active_level_db, gapped.long_term_level_db,
                gapped.activity);
    EXPECT_NEAR(gapped.active_level_db, continuous.active_level_db, c.max_drop_db) << c.on_s << " s bursts";
    EXPECT_LT(gapped.active_level_db, continuous.active_level_db) << c.on_s << " s bursts";
    EXPECT_NEAR(gapped.long_term_level_db, rms_db + 10 * std::log10(on_fraction), 0.02) << c.on_s << " s bursts";
    EXPECT_GT(gapped.activity, c.min_activity) << c.on_s << " s bursts";
    EXPECT_LT(gapped.activity, c.max_activity) << c.on_s << " s bursts";
    // All the energy is in the bursts, so the active level is the tone's spread over the active
    // fraction: A = tone + 10 log10(on fraction / activity).
    EXPECT_NEAR(gapped.active_level_db, rms_db + 10 * std::log10(on_fraction / gapped.activity), 0.02)
        << c.on_s << " s bursts";
    // P.56: A = L − 10 log10(activity).
    EXPECT_NEAR(gapped.active_level_db, gapped.long_term_level_db - 10 * std::log10(gapped.activity), 1e-9);
  }
}

TEST(SpeechLevel, LevelFollowsGainInDecibels) {
  const std::vector<float> base = Tone(0.3, 6.0, 0.7, 0.4);
  const double reference = ActiveSpeechLevel(base, kRate).active_level_db;
  for (double gain_db : {-30.0, -12.0, -3.0, 6.0}) {
    std::vector<float> x = base;
    const double gain = std::pow(10.0, gain_db / 20);
    for (float& v : x) v = static_cast<float>(v * gain);
    EXPECT_NEAR(ActiveSpeechLevel(x, kRate).active_level_db, reference + gain_db, 0.1) << gain_db << " dB";
  }
}

TEST(SpeechLevel, SamplesAboveFullScaleAreStillMeasured) {
  const SpeechLevel level = ActiveSpeechLevel(Tone(3.0, 2.0), kRate);
  EXPECT_NEAR(level.active_level_db, 20 * std::log10(3.0 / std::sqrt(2.0)), 0.1);
}

TEST(SpeechLevel, RefusesSilentEmptyNonFiniteInputAndBadRate) {
  EXPECT_THROW(ActiveSpeechLevel(std::vector<float>(16000, 0.0f), kRate), InputError);
  EXPECT_THROW(ActiveSpeechLevel(std::vector<float>{}, kRate), InputError);
  EXPECT_THROW(ActiveSpeechLevel(Tone(1e-5, 1.0), kRate), InputError);  // below −74 dB
  std::vector<float> x = Tone(0.5, 1.0);
  x[100] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(ActiveSpeechLevel(x, kRate), InputError);
  x[100] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(ActiveSpeechLevel(x, kRate), InputError);
  EXPECT_THROW(ActiveSpeechLevel(Tone(0.5, 1.0), 0.0), InputError);
  std::string message;
  try {
    ActiveSpeechLevel(std::vector<float>(100, 0.0f), kRate);
  } catch (const InputError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("no active speech"), std::string::npos) << message;
}

}  // namespace
}  // namespace viaface::acoustics
