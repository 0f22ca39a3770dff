// Bringing recordings into the corpus layout (`viaface corpus import`), and whole-corpus
// processing: units to mm, short gaps filled, a common marker rate, head motion removed.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "viaface/corpus/corpus_manifest.h"
#include "viaface/corpus/gap_filling.h"
#include "viaface/corpus/head_motion.h"

namespace viaface::corpus {

/// Recording label → face-model marker name, and which recording labels are head markers.
/// File (JSON):
///
///   { "markers": { "LLIP": "LIP_LOWER", "ULIP": "LIP_UPPER", "HD1": "HEAD_L" },
///     "head": ["HD1"] }
///
/// Markers not in "markers" are dropped on import (when "markers" is empty, all are kept
/// under their own names). "head" names recording labels (role kHead).
struct MarkerMapping {
  std::map<std::string, std::string> rename;
  std::vector<std::string> head;
};
MarkerMapping ReadMarkerMapping(const std::filesystem::path& path);  // throws InputError

struct CorpusImportOptions {
  std::filesystem::path source_dir;  // C3D / TSV / CSV / EMA + WAV / FLAC + TextGrid / lab / json, matched by stem
  std::filesystem::path out_dir;     // must not exist; written as out_dir.tmp-… then renamed
  std::optional<std::filesystem::path> mapping_file;  // MarkerMapping JSON
  std::string speaker = "speaker";
  std::string language = "en";
  /// Text per utterance: STEM.txt beside the files when present, else this file of
  /// "STEM<tab or space>text" lines, else the labels' word tier, else empty.
  std::optional<std::filesystem::path> transcript_file;
  bool recursive = true;
  /// Common marker rate of the corpus; 0 = the rate of the first marker file.
  double marker_rate_hz = 0;
  /// Common audio rate; 0 = the rate of the first audio file. Others are resampled.
  int audio_rate_hz = 0;
  /// Gaps up to this long are filled (FillShortGaps); 0 = no filling.
  double max_gap_s = 0.1;
  /// Remove rigid head motion (needs ≥ 3 head markers); the head track is written as
  /// markers/STEM.head.csv and the face markers are stored in the head frame.
  bool remove_head_motion = false;
  std::string version = "0.1.0";  // provenance version
};

struct CorpusImportSummary {
  int utterances = 0;
  int with_audio = 0;
  int with_labels = 0;
  int filled_samples = 0;
  double marker_duration_s = 0;
  long marker_frames = 0;  // after resampling to the common rate
  std::vector<std::string> notes;  // skipped files and why, resampled rates …
};

/// Groups the source files by stem (marker preference: .c3d, then .tsv, then .csv, then .ema;
/// audio and labels are optional; a stem without a marker file is skipped with a note; files
/// named corpus.json, *.head.csv and the mapping file are not data). When the source folder holds
/// a corpus.json, its texts (by marker-file stem) and head markers are used too. Reads them, renames markers,
/// resamples to the common rates, fills short gaps, optionally removes head motion, and writes
/// out_dir with markers/STEM.csv, audio/STEM.wav, labels/STEM.TextGrid and corpus.json
/// (provenance recorded). Atomic: everything goes into a temporary folder beside out_dir that is
/// renamed at the end, so a failure leaves no out_dir. Throws InputError naming the file and place.
CorpusImportSummary ImportCorpus(const CorpusImportOptions& options);

struct CorpusHeadMotionOptions {
  double max_gap_s = 0.1;  // fill short gaps first (0 = off)
  HeadMotionOptions head;
};

/// Writes a copy of the corpus at in_dir into out_dir (must not exist; atomic as above) with head
/// motion removed from every utterance's markers (markers/ID.csv in the head frame, the 6-DOF
/// track as markers/ID.head.csv); audio and labels are copied. Returns the utterance count.
int RemoveCorpusHeadMotion(const std::filesystem::path& in_dir, const std::filesystem::path& out_dir,
                           const CorpusHeadMotionOptions& options = {});

struct CorpusThroughput {
  int utterances = 0;
  double data_minutes = 0;  // marker data processed, in minutes (at its own rate)
  double wall_s = 0;
  /// Minutes of 60 Hz marker data per second of wall time (data at another rate is weighted by
  /// rate / 60 so that the figure counts 60 Hz frame-equivalents).
  double minutes_per_s = 0;
};

/// Times ImportCorpus (source = dir, into a scratch folder under the system temp dir, removed
/// afterwards) with head-motion removal on, over the corpus or folder at dir.
CorpusThroughput BenchmarkCorpusImport(const std::filesystem::path& dir);

}  // namespace viaface::corpus
