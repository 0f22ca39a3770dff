#include "viaface/acoustics/speech_synthesis.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "viaface/acoustics/lpc.h"
#include "viaface/acoustics/speech_analysis.h"
#include "viaface/base/error.h"

namespace viaface::acoustics {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kOrder = 12;

/// LSPs of a flat spectrum (an even spread) with the two nearest `formant_hz` (at 10 kHz) pulled
/// into a narrow pair around it: a spectrum with one dominant resonance there.
Eigen::VectorXd OneFormantLsp(double formant_hz, double pair_gap = 0.03) {
  const double w = 2 * kPi * formant_hz / 10000.0, step = kPi / (kOrder + 1);
  Eigen::VectorXd lsp(kOrder);
  for (int i = 0; i < kOrder; ++i) lsp(i) = step * (i + 1);
  const int j = std::clamp(static_cast<int>(std::floor(w / step)) - 1, 0, kOrder - 2);
  lsp(j) = w - pair_gap / 2;
  lsp(j + 1) = w + pair_gap / 2;
  return lsp;
}
Eigen::VectorXd EvenLsp() {
  Eigen::VectorXd lsp(kOrder);
  for (int i = 0; i < kOrder; ++i) lsp(i) = kPi * (i + 1) / (kOrder + 1);
  return lsp;
}

Eigen::MatrixXd ConstantFrames(int count, const Eigen::VectorXd& lsp, double log_rms) {
  Eigen::MatrixXd frames(count, lsp.size() + 1);
  for (int f = 0; f < count; ++f) {
    frames.row(f).head(lsp.size()) = lsp.transpose();
    frames(f, lsp.size()) = log_rms;
  }
  return frames;
}
ExcitationTrack ConstantExcitation(int count, double f0_hz, double voicing) {
  ExcitationTrack ex;
  ex.f0_hz.assign(count, f0_hz);
  ex.voicing.assign(count, voicing);
  return ex;
}

double Rms(const std::vector<float>& x, std::size_t begin, std::size_t end) {
  double sum = 0;
  for (std::size_t i = begin; i < end; ++i) sum += double(x[i]) * x[i];
  return std::sqrt(sum / double(end - begin));
}
double Db(double ratio) { return 20 * std::log10(ratio); }

// ------------------------------------------------------------------------------------------
// AllPoleFilter

TEST(AllPoleFilter, ImpulseResponseMatchesADirectRecursion) {
  // A(z) from two known resonances: (1 − 2 r cos θ z⁻¹ + r² z⁻²) for (r, θ) = (0.95, 0.6), (0.9, 1.9).
  const auto section = [](double r, double theta) { return std::vector<double>{1.0, -2 * r * std::cos(theta), r * r}; };
  const std::vector<double> s1 = section(0.95, 0.6), s2 = section(0.9, 1.9);
  Eigen::VectorXd a = Eigen::VectorXd::Zero(5);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) a(i + j) += s1[i] * s2[j];
  }
  constexpr int kN = 300;
  constexpr double kGain = 0.7;
  std::vector<double> expected(kN, 0.0);
  for (int n = 0; n < kN; ++n) {
    double y = n == 0 ? kGain : 0.0;
    for (int k = 1; k <= 4; ++k) {
      if (n - k >= 0) y -= a(k) * expected[n - k];
    }
    expected[n] = y;
  }
  std::vector<float> impulse(kN, 0.0f), out(kN);
  impulse[0] = 1.0f;
  std::vector<double> memory;
  AllPoleFilter(a, kGain, impulse.data(), out.data(), kN, &memory);
  for (int n = 0; n < kN; ++n) ASSERT_NEAR(out[n], expected[n], 1e-6 * (1 + std::abs(expected[n]))) << "n = " << n;
  EXPECT_GT(std::abs(expected[100]), 1e-4);  // the response has not died out: the test compares something

  // In pieces, with the state carried in memory: the same samples, and in place.
  std::vector<float> pieces = impulse;
  std::vector<double> state;
  for (int start = 0; start < kN; start += 37) {
    const int count = std::min(37, kN - start);
    AllPoleFilter(a, kGain, pieces.data() + start, pieces.data() + start, count, &state);
  }
  EXPECT_EQ(std::memcmp(pieces.data(), out.data(), sizeof(float) * kN), 0);
}

