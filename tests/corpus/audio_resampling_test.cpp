#include "viaface/corpus/audio_resampling.h"

#include <gtest/gtest.h>

#include <cmath>

namespace viaface::corpus {
namespace {

Audio Sine(int rate_hz, double frequency_hz, double duration_s, double amplitude = 0.5) {
  Audio audio;
  audio.rate_hz = rate_hz;
  audio.samples.resize(static_cast<size_t>(std::lround(rate_hz * duration_s)));
  for (size_t i = 0; i < audio.samples.size(); ++i) {
    audio.samples[i] = static_cast<float>(amplitude * std::sin(2 * M_PI * frequency_hz * i / rate_hz));
  }
  return audio;
}

// Largest deviation from the ideal sine away from the ends (where the filter sees zeros).
double MaxErrorAgainstSine(const Audio& audio, double frequency_hz, double amplitude, double margin_s = 0.01) {
  double max_error = 0;
  const int margin = static_cast<int>(margin_s * audio.rate_hz);
  for (int i = margin; i + margin < static_cast<int>(audio.samples.size()); ++i) {
    max_error = std::max(max_error, std::abs(audio.samples[i] - amplitude * std::sin(2 * M_PI * frequency_hz * i / audio.rate_hz)));
  }
  return max_error;
}

TEST(AudioResampling, DownsampledSineKeepsItsFrequencyPhaseAndLength) {
  const Audio in = Sine(44100, 440.0, 0.5);
  const Audio out = ResampleAudio(in, 16000);
  EXPECT_EQ(out.rate_hz, 16000);
  EXPECT_EQ(out.samples.size(), 8000u);
  // Aligned in time (delay compensated) and in amplitude: the output is the same sine.
  EXPECT_LT(MaxErrorAgainstSine(out, 440.0, 0.5), 0.01);
}

TEST(AudioResampling, UpThenDownRoundTripsAndRemovesContentAboveTheNewNyquist) {
  const Audio in = Sine(16000, 1000.0, 0.25);
  const Audio round = ResampleAudio(ResampleAudio(in, 48000), 16000);
  ASSERT_EQ(round.samples.size(), in.samples.size());
  EXPECT_LT(MaxErrorAgainstSine(round, 1000.0, 0.5), 0.01);
  // 6 kHz is above the 5 kHz Nyquist of 10 kHz: the resampler's low-pass removes it.
  const Audio high = ResampleAudio(Sine(16000, 6000.0, 0.25), 10000);
  double energy = 0;
  for (size_t i = 200; i + 200 < high.samples.size(); ++i) energy += high.samples[i] * high.samples[i];
  EXPECT_LT(std::sqrt(energy / (high.samples.size() - 400)), 0.02);
}

TEST(AudioResampling, SameRateIsACopy) {
  const Audio in = Sine(16000, 300.0, 0.1);
  const Audio out = ResampleAudio(in, 16000);
  EXPECT_EQ(out.samples, in.samples);
}

}  // namespace
}  // namespace viaface::corpus
