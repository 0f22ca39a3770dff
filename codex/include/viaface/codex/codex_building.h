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
/// start_time_s + f / rate_hz) and its phone labels (names, in time order, contiguous or not;
/// gaps between labels become "pau").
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
  /// Phone labels through NormalisePhoneName; an utterance whose labels have no lower-case
  /// letter at all (CMU / HTK upper-case ARPAbet) is folded whole, so its "N" becomes "n".
  bool normalise_phone_names = true;
  /// Called after each utterance, from the worker thread that finished it, under a mutex.
  std::function<void(int done, int total)> progress;
};

/// Loads utterance i of n on request (so a large corpus is never held whole). Called from the
/// worker threads at the same time (for different i): it must be safe for that.
using TrainingSource = std::function<TrainingUtterance(int index)>;

struct CodexBuildSummary {
  int utterances = 0, skipped = 0;     // skipped: no phones, or fewer than 2 frames (noted)
  /// "ID: cause" per skipped utterance, and per utterance whose extraction stayed above the
  /// bound (possible with min_interval_s), in utterance order.
  std::vector<std::string> notes;
  int via_points = 0;
  double seconds_of_speech = 0;
  double worst_error_mm = 0;           // largest per-utterance extraction error
};

/// Extracts via points for each utterance, keeps the head motion stretch given (may be empty),
/// and indexes the result. Per utterance: labels normalised, refused when they overlap, run
/// backwards, or — except pauses — leave the channels' time span by more than one frame; clipped
/// to the frames with a sample (extraction puts its first and last via points there); gaps
/// filled with "pau" and adjacent pauses merged; via points by ExtractViaPoints (ErrorSpec kRms over the output
/// map, 3 outputs per point — a marker, distance in mm — or 1 when the outputs are not x,y,z
/// triples; prune on). The phone set is the sorted names of all utterances. When
/// channels.neutral_markers is empty it becomes the mean over all pause frames without a gap
/// of output_offset + output_map · channels (the channels themselves without a map), when
/// there are marker names and pause frames. channels.rate_hz is the utterances' rate (all must
/// agree) and error_bound_mm the option's. Deterministic for any thread count (the error thrown
/// is the lowest-numbered utterance's). Throws InputError(ID, place, cause) naming the
/// utterance for bad labels, a channel count other than channels.channel_names, or a different
/// rate; InputError("codex build", …) when no utterance is left to build from; whatever the
/// source throws.
Codex BuildCodex(int utterance_count, const TrainingSource& source, CodexChannels channels,
                 CodexHeadMotion head_motion, CodexProvenance provenance,
                 const CodexBuildOptions& options = {}, CodexBuildSummary* summary = nullptr);

/// The phone name as codexes keep it: whitespace removed, lower case, trailing ARPAbet stress
/// digits dropped ("AA1" → "aa"), pau / sil / sp / h# / # / empty → "pau"; "N" and "Q" (the
/// Japanese front end's moraic nasal and geminate) are kept as they are.
std::string NormalisePhoneName(std::string_view phone);

}  // namespace viaface::codex