TEST(AllPoleFilter, FirstOrderImpulseResponseIsAPowerSeries) {
  // 1 / (1 − a z⁻¹): h[n] = g aⁿ.
  constexpr double kA = 0.8, kGain = 2.0;
  Eigen::VectorXd lpc(2);
  lpc << 1.0, -kA;
  std::vector<float> x(40, 0.0f), y(40);
  x[0] = 1.0f;
  AllPoleFilter(lpc, kGain, x.data(), y.data(), 40, nullptr);
  for (int n = 0; n < 40; ++n) EXPECT_NEAR(y[n], kGain * std::pow(kA, n), 1e-6) << "n = " << n;
}

// ------------------------------------------------------------------------------------------
// SynthesiseSpeech

TEST(SynthesiseSpeech, ConstantParametersGiveTheRequestedRms) {
  const double target = 0.05;
  struct Case {
    Eigen::VectorXd lsp;
    double f0, voicing;
  };
  const std::vector<Case> cases = {{EvenLsp(), 100, 0},          {OneFormantLsp(700), 100, 0},
                                   {EvenLsp(), 100, 1},          {OneFormantLsp(700), 100, 1},
                                   {OneFormantLsp(500), 137, 1}, {OneFormantLsp(1200), 210, 0.5}};
  for (const Case& c : cases) {
    const corpus::Audio audio =
        SynthesiseSpeech(ConstantFrames(60, c.lsp, std::log(target)), ConstantExcitation(60, c.f0, c.voicing));
    ASSERT_EQ(audio.rate_hz, 16000);
    // Skip the first 0.1 s (the filters settling).
    const double rms = Rms(audio.samples, 1600, audio.samples.size());
    EXPECT_NEAR(Db(rms / target), 0.0, 1.0) << "f0 " << c.f0 << ", voicing " << c.voicing << ", lsp1 " << c.lsp(0);
  }
}

/// Welch periodogram of x[begin, end): 1024-sample Hann segments, half overlapped; bins 0 … 511.
std::vector<double> WelchSpectrum(const std::vector<float>& x, std::size_t begin, std::size_t end) {
  constexpr int kSeg = 1024;
  std::vector<double> cosines(kSeg), window(kSeg);
  for (int n = 0; n < kSeg; ++n) {
    cosines[n] = std::cos(2 * kPi * n / kSeg);
    window[n] = 0.5 - 0.5 * std::cos(2 * kPi * n / (kSeg - 1));
  }
  std::vector<double> psd(kSeg / 2, 0.0), segment(kSeg);
  for (std::size_t start = begin; start + kSeg <= end; start += kSeg / 2) {
    for (int n = 0; n < kSeg; ++n) segment[n] = window[n] * x[start + n];
    for (int bin = 0; bin < kSeg / 2; ++bin) {
      double re = 0, im = 0;
      for (int n = 0, k = 0; n < kSeg; ++n, k = (k + bin) % kSeg) {
        re += segment[n] * cosines[k];
        im -= segment[n] * cosines[(k + 3 * kSeg / 4) % kSeg];  // sin(θ) = cos(θ − π/2)
      }
      psd[bin] += re * re + im * im;
    }
  }
  return psd;
}

