#include "viaface/synth/eye_motion.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "seeded_random.h"

namespace viaface::synth {
namespace {

// Counter-based draws: the k-th uniform of a stream is a hash of (seed, stream, k), so a
// schedule restarts from its beginning without replaying a generator's state.
constexpr std::uint64_t kBlinkStream = 0xB11Cull, kGazeStream = 0x6A2Eull;

double UniformDraw(std::uint64_t seed, std::uint64_t stream, std::uint64_t& counter) {
  const std::uint64_t bits = detail::Mix(detail::Mix(detail::Mix(seed) ^ stream) + counter++);
  return static_cast<double>(bits >> 11) * 0x1.0p-53;  // [0, 1)
}

}  // namespace

double MinimumJerkStep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}

EyeMotion::EyeMotion(const EyeMotionOptions& options, std::uint64_t seed) : options_(options), seed_(seed) {
  ResetBlinks();
  ResetGaze();
}

double EyeMotion::DrawBlinkInterval() {
  const BlinkOptions& b = options_.blink;
  // Mean interval 60 / rate; the excess over the minimum log-normal with that mean:
  // E[exp(μ + σZ)] = exp(μ + σ²/2).
  const double mean_excess = std::max(0.05, 60.0 / b.rate_per_min - b.min_interval_s);
  const double sigma = b.interval_log_sd;
  const double mu = std::log(mean_excess) - 0.5 * sigma * sigma;
  const double u1 = 1.0 - UniformDraw(seed_, kBlinkStream, blink_state_);
  const double u2 = UniformDraw(seed_, kBlinkStream, blink_state_);
  const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  return b.min_interval_s + std::exp(mu + sigma * z);
}

void EyeMotion::ResetBlinks() {
  blink_state_ = 0;
  // The first blink at a random phase of the first interval (never on the first frame).
  const double first = DrawBlinkInterval();
  blink_start_ = -1e9;
  blink_next_ = 0.2 + UniformDraw(seed_, kBlinkStream, blink_state_) * first;
}

void EyeMotion::DrawFixation(double& yaw_deg, double& pitch_deg) {
  const GazeOptions& g = options_.gaze;
  const double at_camera = UniformDraw(seed_, kGazeStream, gaze_state_);
  const double amplitude = g.min_amplitude_deg + (g.max_amplitude_deg - g.min_amplitude_deg) *
                                                     UniformDraw(seed_, kGazeStream, gaze_state_);
  const double direction = 2.0 * std::numbers::pi * UniformDraw(seed_, kGazeStream, gaze_state_);
  if (at_camera < g.at_camera_share) {
    yaw_deg = pitch_deg = 0.0;
  } else {
    yaw_deg = amplitude * std::cos(direction);
    pitch_deg = 0.5 * amplitude * std::sin(direction);
  }
}

void EyeMotion::ResetGaze() {
  gaze_state_ = 0;
  from_yaw_ = from_pitch_ = to_yaw_ = to_pitch_ = 0.0;
  gaze_start_ = -1e9;
  const GazeOptions& g = options_.gaze;
  gaze_next_ = g.min_interval_s + (g.max_interval_s - g.min_interval_s) *
                                      UniformDraw(seed_, kGazeStream, gaze_state_);
}

face::RenderExtras EyeMotion::At(double t) {
  face::RenderExtras extras;
  if (options_.blink.enabled) {
    if (t < blink_start_) ResetBlinks();  // a query back in time: replay from the start
    while (blink_next_ <= t) {
      blink_start_ = blink_next_;
      blink_next_ = blink_start_ + DrawBlinkInterval();
    }
    const BlinkOptions& b = options_.blink;
    const double s = t - blink_start_;
    if (s < b.close_s) extras.blink = MinimumJerkStep(s / b.close_s);
    else if (s < b.close_s + b.closed_s) extras.blink = 1.0;
    else if (s < b.duration_s()) extras.blink = 1.0 - MinimumJerkStep((s - b.close_s - b.closed_s) / b.open_s);
  }
  if (options_.gaze.enabled) {
    const GazeOptions& g = options_.gaze;
    if (t < gaze_start_) ResetGaze();
    while (gaze_next_ <= t) {
      // The saccade starts from where the eyes are at its onset (the last one is long finished:
      // intervals ≥ 1 s ≫ 50 ms, but say so rather than assume it).
      const double done = MinimumJerkStep((gaze_next_ - gaze_start_) / g.saccade_s);
      from_yaw_ += (to_yaw_ - from_yaw_) * done;
      from_pitch_ += (to_pitch_ - from_pitch_) * done;
      DrawFixation(to_yaw_, to_pitch_);
      gaze_start_ = gaze_next_;
      gaze_next_ = gaze_start_ + g.min_interval_s + (g.max_interval_s - g.min_interval_s) *
                                                        UniformDraw(seed_, kGazeStream, gaze_state_);
    }
    const double s = MinimumJerkStep((t - gaze_start_) / g.saccade_s);
    extras.gaze_yaw_deg = from_yaw_ + (to_yaw_ - from_yaw_) * s;
    extras.gaze_pitch_deg = from_pitch_ + (to_pitch_ - from_pitch_) * s;
  }
  return extras;
}

}  // namespace viaface::synth
