// HTK / MOCHA-TIMIT label files (.lab): one label per line, `START END LABEL`.
//
//   0 0.25 sil                 MOCHA-TIMIT: times in seconds
//   0.25 0.28 breath
//
//   0 2500000 sil              HTK: times as integers in units of 100 ns
//   2500000 2800000 breath
//
// Unit rule (LabTimeUnit::kAuto): if every time in the file is an integer literal (digits only,
// no '.', no exponent) and the largest is ≥ 1000, the file is HTK (100-ns units: 1000 of them is
// only 0.1 ms, shorter than any utterance); otherwise seconds (1000 s would be a 17-minute
// utterance). A file of integers below 1000 is therefore read as seconds ("0 3 sil" is 3 s).
// The unit can be forced with HtkLabOptions::unit.
//
// Details: fields are separated by any ASCII whitespace (space, tab, CR, VT, FF); blank lines are skipped; CRLF accepted.
// HTK's optional fourth field (a score) and auxiliary fields after it are ignored. A line with
// fewer than three fields, a time that is not a finite non-negative number, or END < START is an
// InputError("FILE", "line N", cause). HTK's multi-level files (`///`) are refused. Labels keep
// file order; unsorted or overlapping labels are not refused (the corpus checker reports them).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "viaface/corpus/labels.h"

namespace viaface::corpus {

enum class LabTimeUnit {
  kAuto,           // the rule above
  kSeconds,        // MOCHA-TIMIT, Festival-style
  kHundredNanos,   // HTK: integers, 10^7 per second
};

struct HtkLabOptions {
  LabTimeUnit unit = LabTimeUnit::kAuto;
  std::string tier_name = std::string(kPhoneTierName);  // name of the returned tier
};

/// Reads a .lab file. Throws InputError naming file and line.
LabelTier ReadHtkLab(const std::filesystem::path& path, const HtkLabOptions& options = {});

/// Parses .lab text already in memory; `name` is the file named in errors.
LabelTier ParseHtkLab(std::string_view text, const std::string& name, const HtkLabOptions& options = {});

struct HtkLabWriteOptions {
  /// kSeconds (MOCHA style; each time in its shortest exact form, always with a '.' so kAuto
  /// reads it back as seconds) or kHundredNanos (HTK; times rounded to 100 ns). kAuto = seconds.
  LabTimeUnit unit = LabTimeUnit::kSeconds;
};

/// Writes one tier. Labels with empty text are left out (a .lab line needs a label; the gap
/// stays between the neighbours' times). Throws InputError naming the label index if a text
/// holds whitespace (it would split into fields). Atomic (AtomicOutputFile).
void WriteHtkLab(const std::filesystem::path& path, const LabelTier& tier,
                 const HtkLabWriteOptions& options = {});

/// The text WriteHtkLab writes; `name` is the file named in errors.
std::string FormatHtkLab(const LabelTier& tier, const std::string& name, const HtkLabWriteOptions& options = {});

}  // namespace viaface::corpus
