#include "viaface/corpus/corpus_import.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "viaface/base/atomic_output_folder.h"
#include "viaface/base/error.h"
#include "viaface/base/file_reading.h"
#include "viaface/base/json_reading.h"
#include "viaface/corpus/audio_resampling.h"
#include "viaface/corpus/labels.h"
#include "viaface/corpus/marker_csv.h"
#include "viaface/corpus/marker_file.h"
#include "viaface/corpus/track_resampling.h"

namespace viaface::corpus {
namespace {

namespace fs = std::filesystem;

std::string Lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

enum class Kind { kNone, kMarkers, kAudio, kLabels, kText };

Kind KindOf(const fs::path& path) {
  const std::string name = Lower(path.filename().string());
  if (name == kCorpusManifestName || name.ends_with(".head.csv") || name.ends_with(".head")) return Kind::kNone;
  const std::string ext = Lower(path.extension().string());
  if (ext == ".c3d" || ext == ".tsv" || ext == ".csv" || ext == ".ema") return Kind::kMarkers;
  if (ext == ".wav" || ext == ".flac") return Kind::kAudio;
  if (ext == ".textgrid" || ext == ".lab" || ext == ".json") return Kind::kLabels;
  if (ext == ".txt") return Kind::kText;
  return Kind::kNone;
}

int MarkerPreference(const fs::path& path) {
  const std::string ext = Lower(path.extension().string());
  if (ext == ".c3d") return 0;
  if (ext == ".tsv") return 1;
  if (ext == ".csv") return 2;
  return 3;
}

struct StemFiles {
  std::optional<fs::path> markers, audio, labels, text;
};

// A transcript file's text without the trailing newline and spaces.
std::string ReadTranscript(const fs::path& path) {
  std::string text = base::ReadWholeFile(path);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  return text;
}

std::map<std::string, std::string> ReadTranscripts(const fs::path& path) {
  std::ifstream stream(path);
  if (!stream) throw InputError(path.string(), "", "cannot open transcript file");
  std::map<std::string, std::string> texts;
  int line_number = 0;
  for (std::string line; std::getline(stream, line);) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line.front() == '#') continue;
    const size_t split = line.find_first_of(" \t");
    if (split == std::string::npos) throw InputError(path.string(), "line " + std::to_string(line_number), "expected 'STEM text'");
    const size_t text_begin = line.find_first_not_of(" \t", split);
    texts[line.substr(0, split)] = text_begin == std::string::npos ? "" : line.substr(text_begin);
  }
  return texts;
}

std::string TextFromWordTier(const Labels& labels) {
  for (const LabelTier& tier : labels.tiers) {
    const std::string name = Lower(tier.name);
    if (name != "words" && name != "word") continue;
    std::string text;
    for (const Label& label : tier.labels) {
      const std::string word = Lower(label.text);
      if (word.empty() || word == "sil" || word == "sp" || word == "pau" || word == "<sil>") continue;
      text += (text.empty() ? "" : " ") + label.text;
    }
    return text;
  }
  return {};
}

// Applies the mapping: keeps (and renames) the mapped markers in mapping order of the file, sets
// head roles. Throws when a mapped label is absent.
MarkerTrack ApplyMapping(const MarkerTrack& track, const MarkerMapping& mapping, const std::set<std::string>& head,
                         const fs::path& file) {
  std::vector<int> keep;
  if (mapping.rename.empty()) {
    for (int m = 0; m < track.marker_count(); ++m) keep.push_back(m);
  } else {
    for (const auto& [label, name] : mapping.rename) {
      const int index = track.IndexOf(label);
      if (index < 0) throw InputError(file.string(), "marker '" + label + "'", "marker of the mapping file is not in the recording");
      keep.push_back(index);
    }
    std::sort(keep.begin(), keep.end());
  }
  MarkerTrack selected = track.Select(keep);
  for (MarkerInfo& info : selected.markers) {
    if (head.count(info.name)) info.role = MarkerRole::kHead;
    auto renamed = mapping.rename.find(info.name);
    if (renamed != mapping.rename.end()) info.name = renamed->second;
  }
  return selected;
}

