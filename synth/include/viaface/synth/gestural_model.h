// Gestural model of the simulated recording session: overlapping, critically damped gestures
// toward per-phone articulatory targets in the face model's posture space. Deliberately NOT the
// codex's via-point / minimum-jerk method, so a codex trained on its output learns something real.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "viaface/corpus/marker_track.h"
#include "viaface/face/face_model.h"
#include "viaface/frontend/speech.h"

namespace viaface::synth {

/// One phone's articulatory target: a mix of the canonical postures (a i u e o open relaxed
/// clenched), weights summing to 1, and how strongly the phone resists its neighbours.
struct ArticulatoryTarget {
  std::map<std::string, double> posture_weights;  // posture name → weight (normalised on use)
  double dominance = 1.0;                         // > 1 wins against neighbours (e.g. /p b m/)
  bool bilabial = false;                          // closure is enforced (lips must meet)
};

/// phone → target; phones of English (flite ARPAbet, lower case) and Japanese (the front end's
/// phonemes) share one table. Unknown phones fall back to `fallback`.
struct GestureTable {
  std::map<std::string, ArticulatoryTarget> targets;
  ArticulatoryTarget fallback;  // relaxed, dominance 0.5
  const ArticulatoryTarget& Find(const std::string& phone) const;
};

/// Reads a table kept as reviewable text (data/corpus/gesture_targets.txt):
///   # comment
///   phone  dominance  bilabial(0|1)  posture=weight posture=weight …
/// Throws InputError "FILE: line N: cause" for unknown postures, bad numbers, weights ≤ 0 in sum.
GestureTable ReadGestureTable(const std::filesystem::path& path);
/// The same table compiled in (identical to data/corpus/gesture_targets.txt; a test checks it).
GestureTable DefaultGestureTable();

struct GesturalModelOptions {
  double rate_hz = 60.0;            // output marker rate
  double time_constant_s = 0.022;   // τ of the critically damped dynamics x'' = (g − x)/τ² − 2x'/τ
  double overlap_s = 0.06;          // each gesture's activation starts this much before its phone
                                    // and decays this much after it (coarticulation)
  double integration_step_s = 0.001;
  double lead_silence_s = 0.0;      // extra relaxed frames before the first phone
  /// Bilabial closure: during every bilabial phone the LIP_UPPER–LIP_LOWER distance must come
  /// within this of the distance in the phone's own (closed) target.
  double closure_tolerance_mm = 0.5;
};

/// Per-repetition speaker variability: offsets added to each phone's posture weights.
struct GestureVariation {
  std::map<std::string, Eigen::VectorXd> target_offsets;  // phone → K offsets (sum ≈ 0)
};

/// Posture weights over time: F × K (K = model postures, rows sum to 1), F = frames at rate_hz
/// covering [0, last phone end]. Bilabial closure is not yet enforced here (see below).
Eigen::MatrixXd GesturePostureWeights(const std::vector<std::string>& posture_names,
                                      const GestureTable& table, const std::vector<frontend::PhoneSegment>& phones,
                                      const GesturalModelOptions& options = {},
                                      const GestureVariation& variation = {});

struct GestureSummary {
  int bilabial_phones = 0;
  int closures_fixed = 0;            // bilabial phones whose closure had to be enforced
  double max_closure_error_mm = 0;   // after the fix-up (≤ closure_tolerance_mm)
};

/// All the model's markers (face and head, in markers() order) driven by the gestures, in mm,
/// at options.rate_hz, no head motion, no noise. Marker positions are linear in the posture
/// weights, so each frame is (markers of the K postures) × weights. Bilabial closure is enforced:
/// in each bilabial phone the frame of smallest lip aperture is pulled (in posture space, toward
/// the phone's own closed target, neighbours eased in) until the aperture is within tolerance.
corpus::MarkerTrack AnimateGestures(const face::FaceModel& model, const GestureTable& table,
                                    const std::vector<frontend::PhoneSegment>& phones,
                                    const GesturalModelOptions& options = {},
                                    const GestureVariation& variation = {}, GestureSummary* summary = nullptr);

/// LIP_UPPER–LIP_LOWER distance per frame (mm; NaN where either is missing). Aborts if absent.
Eigen::VectorXd LipAperture(const corpus::MarkerTrack& track);

}  // namespace viaface::synth