TEST(SynthesiseSpeech, TheSpectrumPeaksAtThePlantedFormant) {
  for (const double formant : {600.0, 1500.0, 2500.0}) {
    const Eigen::VectorXd lsp = OneFormantLsp(formant);
    // Where the resonance of 1/A(z) is, at 10 kHz (the pair brackets it).
    const Eigen::VectorXd a = LspToLpc(lsp);
    double expected_hz = 0, best = 0;
    for (double f = 100; f < 5000; f += 1) {
      std::complex<double> sum = 0;
      for (int k = 0; k <= kOrder; ++k) sum += a(k) * std::polar(1.0, -2 * kPi * f / 10000 * k);
      if (1 / std::norm(sum) > best) best = 1 / std::norm(sum), expected_hz = f;
    }
    ASSERT_NEAR(expected_hz, formant, 60);
    const auto peak_hz = [](const std::vector<double>& psd) {
      const int peak = static_cast<int>(std::max_element(psd.begin() + 7, psd.end()) - psd.begin());  // ≥ 109 Hz
      return peak * 16000.0 / 1024;
    };

    // Without de-emphasis and high-pass the output spectrum is 1/|A|² itself.
    SynthesisOptions flat;
    flat.pre_emphasis = 0;
    flat.high_pass_hz = 0;
    const corpus::Audio plain =
        SynthesiseSpeech(ConstantFrames(30, lsp, std::log(0.05)), ConstantExcitation(30, 0, 0), flat);
    EXPECT_NEAR(peak_hz(WelchSpectrum(plain.samples, 800, plain.samples.size())), expected_hz, 40)
        << "planted at " << formant << " Hz";

    // With them (the default), the pre-emphasised output has that spectrum: de-emphasis restores
    // the −6 dB/octave tilt of speech, which lifts the lowest frequencies of every spectrum.
    const corpus::Audio speech =
        SynthesiseSpeech(ConstantFrames(30, lsp, std::log(0.05)), ConstantExcitation(30, 0, 0));
    std::vector<double> psd = WelchSpectrum(speech.samples, 800, speech.samples.size());
    for (std::size_t bin = 0; bin < psd.size(); ++bin) {
      const double w = 2 * kPi * bin / 1024 * 16000 / 10000;  // at 10 kHz
      psd[bin] *= 1 - 2 * 0.97 * std::cos(w) + 0.97 * 0.97;
    }
    EXPECT_NEAR(peak_hz(psd), expected_hz, 40) << "planted at " << formant << " Hz, default chain";
  }
}

/// F0 of the signal from the highest autocorrelation peak between 60 and 400 Hz, refined by a
/// parabola through the peak and its neighbours.
double AutocorrelationF0(const std::vector<float>& x, std::size_t begin, std::size_t end, int rate) {
  const int min_lag = rate / 400, max_lag = rate / 60;
  std::vector<double> r(max_lag + 2, 0.0);
  for (int lag = min_lag - 1; lag <= max_lag + 1; ++lag) {
    for (std::size_t n = begin; n + lag < end; ++n) r[lag] += double(x[n]) * x[n + lag];
  }
  int best = min_lag;
  for (int lag = min_lag; lag <= max_lag; ++lag) {
    if (r[lag] > r[best]) best = lag;
  }
  const double shift = 0.5 * (r[best - 1] - r[best + 1]) / (r[best - 1] - 2 * r[best] + r[best + 1]);
  return rate / (best + shift);
}

TEST(SynthesiseSpeech, VoicedFramesHaveTheirF0) {
  for (const double f0 : {95.0, 120.0, 210.0, 287.0}) {
    const corpus::Audio audio =
        SynthesiseSpeech(ConstantFrames(45, OneFormantLsp(700, 0.08), std::log(0.05)), ConstantExcitation(45, f0, 1));
    const double measured = AutocorrelationF0(audio.samples, 1600, audio.samples.size(), audio.rate_hz);
    EXPECT_NEAR(measured / f0, 1.0, 0.01) << "F0 " << f0 << " Hz, measured " << measured;
  }
}

