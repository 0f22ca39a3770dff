#include "viaface/synth/voice_head_motion.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "seeded_random.h"
#include "viaface/acoustics/pitch_tracker.h"

namespace viaface::synth {
namespace {

constexpr double kDegrees = std::numbers::pi / 180.0;
constexpr double kLevelWindowS = 0.04;

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::clamp(p, 0.0, 1.0) * (values.size() - 1));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

}  // namespace

VoiceFeatures AnalyseVoice(const corpus::Audio& voice, int frames, const VoiceHeadOptions& options) {
  VoiceFeatures out;
  out.f0_hz.assign(frames, 0.0);
  out.level_db.assign(frames, -200.0);
  out.activity.assign(frames, 0.0);
  out.drive.assign(frames, 0.0);
  if (frames <= 0 || voice.rate_hz <= 0 || voice.samples.empty()) return out;
  const double fps = options.fps;

  // Level: RMS over 40 ms centred on each frame.
  const auto n = static_cast<long>(voice.samples.size());
  const long half = std::max(1L, std::lround(kLevelWindowS * voice.rate_hz / 2));
  for (int f = 0; f < frames; ++f) {
    const long centre = std::lround((f + 0.5) / fps * voice.rate_hz);
    double energy = 0;
    for (long i = std::max(0L, centre - half); i < std::min(n, centre + half); ++i)
      energy += double(voice.samples[i]) * voice.samples[i];
    out.level_db[f] = 10.0 * std::log10(energy / (2.0 * half) + 1e-20);
  }
  const double loud = Percentile(out.level_db, 0.95);
  if (loud < options.silence_dbfs) return out;  // silence throughout
  for (int f = 0; f < frames; ++f) {
    const double below = loud - out.level_db[f];
    out.activity[f] = out.level_db[f] < options.silence_dbfs
                          ? 0.0
                          : std::clamp(1.0 - (below - options.active_db) / options.fade_db, 0.0, 1.0);
  }

  // F0 at the movie's frames, as a z-score of semitones about the utterance's median.
  if (voice.rate_hz < 8000) return out;  // the pitch tracker's floor: loudness alone then (drive 0)
  acoustics::PitchOptions pitch;
  pitch.frame_rate_hz = fps;
  pitch.start_time_s = 0.5 / fps;
  const acoustics::PitchTrack track = acoustics::TrackPitch(voice, frames, pitch);
  std::vector<double> semitones;
  std::vector<bool> voiced(frames, false);
  for (int f = 0; f < frames; ++f) {
    voiced[f] = track.voiced[f] && track.f0_hz[f] > 0 && out.activity[f] > 0;
    if (voiced[f]) out.f0_hz[f] = track.f0_hz[f];
  }
  std::vector<double> voiced_f0;
  for (int f = 0; f < frames; ++f)
    if (voiced[f]) voiced_f0.push_back(out.f0_hz[f]);
  if (voiced_f0.empty()) return out;
  const double median = Percentile(voiced_f0, 0.5);
  double sum = 0, sum2 = 0;
  for (double f0 : voiced_f0) {
    const double st = 12.0 * std::log2(f0 / median);
    sum += st, sum2 += st * st;
  }
  const double count = static_cast<double>(voiced_f0.size());
  const double sd = std::sqrt(std::max(0.0, sum2 / count - (sum / count) * (sum / count)));
  const double scale = std::max(sd, options.min_sd_semitones);
  std::vector<double> z(frames, 0.0);
  for (int f = 0; f < frames; ++f)
    if (voiced[f]) z[f] = std::clamp(12.0 * std::log2(out.f0_hz[f] / median) / scale, -options.max_sd, options.max_sd);

  // Unvoiced frames inside a stretch of speech: z interpolated between their voiced neighbours
  // (held at the stretch's ends; 0 in a stretch with no voiced frame).
  for (int f = 0; f < frames;) {
    if (out.activity[f] <= 0) {
      ++f;
      continue;
    }
    int end = f;
    while (end < frames && out.activity[end] > 0) ++end;
    int last = -1;  // the last voiced frame seen in the stretch
    for (int g = f; g < end; ++g) {
      if (!voiced[g]) continue;
      if (last < 0) {
        for (int h = f; h < g; ++h) z[h] = z[g];
      } else {
        for (int h = last + 1; h < g; ++h) z[h] = z[last] + (z[g] - z[last]) * (h - last) / double(g - last);
      }
      last = g;
    }
    if (last >= 0)
      for (int h = last + 1; h < end; ++h) z[h] = z[last];
    f = end;
  }
  for (int f = 0; f < frames; ++f) out.drive[f] = z[f] * out.activity[f];
  return out;
}

