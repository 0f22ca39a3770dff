#include "viaface/synth/voice_head_motion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "viaface/frontend/spoken_chunk.h"

namespace viaface::synth {
namespace {

constexpr int kRate = 16000;
constexpr double kFps = 60.0;

// A buzz (20 harmonics, 1/k amplitudes) whose F0 goes linearly from f0_start to f0_end over
// `voiced_s`, between `silence_s` of silence before and after.
corpus::Audio Buzz(double f0_start, double f0_end, double voiced_s, double silence_s) {
  corpus::Audio audio;
  audio.rate_hz = kRate;
  const auto lead = static_cast<std::size_t>(silence_s * kRate), voiced = static_cast<std::size_t>(voiced_s * kRate);
  audio.samples.assign(2 * lead + voiced, 0.0f);
  double phase = 0;
  for (std::size_t i = 0; i < voiced; ++i) {
    const double f0 = f0_start + (f0_end - f0_start) * i / double(voiced);
    phase += 2 * std::numbers::pi * f0 / kRate;
    double s = 0;
    for (int k = 1; k <= 20; ++k) s += std::sin(k * phase) / k;
    audio.samples[lead + i] = static_cast<float>(0.15 * s);
  }
  return audio;
}

int Frames(const corpus::Audio& audio) { return static_cast<int>(std::lround(audio.duration_s() * kFps)); }

double Correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sa += a[i], sb += b[i], saa += a[i] * a[i], sbb += b[i] * b[i], sab += a[i] * b[i];
  return (n * sab - sa * sb) / std::sqrt((n * saa - sa * sa) * (n * sbb - sb * sb));
}

VoiceHeadOptions Options() {
  VoiceHeadOptions options;
  options.fps = kFps;
  options.pivot = Eigen::Vector3d(0, -40, -60);
  return options;
}

// Yehia et al. (2002): head motion follows F0 linearly. A planted voice whose F0 rises from 100 to
// 180 Hz lifts the chin as it rises: the F0-driven pitch correlates with F0 (r > 0.8) over the
// voiced frames and ends well above where it began.
TEST(VoiceHeadMotion, ARisingF0LiftsTheHead) {
  const corpus::Audio voice = Buzz(100, 180, 2.0, 0.5);
  VoiceHeadMotion head(Options());
  head.Next(voice, Frames(voice));
  const VoiceFeatures features = AnalyseVoice(voice, Frames(voice), Options());
  std::vector<double> f0, pitch;
  for (int f = 0; f < Frames(voice); ++f)
    if (features.f0_hz[f] > 0) f0.push_back(features.f0_hz[f]), pitch.push_back(head.angles()[f].pitch_deg);
  ASSERT_GT(f0.size(), 100u) << "the buzz was not tracked as voiced";
  EXPECT_NEAR(f0.front(), 100, 8);
  EXPECT_NEAR(f0.back(), 180, 8);
  EXPECT_GT(Correlation(f0, pitch), 0.8);
  EXPECT_GT(pitch.back() - pitch.front(), 2.0) << "the nod barely follows the rise (degrees)";
  double peak = 0, roll_peak = 0;
  for (const HeadAngles& a : head.angles()) peak = std::max(peak, std::abs(a.pitch_deg)), roll_peak = std::max(roll_peak, std::abs(a.roll_deg));
  EXPECT_LT(peak, 3.5) << "the nod is not small";
  EXPECT_GT(roll_peak, 0.2);
  EXPECT_LT(roll_peak, 1.2);
}

TEST(VoiceHeadMotion, SilenceGivesNoNodOnlyTheSlowDrift) {
  corpus::Audio silence;
  silence.rate_hz = kRate;
  silence.samples.assign(3 * kRate, 0.0f);
  VoiceHeadMotion head(Options());
  const auto poses = head.Next(silence, 180);
  double yaw_peak = 0;
  for (const HeadAngles& a : head.angles()) {
    EXPECT_EQ(a.pitch_deg, 0.0);
    EXPECT_EQ(a.roll_deg, 0.0);
    yaw_peak = std::max(yaw_peak, std::abs(a.yaw_deg));
  }
  EXPECT_GT(yaw_peak, 0.05);
  EXPECT_LE(yaw_peak, 1.0 + 1e-9);
  // No audio at all is silence too.
  VoiceHeadMotion none(Options());
  none.Next(corpus::Audio{}, 60);
  for (const HeadAngles& a : none.angles()) EXPECT_EQ(a.pitch_deg, 0.0);
}

TEST(VoiceHeadMotion, TheSameSeedGivesIdenticalPosesAnotherSeedAnotherDrift) {
  const corpus::Audio voice = Buzz(120, 160, 1.0, 0.3);
  VoiceHeadOptions options = Options();
  VoiceHeadMotion a(options), b(options);
  options.seed = 99;
  VoiceHeadMotion c(options);
  const auto pa = a.Next(voice, Frames(voice)), pb = b.Next(voice, Frames(voice)), pc = c.Next(voice, Frames(voice));
  int differ = 0;
  for (std::size_t f = 0; f < pa.size(); ++f) {
    EXPECT_EQ(pa[f], pb[f]) << f;
    differ += !pa[f].isApprox(pc[f]);
  }
  EXPECT_GT(differ, static_cast<int>(pa.size()) / 2);
}

TEST(VoiceHeadMotion, FixedIsTheIdentityAndScaledScalesEveryAngle) {
  const corpus::Audio voice = Buzz(100, 180, 1.0, 0.3);
  VoiceHeadOptions fixed = Options(), half = Options();
  fixed.mode = ParseHeadMode("fixed");
  half.mode = ParseHeadMode("scaled:0.5");
  VoiceHeadMotion still(fixed), natural(Options()), scaled(half);
  for (const Eigen::Matrix4f& pose : still.Next(voice, Frames(voice))) EXPECT_TRUE(pose.isIdentity());
  natural.Next(voice, Frames(voice));
  scaled.Next(voice, Frames(voice));
  for (int f = 0; f < Frames(voice); ++f) {
    EXPECT_NEAR(scaled.angles()[f].pitch_deg, 0.5 * natural.angles()[f].pitch_deg, 1e-12);
    EXPECT_NEAR(scaled.angles()[f].yaw_deg, 0.5 * natural.angles()[f].yaw_deg, 1e-12);
  }
}

// say renders chunk by chunk: a chunk cut in the middle of speech joins the next one without a
// jump, and the drift goes on where it was.
TEST(VoiceHeadMotion, ChunkJoinsAreContinuous) {
  const corpus::Audio voice = Buzz(100, 200, 2.0, 0.2);
  const int frames = Frames(voice), cut = frames / 2;
  corpus::Audio first = voice, second = voice;
  const auto samples = static_cast<std::size_t>(std::lround(cut / kFps * kRate));
  first.samples.resize(samples);
  second.samples.erase(second.samples.begin(), second.samples.begin() + samples);
  VoiceHeadMotion head(Options());
  head.Next(first, cut);
  std::vector<HeadAngles> angles = head.angles();
  head.Next(second, frames - cut);
  angles.insert(angles.end(), head.angles().begin(), head.angles().end());
  double largest_step = 0, join_step = 0;
  for (int f = 1; f < frames; ++f) {
    const double step = std::abs(angles[f].pitch_deg - angles[f - 1].pitch_deg) + std::abs(angles[f].yaw_deg - angles[f - 1].yaw_deg);
    if (f == cut) join_step = step;
    else largest_step = std::max(largest_step, step);
  }
  EXPECT_LT(join_step, 0.15) << "a jump of " << join_step << " degrees at the join";
  EXPECT_LT(join_step, 2.0 * largest_step + 1e-3);
}

// The text-to-speech voice say uses: the head nods a few degrees with its F0 (the planted
// relation, now on real intonation), the chin moves a few millimetres.
TEST(VoiceHeadMotion, ASpokenSentenceNodsAFewDegrees) {
  const frontend::SpokenChunk spoken =
      frontend::SpeakChunk("The birch canoe slid on the smooth planks. Glue the sheet to the dark blue background.",
                           frontend::Language::kEnglish);
  ASSERT_TRUE(spoken.audio);
  const int frames = Frames(*spoken.audio);
  VoiceHeadMotion head(Options());
  const auto poses = head.Next(*spoken.audio, frames);
  const VoiceFeatures features = AnalyseVoice(*spoken.audio, frames, Options());
  double pitch_peak = 0, roll_peak = 0, yaw_peak = 0, chin_mm = 0;
  std::vector<double> f0, pitch;
  for (int f = 0; f < frames; ++f) {
    const HeadAngles& a = head.angles()[f];
    pitch_peak = std::max(pitch_peak, std::abs(a.pitch_deg));
    roll_peak = std::max(roll_peak, std::abs(a.roll_deg));
    yaw_peak = std::max(yaw_peak, std::abs(a.yaw_deg));
    const Eigen::Vector3f chin(0, -100, 60);
    chin_mm = std::max(chin_mm, double(((poses[f] * chin.homogeneous()).head<3>() - chin).norm()));
    if (features.f0_hz[f] > 0) f0.push_back(std::log(features.f0_hz[f])), pitch.push_back(a.pitch_deg);
  }
  std::printf("flite sentence, %d frames: peak pitch %.2f deg, roll %.2f deg, yaw %.2f deg, chin moves up to %.1f mm; "
              "r(pitch, log F0) over %zu voiced frames = %.2f\n",
              frames, pitch_peak, roll_peak, yaw_peak, chin_mm, f0.size(), Correlation(f0, pitch));
  EXPECT_GT(pitch_peak, 0.7);
  EXPECT_LT(pitch_peak, 3.5);
  EXPECT_LT(yaw_peak, 1.0 + 1e-9);
  EXPECT_LT(chin_mm, 10.0);
  EXPECT_GT(Correlation(f0, pitch), 0.5);
}

// A nod turns about the top of the spine: the chin moves a few millimetres, not more.
TEST(HeadPoseOfAngles, TurnsAboutThePivot) {
  const Eigen::Vector3d pivot(0, -40, -60);
  const Eigen::Matrix4f pose = HeadPoseOfAngles({3.0, 0.0, 0.0}, pivot);
  const Eigen::Vector4f p = pose * pivot.cast<float>().homogeneous();
  EXPECT_TRUE(p.head<3>().isApprox(pivot.cast<float>(), 1e-5f));
  const Eigen::Vector3f chin(0, -100, 60);
  const Eigen::Vector3f moved = (pose * chin.homogeneous()).head<3>();
  EXPECT_GT(moved.z(), chin.z()) << "lifting the chin brings it forward";
  EXPECT_GT((moved - chin).norm(), 3.0);
  EXPECT_LT((moved - chin).norm(), 10.0);
  const Eigen::Matrix4f up = HeadPoseOfAngles({2.0, 0.0, 0.0}, Eigen::Vector3d::Zero());
  EXPECT_GT((up * Eigen::Vector4f(0, 0, 100, 1)).y(), 0.0f) << "positive pitch looks up";
}

}  // namespace
}  // namespace viaface::synth
