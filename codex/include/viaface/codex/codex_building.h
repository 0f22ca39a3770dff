// Building a codex from phone-labelled channel trajectories: via points per utterance (the
// extraction of via_point_extraction.h), phones mapped to one phone set, duration statistics.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "viaface/codex/codex.h"
#include "viaface/codex/via_point_extraction.h"

namespace viaface::codex {

/// One training utterance: channel samples F × C (NaN gaps) at `rate_hz` (frame f at
/// start_time_s + f / rate_hz) and its phone labels (names, contiguous or not; gaps between
/// labels become "pau").
struct TrainingPhone {
  std::string phone;
  double start_s = 0, end_s = 0;
};
struct TrainingUtterance {
  std::string id, text;
  Eigen::MatrixXd channels;
  double rate_hz = 60.0, start_time_s = 0.0;
  std::vector<TrainingPhone> phones;
};

struct CodexBuildOptions {
  double error_bound_mm = 0.5;         // worst-marker RMS through the output map
  bool refine_times = false;           // Ceres refinement: better fits, ~10× slower
  double min_interval_s = 1.0 / 30.0;  // smallest gap between via points
  int threads = 2;                     // utterances are extracted in parallel; output identical
  /// Phone labels are lower-cased, ARPAbet stress digits dropped, sil/sp/h#/empty → "pau".
  bool normalise_phone_names = true;
  std::function<void(int done, int total)> progress;
};

/// Loads utterance i of n on request (so a large corpus is never held whole).
using TrainingSource = std::function<TrainingUtterance(int index)>;

struct CodexBuildSummary {
  int utterances = 0, skipped = 0;     // skipped: no phones, or fewer than 2 frames (noted)
  std::vector<std::string> notes;      // "ID: cause" per skipped utterance
  int via_points = 0;
  double seconds_of_speech = 0;
  double worst_error_mm = 0;           // largest per-utterance extraction error
};

/// Extracts via points for each utterance, keeps the head motion stretch given (may be empty),
/// and indexes the result. channels.rate_hz and error_bound_mm are set from the options.
/// Deterministic for any thread count. Throws InputError naming the utterance for phone labels
/// that do not fit the channels' time span by more than one frame.
Codex BuildCodex(int utterance_count, const TrainingSource& source, CodexChannels channels,
                 CodexHeadMotion head_motion, CodexProvenance provenance,
                 const CodexBuildOptions& options = {}, CodexBuildSummary* summary = nullptr);

/// The phone name as codexes keep it (see CodexBuildOptions::normalise_phone_names).
std::string NormalisePhoneName(std::string_view phone);

}  // namespace viaface::codex
