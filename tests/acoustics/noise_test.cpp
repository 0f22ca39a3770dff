// Noises and speech in noise: white noise is flat and reproducible, speech-shaped noise has the
// speech's octave-band spectrum, babble talkers are equally loud, flite speech with pauses mixed
// at −9 … +6 dB with each noise measures the SNR asked for, bad input is refused.
#include "viaface/acoustics/noise.h"

#include <gtest/gtest.h>

#include <unsupported/Eigen/FFT>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "viaface/acoustics/speech_level.h"
#include "viaface/base/error.h"
#include "viaface/frontend/flite_speech.h"

namespace viaface::acoustics {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kRate = 16000;  // flite's cmu_us_slt

/// Flite sentences, each followed by `pause_s` of silence.
std::vector<float> FliteWithPauses(const std::vector<std::string>& sentences, double pause_s) {
  std::vector<float> x;
  for (const std::string& sentence : sentences) {
    const frontend::Speech speech = frontend::SpeakWithFlite(sentence);
    EXPECT_EQ(speech.audio.rate_hz, kRate);
    x.insert(x.end(), speech.audio.samples.begin(), speech.audio.samples.end());
    x.insert(x.end(), static_cast<size_t>(pause_s * kRate), 0.0f);
  }
  return x;
}

/// The target speech: three sentences with 0.8 s pauses (about 9 s, about 70 % active).
const std::vector<float>& TargetSpeech() {
  static const std::vector<float> speech = FliteWithPauses(
      {"The birch canoe slid on the smooth planks.", "Glue the sheet to the dark blue background.",
       "It is easy to tell the depth of a well."},
      0.8);
  return speech;
}

/// Four babble talkers, other sentences than the target's (flite has one voice: different
/// sentences and speaking rates stand in for different talkers).
const std::vector<std::vector<float>>& Talkers() {
  static const std::vector<std::vector<float>> talkers = [] {
    const std::vector<std::pair<std::string, double>> lines = {
        {"These days a chicken leg is a rare dish. Rice is often served in round bowls.", 1.0},
        {"The juice of lemons makes fine punch. The box was thrown beside the parked truck.", 1.15},
        {"The hogs were fed chopped corn and garbage. Four hours of steady work faced us.", 0.9},
        {"A large size in stockings is hard to sell. The boy was there when the sun rose.", 1.05},
    };
    std::vector<std::vector<float>> out;
    for (const auto& [text, rate] : lines) {
      const frontend::Speech speech = frontend::SpeakWithFlite(text, rate);
      out.push_back(speech.audio.samples);
      out.back().insert(out.back().end(), static_cast<size_t>(0.3 * kRate), 0.0f);
    }
    return out;
  }();
  return talkers;
}

/// Welch power spectrum (1024-point Hann frames, hop 512) of x, bins 0 … 512: the test's own,
/// written apart from the library's.
std::vector<double> WelchSpectrum(const std::vector<float>& x) {
  constexpr size_t kFrame = 1024;
  Eigen::FFT<double> fft;
  std::vector<double> frame(kFrame), power(kFrame / 2 + 1, 0.0);
  std::vector<std::complex<double>> spectrum;
  for (size_t start = 0; start + kFrame <= x.size(); start += kFrame / 2) {
    for (size_t i = 0; i < kFrame; ++i) frame[i] = (0.5 - 0.5 * std::cos(2 * kPi * i / kFrame)) * x[start + i];
    fft.fwd(spectrum, frame);
    for (size_t k = 0; k < power.size(); ++k) power[k] += std::norm(spectrum[k]);
  }
  return power;
}

/// Energy in [low_hz, high_hz) of a Welch spectrum at kRate.
double BandEnergy(const std::vector<double>& power, double low_hz, double high_hz) {
  double e = 0.0;
  for (size_t k = 0; k < power.size(); ++k) {
    const double f = static_cast<double>(k) * kRate / 1024.0;
    if (f >= low_hz && f < high_hz) e += power[k];
  }
  return e;
}

/// Octave-band energies (centres 125 Hz … 4 kHz) in dB relative to their sum.
std::vector<double> RelativeOctaveBands(const std::vector<float>& x) {
  const std::vector<double> power = WelchSpectrum(x);
  std::vector<double> bands;
  double total = 0.0;
  for (double centre = 125.0; centre <= 4000.0; centre *= 2) {
    bands.push_back(BandEnergy(power, centre / std::sqrt(2.0), centre * std::sqrt(2.0)));
    total += bands.back();
  }
  for (double& b : bands) b = 10 * std::log10(b / total);
  return bands;
}

double RmsDb(const std::vector<float>& x) {
  double sum = 0.0;
  for (float v : x) sum += static_cast<double>(v) * v;
  return 10 * std::log10(sum / static_cast<double>(x.size()));
}

bool SameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

TEST(Noise, WhiteNoiseIsReproducibleForASeedAndDiffersAcrossSeeds) {
  const std::vector<float> a = WhiteNoise(100001, 7), b = WhiteNoise(100001, 7), c = WhiteNoise(100001, 8);
  EXPECT_TRUE(SameBits(a, b));
  EXPECT_FALSE(SameBits(a, c));
  EXPECT_EQ(a.size(), 100001u);
  double mean = 0.0;
  for (float v : a) mean += v;
  mean /= static_cast<double>(a.size());
  EXPECT_NEAR(mean, 0.0, 0.002);                              // σ / √n = 3e-4
  EXPECT_NEAR(RmsDb(a), 20 * std::log10(kNoiseRms), 0.05);    // ±0.02 dB at 1 σ
  EXPECT_LT(*std::max_element(a.begin(), a.end()), 1.0f);
  // Gaussian: 95.45 % of the samples within 2 σ.
  const auto inside = std::count_if(a.begin(), a.end(), [](float v) { return std::abs(v) < 2 * kNoiseRms; });
  EXPECT_NEAR(static_cast<double>(inside) / static_cast<double>(a.size()), 0.9545, 0.003);
}

TEST(Noise, WhiteNoiseSpectrumIsFlat) {
  const std::vector<double> power = WelchSpectrum(WhiteNoise(20 * kRate, 3));
  // Eight equal bands of 1 kHz: each holds the same share of the power within 0.3 dB
  // (≈ 620 frames × 64 bins averaged: about 0.02 dB of scatter).
  std::vector<double> bands;
  double mean = 0.0;
  for (int b = 0; b < 8; ++b) {
    bands.push_back(BandEnergy(power, 1000.0 * b + 50, 1000.0 * (b + 1) - 50));
    mean += bands.back() / 8;
  }
  for (int b = 0; b < 8; ++b) {
    EXPECT_NEAR(10 * std::log10(bands[b] / mean), 0.0, 0.3) << "band " << b;
  }
}

TEST(Noise, SpeechShapedNoiseFollowsTheSpeechOctaveBandSpectrum) {
  const std::vector<float>& speech = TargetSpeech();
  const std::vector<float> noise = SpeechShapedNoise({speech}, 20 * kRate, 11);
  ASSERT_EQ(noise.size(), static_cast<size_t>(20 * kRate));
  EXPECT_NEAR(RmsDb(noise), 20 * std::log10(kNoiseRms), 1e-4);
  const std::vector<double> want = RelativeOctaveBands(speech), got = RelativeOctaveBands(noise);
  double flat_error = 0.0;  // how far a flat spectrum would be: the test must be able to fail
  const std::vector<double> white = RelativeOctaveBands(WhiteNoise(20 * kRate, 11));
  for (size_t b = 0; b < want.size(); ++b) {
    std::printf("octave band %4.0f Hz: speech %6.2f dB, speech-shaped noise %6.2f dB, white %6.2f dB\n",
                125.0 * std::pow(2.0, static_cast<double>(b)), want[b], got[b], white[b]);
    EXPECT_NEAR(got[b], want[b], 2.0) << "band " << b;
    flat_error = std::max(flat_error, std::abs(white[b] - want[b]));
  }
  EXPECT_GT(flat_error, 6.0);
  // Reproducible per seed.
  EXPECT_TRUE(SameBits(noise, SpeechShapedNoise({speech}, 20 * kRate, 11)));
  EXPECT_FALSE(SameBits(noise, SpeechShapedNoise({speech}, 20 * kRate, 12)));
}

TEST(Noise, BabbleTalkersContributeAtEqualActiveLevels) {
  const std::vector<std::vector<float>>& talkers = Talkers();
  const size_t samples = 6 * kRate;
  const BabbleNoise babble = Babble(talkers, kRate, samples, 5);
  ASSERT_EQ(babble.samples.size(), samples);
  ASSERT_EQ(babble.offsets.size(), talkers.size());
  ASSERT_EQ(babble.gains.size(), talkers.size());
  std::vector<double> sum(samples, 0.0);
  for (size_t t = 0; t < talkers.size(); ++t) {
    const std::vector<float>& x = talkers[t];
    std::vector<float> contribution(samples);
    for (size_t i = 0; i < samples; ++i) {
      contribution[i] = static_cast<float>(babble.gains[t] * x[(babble.offsets[t] + i) % x.size()]);
      sum[i] += contribution[i];
    }
    const double level = ActiveSpeechLevel(contribution, kRate).active_level_db;
    std::printf("babble talker %zu: offset %zu, gain %.3f, active level %.3f dB\n", t, babble.offsets[t],
                babble.gains[t], level);
    EXPECT_NEAR(level, kBabbleTalkerLevelDb, 0.1) << "talker " << t;
  }
  double max_error = 0.0;
  for (size_t i = 0; i < samples; ++i) max_error = std::max(max_error, std::abs(sum[i] - babble.samples[i]));
  EXPECT_LT(max_error, 1e-5);
  // The offsets are random per seed.
  EXPECT_NE(Babble(talkers, kRate, samples, 6).offsets, babble.offsets);
  EXPECT_TRUE(SameBits(Babble(talkers, kRate, samples, 5).samples, babble.samples));
}

// The acceptance test: flite speech with pauses at −9, −3, 0 and +6 dB SNR in white,
// speech-shaped and babble noise measures the SNR asked for within 0.2 dB.
TEST(NoiseMix, AchievesTheRequestedSnrWithEachNoiseType) {
  const std::vector<float>& speech = TargetSpeech();
  const size_t n = speech.size() + kRate;  // longer than the speech: only its first part is used
  const std::vector<std::pair<std::string, std::vector<float>>> noises = {
      {"white", WhiteNoise(n, 1)},
      {"speech-shaped", SpeechShapedNoise({speech}, n, 2)},
      {"babble", Babble(Talkers(), kRate, n, 3).samples},
  };
  const double speech_db = ActiveSpeechLevel(speech, kRate).active_level_db;
  for (const auto& [name, noise] : noises) {
    for (double snr : {-9.0, -3.0, 0.0, 6.0}) {
      const SpeechInNoise mix = MixAtSnr(speech, noise, kRate, snr);
      ASSERT_EQ(mix.mixed.size(), speech.size());
      std::printf("%-13s SNR %+5.1f dB: achieved %+8.4f dB (error %+.4f), noise gain %.4f, scale %.4f\n",
                  name.c_str(), snr, mix.achieved_snr_db, mix.achieved_snr_db - snr, mix.noise_gain, mix.scale);
      EXPECT_NEAR(mix.achieved_snr_db, snr, 0.2) << name << " at " << snr << " dB";
      // The report agrees with the test's own measurement of the parts of the mixture.
      std::vector<float> s(speech.size()), v(speech.size());
      float peak = 0.0f;
      double mix_error = 0.0;
      for (size_t i = 0; i < speech.size(); ++i) {
        s[i] = static_cast<float>(mix.scale * speech[i]);
        v[i] = static_cast<float>(mix.scale * mix.noise_gain * noise[i]);
        peak = std::max(peak, std::abs(mix.mixed[i]));
        mix_error = std::max(mix_error, std::abs(static_cast<double>(s[i]) + v[i] - mix.mixed[i]));
      }
      EXPECT_NEAR(ActiveSpeechLevel(s, kRate).active_level_db - RmsDb(v), mix.achieved_snr_db, 1e-9);
      EXPECT_LT(mix_error, 1e-6);
      EXPECT_LE(peak, 1.0f);
      EXPECT_EQ(mix.scaled, mix.scale < 1.0);
      if (!mix.scaled) {
        EXPECT_NEAR(RmsDb(v), speech_db - snr, 1e-3);
      }
    }
  }
}

TEST(NoiseMix, ScalesAClippingMixtureDownAndKeepsTheSnr) {
  const std::vector<float>& speech = TargetSpeech();
  const SpeechInNoise mix = MixAtSnr(speech, WhiteNoise(speech.size(), 4), kRate, -20.0);
  EXPECT_TRUE(mix.scaled);
  EXPECT_LT(mix.scale, 0.5);
  EXPECT_NEAR(mix.achieved_snr_db, -20.0, 0.2);
  float peak = 0.0f;
  for (float v : mix.mixed) peak = std::max(peak, std::abs(v));
  EXPECT_LE(peak, 1.0f);
  EXPECT_GT(peak, 0.999f);
}

TEST(NoiseMix, RefusesShortNoiseSilentSpeechAndNonFiniteSamples) {
  const std::vector<float>& speech = TargetSpeech();
  const std::vector<float> noise = WhiteNoise(speech.size(), 1);
  EXPECT_THROW(MixAtSnr(speech, std::vector<float>(noise.begin(), noise.end() - 1), kRate, 0.0), InputError);
  EXPECT_THROW(MixAtSnr(std::vector<float>(speech.size(), 0.0f), noise, kRate, 0.0), InputError);
  EXPECT_THROW(MixAtSnr(speech, std::vector<float>(speech.size(), 0.0f), kRate, 0.0), InputError);
  EXPECT_THROW(MixAtSnr(speech, noise, kRate, std::numeric_limits<double>::quiet_NaN()), InputError);
  std::vector<float> bad = speech;
  bad[1234] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(MixAtSnr(bad, noise, kRate, 0.0), InputError);
  std::vector<float> bad_noise = noise;
  bad_noise[99] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(MixAtSnr(speech, bad_noise, kRate, 0.0), InputError);

  EXPECT_THROW(SpeechShapedNoise({std::vector<float>(5000, 0.0f)}, 1000, 1), InputError);
  EXPECT_THROW(SpeechShapedNoise({}, 1000, 1), InputError);
  EXPECT_THROW(SpeechShapedNoise({bad}, 1000, 1), InputError);
  EXPECT_THROW(Babble({}, kRate, 1000, 1), InputError);
  EXPECT_THROW(Babble({speech, std::vector<float>(8000, 0.0f)}, kRate, 16000, 1), InputError);
  EXPECT_THROW(Babble({speech, bad}, kRate, 16000, 1), InputError);
  std::string message;
  try {
    MixAtSnr(speech, std::vector<float>(noise.begin(), noise.begin() + 10), kRate, 0.0);
  } catch (const InputError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("fewer than the speech"), std::string::npos) << message;
}

}  // namespace
}  // namespace viaface::acoustics