// Reorders `track`'s markers to `order` (names); throws if the sets differ.
MarkerTrack InOrder(const MarkerTrack& track, const std::vector<MarkerInfo>& order, const fs::path& file) {
  if (track.marker_count() != static_cast<int>(order.size())) {
    throw InputError(file.string(), "", "has " + std::to_string(track.marker_count()) + " markers but the first recording has " +
                                            std::to_string(order.size()) + " (one marker set per corpus)");
  }
  std::vector<int> indices;
  for (const MarkerInfo& info : order) {
    const int index = track.IndexOf(info.name);
    if (index < 0) throw InputError(file.string(), "marker '" + info.name + "'", "marker of the first recording is missing");
    indices.push_back(index);
  }
  return track.Select(indices);
}

// EstimateHeadMotion names the marker set but not the file; add it.
HeadMotion EstimateHeadMotionOf(const MarkerTrack& track, const fs::path& file, const HeadMotionOptions& options) {
  try {
    return EstimateHeadMotion(track, options);
  } catch (const InputError& error) {
    throw InputError(file.string(), error.place().empty() ? "head markers" : error.place(),
                     error.cause().empty() ? error.what() : error.cause());
  }
}

}  // namespace

MarkerMapping ReadMarkerMapping(const fs::path& path) {
  if (!fs::is_regular_file(path)) throw InputError(path.string(), "", "cannot open marker mapping file");
  const nlohmann::json root = base::ReadJsonFile(path);
  if (!root.is_object()) throw InputError(path.string(), "", "the mapping must be a JSON object");
  MarkerMapping mapping;
  std::set<std::string> targets;
  if (root.contains("markers")) {
    const auto& markers = root.at("markers");
    if (!markers.is_object()) throw InputError(path.string(), "field 'markers'", "must be an object: recording label → marker name");
    for (const auto& [label, name] : markers.items()) {
      if (!name.is_string()) throw InputError(path.string(), "markers." + label, "marker name must be a string");
      if (!targets.insert(name.get<std::string>()).second) {
        throw InputError(path.string(), "markers." + label, "marker name '" + name.get<std::string>() + "' is used twice");
      }
      mapping.rename[label] = name.get<std::string>();
    }
  }
  if (root.contains("head")) {
    const auto& head = root.at("head");
    if (!head.is_array()) throw InputError(path.string(), "field 'head'", "must be an array of recording labels");
    for (const auto& label : head) {
      if (!label.is_string()) throw InputError(path.string(), "field 'head'", "labels must be strings");
      if (!mapping.rename.empty() && !mapping.rename.count(label.get<std::string>())) {
        throw InputError(path.string(), "field 'head'", "head label '" + label.get<std::string>() + "' is not in 'markers'");
      }
      mapping.head.push_back(label.get<std::string>());
    }
  }
  return mapping;
}

