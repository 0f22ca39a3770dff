// A corpus on disk: a folder with a manifest (corpus.json) naming the speaker, language, marker
// set, units, rates, provenance and one entry per utterance; utterances are loaded one at a time.
// The layout is documented with an example in docs/corpus.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "viaface/corpus/audio.h"
#include "viaface/corpus/labels.h"
#include "viaface/corpus/marker_track.h"

namespace viaface::corpus {

/// The manifest's file name inside a corpus folder.
inline constexpr const char* kCorpusManifestName = "corpus.json";
/// `"format"` value and version of the manifest (codec2-style magic + version).
inline constexpr const char* kCorpusManifestMagic = "viaface-corpus";
inline constexpr int kCorpusManifestVersion = 1;

enum class ProvenanceKind { kRecorded, kSimulated };
std::string_view ToString(ProvenanceKind kind);                // "recorded" | "simulated"
ProvenanceKind ProvenanceKindFromString(std::string_view text);  // throws InputError otherwise

struct Provenance {
  ProvenanceKind kind = ProvenanceKind::kRecorded;
  std::string generator;            // e.g. "viaface corpus simulate" or "viaface corpus import"
  std::string version;              // the generator's version, e.g. "0.1.0"
  std::optional<std::uint64_t> seed;  // simulated corpora: the seed that reproduces them
  std::string source;               // free text: lab, session, source folder …
};

/// Paths relative to the corpus folder (as written in the manifest); empty = not present.
struct UtteranceFiles {
  std::filesystem::path markers;  // .c3d, .csv, .tsv (viaface or Qualisys), .ema
  std::filesystem::path audio;    // anything libsndfile reads (.wav, .flac)
  std::filesystem::path labels;   // .TextGrid, .lab, .json
};

struct UtteranceEntry {
  std::string id;    // unique within the corpus
  std::string text;  // the sentence as spoken (may be empty)
  UtteranceFiles files;
};

struct CorpusManifest {
  std::string speaker;
  std::string language;  // BCP 47-ish: "en", "ja"
  /// The marker set with roles (face / head), in the order tracks are given after loading.
  std::vector<MarkerInfo> markers;
  /// Unit of marker coordinates that files without their own unit declaration are in: "mm", "cm"
  /// or "m". Readers that find a unit in the file (C3D POINT:UNITS, CSV `# units:`) convert to mm
  /// themselves; LoadUtterance scales by this factor otherwise. Corpora we write always say "mm".
  std::string units = "mm";
  double marker_rate_hz = 60.0;  // every marker file's rate must match (CheckCorpus)
  int audio_rate_hz = 16000;     // every audio file's rate must match (CheckCorpus)
  Provenance provenance;
  std::vector<UtteranceEntry> utterances;
};

/// Factor from a unit name ("mm", "cm", "m") to millimetres; std::nullopt for anything else.
std::optional<double> UnitToMm(std::string_view unit);

/// Reads a manifest file. Throws InputError naming the file (and the JSON byte offset or the
/// utterance index) for unreadable JSON, a wrong magic or version, missing or mistyped fields,
/// duplicate utterance ids, unknown roles, kinds or units.
CorpusManifest ReadCorpusManifest(const std::filesystem::path& manifest_path);

/// Writes DIR/corpus.json (atomic: temp file + rename). DIR must exist.
void WriteCorpusManifest(const std::filesystem::path& dir, const CorpusManifest& manifest);

/// One utterance's data, loaded on request.
struct Utterance {
  std::string id;
  std::string text;
  std::optional<MarkerTrack> markers;  // positions in mm, roles from the manifest
  std::optional<Audio> audio;
  std::optional<Labels> labels;
};

struct UtteranceLoadOptions {
  bool markers = true;
  bool audio = true;
  bool labels = true;
  AudioReadOptions audio_options;
};

/// A corpus folder with its manifest read and its file paths resolved; no data is loaded until
/// LoadUtterance. Cheap to copy.
class Corpus {
 public:
  Corpus(std::filesystem::path dir, CorpusManifest manifest);

  const std::filesystem::path& dir() const { return dir_; }
  const CorpusManifest& manifest() const { return manifest_; }
  int utterance_count() const { return static_cast<int>(manifest_.utterances.size()); }
  const UtteranceEntry& entry(int index) const;

  /// Index of the utterance with this id, or -1.
  int IndexOf(std::string_view id) const;

  /// Absolute paths of an utterance's files (std::nullopt when the manifest names none).
  std::optional<std::filesystem::path> MarkersPath(int index) const;
  std::optional<std::filesystem::path> AudioPath(int index) const;
  std::optional<std::filesystem::path> LabelsPath(int index) const;

  /// Reads the utterance's files (ReadMarkerFile, ReadAudio, ReadLabels). Marker roles are set
  /// from the manifest (markers the manifest lists as head become kHead), coordinates normalised
  /// to mm. Throws InputError from the readers (naming the file and place).
  Utterance LoadUtterance(int index, const UtteranceLoadOptions& options = {}) const;

 private:
  std::filesystem::path dir_;
  CorpusManifest manifest_;
};

/// Reads DIR/corpus.json and resolves the files. Throws InputError when the folder or the
/// manifest is missing or malformed (it does not check the data files: see CheckCorpus).
Corpus LoadCorpus(const std::filesystem::path& dir);

}  // namespace viaface::corpus
