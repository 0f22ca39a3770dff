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
  std::vector<std::string> phones;
  Eigen::MatrixXd targets;   // P × C
  Eigen::VectorXd fallback;  // C
  Eigen::VectorXd Target(const std::string& phone) const;
};
PhoneTargets LearnPhoneTargets(const std::vector<TrainingUtterance>& utterances);

/// Cohen & Massaro (1993): each phone s has a dominance D_s(t) = α_s exp(−θ |t − c_s|^c)
/// (c_s the phone centre; θ before and after may differ), and the trajectory is
/// Σ D_s(t) T_s / Σ D_s(t). α is larger for bilabials and pauses.
struct DominanceOptions {
  double theta_before = 20.0, theta_after = 20.0;  // 1/s^c
  double exponent = 1.0;                           // c
  double alpha = 1.0, alpha_bilabial = 4.0, alpha_silence = 2.0;
};
Eigen::MatrixXd CohenMassaroTrajectory(const PhoneTargets& targets, const std::vector<TargetPhone>& phones,
                                       double rate_hz, double start_time_s, int frame_count,
                                       const DominanceOptions& options = {});

/// Key frames at phone centres (each phone's target), linearly interpolated, held at the ends.
Eigen::MatrixXd KeyframeTrajectory(const PhoneTargets& targets, const std::vector<TargetPhone>& phones,
                                   double rate_hz, double start_time_s, int frame_count);

}  // namespace viaface::codex
