// Praat TextGrid files (text forms) for phone and word labels: the format of Praat and of most
// forced aligners (Montreal Forced Aligner, WebMAUS).
//
// Both text forms Praat writes are read by one tokenizer, as Praat itself reads them: only the
// numbers, the "strings" and the <flags> matter, in order; everything else (`xmin =`,
// `intervals: size =`, `item [1]:`) is decoration. A `!` starts a comment to the end of the line;
// `[…]` (an index) is skipped; inside a string `""` is one `"` and line breaks are allowed.
//
// Long form (Praat's "Save as text file"):       Short form ("Save as short text file"):
//   File type = "ooTextFile"                       File type = "ooTextFile"
//   Object class = "TextGrid"                      Object class = "TextGrid"
//
//   xmin = 0                                       0
//   xmax = 1.5                                     1.5
//   tiers? <exists>                                <exists>
//   size = 1                                       1
//   item []:                                       "IntervalTier"
//       item [1]:                                  "phones"
//           class = "IntervalTier"                 0
//           name = "phones"                        1.5
//           xmin = 0                               2
//           xmax = 1.5                             0
//           intervals: size = 2                    0.4
//           intervals [1]:                         "sil"
//               xmin = 0                           0.4
//               xmax = 0.4                         1.5
//               text = "sil"                       "a"
//           intervals [2]:
//               xmin = 0.4
//               xmax = 1.5
//               text = "a"
//
// Sequence after the header: grid xmin, xmax, <exists> (or <absent>: no tiers), tier count; per
// tier: class, name, xmin, xmax, item count, then per item `xmin xmax "text"` (IntervalTier) or
// `time "mark"` (TextTier, a point tier).
//
// Decisions:
// - Point tiers (TextTier) are skipped, with a note in Labels::notes naming the tier and line:
//   labels here are intervals, and a Praat file with a tone or event tier should still give
//   its phone and word tiers.
// - Encoding: UTF-8 (with or without BOM) and UTF-16 LE/BE (with BOM — Praat writes UTF-16 BE
//   when a label is not ASCII — or without, detected from the NUL bytes of ASCII text) are
//   decoded; texts come out as UTF-8. Invalid UTF-8 or UTF-16 is an InputError.
// - Checks: every time finite; xmin ≤ xmax for the grid, each tier and each interval; each tier
//   inside the grid and each interval inside its tier (tolerance 1e-9 s). Labels are kept in file
//   order, unsorted or overlapping (the corpus checker reports those). A tier's own xmin/xmax
//   are checked, then dropped (Labels keeps the grid's domain only).
// - Refused with a clear cause: binary TextGrids ("ooBinaryFile"), Praat's chronological
//   TextGrid, any other object class, truncated files, a missing string or number.
// Errors: InputError("FILE", "line N", cause), N the 1-based line of the offending token.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "viaface/corpus/labels.h"

namespace viaface::corpus {

/// Reads a TextGrid file (long or short text form, UTF-8 or UTF-16). Throws InputError.
Labels ReadTextGrid(const std::filesystem::path& path);

/// Parses TextGrid bytes already in memory; `name` is the file named in errors.
Labels ParseTextGrid(std::string_view bytes, const std::string& name);

struct TextGridWriteOptions {
  bool short_form = false;  // false: Praat's long text form; true: the short form
  /// Praat needs every interval tier to tile [xmin, xmax]: fill gaps before, between and after
  /// the (time-ordered) labels with empty intervals. Overlapping labels are written as they are.
  bool fill_gaps = true;
};

/// Writes UTF-8 text Praat opens. The grid's domain is [labels.start_s, labels.end_s], widened
/// to hold every label; every tier shares it. Times are written in the shortest form that reads
/// back to the same double, so write → read is exact. Atomic (AtomicOutputFile).
void WriteTextGrid(const std::filesystem::path& path, const Labels& labels,
                   const TextGridWriteOptions& options = {});

/// The text WriteTextGrid writes.
std::string FormatTextGrid(const Labels& labels, const TextGridWriteOptions& options = {});

}  // namespace viaface::corpus
