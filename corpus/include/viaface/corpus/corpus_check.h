// Validation of a corpus folder (`viaface corpus check`): every problem is reported, each with
// its file, a place (line, time or frame) and a severity, instead of stopping at the first.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace viaface::corpus {

/// Exit-code policy (docs/corpus.md): any kFatal problem → `corpus check` exits 1; warnings alone
/// → exit 0. Fatal: the utterance cannot be used as it stands (a file missing or unreadable, a
/// rate that disagrees with the manifest, labels past the end of the audio, unsorted or
/// overlapping labels, a marker with no sample at all, degenerate head markers, text and labels
/// that clearly disagree). Warning: usable with care (a stretch where every face marker is
/// missing — excluded from training downstream —, no head markers at all, text that could not
/// be transcribed).
enum class Severity { kWarning, kFatal };
std::string_view ToString(Severity severity);  // "warning" | "fatal"

struct CorpusProblem {
  Severity severity = Severity::kFatal;
  std::string file;   // as the manifest names it (relative), or the manifest itself
  std::string place;  // "line 12", "t = 1.234 s", "frames 10–40 (t = 0.167–0.667 s)", "utterance 's01'"
  std::string message;
};

/// "fatal: FILE: PLACE: MESSAGE" (parts left out when empty).
std::string ToString(const CorpusProblem& problem);

/// Words → phones for the text-vs-labels check (the coordinator passes the flite front end);
/// std::nullopt when the text cannot be transcribed (then a warning, not a fatal problem).
using PhoneTranscriber = std::function<std::optional<std::vector<std::string>>(const std::string& text)>;

struct CorpusCheckOptions {
  /// Relative tolerance between a file's rate and the manifest's.
  double rate_tolerance = 0.01;
  /// A label may end this much after the end of the audio before it counts as past the end.
  double label_end_tolerance_s = 0.02;
  /// Stretches where every face marker is missing are reported when they last at least this.
  double all_missing_min_s = 0.0;
  /// Head markers whose spread about their best-fit line is below this are collinear.
  double collinear_tolerance_mm = 1.0;
  /// Text vs phone labels: reported when the edit distance between the label phones and the
  /// transcriber's phones (silences removed, case and stress digits folded) exceeds this share of
  /// the longer sequence. Tolerant by design: front ends and aligners differ in a few phones.
  double max_phone_error_rate = 0.4;
  /// Text vs word tier: the same measure over the letters of the words (case, punctuation and word breaks folded).
  double max_word_error_rate = 0.25;
  /// Null: the phone comparison is skipped (the word-tier comparison still runs).
  PhoneTranscriber transcriber;
};

/// Checks DIR: the manifest (present, parseable), then per utterance: its files exist and read;
/// marker rate and audio rate match the manifest; the manifest's markers are in the marker file;
/// every label tier sorted and without overlaps (intervals with start ≤ end), none past the end
/// of the audio; no marker without any sample; stretches where every face marker is missing;
/// head markers ≥ 3 and not collinear (at the frame where most of them are present); text vs
/// the phone tier (through options.transcriber) and vs the word tier. Never throws for problems
/// in the data: they become CorpusProblems.
std::vector<CorpusProblem> CheckCorpus(const std::filesystem::path& dir, const CorpusCheckOptions& options = {});

/// True when any problem is fatal.
bool HasFatalProblem(const std::vector<CorpusProblem>& problems);

/// The exit code of `corpus check` for these problems: 1 if any is fatal, else 0.
int CheckExitCode(const std::vector<CorpusProblem>& problems);

/// Levenshtein distance between two token sequences (unit costs).
int EditDistance(const std::vector<std::string>& a, const std::vector<std::string>& b);

}  // namespace viaface::corpus
