#include "viaface/base/atomic_output_folder.h"
#include "viaface/synth/corpus_simulation.h"

#include <unistd.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <random>
#include <set>
#include <sstream>

#include <Eigen/Geometry>

#include "gesture_targets_table.h"
#include "seeded_random.h"
#include "viaface/base/cached_artefact.h"
#include "viaface/base/error.h"
#include "viaface/base/file_reading.h"
#include "viaface/base/project_data.h"
#include "viaface/base/utf8.h"
#include "viaface/corpus/audio.h"
#include "viaface/corpus/c3d.h"
#include "viaface/corpus/corpus_manifest.h"
#include "viaface/corpus/labels.h"
#include "viaface/corpus/marker_csv.h"
#include "viaface/corpus/textgrid.h"
#include "viaface/face/face_catalog.h"
#include "viaface/frontend/espeak_speech.h"
#include "viaface/frontend/flite_speech.h"
#include "viaface/frontend/japanese_front_end.h"

namespace viaface::synth {
namespace {

using detail::Mix;
using detail::Random;

struct SpokenUtterance {
  frontend::Speech speech;  // phones in the gestural table's phone set; words with times
};

SpokenUtterance SpeakEnglish(const ScriptSentence& sentence, double tempo) {
  SpokenUtterance out;
  out.speech = frontend::SpeakWithFlite(sentence.text, tempo);
  return out;
}

SpokenUtterance SpeakJapanese(const ScriptSentence& sentence, double tempo) {
  std::vector<frontend::Mora> morae;
  try {
    morae = frontend::ParseJapanese(sentence.text);
  } catch (const InputError& e) {
    throw InputError("script", "sentence " + sentence.id, e.what());
  }
  frontend::EspeakOptions options;
  options.rate_wpm = static_cast<int>(std::lround(options.rate_wpm * tempo));
  SpokenUtterance out;
  out.speech = frontend::SpeakJapaneseWithEspeak(morae, options).speech;
  const std::vector<frontend::PhoneSegment>& phones = out.speech.phones;
  // Times of each mora: walk the phones (pauses only where a pause mora is).
  std::vector<std::pair<double, double>> mora_times(morae.size());
  size_t p = 0;
  for (size_t m = 0; m < morae.size(); ++m) {
    const frontend::Mora& mora = morae[m];
    if (mora.phonemes.size() == 1 && mora.phonemes[0] == ":") {
      mora_times[m] = m > 0 ? mora_times[m - 1] : std::pair{0.0, 0.0};
      continue;
    }
    if (mora.pause()) {
      const double t = p < phones.size() ? phones[p].start_s : phones.back().end_s;
      mora_times[m] = {t, t};
      if (p < phones.size() && phones[p].phone == "pau") mora_times[m].second = phones[p++].end_s;
      continue;
    }
    while (p < phones.size() && phones[p].phone == "pau") ++p;
    const size_t first = std::min(p, phones.size() - 1);
    p = std::min(p + mora.phonemes.size(), phones.size());
    mora_times[m] = {phones[first].start_s, phones[std::max(first, p - 1)].end_s};
  }
  for (const frontend::JapaneseWord& word : frontend::JapaneseWords(sentence.text)) {
    if (word.mora_count <= 0 || word.first_mora + word.mora_count > static_cast<int>(morae.size())) continue;
    out.speech.words.push_back({word.text, mora_times[word.first_mora].first,
                                mora_times[word.first_mora + word.mora_count - 1].second});
  }
  return out;
}

// Slow rigid head motion: each rotation axis and translation axis is a sum of two sinusoids with
// random frequencies in [0.05 Hz, head_frequency_hz] and phases, about a pivot near the neck.
void AddHeadMotion(corpus::MarkerTrack& track, const SimulationOptions& options, Random& random) {
  struct Wave {
    double amplitude, frequency_hz, phase;
  };
  std::vector<Wave> waves;
  for (int axis = 0; axis < 6; ++axis) {
    const double amplitude = axis < 3 ? options.head_rotation_deg * std::numbers::pi / 180.0 : options.head_translation_mm;
    for (int c = 0; c < 2; ++c)
      waves.push_back({0.5 * amplitude, random.Uniform(0.05, std::max(0.05, options.head_frequency_hz)),
                       random.Uniform(0.0, 2.0 * std::numbers::pi)});
  }
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
  const std::vector<int> head = track.IndicesWithRole(corpus::MarkerRole::kHead);
  for (int i : head) pivot += track.Position(0, i);
  if (!head.empty()) pivot /= static_cast<double>(head.size());
  pivot += Eigen::Vector3d(0.0, -90.0, -60.0);  // roughly the upper neck, below and behind
  for (int f = 0; f < track.frame_count(); ++f) {
    const double t = f / track.rate_hz;
    double value[6];
    for (int axis = 0; axis < 6; ++axis) {
      value[axis] = 0.0;
      for (int c = 0; c < 2; ++c) {
        const Wave& w = waves[2 * axis + c];
        value[axis] += w.amplitude * std::sin(2.0 * std::numbers::pi * w.frequency_hz * t + w.phase);
      }
    }
    const Eigen::Matrix3d rotation = (Eigen::AngleAxisd(value[1], Eigen::Vector3d::UnitY()) *   // yaw
                                      Eigen::AngleAxisd(value[0], Eigen::Vector3d::UnitX()) *   // pitch
                                      Eigen::AngleAxisd(value[2], Eigen::Vector3d::UnitZ()))    // roll
                                         .toRotationMatrix();
    const Eigen::Vector3d translation(value[3], value[4], value[5]);
    for (int i = 0; i < track.marker_count(); ++i)
      track.SetPosition(f, i, rotation * (track.Position(f, i) - pivot) + pivot + translation);
  }
}

int AddDropouts(corpus::MarkerTrack& track, const SimulationOptions& options, Random& random) {
  const std::vector<int> face = track.IndicesWithRole(corpus::MarkerRole::kFace);
  if (face.empty() || options.dropouts_per_minute <= 0.0) return 0;
  int count = 0;
  const double per_s = options.dropouts_per_minute / 60.0;
  // Poisson process: exponential gaps between dropout onsets.
  for (double t = -std::log(1.0 - random.Uniform()) / per_s; t < track.duration_s();
       t += -std::log(1.0 - random.Uniform()) / per_s) {
    const int marker = face[random.Index(static_cast<int>(face.size()))];
    const double length_s = random.Uniform(options.dropout_min_s, options.dropout_max_s);
    const int first = static_cast<int>(t * track.rate_hz);
    const int last = std::min(track.frame_count() - 1, static_cast<int>((t + length_s) * track.rate_hz));
    for (int f = first; f <= last; ++f)
      track.positions.row(f).segment<3>(3 * marker).setConstant(std::numeric_limits<double>::quiet_NaN());
    ++count;
  }
  return count;
}

corpus::LabelTier TierOf(const std::string& name, const std::vector<frontend::PhoneSegment>& segments) {
  corpus::LabelTier tier{name, {}};
  for (const frontend::PhoneSegment& s : segments)
    if (s.end_s > s.start_s) tier.labels.push_back({s.start_s, s.end_s, s.phone});
  return tier;
}

std::string Format(double value) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

std::string OptionsKey(const SimulationOptions& o) {
  std::ostringstream key;
  key << "seed " << o.seed << " reps " << o.repetitions << " speaker " << o.speaker << " rate " << Format(o.rate_hz)
      << " noise " << Format(o.noise_mm) << " drop " << Format(o.dropouts_per_minute) << " " << Format(o.dropout_min_s)
      << " " << Format(o.dropout_max_s) << " head " << Format(o.head_rotation_deg) << " "
      << Format(o.head_translation_mm) << " " << Format(o.head_frequency_hz) << " tempo " << Format(o.tempo_jitter)
      << " target " << Format(o.target_jitter) << " files " << o.write_c3d << o.write_csv << " gestures "
      << Format(o.gestures.rate_hz) << " " << Format(o.gestures.time_constant_s) << " " << Format(o.gestures.overlap_s)
      << " " << Format(o.gestures.integration_step_s) << " " << Format(o.gestures.lead_silence_s) << " "
      << Format(o.gestures.closure_tolerance_mm) << "\n";
  return key.str();
}

// What determines the simulated markers of a model: posture names, marker names and roles, and
// the markers of every posture (markers are linear in the posture weights).
std::string ModelKey(const face::FaceModel& model) {
  std::ostringstream key;
  for (const std::string& name : model.posture_names()) key << name << " ";
  for (const face::MarkerBinding& m : model.markers()) key << m.name << ":" << corpus::ToString(m.role) << " ";
  key << "\n";
  for (int j = 0; j < model.posture_count(); ++j) {
    const Eigen::VectorXd markers =
        model.MarkersOfShape(model.ShapeFromCoefficients(model.posture_coefficients().col(j)));
    for (int i = 0; i < markers.size(); ++i) key << Format(markers[i]) << " ";
    key << "\n";
  }
  return key.str();
}

}  // namespace

SimulationScript ReadSimulationScript(const std::filesystem::path& path, const std::string& language) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "cannot open the script");
  SimulationScript script;
  std::set<std::string> ids;
  std::string line;
  int line_number = 0, count = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const std::string place = "line " + std::to_string(line_number);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // UTF-8 BOM
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    if (const size_t bad = base::FindInvalidUtf8(line); bad != std::string::npos)
      throw InputError(path.string(), place + ", byte " + std::to_string(bad + 1), "invalid UTF-8");
    ++count;
    ScriptSentence sentence;
    sentence.language = language;
    const size_t tab = line.find('\t');
    if (tab != std::string::npos) {
      sentence.id = line.substr(0, tab);
      sentence.text = line.substr(tab + 1);
    } else {
      char id[32];
      std::snprintf(id, sizeof id, "%s_%04d", language.c_str(), count);
      sentence.id = id;
      sentence.text = line.substr(first);
    }
    if (sentence.id.empty() || sentence.id.find_first_of("/\\ ") != std::string::npos)
      throw InputError(path.string(), place, "bad utterance id '" + sentence.id + "'");
    if (!ids.insert(sentence.id).second) throw InputError(path.string(), place, "duplicate id '" + sentence.id + "'");
    script.sentences.push_back(std::move(sentence));
  }
  return script;
}

