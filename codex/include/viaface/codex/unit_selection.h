// Unit selection over the codex: for each target phone the best available tokens (exact
// triphone, viseme-class contexts, diphone, monophone), the cheapest sequence by dynamic
// programming over target and join costs, each unit warped to the target durations and joined
// to its neighbour inside the phones they share; the result is one via-point sequence.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "viaface/codex/codex.h"
#include "viaface/codex/min_jerk_spline.h"
#include "viaface/codex/via_points.h"

namespace viaface::codex {

/// A phone to synthesise, in codex phone names, with its target times (s).
struct TargetPhone {
  std::string phone;
  double start_s = 0, end_s = 0;
};

/// How a target phone's candidates matched its context, best first.
enum class BackoffLevel {
  kTriphone,   // left, centre and right all exact
  kViseme,     // centre exact, both contexts of the same viseme class
  kDiphone,    // centre exact and one context exact (the other anything)
  kMonophone,  // centre exact only
};
std::string_view ToString(BackoffLevel level);  // "triphone" | "viseme" | "diphone" | "monophone"

struct SelectionOptions {
  int max_candidates = 24;        // tokens kept per target phone (lowest target cost first, ties by token)
  double duration_weight = 1.0;   // target cost: weight × (log(token centre / target duration))²
  double context_weight = 1.0;    // target cost per mismatching context: 0 exact, 0.5 same viseme, 1 other
  double join_weight = 1.0;       // join cost: mean squared marker distance (mm²) at the cut …
  double join_velocity_weight = 0.01;  // … plus this × mean squared velocity difference ((mm/s)²)
  int cut_candidates = 5;         // cut times tried per join, evenly inside the shared span
  double join_guard_s = 1.0 / 30.0;  // via points closer than this to a cut are dropped
};

struct SelectedUnit {
  int token = -1;                 // index into Codex::tokens()
  BackoffLevel level = BackoffLevel::kMonophone;
  double target_cost = 0, join_cost = 0;  // join_cost: to the previous unit (0 for the first)
  double cut_s = 0;               // time of the cut to the next unit (the last: its end)
};

struct Selection {
  std::vector<SelectedUnit> units;   // one per target phone
  /// The concatenated via points (times s, channel units, strictly increasing, first at the
  /// first target phone's start, last at the last one's end, at least 1 ms apart).
  /// MinJerkSpline through them (zero end velocity and acceleration) gives the trajectory; a join
  /// point sits at every cut.
  ViaPointArrays via;
  double total_cost = 0;
};

/// The method (Hunt & Black 1996 unit selection over triphone-sized via-point arrays):
///  - candidates of target phone i: the first back-off level (triphone, viseme, diphone,
///    monophone) with any token; the utterance edge and pauses count as "silence" for viseme
///    classes (VisemeClass with the codex's language); at most max_candidates, by target cost
///    = duration_weight·log²(token centre duration / target duration) + context_weight·(mismatch
///    left + right), mismatch 0 exact, 0.5 same viseme class, 1 other;
///  - each candidate warped onto the target (WarpUnit);
///  - join cost between units of phones i and i+1: the minimum over cut_candidates cut times
///    mid(i) + (k+1)/(K+1)·(mid(i+1) − mid(i)) (mid = phone centre) of join_weight · mean over
///    markers of ‖W Δposition‖² + join_velocity_weight · mean over markers of ‖W Δvelocity‖²
///    (W = output_map, identity when empty; mean over markers = 3/rows × the sum);
///  - Viterbi over target + join costs, ties to the lower-ranked candidate;
///  - concatenation: the first unit's value at the start; each unit's own via points more than
///    join_guard_s inside its stretch between cuts; at each cut the mean of the two units'
///    values; the last unit's value at the end; points closer than 1 ms merged (never a join
///    point). One spline through all of it is continuous in position, velocity and acceleration
///    and passes through each unit's own extreme postures (lip closures).
/// Throws InputError("unit selection", "phone N" (0-based), cause) for a target phone the codex
/// does not have (naming it), target times that are not increasing (place "phone N"), or an empty
/// target. Deterministic.
Selection SelectUnits(const Codex& codex, const std::vector<TargetPhone>& targets,
                      const SelectionOptions& options = {});

/// Token `token` as the unit of target phone `phone`: its normalised via points (see
/// Codex::NormalisedTokenViaPoints) mapped piecewise linearly onto the target phones — u in
/// [k, k+1) goes to start(phone+k) + (u − k)·duration(phone+k), k = −1, 0, 1. Where the target
/// has no phone before (after) `phone`, the token's points beyond are dropped and the span ends
/// at the target phone's start (end) with the source utterance's spline value there. Points
/// closer than 1 ms are merged (the later dropped, except the last).
/// The unit's trajectory in target time is MinJerkSpline(via, ends): the end velocities and
/// accelerations are the source motion's at the span's ends, rescaled by the warp (a zero-end
/// spline would flatten every unit near its ends, which lie inside the phones where units are cut).
struct WarpedUnit {
  ViaPointArrays via;         // times in s (target), channel units
  SplineEndConditions ends;   // per channel, in target time
};
WarpedUnit WarpUnit(const Codex& codex, int token, const std::vector<TargetPhone>& targets, int phone);

/// One line per phone for `say --explain`: time, phone in context, back-off level, source
/// utterance id and time (the start of the token's centre phone there), target and join cost:
///   t=0.512–0.598  p  (ah-p+ao)  triphone  from en_0012 @1.234 s  target 0.03 join 0.41
std::string ExplainSelection(const Codex& codex, const std::vector<TargetPhone>& targets, const Selection& selection);

}  // namespace viaface::codex