TEST(SynthesiseSpeech, AnalysingTheOutputGivesBackItsParameters) {
  // Synthesis → analysis (speech_analysis.h, the same conventions: log RMS of the
  // un-emphasised speech, LSPs of the pre-emphasised): the log RMS within 1 dB, the formant
  // pair where it was planted, F0 where it was.
  const Eigen::VectorXd lsp = OneFormantLsp(900, 0.04);
  const double log_rms = std::log(0.03);
  int pair = 0;
  for (int i = 1; i + 1 < kOrder; ++i) {
    if (lsp(i + 1) - lsp(i) < lsp(pair + 1) - lsp(pair)) pair = i;
  }
  for (const double voicing : {0.0, 1.0}) {
    const corpus::Audio audio =
        SynthesiseSpeech(ConstantFrames(40, lsp, log_rms), ConstantExcitation(40, 140, voicing));
    const SpeechParameters analysed = AnalyseSpeech(audio, 40, "synthesised");
    // A 25 ms window of noise holds few degrees of freedom, so the frame powers and the pair's
    // centre are averaged over frames.
    double power = 0, centre = 0;
    for (int f = 10; f < 35; ++f) {
      power += std::exp(2 * analysed.frames(f, kOrder)) / 25;
      centre += 0.5 * (analysed.frames(f, pair) + analysed.frames(f, pair + 1)) / 25;
      if (voicing == 1) {
        EXPECT_NEAR(analysed.frames(f, kOrder) - log_rms, 0.0, std::log(10.0) / 20) << "frame " << f;
        EXPECT_TRUE(analysed.pitch.voiced[f]) << "frame " << f;
        EXPECT_NEAR(analysed.pitch.f0_hz[f], 140.0, 2.0) << "frame " << f;
      }
    }
    EXPECT_NEAR(Db(std::sqrt(power)) - Db(std::exp(log_rms)), 0.0, 1.0) << "voicing " << voicing;
    // The pair straddling 900 Hz, found again within 20 Hz (0.0126 rad) from noise.
    if (voicing == 0) {
      EXPECT_NEAR(centre, 0.5 * (lsp(pair) + lsp(pair + 1)), 0.0126);
    }
  }
}

TEST(SynthesiseSpeech, LastsFramesOverTheFrameRate) {
  for (const int frames : {1, 2, 61, 200}) {
    const corpus::Audio a = SynthesiseSpeech(ConstantFrames(frames, EvenLsp(), -3), ConstantExcitation(frames, 120, 1));
    EXPECT_EQ(a.samples.size(), static_cast<std::size_t>(std::llround(frames / 60.0 * 16000))) << frames;
  }
  ExcitationTrack ex = ConstantExcitation(37, 120, 0.5);
  ex.frame_rate_hz = 100;
  SynthesisOptions options;
  options.output_rate_hz = 22050;
  EXPECT_EQ(SynthesiseSpeech(ConstantFrames(37, EvenLsp(), -3), ex, options).samples.size(), 8159u);  // 0.37 s
  options.output_rate_hz = 10000;  // the synthesis rate: no resampling
  EXPECT_EQ(SynthesiseSpeech(ConstantFrames(37, EvenLsp(), -3), ex, options).samples.size(), 3700u);
  EXPECT_TRUE(SynthesiseSpeech(Eigen::MatrixXd(0, kOrder + 1), ConstantExcitation(0, 0, 0)).samples.empty());
}

TEST(SynthesiseSpeech, IsDeterministicAndSeeded) {
  Eigen::MatrixXd frames = ConstantFrames(30, OneFormantLsp(900), std::log(0.1));
  for (int f = 0; f < 30; ++f) frames(f, 0) += 0.01 * f;  // moving parameters
  const ExcitationTrack ex = ConstantExcitation(30, 150, 0.6);
  const corpus::Audio a = SynthesiseSpeech(frames, ex), b = SynthesiseSpeech(frames, ex);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  EXPECT_EQ(std::memcmp(a.samples.data(), b.samples.data(), sizeof(float) * a.samples.size()), 0);
  SynthesisOptions other;
  other.noise_seed = 2;
  const corpus::Audio c = SynthesiseSpeech(frames, ex, other);
  EXPECT_NE(std::memcmp(a.samples.data(), c.samples.data(), sizeof(float) * a.samples.size()), 0);
}

