// Blinks and small gaze shifts of a talking face: seeded schedules on the movie's clock, applied
// outside the PCA face (face::RenderExtras), so they never move the markers or the mouth.
#pragma once

#include <cstdint>

#include "viaface/face/face_model.h"

namespace viaface::synth {

/// The seed of a run that names none (say, animate without --seed).
inline constexpr std::uint64_t kDefaultSeed = 1;

/// Spontaneous blinks. Rate: 17 ± 13 /min at rest and 26 ± 16 /min in conversation
/// (Bentivoglio et al. 1997, Movement Disorders 12(6): 1028–1034); a speaker, 23 /min. The
/// intervals are the minimum plus a log-normal excess with the mean that makes the rate (blink
/// intervals are strongly right-skewed). The lid profile: a fast down phase and a slower up phase
/// (VanderWerf et al. 2003, J Neurophysiol 89: 2784–2796: down ~ 80–100 ms, up about twice as
/// long), each a minimum-jerk stroke, 0.27 s in all.
struct BlinkOptions {
  bool enabled = true;
  double rate_per_min = 23.0;
  double min_interval_s = 1.0;    // no blink sooner than this after the last one began
  double interval_log_sd = 0.6;   // σ of the log of the excess over the minimum
  double close_s = 0.09;          // lids down
  double closed_s = 0.02;         // held shut
  double open_s = 0.16;           // lids up
  double duration_s() const { return close_s + closed_s + open_s; }
};

/// Small gaze shifts: saccades every 1–4 s (uniform) to a fixation that is back at the camera
/// (at_camera_share of them) or 1–3° away from it in a random direction (vertical offsets
/// halved: conversational gaze wanders mostly sideways), each a 50 ms minimum-jerk transition,
/// held in between.
struct GazeOptions {
  bool enabled = true;
  double min_interval_s = 1.0, max_interval_s = 4.0;
  double min_amplitude_deg = 1.0, max_amplitude_deg = 3.0;
  double at_camera_share = 0.6;
  double saccade_s = 0.05;
};

struct EyeMotionOptions {
  BlinkOptions blink;
  GazeOptions gaze;
};

/// The blink closure (0 open … 1 shut) and the gaze offset from the camera's direction (degrees,
/// RenderExtras conventions) at a time on the movie's clock. The schedules are drawn lazily from
/// the seed, so a run of any length costs O(1) memory and the same seed gives the same blinks
/// and gaze at the same times, whatever the order of the queries (fastest in increasing time).
class EyeMotion {
 public:
  explicit EyeMotion(const EyeMotionOptions& options = {}, std::uint64_t seed = kDefaultSeed);
  /// time_s ≥ 0. Blink 0 and gaze 0 when they are disabled.
  face::RenderExtras At(double time_s);
  const EyeMotionOptions& options() const { return options_; }

 private:
  void ResetBlinks();
  void ResetGaze();
  double DrawBlinkInterval();
  void DrawFixation(double& yaw_deg, double& pitch_deg);

  EyeMotionOptions options_;
  std::uint64_t seed_;
  std::uint64_t blink_state_ = 0, gaze_state_ = 0;  // draws so far, for a deterministic reset
  // Blinks: the last blink starting at or before the last query, and the next one.
  double blink_start_ = 0, blink_next_ = 0;
  // Gaze: the fixation being moved to (from `from`), since gaze_start_, and the next saccade.
  double gaze_start_ = 0, gaze_next_ = 0;
  double from_yaw_ = 0, from_pitch_ = 0, to_yaw_ = 0, to_pitch_ = 0;
};

/// The minimum-jerk stroke 10u³ − 15u⁴ + 6u⁵ of u clamped to [0, 1].
double MinimumJerkStep(double u);

}  // namespace viaface::synth