SimulationSummary SimulateCorpus(const face::FaceModel& model, const SimulationScript& script,
                                 const std::filesystem::path& out_dir, const SimulationOptions& options) {
  assert(options.repetitions >= 1 && options.rate_hz > 0);
  std::vector<const ScriptSentence*> chosen;
  std::set<std::string> languages;
  for (const ScriptSentence& s : script.sentences) {
    if (std::find(options.languages.begin(), options.languages.end(), s.language) == options.languages.end()) continue;
    if (s.language != "en" && s.language != "ja")
      throw InputError("script", "sentence " + s.id, "unknown language '" + s.language + "' (en or ja)");
    chosen.push_back(&s);
    languages.insert(s.language);
  }
  if (chosen.empty()) throw InputError("script", "", "no sentences in the chosen languages");
  if (languages.size() > 1)
    throw InputError("script", "", "mixes languages en and ja: simulate each into its own corpus (SimulationOptions::languages)");
  const std::string language = *languages.begin();

  // All or nothing: the corpus is written into a temporary folder beside out_dir and renamed
  // into place at the end, so a run killed half way leaves no corpus that looks whole (an
  // empty out_dir, as a caller may make, is taken over).
  std::error_code ignored;
  if (std::filesystem::is_directory(out_dir, ignored) && std::filesystem::is_empty(out_dir, ignored))
    std::filesystem::remove(out_dir, ignored);
  if (out_dir.has_parent_path()) std::filesystem::create_directories(out_dir.parent_path());
  base::AtomicOutputFolder folder(out_dir);
  const std::filesystem::path& written = folder.temp_path();
  std::filesystem::create_directories(written / "markers");
  std::filesystem::create_directories(written / "audio");
  std::filesystem::create_directories(written / "labels");

  const GestureTable table = DefaultGestureTable();
  GesturalModelOptions gestures = options.gestures;
  gestures.rate_hz = options.rate_hz;

  corpus::CorpusManifest manifest;
  manifest.speaker = options.speaker;
  manifest.language = language;
  for (const face::MarkerBinding& m : model.markers()) manifest.markers.push_back({m.name, m.role});
  manifest.units = "mm";
  manifest.marker_rate_hz = options.rate_hz;
  manifest.provenance.kind = corpus::ProvenanceKind::kSimulated;
  manifest.provenance.generator = "viaface corpus simulate";
  manifest.provenance.version = kCorpusSimulatorVersion;
  manifest.provenance.seed = options.seed;
  manifest.provenance.source = "face model '" + model.name() + "'; gestural model (critically damped gestures, " +
                               "targets data/corpus/gesture_targets.txt); " +
                               (language == "en" ? "flite cmu_us_slt" : "japanese mora front end + espeak-ng ja");

  SimulationSummary summary;
  summary.out_dir = out_dir;
  for (size_t index = 0; index < chosen.size(); ++index) {
    const ScriptSentence& sentence = *chosen[index];
    for (int repetition = 1; repetition <= options.repetitions; ++repetition) {
      Random random(Mix(Mix(options.seed) ^ Mix(0x51ull + index * 1000003ull + repetition)));
      const std::string id = options.repetitions > 1 ? sentence.id + "_r" + std::to_string(repetition) : sentence.id;
      const double tempo = 1.0 + random.Uniform(-options.tempo_jitter, options.tempo_jitter);
      SpokenUtterance spoken;
      try {
        spoken = language == "en" ? SpeakEnglish(sentence, tempo) : SpeakJapanese(sentence, tempo);
      } catch (const InputError& e) {
        throw InputError("script", "sentence " + sentence.id, e.what());
      }
      // Speaker variability: per-repetition offsets of every phone's posture weights (sum 0).
      GestureVariation variation;
      std::set<std::string> phone_set;
      for (const frontend::PhoneSegment& p : spoken.speech.phones) phone_set.insert(p.phone);
      for (const std::string& phone : phone_set) {  // std::set: a fixed order, so a fixed stream
        Eigen::VectorXd offset(model.posture_count());
        for (int k = 0; k < offset.size(); ++k) offset[k] = options.target_jitter * random.Normal();
        offset.array() -= offset.mean();
        variation.target_offsets[phone] = offset;
      }
      GestureSummary gesture_summary;
      corpus::MarkerTrack track =
          AnimateGestures(model, table, spoken.speech.phones, gestures, variation, &gesture_summary);
      AddHeadMotion(track, options, random);
      if (options.noise_mm > 0.0)
        for (int f = 0; f < track.frame_count(); ++f)
          for (int c = 0; c < track.positions.cols(); ++c) track.positions(f, c) += options.noise_mm * random.Normal();
      const int dropouts = AddDropouts(track, options, random);

      corpus::UtteranceEntry entry;
      entry.id = id;
      entry.text = sentence.text;
      const std::filesystem::path c3d = std::filesystem::path("markers") / (id + ".c3d");
      const std::filesystem::path csv = std::filesystem::path("markers") / (id + ".csv");
      if (options.write_c3d) corpus::WriteC3d(written / c3d, track);
      if (options.write_csv) corpus::WriteMarkerCsv(written / csv, track);
      entry.files.markers = options.write_c3d ? c3d : options.write_csv ? csv : std::filesystem::path();
      entry.files.audio = std::filesystem::path("audio") / (id + ".wav");
      corpus::WriteWav(written / entry.files.audio, spoken.speech.audio);
      corpus::Labels labels;
      labels.start_s = 0.0;
      labels.end_s = spoken.speech.audio.duration_s();
      labels.tiers.push_back(TierOf(std::string(corpus::kPhoneTierName), spoken.speech.phones));
      labels.tiers.push_back(TierOf("words", spoken.speech.words));
      entry.files.labels = std::filesystem::path("labels") / (id + ".TextGrid");
      corpus::WriteTextGrid(written / entry.files.labels, labels);
      manifest.audio_rate_hz = spoken.speech.audio.rate_hz;
      manifest.utterances.push_back(entry);

      summary.utterances.push_back({id, language, sentence.text, spoken.speech.audio.duration_s(),
                                    track.frame_count(), dropouts, gesture_summary.closures_fixed});
      summary.total_duration_s += spoken.speech.audio.duration_s();
      summary.bilabial_phones += gesture_summary.bilabial_phones;
      summary.closures_fixed += gesture_summary.closures_fixed;
    }
  }
  corpus::WriteCorpusManifest(written, manifest);
  folder.Commit();
  return summary;
}