TEST(SynthesiseSpeech, WildParametersNeverGiveNaNOrABlowUp) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> wild(-10.0, 10.0);
  constexpr int kWild = 90, kCalm = 60;
  const double target = 0.05;
  Eigen::MatrixXd frames = ConstantFrames(kWild + kCalm, OneFormantLsp(800), std::log(target));
  ExcitationTrack ex = ConstantExcitation(kWild + kCalm, 130, 1);
  for (int f = 0; f < kWild; ++f) {
    switch (f % 9) {
      case 0:
        frames.row(f).head(kOrder).setConstant(nan);
        break;
      case 1:
        frames.row(f).head(kOrder) = EvenLsp().reverse().transpose();
        break;  // out of order
      case 2:
        frames.row(f).head(kOrder).setConstant(0.5);
        break;  // all equal
      case 3:
        for (int i = 0; i < kOrder; ++i) frames(f, i) = 0.001 * i;
        break;  // crowded at 0
      case 4:
        for (int i = 0; i < kOrder; ++i) frames(f, i) = kPi - 0.001 * i;
        break;  // crowded at π
      case 5:
        for (int i = 0; i < kOrder; ++i) frames(f, i) = wild(rng);
        break;
      case 6:
        frames.row(f).head(kOrder).setConstant(inf);
        frames(f, 3) = -inf;
        break;
      default:
        break;
    }
    frames(f, kOrder) = std::array<double, 5>{1e6, nan, -inf, inf, 50}[f % 5];
    ex.f0_hz[f] = std::array<double, 6>{nan, -5, 0, 1e9, inf, 3}[f % 6];
    ex.voicing[f] = std::array<double, 4>{nan, 7, -1, 0.5}[f % 4];
  }
  const corpus::Audio audio = SynthesiseSpeech(frames, ex);
  ASSERT_EQ(audio.samples.size(), static_cast<std::size_t>(std::llround((kWild + kCalm) / 60.0 * 16000)));
  for (float s : audio.samples) {
    ASSERT_TRUE(std::isfinite(s));
    ASSERT_LE(std::abs(s), 1.0f);
  }
  // Once the parameters are sane again the output is too: the target RMS within 1 dB over the
  // last 0.5 s (the filter did not run away and stay there).
  const std::size_t last = audio.samples.size();
  EXPECT_NEAR(Db(Rms(audio.samples, last - 8000, last) / target), 0.0, 1.0);
}

TEST(SynthesiseSpeech, InconsistentInputsAreRefused) {
  EXPECT_THROW(SynthesiseSpeech(ConstantFrames(10, EvenLsp(), -3), ConstantExcitation(9, 100, 1)), InputError);
  EXPECT_THROW(SynthesiseSpeech(Eigen::MatrixXd::Zero(10, 1), ConstantExcitation(10, 100, 1)), InputError);
  ExcitationTrack ex = ConstantExcitation(10, 100, 1);
  ex.frame_rate_hz = 0;
  EXPECT_THROW(SynthesiseSpeech(ConstantFrames(10, EvenLsp(), -3), ex), InputError);
}

// ------------------------------------------------------------------------------------------
// FujisakiContour

