// Gap handling for marker tracks: short occlusions are bridged by a smooth spline and marked as
// filled; long ones stay gaps, and a per-frame mask says which frames are usable for training.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "viaface/corpus/marker_track.h"

namespace viaface::corpus {

struct GapFillingResult {
  MarkerTrack track;  // the input with every gap of ≤ max_gap_s filled
  /// F × M: true where the sample was filled (was a gap in the input).
  Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic> filled;
  /// Per frame: every face marker (kFace) is present after filling. Frames inside long gaps are
  /// false and must be left out of training (codex, estimators) downstream.
  std::vector<bool> usable;
  int filled_samples = 0;     // marker-frames filled
  int remaining_gaps = 0;     // gaps (runs) left because they were too long or at an end
};

/// Fills each gap — a run of missing frames of one marker — that lasts at most max_gap_s (its
/// missing frame count ≤ max_gap_s · rate_hz) and has a present sample on both sides, by a cubic
/// Hermite spline per coordinate between the two samples that bound it, with end tangents from
/// the present samples beyond them (the second-order one-sided difference when two are present,
/// exact for a quadratic; fewer neighbours fall back to the chord, so a run of a single sample
/// between gaps gives a straight line). The curve is
/// C¹ with the data at both ends. Gaps touching the first or last frame are never extrapolated.
/// Aborts if max_gap_s < 0.
GapFillingResult FillShortGaps(const MarkerTrack& track, double max_gap_s);

/// Per frame: every face marker present (no filling). Same meaning as GapFillingResult::usable.
std::vector<bool> UsableFrames(const MarkerTrack& track);

}  // namespace viaface::corpus