Eigen::Matrix4f HeadPoseOfAngles(const HeadAngles& a, const Eigen::Vector3d& pivot) {
  const Eigen::Matrix3d rotation = (Eigen::AngleAxisd(a.yaw_deg * kDegrees, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(-a.pitch_deg * kDegrees, Eigen::Vector3d::UnitX()) *
                                    Eigen::AngleAxisd(a.roll_deg * kDegrees, Eigen::Vector3d::UnitZ()))
                                       .toRotationMatrix();
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
  pose.topLeftCorner<3, 3>() = rotation;
  pose.topRightCorner<3, 1>() = pivot - rotation * pivot;
  return pose.cast<float>();
}

VoiceHeadMotion::VoiceHeadMotion(const VoiceHeadOptions& options) : options_(options) {
  // The drift's three sinusoids: frequencies in 0.07–0.25 Hz, random phases, amplitudes that
  // share the peak.
  detail::Random random(detail::Mix(detail::Mix(options.seed) ^ 0x4EADull));
  double total = 0;
  for (int i = 0; i < 3; ++i) {
    frequency_hz_[i] = random.Uniform(0.07, 0.25);
    phase_[i] = random.Uniform(0.0, 2.0 * std::numbers::pi);
    amplitude_deg_[i] = random.Uniform(0.5, 1.0);
    total += amplitude_deg_[i];
  }
  for (double& a : amplitude_deg_) a *= options.yaw_noise_deg / total;
}

double VoiceHeadMotion::YawNoise(long frame) const {
  const double t = frame / options_.fps;
  double yaw = 0;
  for (int i = 0; i < 3; ++i) yaw += amplitude_deg_[i] * std::sin(2.0 * std::numbers::pi * frequency_hz_[i] * t + phase_[i]);
  return yaw;
}

std::vector<Eigen::Matrix4f> VoiceHeadMotion::Next(const corpus::Audio& voice, int frames) {
  frames = std::max(frames, 0);
  angles_.assign(frames, HeadAngles{});
  std::vector<Eigen::Matrix4f> poses(frames, Eigen::Matrix4f::Identity());
  if (!moving()) {
    frames_done_ += frames;
    return poses;
  }
  const double k = options_.mode.kind == HeadMode::Kind::kScaled ? options_.mode.scale : 1.0;
  const VoiceFeatures features = AnalyseVoice(voice, frames, options_);
  const double tau_s = options_.smoothing_s / 2.45;
  const double alpha = 1.0 - std::exp(-1.0 / (tau_s * options_.fps));
  const int lead = static_cast<int>(std::lround(2.0 * tau_s * options_.fps));
  for (int f = 0; f < frames; ++f) {
    const double input = f + lead < frames ? features.drive[f + lead] : 0.0;  // a chunk ends in a pause
    stage1_ += alpha * (input - stage1_);
    stage2_ += alpha * (stage1_ - stage2_);
    HeadAngles& a = angles_[f];
    a.pitch_deg = k * options_.pitch_deg_per_sd * stage2_;
    a.roll_deg = k * options_.roll_deg_per_sd * stage2_;
    a.yaw_deg = k * YawNoise(frames_done_ + f);
    poses[f] = HeadPoseOfAngles(a, options_.pivot);
  }
  frames_done_ += frames;
  return poses;
}

}  // namespace viaface::synth
