// Reads and writes marker tracks as delimited text (CSV, or TSV by the `.tsv` extension):
// the plain interchange format for measured or simulated marker data.
//
// Layout (a `#` line before the column header is a directive or a comment):
//
//   # viaface-markers 1
//   # units: mm
//   # rate_hz: 60
//   # head: HEAD_L HEAD_R HEAD_F HEAD_T HEAD_N
//   time_s,LIP_UPPER.x,LIP_UPPER.y,LIP_UPPER.z,...
//   0.000000,1.2500,-30.1000,95.2000,...
//
// - `# viaface-markers 1`: magic and format version. Written always; optional on read, but a
//   file that has it must say version 1.
// - `# units: mm | cm | m`: unit of the coordinates (default mm); converted to mm on read.
// - `# rate_hz: R`: optional. The rate comes from the time column; when this line is present it
//   must agree with the time column within 1 % and is then used as the exact rate (so a written
//   file reads back at its exact rate). A one-frame file needs it.
// - `# head: NAMES`: optional, whitespace-separated names of the markers on the rigid head
//   appliance (role kHead); every other marker has role kFace. Head names can also come from a
//   side file `FILE.head` or `FILE-without-extension.head` (one name per line, `#` comments) and
//   from MarkerCsvOptions::head_markers; all three sources are merged. Naming a marker that is
//   not a column is an error.
// - Other `#` lines are comments. Blank lines are skipped; CRLF line ends are accepted.
// - Column header: `time_s`, then `NAME.x,NAME.y,NAME.z` for each marker (a triple per marker,
//   in that order; names unique; the name is everything before the last '.').
// - Rows: time in seconds, then the coordinates. An empty cell is a gap (occluded marker): all
//   three coordinates of a marker must be empty together. Cells may carry surrounding spaces.
//   Each row must have exactly as many cells as the header.
// - Times must increase with a uniform step (each step within 1 % of the mean step); the first
//   time is the track's start time.
//
// Errors (InputError: "FILE: line N: cause", with the column where one is at fault): missing or
// unreadable file, no column header, bad column names, duplicate markers, wrong cell count,
// NaN / inf / non-numbers, a half-empty marker, zero frames, non-increasing or non-uniform time.
//
// Other layouts (Qualisys TSV with its NO_OF_FRAMES header, C3D, MOCHA .ema) have their own
// readers; marker_file.h detects the format of any marker file and dispatches.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "viaface/corpus/marker_track.h"

namespace viaface::corpus {

struct MarkerCsvOptions {
  /// Names of head markers, merged with the file's `# head:` line and its `.head` side file.
  std::vector<std::string> head_markers;
};

/// Reads a CSV or TSV marker file (tabs when the extension is .tsv, else commas). Positions in mm.
MarkerTrack ReadMarkerCsv(const std::filesystem::path& path, const MarkerCsvOptions& options = {});

/// A marker file written row by row in the layout above (`.tsv` → tabs), so a long run never holds
/// its track whole: header with magic, units (mm), rate, head marker names and any comment
/// lines; time as %.6f s, coordinates as %.4f mm, gaps (a non-finite triple) empty. Written to a
/// temporary beside `path`, renamed into place by Commit(); an uncommitted writer removes it.
class MarkerCsvWriter {
 public:
  /// Throws InputError for marker names the layout cannot hold (empty, duplicate, or containing
  /// a separator, whitespace or '#') and when the temporary cannot be created. `comments`: lines
  /// written as "# LINE" after the directives. Aborts if rate_hz ≤ 0.
  MarkerCsvWriter(const std::filesystem::path& path, const std::vector<MarkerInfo>& markers, double rate_hz,
                  const std::vector<std::string>& comments = {});
  ~MarkerCsvWriter();
  MarkerCsvWriter(const MarkerCsvWriter&) = delete;
  MarkerCsvWriter& operator=(const MarkerCsvWriter&) = delete;

  /// One row: the time (s) and 3M positions (mm), marker-major (x y z of each marker).
  void Add(double time_s, const Eigen::Ref<const Eigen::VectorXd>& positions);
  /// Finishes the file (still under its temporary name). Throws InputError on a write failure.
  void Close();
  /// Close() if not yet closed, then renames the temporary into place.
  void Commit();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// Writes the whole track with MarkerCsvWriter. Atomic: a failure leaves no partial file and an
/// existing file untouched.
void WriteMarkerCsv(const std::filesystem::path& path, const MarkerTrack& track);

}  // namespace viaface::corpus
