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
  int max_candidates = 24;        // tokens kept per target phone (closest durations first)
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
  /// first target phone's start, last at the last one's end). MinJerkSpline through them gives
  /// the trajectory; a join point sits at every cut.
  ViaPointArrays via;
  double total_cost = 0;
};

/// Throws InputError("unit selection", "phone N", cause) for a target phone the codex does not
/// have, an empty target, or target times that are not increasing. Deterministic.
Selection SelectUnits(const Codex& codex, const std::vector<TargetPhone>& targets,
                      const SelectionOptions& options = {});

/// One line per phone for `say --explain`: time, phone in context, back-off level, source
/// utterance id and time, target and join cost.
std::string ExplainSelection(const Codex& codex, const std::vector<TargetPhone>& targets, const Selection& selection);

}  // namespace viaface::codex
