// Framewise speech analysis: a synthetic vowel through a known all-pole filter analyses to that
// filter's LSPs, the log RMS follows a planted envelope, bad audio is refused by name.
#include "viaface/acoustics/speech_analysis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "viaface/acoustics/lpc.h"
#include "viaface/base/error.h"
#include "viaface/corpus/audio_resampling.h"
#include "viaface/frontend/flite_speech.h"

namespace viaface::acoustics {
namespace {

constexpr double kPi = std::numbers::pi;

/// A(z) = Π (1 − 2 r cos θ z^−1 + r² z^−2) for formants (Hz) and bandwidths (Hz) at rate_hz:
/// r = exp(−π B / fs), θ = 2π F / fs (Rabiner & Schafer 1978 §3.4).
Eigen::VectorXd FormantFilter(const std::vector<std::pair<double, double>>& formants, double rate_hz) {
  Eigen::VectorXd a = Eigen::VectorXd::Ones(1);
  for (auto [f, b] : formants) {
    const double r = std::exp(-kPi * b / rate_hz), theta = 2 * kPi * f / rate_hz;
    Eigen::VectorXd next = Eigen::VectorXd::Zero(a.size() + 2);
    next.head(a.size()) += a;
    next.segment(1, a.size()) += -2 * r * std::cos(theta) * a;
    next.tail(a.size()) += r * r * a;
    a = next;
  }
  return a;
}

/// Pulses at f0 through the de-emphasis 1/(1 − 0.97 z^−1) (a glottal-like tilt that the
/// analysis' pre-emphasis removes) and then 1/A(z), at rate_hz, peak-normalised to `peak`.
corpus::Audio SyntheticVowel(const Eigen::VectorXd& a, double f0_hz, double duration_s, int rate_hz, double peak) {
  const int count = static_cast<int>(duration_s * rate_hz), p = static_cast<int>(a.size()) - 1;
  std::vector<double> e(count, 0.0);
  for (int k = 0;; ++k) {
    const int i = static_cast<int>(std::lround(k * rate_hz / f0_hz));
    if (i >= count) break;
    e[i] = 1.0;
  }
  double tilt = 0;
  for (double& v : e) v = tilt = v + 0.97 * tilt;
  std::vector<double> y(count, 0.0);
  double max_abs = 0;
  for (int n = 0; n < count; ++n) {
    double s = e[n];
    for (int k = 1; k <= p && k <= n; ++k) s -= a[k] * y[n - k];
    y[n] = s;
    max_abs = std::max(max_abs, std::abs(s));
  }
  corpus::Audio out;
  out.rate_hz = rate_hz;
  out.samples.resize(count);
  for (int n = 0; n < count; ++n) out.samples[n] = static_cast<float>(peak * y[n] / max_abs);
  return out;
}

int FrameCount(const corpus::Audio& a, double rate_hz = 60.0) {
  return static_cast<int>(std::floor(a.duration_s() * rate_hz)) + 1;
}

TEST(SpeechAnalysisTest, ASyntheticVowelAnalysesToItsFiltersLsps) {
  // An /a/-like filter of order 10 at the analysis rate, resampled to 16 kHz as a recording would be.
  const Eigen::VectorXd a = FormantFilter({{700, 80}, {1220, 90}, {2600, 120}, {3300, 160}, {4100, 200}}, 10000);
  const Eigen::VectorXd expected = LpcToLsp(a);
  const corpus::Audio vowel = corpus::ResampleAudio(SyntheticVowel(a, 100.0, 1.0, 10000, 0.5), 16000);
  AnalysisOptions options;
  options.lpc_order = 10;
  SpeechParameters sp = AnalyseSpeech(vowel, FrameCount(vowel), "vowel.wav", options);
  ASSERT_EQ(sp.frames.cols(), 11);
  ASSERT_EQ(sp.frame_count(), 61);
  Eigen::VectorXd mean_error = Eigen::VectorXd::Zero(10);
  int frames = 0;
  for (int f = 3; f <= 57; ++f) {
    const Eigen::VectorXd lsp = sp.frames.row(f).head(10).transpose();
    const Eigen::VectorXd error = (lsp - expected).cwiseAbs();
    EXPECT_LT(error.maxCoeff(), 0.06) << "frame " << f << ": " << lsp.transpose() << " vs " << expected.transpose();
    mean_error += error;
    ++frames;
  }
  mean_error /= frames;
  // 0.02 rad is 32 Hz at 10 kHz: the harmonics 100 Hz apart sample the envelope, and the lag
  // window widens the bandwidths, so the fit is close but not exact.
  EXPECT_LT(mean_error.maxCoeff(), 0.025) << mean_error.transpose();
  // And F0 is found.
  for (int f = 3; f <= 57; ++f) {
    ASSERT_TRUE(sp.pitch.voiced[f]) << f;
    EXPECT_NEAR(sp.pitch.f0_hz[f], 100.0, 1.0) << f;
  }
}

TEST(SpeechAnalysisTest, LogRmsTracksAPlantedAmplitudeEnvelope) {
  // A 1 kHz tone of RMS e(t) = 0.05 · exp(sin(2π · 1.5 t)) over 1.2 s at 22.05 kHz.
  corpus::Audio a;
  a.rate_hz = 22050;
  a.samples.resize(static_cast<size_t>(1.2 * a.rate_hz));
  auto envelope = [](double t) { return 0.05 * std::exp(std::sin(2 * kPi * 1.5 * t)); };
  for (size_t n = 0; n < a.samples.size(); ++n) {
    const double t = static_cast<double>(n) / a.rate_hz;
    a.samples[n] = static_cast<float>(std::sqrt(2.0) * envelope(t) * std::sin(2 * kPi * 1000 * t));
  }
  SpeechParameters sp = AnalyseSpeech(a, FrameCount(a), "tone.wav");
  ASSERT_EQ(sp.frames.cols(), 13);
  for (int f = 2; f < sp.frame_count() - 2; ++f) {
    const double t = f / 60.0;
    EXPECT_NEAR(sp.frames(f, 12), std::log(envelope(t)), 0.02) << "t = " << t;
  }
}

TEST(SpeechAnalysisTest, FramesOutsideTheAudioAreAtTheFloorWithNeutralLsps) {
  corpus::Audio a;
  a.rate_hz = 16000;
  a.samples.resize(16000);
  std::mt19937_64 rng(8);
  std::normal_distribution<float> n(0.0f, 0.1f);
  for (float& s : a.samples) s = n(rng);
  AnalysisOptions options;
  options.start_time_s = 0.5;  // frames run to 0.5 + 59/60 s, past the end at 1 s
  SpeechParameters sp = AnalyseSpeech(a, 60, "noise.wav", options);
  EXPECT_EQ(sp.start_time_s, 0.5);
  EXPECT_EQ(sp.pitch.start_time_s, 0.5);
  EXPECT_EQ(sp.pitch.f0_hz.size(), 60u);
  // White noise keeps 5 of its 8 kHz of band at the 10 kHz analysis rate: RMS 0.1 · √(5/8).
  EXPECT_NEAR(sp.frames(0, 12), std::log(0.1 * std::sqrt(5.0 / 8.0)), 0.15);
  EXPECT_EQ(sp.frames(59, 12), options.log_rms_floor);
  for (int i = 0; i < 12; ++i) EXPECT_NEAR(sp.frames(59, i), kPi * (i + 1) / 13, 1e-9);
}

TEST(SpeechAnalysisTest, LspsOfSpeechAreIncreasingWithTheMinimumGap) {
  frontend::Speech speech = frontend::SpeakWithFlite("Rice is often served in round bowls.");
  AnalysisOptions options;
  SpeechParameters sp = AnalyseSpeech(speech.audio, FrameCount(speech.audio), "flite", options);
  ASSERT_TRUE(sp.frames.allFinite());
  for (int f = 0; f < sp.frame_count(); ++f) {
    EXPECT_GE(sp.frames(f, 0), options.min_lsp_gap - 1e-12);
    EXPECT_LE(sp.frames(f, 11), kPi - options.min_lsp_gap + 1e-12);
    for (int i = 1; i < 12; ++i) EXPECT_GE(sp.frames(f, i) - sp.frames(f, i - 1), options.min_lsp_gap - 1e-12) << f;
    EXPECT_TRUE(IsStableLpc(LspToLpc(sp.frames.row(f).head(12).transpose()))) << f;
    EXPECT_GE(sp.frames(f, 12), options.log_rms_floor);
  }
  // Deterministic.
  SpeechParameters again = AnalyseSpeech(speech.audio, FrameCount(speech.audio), "flite", options);
  EXPECT_EQ(again.frames, sp.frames);
  EXPECT_EQ(again.pitch.f0_hz, sp.pitch.f0_hz);
  EXPECT_EQ(SpeechParameterNames(3), (std::vector<std::string>{"lsp1", "lsp2", "lsp3", "log_rms"}));
}

/// The InputError's file is the name given, and its cause contains `words`.
void ExpectRefused(const corpus::Audio& a, const std::string& words) {
  try {
    AnalyseSpeech(a, 10, "take7.wav");
    ADD_FAILURE() << "accepted; expected an error saying '" << words << "'";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "take7.wav");
    EXPECT_NE(e.cause().find(words), std::string::npos) << e.what();
  }
}

TEST(SpeechAnalysisTest, EmptyAudioIsRefused) {
  corpus::Audio a;
  a.rate_hz = 16000;
  ExpectRefused(a, "empty");
}

TEST(SpeechAnalysisTest, AudioShorterThanOneWindowIsRefused) {
  corpus::Audio a;
  a.rate_hz = 16000;
  a.samples.assign(300, 0.1f);  // 18.75 ms < 25 ms
  ExpectRefused(a, "shorter than one analysis window");
}

TEST(SpeechAnalysisTest, SilentAudioIsRefused) {
  corpus::Audio a;
  a.rate_hz = 16000;
  a.samples.assign(16000, 0.0f);
  ExpectRefused(a, "silent");
}

TEST(SpeechAnalysisTest, ClippedAudioIsRefusedButAFewFullScaleSamplesAreNot) {
  corpus::Audio a;
  a.rate_hz = 16000;
  a.samples.resize(16000);
  for (size_t n = 0; n < a.samples.size(); ++n) a.samples[n] = static_cast<float>(0.5 * std::sin(0.05 * n));
  corpus::Audio few = a, many = a;
  for (int i = 0; i < 150; ++i) few.samples[i * 100] = i % 2 ? 1.0f : -1.0f;    // 0.94 %
  for (int i = 0; i < 170; ++i) many.samples[i * 90] = i % 2 ? 1.0f : -1.0f;    // 1.06 %
  EXPECT_NO_THROW(AnalyseSpeech(few, 10, "take7.wav"));
  ExpectRefused(many, "clipped");
}

TEST(SpeechAnalysisTest, NonFiniteSamplesAreRefusedWithTheirPlace) {
  corpus::Audio a;
  a.rate_hz = 16000;
  a.samples.assign(16000, 0.1f);
  a.samples[8000] = std::nanf("");
  try {
    AnalyseSpeech(a, 10, "take7.wav");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "take7.wav");
    EXPECT_NE(e.place().find("sample 8000"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace viaface::acoustics