CorpusImportSummary ImportCorpus(const CorpusImportOptions& options) {
  std::error_code error;
  if (!fs::is_directory(options.source_dir, error)) throw InputError(options.source_dir.string(), "", "source folder does not exist");
  const MarkerMapping mapping = options.mapping_file ? ReadMarkerMapping(*options.mapping_file) : MarkerMapping{};
  std::set<std::string> head(mapping.head.begin(), mapping.head.end());
  std::map<std::string, std::string> texts;
  if (options.transcript_file) texts = ReadTranscripts(*options.transcript_file);

  // A corpus as source (e.g. the simulated one): its texts and head roles come along.
  std::map<std::string, std::string> manifest_texts;
  if (fs::exists(options.source_dir / kCorpusManifestName, error)) {
    const CorpusManifest source = ReadCorpusManifest(options.source_dir / kCorpusManifestName);
    for (const MarkerInfo& info : source.markers) {
      if (info.role == MarkerRole::kHead && mapping.rename.empty()) head.insert(info.name);
    }
    for (const UtteranceEntry& entry : source.utterances) {
      if (!entry.files.markers.empty()) manifest_texts[entry.files.markers.stem().string()] = entry.text;
      manifest_texts[entry.id] = entry.text;
    }
  }

  CorpusImportSummary summary;
  std::map<std::string, StemFiles> stems;
  std::vector<fs::path> files;
  auto consider = [&](const fs::directory_entry& entry) {
    if (entry.is_regular_file()) files.push_back(entry.path());
  };
  if (options.recursive) {
    for (auto it = fs::recursive_directory_iterator(options.source_dir); it != fs::recursive_directory_iterator(); ++it) {
      if (it->path().filename().string().starts_with(".")) {
        if (it->is_directory()) it.disable_recursion_pending();
        continue;
      }
      consider(*it);
    }
  } else {
    for (const auto& entry : fs::directory_iterator(options.source_dir)) consider(entry);
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& file : files) {
    if (options.mapping_file && fs::equivalent(file, *options.mapping_file, error)) continue;
    if (options.transcript_file && fs::equivalent(file, *options.transcript_file, error)) continue;
    StemFiles& stem = stems[file.stem().string()];
    switch (KindOf(file)) {
      case Kind::kMarkers:
        if (!stem.markers || MarkerPreference(file) < MarkerPreference(*stem.markers)) stem.markers = file;
        break;
      case Kind::kAudio:
        if (!stem.audio) stem.audio = file;
        break;
      case Kind::kLabels:
        if (!stem.labels) stem.labels = file;
        break;
      case Kind::kText:
        if (!stem.text) stem.text = file;
        break;
      case Kind::kNone:
        break;
    }
  }

  base::AtomicOutputFolder out(options.out_dir);
  fs::create_directories(out.temp_path() / "markers");
  fs::create_directories(out.temp_path() / "audio");
  fs::create_directories(out.temp_path() / "labels");

  CorpusManifest manifest;
  manifest.speaker = options.speaker;
  manifest.language = options.language;
  manifest.units = "mm";
  manifest.marker_rate_hz = options.marker_rate_hz;
  manifest.audio_rate_hz = options.audio_rate_hz;
  manifest.provenance = {ProvenanceKind::kRecorded, "viaface corpus import", options.version, std::nullopt,
                         options.source_dir.string()};
  bool have_markers = false;

  for (const auto& [stem, found] : stems) {
    if (!found.markers) {
      if (found.audio || found.labels) summary.notes.push_back("'" + stem + "': no marker file, skipped");
      continue;
    }
    UtteranceEntry entry;
    entry.id = stem;
    MarkerFileOptions read_options;
    read_options.head_markers.assign(head.begin(), head.end());
    MarkerTrack track = ApplyMapping(ReadMarkerFile(*found.markers, read_options), mapping, head, *found.markers);
    if (!have_markers) {
      manifest.markers = track.markers;
      if (manifest.marker_rate_hz <= 0) manifest.marker_rate_hz = track.rate_hz;
      have_markers = true;
    } else {
      track = InOrder(track, manifest.markers, *found.markers);
    }
    if (std::abs(track.rate_hz - manifest.marker_rate_hz) > 1e-9 * manifest.marker_rate_hz) {
      summary.notes.push_back("'" + stem + "': markers resampled from " + std::to_string(track.rate_hz) + " Hz");
      track = ResampleTrack(track, manifest.marker_rate_hz);
      track.rate_hz = manifest.marker_rate_hz;
    }
    if (options.max_gap_s > 0) {
      GapFillingResult filled = FillShortGaps(track, options.max_gap_s);
      summary.filled_samples += filled.filled_samples;
      track = std::move(filled.track);
    }
    if (options.remove_head_motion) {
      const HeadMotion motion = EstimateHeadMotionOf(track, *found.markers, {});
      track = RemoveHeadMotion(track, motion);
      WriteHeadMotionCsv(out.temp_path() / "markers" / (stem + ".head.csv"), motion);
    }
    summary.marker_duration_s += track.duration_s();
    summary.marker_frames += track.frame_count();
    entry.files.markers = fs::path("markers") / (stem + ".csv");
    WriteMarkerCsv(out.temp_path() / entry.files.markers, track);

    if (found.audio) {
      Audio audio = ReadAudio(*found.audio);
      if (manifest.audio_rate_hz <= 0) manifest.audio_rate_hz = audio.rate_hz;
      if (audio.rate_hz != manifest.audio_rate_hz) {
        summary.notes.push_back("'" + stem + "': audio resampled from " + std::to_string(audio.rate_hz) + " Hz");
        audio = ResampleAudio(audio, manifest.audio_rate_hz);
      }
      entry.files.audio = fs::path("audio") / (stem + ".wav");
      WriteWav(out.temp_path() / entry.files.audio, audio);
      ++summary.with_audio;
    }
    std::optional<Labels> labels;
    if (found.labels) {
      labels = ReadLabels(*found.labels);
      entry.files.labels = fs::path("labels") / (stem + ".TextGrid");
      WriteLabels(out.temp_path() / entry.files.labels, *labels);
      ++summary.with_labels;
    }
    if (found.text) entry.text = ReadTranscript(*found.text);
    else if (texts.count(stem)) entry.text = texts.at(stem);
    else if (manifest_texts.count(stem)) entry.text = manifest_texts.at(stem);
    else if (labels) entry.text = TextFromWordTier(*labels);
    manifest.utterances.push_back(std::move(entry));
    ++summary.utterances;
  }
  if (summary.utterances == 0) {
    throw InputError(options.source_dir.string(), "", "no marker files (.c3d, .tsv, .csv, .ema) found to import");
  }
  if (manifest.audio_rate_hz <= 0) manifest.audio_rate_hz = 16000;  // no audio at all: nominal
  WriteCorpusManifest(out.temp_path(), manifest);
  out.Commit();
  return summary;
}

