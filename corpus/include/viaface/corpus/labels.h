// Phone and word labels of an utterance: named tiers of timed intervals, read from and
// written to Praat TextGrid, HTK / MOCHA .lab and viaface's own JSON (chosen by extension).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace viaface::corpus {

/// One labelled interval, in seconds from the start of the recording. An empty text is an
/// unlabelled stretch (Praat's empty intervals); readers keep such intervals as they are.
struct Label {
  double start_s = 0.0;
  double end_s = 0.0;
  std::string text;  // UTF-8
};

/// A named sequence of labels ("phones", "words", …), in file order. Readers do not sort and
/// do not refuse unsorted or overlapping labels (the corpus checker reports those).
struct LabelTier {
  std::string name;
  std::vector<Label> labels;
};

/// All tiers of one utterance over the time domain [start_s, end_s].
struct Labels {
  double start_s = 0.0;
  double end_s = 0.0;
  std::vector<LabelTier> tiers;
  /// What a reader left out and why, e.g. "tier 'tones' (line 40): point tier skipped".
  std::vector<std::string> notes;

  /// The first tier with this name, or nullptr.
  const LabelTier* Find(std::string_view name) const;
};

/// The tier name readers give a single-tier format (.lab) and writers prefer for it.
inline constexpr std::string_view kPhoneTierName = "phones";

/// Reads labels by extension (case-insensitive): `.TextGrid` (ReadTextGrid), `.lab` (ReadHtkLab:
/// one tier named "phones", domain [min(0, first start), last end]), `.json` (ReadLabelsJson).
/// Throws InputError for any other extension and for every reader's errors.
Labels ReadLabels(const std::filesystem::path& path);

/// Writes labels by extension, like ReadLabels. `.lab` holds one tier: the one named "phones"
/// if present, else the first (InputError if there is none). Atomic (AtomicOutputFile).
void WriteLabels(const std::filesystem::path& path, const Labels& labels);

}  // namespace viaface::corpus
