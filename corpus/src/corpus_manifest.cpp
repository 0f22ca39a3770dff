#include "viaface/corpus/corpus_manifest.h"

#include <cassert>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"
#include "viaface/base/json_reading.h"
#include "viaface/corpus/marker_file.h"

namespace viaface::corpus {
namespace {

using nlohmann::json;

struct ManifestReader {
  std::string file;

  [[noreturn]] void Fail(const std::string& place, const std::string& cause) const { throw InputError(file, place, cause); }

  const json& Field(const json& object, const char* key, const std::string& place) const {
    if (!object.is_object()) Fail(place, "expected a JSON object");
    auto it = object.find(key);
    if (it == object.end()) Fail(place, std::string("missing field '") + key + "'");
    return *it;
  }
  std::string String(const json& object, const char* key, const std::string& place, bool required = true) const {
    if (!required && (!object.contains(key) || object.at(key).is_null())) return {};
    const json& value = Field(object, key, place);
    if (!value.is_string()) Fail(place, std::string("field '") + key + "' must be a string");
    return value.get<std::string>();
  }
  double Number(const json& object, const char* key, const std::string& place) const {
    const json& value = Field(object, key, place);
    if (!value.is_number()) Fail(place, std::string("field '") + key + "' must be a number");
    const double number = value.get<double>();
    if (!(number > 0)) Fail(place, std::string("field '") + key + "' must be positive");
    return number;
  }
};

}  // namespace

std::string_view ToString(ProvenanceKind kind) { return kind == ProvenanceKind::kSimulated ? "simulated" : "recorded"; }

ProvenanceKind ProvenanceKindFromString(std::string_view text) {
  if (text == "recorded") return ProvenanceKind::kRecorded;
  if (text == "simulated") return ProvenanceKind::kSimulated;
  throw InputError("provenance kind '" + std::string(text) + "' is neither 'recorded' nor 'simulated'");
}

std::optional<double> UnitToMm(std::string_view unit) {
  if (unit == "mm") return 1.0;
  if (unit == "cm") return 10.0;
  if (unit == "m") return 1000.0;
  return std::nullopt;
}

CorpusManifest ReadCorpusManifest(const std::filesystem::path& manifest_path) {
  ManifestReader reader{manifest_path.string()};
  if (!std::filesystem::is_regular_file(manifest_path)) reader.Fail("", "cannot open corpus manifest");
  const json root = base::ReadJsonFile(manifest_path);
  if (!root.is_object()) reader.Fail("", "the manifest must be a JSON object");
  if (reader.String(root, "format", "top level") != kCorpusManifestMagic) {
    reader.Fail("field 'format'", std::string("expected '") + kCorpusManifestMagic + "'");
  }
  const json& version = reader.Field(root, "version", "top level");
  if (!version.is_number_integer() || version.get<int>() != kCorpusManifestVersion) {
    reader.Fail("field 'version'", "unsupported manifest version (this build reads version " +
                                       std::to_string(kCorpusManifestVersion) + ")");
  }
  CorpusManifest manifest;
  manifest.speaker = reader.String(root, "speaker", "top level");
  manifest.language = reader.String(root, "language", "top level");
  manifest.units = root.contains("units") ? reader.String(root, "units", "top level") : "mm";
  if (!UnitToMm(manifest.units)) reader.Fail("field 'units'", "unit '" + manifest.units + "' is not mm, cm or m");
  manifest.marker_rate_hz = reader.Number(root, "marker_rate_hz", "top level");
  const double audio_rate = reader.Number(root, "audio_rate_hz", "top level");
  manifest.audio_rate_hz = static_cast<int>(audio_rate);
  if (manifest.audio_rate_hz != audio_rate) reader.Fail("field 'audio_rate_hz'", "must be an integer");

  const json& markers = reader.Field(root, "markers", "top level");
  if (!markers.is_array()) reader.Fail("field 'markers'", "must be an array");
  std::set<std::string> marker_names;
  for (size_t i = 0; i < markers.size(); ++i) {
    const std::string place = "markers[" + std::to_string(i) + "]";
    MarkerInfo info;
    info.name = reader.String(markers[i], "name", place);
    const std::string role = reader.String(markers[i], "role", place);
    if (role == "face") info.role = MarkerRole::kFace;
    else if (role == "head") info.role = MarkerRole::kHead;
    else reader.Fail(place, "role '" + role + "' is neither 'face' nor 'head'");
    if (!marker_names.insert(info.name).second) reader.Fail(place, "duplicate marker '" + info.name + "'");
    manifest.markers.push_back(std::move(info));
  }

  const json& provenance = reader.Field(root, "provenance", "top level");
  const std::string kind = reader.String(provenance, "kind", "provenance");
  if (kind != "recorded" && kind != "simulated") reader.Fail("provenance", "kind '" + kind + "' is neither 'recorded' nor 'simulated'");
  manifest.provenance.kind = ProvenanceKindFromString(kind);
  manifest.provenance.generator = reader.String(provenance, "generator", "provenance", false);
  manifest.provenance.version = reader.String(provenance, "version", "provenance", false);
  manifest.provenance.source = reader.String(provenance, "source", "provenance", false);
  if (provenance.contains("seed") && !provenance.at("seed").is_null()) {
    if (!provenance.at("seed").is_number_unsigned()) reader.Fail("provenance", "seed must be a non-negative integer");
    manifest.provenance.seed = provenance.at("seed").get<std::uint64_t>();
  }

  const json& utterances = reader.Field(root, "utterances", "top level");
  if (!utterances.is_array()) reader.Fail("field 'utterances'", "must be an array");
  std::set<std::string> ids;
  for (size_t i = 0; i < utterances.size(); ++i) {
    const std::string place = "utterances[" + std::to_string(i) + "]";
    UtteranceEntry entry;
    entry.id = reader.String(utterances[i], "id", place);
    if (entry.id.empty()) reader.Fail(place, "empty utterance id");
    if (!ids.insert(entry.id).second) reader.Fail(place, "duplicate utterance id '" + entry.id + "'");
    entry.text = reader.String(utterances[i], "text", place, false);
    if (utterances[i].contains("files")) {
      const json& files = utterances[i].at("files");
      const std::string files_place = place + ".files";
      entry.files.markers = reader.String(files, "markers", files_place, false);
      entry.files.audio = reader.String(files, "audio", files_place, false);
      entry.files.labels = reader.String(files, "labels", files_place, false);
    }
    manifest.utterances.push_back(std::move(entry));
  }
  return manifest;
}

void WriteCorpusManifest(const std::filesystem::path& dir, const CorpusManifest& manifest) {
  json root;
  root["format"] = kCorpusManifestMagic;
  root["version"] = kCorpusManifestVersion;
  root["speaker"] = manifest.speaker;
  root["language"] = manifest.language;
  root["units"] = manifest.units;
  root["marker_rate_hz"] = manifest.marker_rate_hz;
  root["audio_rate_hz"] = manifest.audio_rate_hz;
  json markers = json::array();
  for (const MarkerInfo& info : manifest.markers) {
    markers.push_back({{"name", info.name}, {"role", std::string(ToString(info.role))}});
  }
  root["markers"] = markers;
  json provenance = {{"kind", std::string(ToString(manifest.provenance.kind))},
                     {"generator", manifest.provenance.generator},
                     {"version", manifest.provenance.version}};
  if (manifest.provenance.seed) provenance["seed"] = *manifest.provenance.seed;
  if (!manifest.provenance.source.empty()) provenance["source"] = manifest.provenance.source;
  root["provenance"] = provenance;
  json utterances = json::array();
  for (const UtteranceEntry& entry : manifest.utterances) {
    json files = json::object();
    if (!entry.files.markers.empty()) files["markers"] = entry.files.markers.generic_string();
    if (!entry.files.audio.empty()) files["audio"] = entry.files.audio.generic_string();
    if (!entry.files.labels.empty()) files["labels"] = entry.files.labels.generic_string();
    utterances.push_back({{"id", entry.id}, {"text", entry.text}, {"files", files}});
  }
  root["utterances"] = utterances;

  base::AtomicOutputFile out(dir / kCorpusManifestName);
  {
    std::ofstream stream(out.temp_path());
    stream << root.dump(2) << '\n';
    stream.close();
    if (!stream) throw InputError(out.final_path().string(), "", "cannot write corpus manifest");
  }
  out.Commit();
}

Corpus::Corpus(std::filesystem::path dir, CorpusManifest manifest) : dir_(std::move(dir)), manifest_(std::move(manifest)) {}

const UtteranceEntry& Corpus::entry(int index) const {
  assert(index >= 0 && index < utterance_count() && "Corpus: utterance index out of range");
  return manifest_.utterances[index];
}

int Corpus::IndexOf(std::string_view id) const {
  for (int i = 0; i < utterance_count(); ++i) {
    if (manifest_.utterances[i].id == id) return i;
  }
  return -1;
}

namespace {
std::optional<std::filesystem::path> Resolve(const std::filesystem::path& dir, const std::filesystem::path& file) {
  if (file.empty()) return std::nullopt;
  return file.is_absolute() ? file : dir / file;
}
}  // namespace

std::optional<std::filesystem::path> Corpus::MarkersPath(int index) const { return Resolve(dir_, entry(index).files.markers); }
std::optional<std::filesystem::path> Corpus::AudioPath(int index) const { return Resolve(dir_, entry(index).files.audio); }
std::optional<std::filesystem::path> Corpus::LabelsPath(int index) const { return Resolve(dir_, entry(index).files.labels); }

Utterance Corpus::LoadUtterance(int index, const UtteranceLoadOptions& options) const {
  const UtteranceEntry& e = entry(index);
  Utterance utterance;
  utterance.id = e.id;
  utterance.text = e.text;
  if (options.markers) {
    if (auto path = MarkersPath(index)) {
      MarkerFileOptions read_options;
      for (const MarkerInfo& info : manifest_.markers) {
        if (info.role == MarkerRole::kHead) read_options.head_markers.push_back(info.name);
      }
      MarkerTrack track = ReadMarkerFile(*path, read_options);
      // The manifest is the authority on roles: a marker it lists takes the manifest's role.
      for (MarkerInfo& info : track.markers) {
        for (const MarkerInfo& listed : manifest_.markers) {
          if (listed.name == info.name) info.role = listed.role;
        }
      }
      // Files whose format declares no unit are in the manifest's unit (formats with units are
      // already in mm: see CorpusManifest::units).
      const MarkerFileFormat format = DetectMarkerFileFormat(*path);
      const double factor = UnitToMm(manifest_.units).value_or(1.0);
      if (factor != 1.0 && format == MarkerFileFormat::kQualisysTsv) track.positions *= factor;
      utterance.markers = std::move(track);
    }
  }
  if (options.audio) {
    if (auto path = AudioPath(index)) utterance.audio = ReadAudio(*path, options.audio_options);
  }
  if (options.labels) {
    if (auto path = LabelsPath(index)) utterance.labels = ReadLabels(*path);
  }
  return utterance;
}

Corpus LoadCorpus(const std::filesystem::path& dir) {
  std::error_code error;
  if (!std::filesystem::is_directory(dir, error)) throw InputError(dir.string(), "", "corpus folder does not exist");
  const std::filesystem::path manifest = dir / kCorpusManifestName;
  if (!std::filesystem::exists(manifest, error)) {
    throw InputError(manifest.string(), "", "corpus manifest is missing (a corpus folder holds corpus.json)");
  }
  return Corpus(dir, ReadCorpusManifest(manifest));
}

}  // namespace viaface::corpus