int RemoveCorpusHeadMotion(const fs::path& in_dir, const fs::path& out_dir, const CorpusHeadMotionOptions& options) {
  const Corpus corpus = LoadCorpus(in_dir);
  base::AtomicOutputFolder out(out_dir);
  CorpusManifest manifest = corpus.manifest();
  manifest.units = "mm";
  for (int i = 0; i < corpus.utterance_count(); ++i) {
    UtteranceEntry& entry = manifest.utterances[i];
    if (auto path = corpus.MarkersPath(i)) {
      UtteranceLoadOptions load;
      load.audio = load.labels = false;
      MarkerTrack track = *corpus.LoadUtterance(i, load).markers;
      if (options.max_gap_s > 0) track = FillShortGaps(track, options.max_gap_s).track;
      const HeadMotion motion = EstimateHeadMotionOf(track, *path, options.head);
      fs::create_directories(out.temp_path() / "markers");
      entry.files.markers = fs::path("markers") / (entry.id + ".csv");
      WriteMarkerCsv(out.temp_path() / entry.files.markers, RemoveHeadMotion(track, motion));
      WriteHeadMotionCsv(out.temp_path() / "markers" / (entry.id + ".head.csv"), motion);
    }
    auto copy = [&](const std::optional<fs::path>& from, fs::path& relative) {
      if (!from) return;
      const fs::path to = out.temp_path() / relative;
      fs::create_directories(to.parent_path());
      std::error_code error;
      fs::copy_file(*from, to, fs::copy_options::overwrite_existing, error);
      if (error) throw InputError(from->string(), "", "cannot copy into the new corpus: " + error.message());
    };
    copy(corpus.AudioPath(i), entry.files.audio);
    copy(corpus.LabelsPath(i), entry.files.labels);
  }
  WriteCorpusManifest(out.temp_path(), manifest);
  out.Commit();
  return corpus.utterance_count();
}

CorpusThroughput BenchmarkCorpusImport(const fs::path& dir) {
  const fs::path scratch = fs::temp_directory_path() / ("viaface-import-benchmark-" + std::to_string(::getpid()));
  std::error_code ignored;
  fs::remove_all(scratch, ignored);
  CorpusImportOptions options;
  options.source_dir = dir;
  options.out_dir = scratch;
  options.remove_head_motion = true;
  const auto start = std::chrono::steady_clock::now();
  CorpusImportSummary summary;
  try {
    summary = ImportCorpus(options);
  } catch (...) {
    fs::remove_all(scratch, ignored);
    throw;
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  fs::remove_all(scratch, ignored);
  CorpusThroughput result;
  result.utterances = summary.utterances;
  result.data_minutes = summary.marker_duration_s / 60.0;
  result.wall_s = wall_s;
  result.minutes_per_s = wall_s > 0 ? summary.marker_frames / 60.0 / 60.0 / wall_s : 0.0;
  return result;
}

}  // namespace viaface::corpus
