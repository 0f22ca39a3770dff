// The head motion of `say`, driven by the voice: Yehia, Kuratate & Vatikiotis-Bateson (2002,
// "Linking facial animation, head motion and speech acoustics", J. Phonetics 30: 555–568) found
// rigid head motion and F0 linearly related (r ≈ 0.7–0.8 for the head's rotation from F0 and
// back), so the head nods with the voice's F0 and rolls a little with it, while a slow seeded
// drift turns it sideways. Small and seeded: a few degrees, a few millimetres.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "viaface/corpus/audio.h"
#include "viaface/synth/animate.h"
#include "viaface/synth/eye_motion.h"

namespace viaface::synth {

/// Per frame of the movie (frame f centred at (f + ½) / fps):
///   level: RMS over 40 ms, dBFS; activity a ∈ [0, 1]: 1 within active_db of the utterance's
///     loud level (its 95th-percentile frame), 0 from active_db + fade_db below it or below
///     silence_dbfs, linear between — so a pause or silence drives nothing;
///   F0: acoustics::TrackPitch (YIN + Viterbi) at the movie's frame rate; in semitones about the
///     utterance's median voiced F0, divided by their standard deviation (at least
///     min_sd_semitones, so a flat utterance is not blown up), clamped to ±max_sd: a z-score;
///     unvoiced frames inside speech take the z interpolated between their voiced neighbours;
///   drive = z · a, low-passed by two one-pole stages of time constant smoothing_s / 2.45 each
///     (an impulse response ~ 0.25 s wide at half height), fed lead_s early to make up for their
///     delay (2τ);
///   pitch (chin up, positive) = pitch_deg_per_sd · drive, roll = roll_deg_per_sd · drive: peaks
///     about ±3° and ±1°; yaw = a sum of three sinusoids of 0.07–0.25 Hz with seeded phases and
///     frequencies, peak yaw_noise_deg, whatever the voice.
/// Rotations turn about `pivot` (FaceLandmarks::neck_pivot, the top of the spine), so a nod also
/// moves the face a few millimetres. The utterance is the chunk of one Next() call.
struct VoiceHeadOptions {
  HeadMode mode;                      // fixed: identity; scaled:K: every angle × K
  double fps = 60.0;
  std::uint64_t seed = kDefaultSeed;
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();  // model frame, mm
  double pitch_deg_per_sd = 1.2;
  double roll_deg_per_sd = 0.4;
  double max_sd = 2.5;
  double min_sd_semitones = 1.0;
  double smoothing_s = 0.25;
  double yaw_noise_deg = 1.0;
  double active_db = 25.0, fade_db = 10.0, silence_dbfs = -60.0;
};

/// One frame's head angles, degrees: pitch positive lifts the chin, roll positive tilts the head
/// towards the subject's right shoulder (−x), yaw positive turns the face towards the subject's
/// left. pitch and roll come from the voice, yaw from the seeded drift.
struct HeadAngles {
  double pitch_deg = 0, roll_deg = 0, yaw_deg = 0;
};

/// The voice of one chunk, frame by frame (see VoiceHeadOptions).
struct VoiceFeatures {
  std::vector<double> f0_hz;      // 0 where unvoiced
  std::vector<double> level_db;   // dBFS
  std::vector<double> activity;   // a ∈ [0, 1]
  std::vector<double> drive;      // z · a, before smoothing
};
/// `frames` frames from the start of `voice` (rate 0 or no samples: silence; samples past its end
/// count as silence).
VoiceFeatures AnalyseVoice(const corpus::Audio& voice, int frames, const VoiceHeadOptions& options);

/// The rigid pose (model frame) of head angles turned about `pivot`:
/// T(pivot) · Ry(yaw) · Rx(−pitch) · Rz(roll) · T(−pivot).
Eigen::Matrix4f HeadPoseOfAngles(const HeadAngles& angles, const Eigen::Vector3d& pivot);

/// The head of a streamed movie, chunk after chunk: the filter's state and the frame count carry
/// over, so the head is continuous across chunk joins, and the same seed and voice give the same
/// poses. One thread.
class VoiceHeadMotion {
 public:
  explicit VoiceHeadMotion(const VoiceHeadOptions& options);
  /// The poses of the next `frames` frames from their voice (audio from the first of them).
  std::vector<Eigen::Matrix4f> Next(const corpus::Audio& voice, int frames);
  /// The angles of the frames of the last Next() call (all zero when the head is fixed).
  const std::vector<HeadAngles>& angles() const { return angles_; }
  bool moving() const { return options_.mode.kind != HeadMode::Kind::kFixed; }

 private:
  double YawNoise(long frame) const;

  VoiceHeadOptions options_;
  double frequency_hz_[3] = {}, phase_[3] = {}, amplitude_deg_[3] = {};
  long frames_done_ = 0;
  double stage1_ = 0, stage2_ = 0;  // the low-pass's state
  std::vector<HeadAngles> angles_;
};

}  // namespace viaface::synth