TEST(FujisakiContour, APhraseRisesToItsPeakAtOneOverAlphaThenDeclines) {
  ContourOptions o;
  o.base_f0_hz = 180;
  constexpr double kRate = 100;
  const std::vector<double> f0 = FujisakiContour(300, kRate, 0.0, {0.0}, {}, o);
  ASSERT_EQ(f0.size(), 300u);
  EXPECT_DOUBLE_EQ(f0[0], 180.0);  // Gp(0) = 0
  const auto peak = std::max_element(f0.begin(), f0.end()) - f0.begin();
  EXPECT_NEAR(peak / kRate, 1.0 / o.alpha, 0.011);
  for (std::size_t i = peak + 1; i < f0.size(); ++i) ASSERT_LT(f0[i], f0[i - 1]) << "frame " << i;
  // Closed form at t = 0.5 s: ln F0 = ln Fb + Ap α² t e^(−αt).
  EXPECT_NEAR(std::log(f0[50]), std::log(180.0) + o.phrase_amplitude * 9 * 0.5 * std::exp(-1.5), 1e-12);
  // Before the phrase command, the base.
  const std::vector<double> late = FujisakiContour(50, kRate, 0.0, {1.0}, {}, o);
  EXPECT_DOUBLE_EQ(late[49], 180.0);
}

TEST(FujisakiContour, AnAccentRaisesF0AfterItsOnsetToTheCeilingAndReleasesIt) {
  ContourOptions o;
  constexpr double kRate = 100;
  const std::vector<double> phrase_only = FujisakiContour(300, kRate, 0.0, {0.0}, {}, o);
  const std::vector<double> accented = FujisakiContour(300, kRate, 0.0, {0.0}, {{1.0, 1.5}}, o);
  std::vector<double> ratio(300);
  for (int i = 0; i < 300; ++i) ratio[i] = std::log(accented[i] / phrase_only[i]);  // the accent component alone
  for (int i = 0; i <= 100; ++i) EXPECT_DOUBLE_EQ(ratio[i], 0.0) << "frame " << i;  // nothing before the onset
  for (int i = 101; i <= 115; ++i) EXPECT_GT(ratio[i], ratio[i - 1]) << "rising, frame " << i;
  for (int i = 116; i <= 150; ++i) EXPECT_GE(ratio[i], ratio[i - 1] - 1e-12) << "rising or at the ceiling, frame " << i;
  // The ceiling γ is reached when βt ≈ 3.9 (t ≈ 0.19 s): at 1.4 s the component is Aa γ exactly.
  EXPECT_NEAR(ratio[140], o.accent_amplitude * o.accent_ceiling, 1e-12);
  const auto peak = std::max_element(ratio.begin(), ratio.end()) - ratio.begin();
  EXPECT_GT(peak, 100);
  EXPECT_LE(peak, 151);
  // Released after the offset: the two clipped step responses cancel once both reach γ.
  for (int i = 152; i <= 165; ++i) EXPECT_LT(ratio[i], ratio[i - 1]) << "released, frame " << i;
  EXPECT_NEAR(ratio[299], 0.0, 1e-12);
  // The ends swapped mean the same accent.
  EXPECT_EQ(FujisakiContour(300, kRate, 0.0, {0.0}, {{1.5, 1.0}}, o), accented);
  EXPECT_THROW(FujisakiContour(10, 0.0, 0.0, {0.0}, {}, o), InputError);
}

TEST(SynthesiseSpeech, SpeedIsWellAboveRealTime) {
  // 10 s of moving voiced and unvoiced speech; the figure is printed for the README.
  constexpr int kFrames = 600;
  Eigen::MatrixXd frames = ConstantFrames(kFrames, OneFormantLsp(700), std::log(0.05));
  ExcitationTrack ex = ConstantExcitation(kFrames, 120, 1);
  for (int f = 0; f < kFrames; ++f) {
    frames.row(f).head(kOrder) = OneFormantLsp(500 + 400 * std::sin(f * 0.1)).transpose();
    ex.voicing[f] = (f / 20) % 3 == 0 ? 0.0 : 1.0;
  }
  const auto start = std::chrono::steady_clock::now();
  const corpus::Audio audio = SynthesiseSpeech(frames, ex);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double speed = audio.duration_s() / seconds;
  std::printf("synthesis: %.1f s of speech in %.3f s of wall time: %.0f× real time\n", audio.duration_s(), seconds,
              speed);
  EXPECT_GT(speed, 5.0);
}

}  // namespace
}  // namespace viaface::acoustics