std::filesystem::path DefaultScriptDir() { return base::ProjectDataDir() / "corpus"; }

DefaultCorpus EnsureDefaultCorpus(const face::FaceModel& model, const DefaultCorpusOptions& options) {
  const std::filesystem::path cache = options.cache_dir.empty() ? base::CacheDir("corpus") : options.cache_dir;
  const std::filesystem::path scripts = options.script_dir.empty() ? DefaultScriptDir() : options.script_dir;
  const std::vector<std::string>& languages = options.simulation.languages;
  const bool want_en = std::find(languages.begin(), languages.end(), "en") != languages.end();
  const bool want_ja = std::find(languages.begin(), languages.end(), "ja") != languages.end();
  std::string key = std::string("viaface default corpus ") + kCorpusSimulatorVersion + "\n" +
                    OptionsKey(options.simulation) + kGestureTargetsText + ModelKey(model);
  if (want_en) key += "en\n" + base::ReadWholeFile(scripts / "script_en.txt");
  if (want_ja) key += "ja\n" + base::ReadWholeFile(scripts / "script_ja.txt");
  DefaultCorpus result;
  result.root = cache / ("default-" + base::KeyDigest(key));
  if (want_en) result.en = result.root / "en";
  if (want_ja) result.ja = result.root / "ja";

  base::CachedArtefactOptions cache_options;
  cache_options.shape = base::ArtefactShape::kFolder;
  cache_options.on_wait = options.on_wait;
  const base::CachedArtefact made = base::EnsureCachedArtefact(
      result.root,
      [&](const std::filesystem::path& temp) {
        for (const std::string language : {"en", "ja"}) {
          if ((language == "en" && !want_en) || (language == "ja" && !want_ja)) continue;
          SimulationOptions simulation = options.simulation;
          simulation.languages = {language};
          const SimulationScript script = ReadSimulationScript(scripts / ("script_" + language + ".txt"), language);
          SimulateCorpus(model, script, temp / language, simulation);
        }
        std::ofstream(temp / "complete") << key.substr(0, key.find('\n')) << "\n";
      },
      cache_options);
  result.generated = made.built;
  return result;
}

base::CachedArtefactOptions WaitReportedTo(
    const std::function<void(const std::string& stage, int done, int total)>& progress) {
  base::CachedArtefactOptions options;
  if (progress) options.on_wait = [progress] { progress(kWaitingStage, 0, 1); };
  return options;
}

DefaultCorpus EnsureDefaultCorpusWithProgress(
    const face::FaceModel& model, const std::function<void(const std::string& stage, int done, int total)>& progress) {
  DefaultCorpusOptions options;
  options.on_wait = WaitReportedTo(progress).on_wait;
  if (progress) progress("corpus", 0, 1);
  DefaultCorpus corpus = EnsureDefaultCorpus(model, options);
  if (progress) progress("corpus", 1, 1);
  return corpus;
}

}  // namespace viaface::synth
