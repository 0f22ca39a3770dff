// `viaface batch` plans: one stimulus a row (CSV or JSON Lines), every row checked before any
// work starts; shards of a plan; full-factorial plans from a sentence list; PsychoPy's CSV.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace viaface::synth {

/// What a stimulus shows and plays. av: face and sound; audio: the sound with a still frame
/// (the item's own first frame: the face at rest before it speaks); video: the face, silent;
/// incongruent: this item's face with the sound of item `audio_from`, aligned at the start;
/// face-audio: the sound synthesised from the face motion (say --audio face).
enum class StimulusCondition { kAv, kAudio, kVideo, kIncongruent, kFaceAudio };
const char* ToString(StimulusCondition condition);

enum class NoiseKind { kWhite, kSpeechShaped, kBabble };
const char* ToString(NoiseKind kind);

/// One row of a plan, paths resolved against the plan's folder. Exactly one source: text (with
/// lang), markers (+ optional audio and labels), or vpt (+ optional audio).
struct BatchItem {
  int row = 0;                      // the row's line in the plan file (1-based; CSV header = 1)
  std::string id;                   // [A-Za-z0-9._-]+, unique: the outputs' names
  std::string text, lang = "auto";
  std::filesystem::path markers, audio, labels, vpt;
  std::string face = "auto";
  int width = 640, height = 480;
  double fps = 60;
  StimulusCondition condition = StimulusCondition::kAv;
  std::string audio_from;           // incongruent: the id whose sound this item plays
  /// incongruent: how the partner's speech is placed under the face. start: both from 0;
  /// phones: shifted (not warped) so that the two items' speech phones line up best — the mean
  /// difference of their boundaries when both have as many phones (McGurk pairs such as /ba/ and
  /// /ga/), else the first speech phone's onset.
  std::string align = "start";
  std::optional<double> snr_db;     // speech in noise: SNR on the speech's active level (P.56)
  NoiseKind noise = NoiseKind::kWhite;
  int talkers = 6;                  // babble: text-to-speech talkers summed
  std::string head = "natural";     // natural | fixed | scaled:K
  std::string view;                 // YAW,PITCH in degrees (say / animate --view); empty: 0,0
  std::string background;           // #rrggbb (--background); empty: the default grey
  std::uint64_t seed = 1;           // blinks, gaze, head drift; the noise's seed is derived from it and the id
  std::vector<std::string> also;    // say's side files kept beside the stimulus: csv, textgrid, vpt

  bool from_text() const { return !text.empty(); }
  bool from_markers() const { return !markers.empty(); }
  bool from_vpt() const { return !vpt.empty(); }
};

/// The columns a plan may have, in the order `batch plan` writes them.
const std::vector<std::string>& BatchPlanColumns();

/// Reads a plan: `.csv` (RFC 4180: a header row, fields with commas or quotes quoted, "" inside
/// quotes) or `.jsonl` (one object a line, blank lines skipped). Every row is checked — unknown
/// column, no or two sources, missing file, bad number, SNR outside −30…40 dB, unknown condition,
/// noise or head, incongruent without a known audio_from, duplicate id — and all problems are
/// thrown together as one InputError, one line each ("plan.csv: row 4: snr_db 'x' is not a number").
std::vector<BatchItem> ReadBatchPlan(const std::filesystem::path& plan);

/// The canonical parameters of an item (what its outputs depend on), as compact JSON with
/// sorted keys: the resume check compares it, the manifest records it.
std::string BatchItemParameters(const BatchItem& item);

/// The seed of an item's noise: a hash of its seed and id, so shards and reruns agree.
std::uint64_t NoiseSeed(const BatchItem& item);

/// Shard `index` of `count` (0 ≤ index < count): the items whose position in the plan is
/// index mod count — deterministic, and every item in exactly one shard. Parses "I/N".
struct Shard {
  int index = 0, count = 1;
};
Shard ParseShard(const std::string& text);  // UsageError for anything but I/N with 0 ≤ I < N
std::vector<BatchItem> ShardOf(const std::vector<BatchItem>& items, const Shard& shard);

/// A CSV field as RFC 4180 writes it: quoted (quotes doubled) when it holds a comma, quote or line break.
std::string QuoteCsvField(const std::string& value);

/// A full-factorial plan: every sentence × condition × SNR (an empty SNR list: clean only).
/// Faces are counterbalanced across sentences and conditions by a Latin square (the face of
/// sentence s in condition c is faces[(s + c) mod F]), so every face appears equally often in
/// every condition when the sentence count is a multiple of F. Incongruent items take the
/// speech of the next sentence's av item at the same SNR (cyclically). Ids: s001-av-snr-6 etc.
struct FactorialPlanOptions {
  std::vector<std::string> sentences;
  std::vector<std::string> conditions = {"av"};
  std::vector<double> snrs_db;
  std::string noise = "speech-shaped";
  std::vector<std::string> faces = {"auto"};
  std::string lang = "auto";
  std::string size = "640x480";
  double fps = 60;
  std::uint64_t seed = 1;
};
/// The plan as CSV text (BatchPlanColumns' order). Throws UsageError on an unknown condition
/// or noise, or no sentences.
std::string FormatFactorialPlan(const FactorialPlanOptions& options);

}  // namespace viaface::synth
