// viaface's own JSON label format: every tier of an utterance in one file, exact times.
//
//   {
//     "format": "viaface-labels",
//     "version": 1,
//     "start_s": 0,
//     "end_s": 2.2,
//     "tiers": [
//       {"name": "phones", "labels": [
//         {"start_s": 0, "end_s": 0.25, "text": "sil"},
//         {"start_s": 0.25, "end_s": 0.28, "text": "breath"}
//       ]}
//     ]
//   }
//
// "format" and "version" are the magic and version (required; version must be 1). "start_s" and
// "end_s" are the utterance's domain (optional: default min(0, smallest start) and the largest
// end). Every
// label needs all three keys; times finite, start_s ≤ end_s, labels within the domain (1e-9 s).
// Unknown keys are ignored (room for later versions). Times are written in their shortest exact
// form, so write → read is identical. Errors: InputError("FILE", place, cause) with place
// "line N" for JSON syntax and a path like "tiers[0].labels[3].end_s" for content.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "viaface/corpus/labels.h"

namespace viaface::corpus {

/// Reads a viaface labels JSON file. Throws InputError.
Labels ReadLabelsJson(const std::filesystem::path& path);

/// Parses labels JSON already in memory; `name` is the file named in errors.
Labels ParseLabelsJson(std::string_view text, const std::string& name);

/// Writes labels JSON (one label per line). Atomic (AtomicOutputFile).
void WriteLabelsJson(const std::filesystem::path& path, const Labels& labels);

/// The text WriteLabelsJson writes.
std::string FormatLabelsJson(const Labels& labels);

}  // namespace viaface::corpus
