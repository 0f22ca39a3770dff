// Reads Qualisys Track Manager (QTM) TSV exports of 3D marker data: a header block of
// KEY<TAB>value lines, then tab-separated data rows. The other common lab text export besides C3D.
//
// Layout (QTM "Export to TSV", 3D data):
//   NO_OF_FRAMES	600
//   NO_OF_CAMERAS	8
//   NO_OF_MARKERS	3
//   FREQUENCY	60
//   NO_OF_ANALOG	0
//   ANALOG_FREQUENCY	0
//   DESCRIPTION	--
//   TIME_STAMP	2024-01-05, 10:11:12.123	123.45
//   DATA_INCLUDED	3D
//   MARKER_NAMES	LIP_UPPER	LIP_LOWER	HEAD_L
//   TRAJECTORY_TYPES	Measured	Measured	Gap-filled      (newer exports; ignored)
//   Frame	Time	LIP_UPPER X	LIP_UPPER Y	LIP_UPPER Z	...    (newer exports; optional)
//   1	0.00000	12.345	-30.100	95.200	...
// - Required keys: NO_OF_FRAMES, NO_OF_MARKERS, FREQUENCY, MARKER_NAMES (as many names as
//   NO_OF_MARKERS). Other keys are kept out of the track and ignored. Keys may appear in any order.
// - Data rows hold 3 × NO_OF_MARKERS coordinates in mm, optionally preceded by Frame and Time
//   columns (detected from the column-header row when present, else from the cell count). The
//   number of rows must equal NO_OF_FRAMES. Start time: the first Time cell when present, else 0.
// - Gaps: empty cells, or (QTM's own convention for unidentified markers) 0 0 0 when
//   QualisysTsvOptions::zero_is_gap is set (default).
// Errors: InputError "FILE: line N: cause".
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "viaface/corpus/marker_track.h"

namespace viaface::corpus {

struct QualisysTsvOptions {
  /// Names of head-appliance markers (role kHead); naming one the file lacks is an error.
  std::vector<std::string> head_markers;
  /// QTM writes 0.000 0.000 0.000 for a marker it did not see: read that as a gap.
  bool zero_is_gap = true;
};

/// True when the first non-blank line of the file starts with the key NO_OF_FRAMES.
bool LooksLikeQualisysTsv(const std::filesystem::path& path);

MarkerTrack ReadQualisysTsv(const std::filesystem::path& path, const QualisysTsvOptions& options = {});

}  // namespace viaface::corpus
