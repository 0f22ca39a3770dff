// Two classic ways to turn timed phones into trajectories, as baselines for the codex:
// Cohen–Massaro dominance-function coarticulation over per-phone targets, and linear
// interpolation between per-phone key frames.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "viaface/codex/codex_building.h"
#include "viaface/codex/unit_selection.h"

namespace viaface::codex {

/// Per-phone targets learnt from training utterances: the mean channel vector over the middle
/// third of each phone's frames (NaN frames skipped), and a fallback (the mean of all targets)
/// for phones never seen.
struct PhoneTargets {
  std::vector<std::string> phones;  // P, sorted, as NormalisePhoneName gives them
  Eigen::MatrixXd targets;   // P × C
  Eigen::VectorXd fallback;  // C
  /// The phone's row (looked up as given, then normalised), else the fallback.
  Eigen::VectorXd Target(const std::string& phone) const;
};
/// Pools, per phone (names normalised), every frame whose time lies in [start + d/3, end − d/3]
/// (d the label's duration; a phone shorter than that takes the frame nearest its centre), per
/// channel skipping NaN. A channel a phone never showed takes the fallback's value. Labels are
/// used as given (no "pau" is put in gaps). Throws InputError naming the utterance when the
/// channel counts differ, and when no frame is labelled at all.
PhoneTargets LearnPhoneTargets(const std::vector<TrainingUtterance>& utterances);

/// Cohen & Massaro (1993), "Modeling coarticulation in synthetic visual speech", in Models and
/// Techniques in Computer Animation (Springer), 139–156: each phone s has a dominance
/// D_s(t) = α_s exp(−θ |τ|^c), τ = t − c_s (c_s the phone centre), θ = θ_before for τ < 0 and
/// θ_after otherwise, and the trajectory is F(t) = Σ_s D_s(t) T_s / Σ_s D_s(t) (T_s the phone's
/// target). α is alpha_bilabial for VisemeClass "bilabial", alpha_silence for pauses, else
/// alpha. Where every D_s underflows (Σ D → 0, far from all phones) the nearest phone's target
/// is used. Returns frame_count × C (frame f at start_time_s + f / rate_hz); unknown phones take
/// the fallback; no phones: the fallback throughout.
struct DominanceOptions {
  double theta_before = 20.0, theta_after = 20.0;  // 1/s^c
  double exponent = 1.0;                           // c
  double alpha = 1.0, alpha_bilabial = 4.0, alpha_silence = 2.0;
};
Eigen::MatrixXd CohenMassaroTrajectory(const PhoneTargets& targets, const std::vector<TargetPhone>& phones,
                                       double rate_hz, double start_time_s, int frame_count,
                                       const DominanceOptions& options = {});

/// Key frames at phone centres (each phone's target), linearly interpolated, held at the ends.
/// Returns frame_count × C like CohenMassaroTrajectory.
Eigen::MatrixXd KeyframeTrajectory(const PhoneTargets& targets, const std::vector<TargetPhone>& phones,
                                   double rate_hz, double start_time_s, int frame_count);

}  // namespace viaface::codex
