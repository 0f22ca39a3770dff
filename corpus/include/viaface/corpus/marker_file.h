// One entry point for every marker-file format: detects the format from the file's content
// (and extension) and calls the matching reader, so import and CLI code need not care.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "viaface/corpus/marker_track.h"

namespace viaface::corpus {

enum class MarkerFileFormat {
  kCsv,          // viaface layout, comma-separated (marker_csv.h)
  kTsv,          // viaface layout, tab-separated, extension .tsv (marker_csv.h)
  kQualisysTsv,  // QTM export: first line NO_OF_FRAMES (qualisys_tsv.h)
  kC3d,          // binary C3D: byte 2 is 0x50 (c3d.h)
  kMochaEma,     // MOCHA-TIMIT ASCII EMA, extension .ema (mocha_ema.h)
};

std::string_view ToString(MarkerFileFormat format);  // "csv", "tsv", "qualisys-tsv", "c3d", "mocha-ema"

/// Content first: the C3D signature (second byte 0x50, first byte a parameter block number 2..31) or a
/// first line starting NO_OF_FRAMES wins over the extension; then the extension: .c3d → kC3d,
/// .ema → kMochaEma, .tsv → kTsv, anything else → kCsv. An unreadable file is judged by extension.
MarkerFileFormat DetectMarkerFileFormat(const std::filesystem::path& path);

struct MarkerFileOptions {
  /// Head-appliance marker names, passed to every reader (MOCHA's reference coils are head anyway).
  std::vector<std::string> head_markers;
  /// Qualisys TSV: read 0 0 0 as a gap.
  bool qualisys_zero_is_gap = true;
};

/// Reads any marker file above into a MarkerTrack in mm. Throws InputError from the reader.
MarkerTrack ReadMarkerFile(const std::filesystem::path& path, const MarkerFileOptions& options = {});

/// Writes by extension: .c3d → WriteC3d (float storage), else WriteMarkerCsv (.tsv → tabs).
void WriteMarkerFile(const std::filesystem::path& path, const MarkerTrack& track);

}  // namespace viaface::corpus
