// The YIN + Viterbi pitch tracker on signals of known F0 (tones, pulse trains, a glide), on
// signals with no F0 (silence, noise), on octave traps, and on flite speech.
#include "viaface/acoustics/pitch_tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "test_assets.h"
#include "viaface/frontend/flite_speech.h"

namespace viaface::acoustics {
namespace {

constexpr double kPi = std::numbers::pi;

corpus::Audio Tone(const std::vector<std::pair<double, double>>& partials, double duration_s, int rate_hz = 16000) {
  corpus::Audio a;
  a.rate_hz = rate_hz;
  a.samples.resize(static_cast<size_t>(duration_s * rate_hz));
  for (size_t n = 0; n < a.samples.size(); ++n) {
    double s = 0;
    for (auto [f, amp] : partials) s += amp * std::sin(2 * kPi * f * n / rate_hz + 0.3);
    a.samples[n] = static_cast<float>(s);
  }
  return a;
}

/// Unit pulses every rate/f0 samples (rounded, so the period jitters by up to a sample when it
/// is not a whole number of samples) through a one-pole low-pass, a crude glottal source.
corpus::Audio PulseTrain(double f0_hz, double duration_s, int rate_hz = 16000) {
  corpus::Audio a;
  a.rate_hz = rate_hz;
  a.samples.assign(static_cast<size_t>(duration_s * rate_hz), 0.0f);
  for (int k = 0;; ++k) {
    const long long i = std::llround(k * rate_hz / f0_hz);
    if (i >= static_cast<long long>(a.samples.size())) break;
    a.samples[i] = 1.0f;
  }
  double y = 0;
  for (float& s : a.samples) {
    y = s + 0.9 * y;
    s = static_cast<float>(0.1 * y);
  }
  return a;
}

int FrameCount(const corpus::Audio& a, double rate_hz = 60.0) {
  return static_cast<int>(std::floor(a.duration_s() * rate_hz)) + 1;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

/// Checks that every frame whose 40 ms window lies inside [from_s, to_s] is voiced at f0 ± 1 %.
void ExpectSteadyF0(const PitchTrack& t, double f0, double from_s, double to_s, const std::string& what) {
  int checked = 0;
  for (size_t f = 0; f < t.f0_hz.size(); ++f) {
    const double time = t.start_time_s + f / t.frame_rate_hz;
    if (time < from_s + 0.04 || time > to_s - 0.04) continue;
    ++checked;
    ASSERT_TRUE(t.voiced[f]) << what << ": frame " << f;
    EXPECT_NEAR(t.f0_hz[f], f0, 0.01 * f0) << what << ": frame " << f;
    EXPECT_GT(t.periodicity[f], 0.9) << what << ": frame " << f;
  }
  EXPECT_GT(checked, 20) << what;
}

TEST(PitchTrackerTest, PureTonesAtKnownF0AreTrackedWithinOnePercent) {
  for (double f0 : {100.0, 150.0, 220.0}) {
    corpus::Audio a = Tone({{f0, 0.5}}, 0.8);
    PitchTrack t = TrackPitch(a, FrameCount(a));
    ExpectSteadyF0(t, f0, 0.0, 0.8, "tone " + std::to_string(f0));
  }
  // Another sample rate, and a tone near each end of the range.
  ExpectSteadyF0(TrackPitch(Tone({{70.0, 0.3}}, 0.8, 44100), 49), 70.0, 0.0, 0.8, "70 Hz at 44.1 kHz");
  ExpectSteadyF0(TrackPitch(Tone({{380.0, 0.3}}, 0.8, 8000), 49), 380.0, 0.0, 0.8, "380 Hz at 8 kHz");
}

TEST(PitchTrackerTest, PulseTrainsAtKnownF0AreTrackedWithinOnePercent) {
  for (double f0 : {100.0, 150.0, 220.0}) {
    corpus::Audio a = PulseTrain(f0, 0.8);
    PitchTrack t = TrackPitch(a, FrameCount(a));
    ExpectSteadyF0(t, f0, 0.0, 0.8, "pulses " + std::to_string(f0));
  }
}

TEST(PitchTrackerTest, SilenceIsUnvoiced) {
  corpus::Audio a;
  a.rate_hz = 16000;
  a.samples.assign(16000, 0.0f);
  PitchTrack t = TrackPitch(a, 60);
  ASSERT_EQ(t.f0_hz.size(), 60u);
  for (int f = 0; f < 60; ++f) {
    EXPECT_FALSE(t.voiced[f]);
    EXPECT_EQ(t.f0_hz[f], 0.0);
  }
  // A whisper below the silence level (−50 dBFS) is silence too, even when periodic.
  PitchTrack quiet = TrackPitch(Tone({{150.0, 0.002}}, 1.0), 60);
  EXPECT_EQ(std::count(quiet.voiced.begin(), quiet.voiced.end(), true), 0);
}

TEST(PitchTrackerTest, WhiteNoiseIsUnvoiced) {
  corpus::Audio a;
  a.rate_hz = 16000;
  a.samples.resize(32000);
  std::mt19937_64 rng(4);
  std::normal_distribution<float> n(0.0f, 0.1f);
  for (float& s : a.samples) s = n(rng);
  PitchTrack t = TrackPitch(a, 120);
  EXPECT_EQ(std::count(t.voiced.begin(), t.voiced.end(), true), 0);
  for (double p : t.periodicity) EXPECT_LT(p, 0.5);
}

TEST(PitchTrackerTest, AStrongOctaveComponentDoesNotMakeItJump) {
  // 150 Hz with half as much 300 Hz: the period is still 1/150 s.
  PitchTrack up = TrackPitch(Tone({{150.0, 0.4}, {300.0, 0.2}}, 0.8), 49);
  ExpectSteadyF0(up, 150.0, 0.0, 0.8, "150 + 300/2");
  // 200 Hz with half as much 100 Hz beneath it: the period is 1/100 s, not the louder 1/200.
  PitchTrack down = TrackPitch(Tone({{200.0, 0.4}, {100.0, 0.2}}, 0.8), 49);
  ExpectSteadyF0(down, 100.0, 0.0, 0.8, "200 + 100/2");
}

TEST(PitchTrackerTest, AGlideIsFollowedWithoutBeingHeldBack) {
  // F0 rising exponentially from 120 to 240 Hz over one second (an octave per second).
  corpus::Audio a;
  a.rate_hz = 16000;
  a.samples.resize(16000);
  double phase = 0;
  for (size_t n = 0; n < a.samples.size(); ++n) {
    const double f = 120.0 * std::pow(2.0, n / 16000.0);
    phase += 2 * kPi * f / 16000;
    a.samples[n] = static_cast<float>(0.3 * std::sin(phase) + 0.1 * std::sin(2 * phase));
  }
  PitchTrack t = TrackPitch(a, 61);
  for (int f = 3; f <= 57; ++f) {
    const double expected = 120.0 * std::pow(2.0, f / 60.0);
    ASSERT_TRUE(t.voiced[f]) << f;
    EXPECT_NEAR(t.f0_hz[f], expected, 0.015 * expected) << "frame " << f;
  }
}

TEST(PitchTrackerTest, FramesFollowTheStartTimeAndAreUnvoicedOutsideTheAudio) {
  // Silence for 0.5 s, then a 150 Hz tone for 0.5 s; frames run from −0.2 s to 1.3 s.
  corpus::Audio a = Tone({{150.0, 0.4}}, 1.0);
  std::fill(a.samples.begin(), a.samples.begin() + 8000, 0.0f);
  PitchOptions options;
  options.start_time_s = -0.2;
  PitchTrack t = TrackPitch(a, 91, options);
  EXPECT_EQ(t.start_time_s, -0.2);
  for (int f = 0; f < 91; ++f) {
    const double time = -0.2 + f / 60.0;
    if (time < 0.47 || time > 1.03) {
      EXPECT_FALSE(t.voiced[f]) << "t = " << time;
    } else if (time > 0.53 && time < 0.97) {
      ASSERT_TRUE(t.voiced[f]) << "t = " << time;
      EXPECT_NEAR(t.f0_hz[f], 150.0, 1.5) << "t = " << time;
    }
  }
}

TEST(PitchTrackerTest, IsDeterministic) {
  frontend::Speech speech = frontend::SpeakWithFlite("Deterministic answers, please.");
  const int frames = FrameCount(speech.audio);
  PitchTrack a = TrackPitch(speech.audio, frames), b = TrackPitch(speech.audio, frames);
  EXPECT_EQ(a.f0_hz, b.f0_hz);
  EXPECT_EQ(a.voiced, b.voiced);
  EXPECT_EQ(a.periodicity, b.periodicity);
}

TEST(PitchTrackerTest, FliteSpeechHasAPlausibleF0AndVoicedVowels) {
  frontend::Speech speech = frontend::SpeakWithFlite("The birch canoe slid on the smooth planks. Glue the sheet to the dark blue background.");
  PitchTrack t = TrackPitch(speech.audio, FrameCount(speech.audio));
  std::vector<double> voiced_f0;
  for (size_t f = 0; f < t.f0_hz.size(); ++f) {
    if (t.voiced[f]) voiced_f0.push_back(t.f0_hz[f]);
  }
  const double median = Median(voiced_f0);
  EXPECT_GT(median, 150.0);
  EXPECT_LT(median, 250.0);
  // Frames well inside vowels are voiced; frames well inside pauses are not.
  const std::string vowels[] = {"aa", "ae", "ah", "ao", "aw", "ax", "ay", "eh", "er", "ey", "ih", "iy", "ow", "oy", "uh", "uw"};
  int vowel_frames = 0, vowel_voiced = 0, pause_frames = 0, pause_voiced = 0;
  for (const frontend::PhoneSegment& p : speech.phones) {
    const bool vowel = std::find(std::begin(vowels), std::end(vowels), p.phone) != std::end(vowels);
    const bool pause = p.phone == "pau";
    if (!vowel && !pause) continue;
    for (size_t f = 0; f < t.f0_hz.size(); ++f) {
      const double time = f / 60.0;
      if (time < p.start_s + 0.025 || time > p.end_s - 0.025) continue;
      (vowel ? vowel_frames : pause_frames)++;
      if (t.voiced[f]) (vowel ? vowel_voiced : pause_voiced)++;
    }
  }
  ASSERT_GT(vowel_frames, 30);
  EXPECT_GT(vowel_voiced, 0.9 * vowel_frames) << vowel_voiced << " of " << vowel_frames;
  EXPECT_LE(pause_voiced, 0.1 * pause_frames) << pause_voiced << " of " << pause_frames;
  // And no octave jumps between neighbouring voiced frames.
  int jumps = 0;
  for (size_t f = 1; f < t.f0_hz.size(); ++f) {
    if (t.voiced[f] && t.voiced[f - 1] && std::abs(std::log2(t.f0_hz[f] / t.f0_hz[f - 1])) > 0.7) ++jumps;
  }
  EXPECT_EQ(jumps, 0);
}

/// Glottal closure instants (s) from a laryngograph (EGG) signal: closure is the steepest rise
/// of vocal-fold contact, a sharp peak of the differentiated EGG (Henrich et al. 2004, JASA
/// 115). Peaks are local maxima over ±1.25 ms that reach 30 % of the largest rise within
/// ±20 ms and stand above the noise of an open glottis.
std::vector<double> GlottalClosures(const corpus::Audio& egg) {
  const int n = static_cast<int>(egg.samples.size()), half = egg.rate_hz / 800, context = egg.rate_hz / 50;
  std::vector<double> d(n, 0.0);
  for (int i = 1; i < n; ++i) d[i] = egg.samples[i] - egg.samples[i - 1];
  std::vector<double> closures;
  for (int i = context; i < n - context; ++i) {
    bool peak = d[i] > 0.005;
    for (int k = -half; k <= half && peak; ++k) peak = k == 0 || (k < 0 ? d[i + k] < d[i] : d[i + k] <= d[i]);
    if (!peak) continue;
    const double local = *std::max_element(d.begin() + i - context, d.begin() + i + context + 1);
    if (d[i] >= 0.3 * local) closures.push_back(static_cast<double>(i) / egg.rate_hz);
  }
  return closures;
}

/// Reference F0 at time t from the closures in t ± 20 ms: voiced when there are at least three
/// whole cycles of regular length (longest < 1.25 × shortest), F0 = cycles / their total length.
double ReferenceF0(const std::vector<double>& closures, double t) {
  std::vector<double> periods;
  for (size_t i = 1; i < closures.size(); ++i) {
    if (closures[i - 1] >= t - 0.02 && closures[i] <= t + 0.02) periods.push_back(closures[i] - closures[i - 1]);
  }
  if (periods.size() < 3) return 0.0;
  const auto [lo, hi] = std::minmax_element(periods.begin(), periods.end());
  if (*hi >= 1.25 * *lo || *lo < 1.0 / 400) return 0.0;
  double sum = 0;
  for (double p : periods) sum += p;
  return periods.size() / sum;
}

TEST(PitchTrackerDataTest, MochaSpeechAgreesWithItsLaryngograph) {
  // MOCHA-TIMIT fsew0 utterance 001 (female, "This was easy for us."): the speech and a
  // laryngograph recorded with it. F0 from the laryngograph's glottal closures is the reference
  // (independent of YIN: no difference function, no vocal tract in the signal).
  VIAFACE_REQUIRE_ASSETS(assets);
  const auto dir = assets / "mocha-timit-sample";
  const corpus::Audio speech = corpus::ReadAudio(dir / "fsew0_001.wav");
  const std::vector<double> closures = GlottalClosures(corpus::ReadAudio(dir / "fsew0_001.lar"));
  const int frames = FrameCount(speech);
  PitchTrack t = TrackPitch(speech, frames);
  int reference_voiced = 0, both = 0, within = 0, false_voiced = 0, reference_unvoiced = 0;
  std::vector<double> errors;
  for (int f = 0; f < frames; ++f) {
    const double ref = ReferenceF0(closures, f / 60.0);
    if (ref > 0) {
      ++reference_voiced;
      if (!t.voiced[f]) continue;
      ++both;
      errors.push_back(std::abs(t.f0_hz[f] / ref - 1));
      if (errors.back() < 0.07) ++within;
    } else {
      ++reference_unvoiced;
      if (t.voiced[f]) ++false_voiced;
    }
  }
  // Measured: 36 of 43 reference-voiced frames voiced, all 36 within 7 % (median 1.1 %; YIN
  // weights the louder end of a 40 ms window, the reference every cycle equally, so they part
  // by up to 6 % where F0 and level fall together), 4 of 90 other frames voiced.
  ASSERT_GT(reference_voiced, 30);
  EXPECT_GE(both, 0.75 * reference_voiced) << both << " of " << reference_voiced;
  EXPECT_GE(within, 0.9 * both) << within << " of " << both;
  EXPECT_LT(Median(errors), 0.025);
  EXPECT_LE(false_voiced, 0.1 * reference_unvoiced) << false_voiced << " of " << reference_unvoiced;
}

}  // namespace
}  // namespace viaface::acoustics
