#include "viaface/synth/batch_plan.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "viaface/base/error.h"
#include "viaface/base/file_reading.h"
#include "viaface/base/utf8.h"

namespace viaface::synth {
namespace fs = std::filesystem;

const char* ToString(StimulusCondition condition) {
  switch (condition) {
    case StimulusCondition::kAv: return "av";
    case StimulusCondition::kAudio: return "audio";
    case StimulusCondition::kVideo: return "video";
    case StimulusCondition::kIncongruent: return "incongruent";
    case StimulusCondition::kFaceAudio: return "face-audio";
  }
  return "?";
}

const char* ToString(NoiseKind kind) {
  switch (kind) {
    case NoiseKind::kWhite: return "white";
    case NoiseKind::kSpeechShaped: return "speech-shaped";
    case NoiseKind::kBabble: return "babble";
  }
  return "?";
}

const std::vector<std::string>& BatchPlanColumns() {
  static const std::vector<std::string> columns = {
      "id",    "text", "lang",  "markers", "audio", "labels", "vpt",  "face",       "size", "fps",
      "condition", "audio_from", "align", "snr_db", "noise", "talkers", "head", "view", "background", "seed", "also"};
  return columns;
}

namespace {

// One plan row as column → text, with the row's line number.
struct RawRow {
  int line = 0;
  std::map<std::string, std::string> fields;
};

// Splits CSV text into records (RFC 4180): quoted fields may hold commas, quotes ("") and line
// breaks. Each record keeps the line it starts on. Written here: Debian's C CSV libraries
// (libcsv) would add a dependency for thirty lines.
std::vector<std::pair<int, std::vector<std::string>>> SplitCsv(const std::string& text, const std::string& file) {
  std::vector<std::pair<int, std::vector<std::string>>> records;
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false, field_started = false;
  int line = 1, record_line = 1;
  auto end_field = [&] {
    fields.push_back(field);
    field.clear();
    field_started = false;
  };
  auto end_record = [&] {
    end_field();
    const bool blank = fields.size() == 1 && fields[0].empty();
    if (!blank) records.emplace_back(record_line, fields);
    fields.clear();
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        if (c == '\n') ++line;
        field += c;
      }
    } else if (c == '"' && !field_started && field.empty()) {
      quoted = field_started = true;
    } else if (c == ',') {
      end_field();
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      end_record();
      ++line;
      record_line = line;
    } else {
      field += c;
      field_started = true;
    }
  }
  if (quoted) throw InputError(file, "line " + std::to_string(record_line), "a quoted field is not closed");
  if (!field.empty() || !fields.empty()) end_record();
  return records;
}

std::string Trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

std::vector<RawRow> ReadCsvRows(const std::string& text, const std::string& file, std::vector<std::string>& problems) {
  const auto records = SplitCsv(text, file);
  if (records.empty()) throw InputError(file, "line 1", "the plan is empty (expected a header row: id,text,…)");
  std::vector<std::string> header;
  std::set<std::string> seen;
  const auto& known = BatchPlanColumns();
  for (const auto& name : records[0].second) {
    const std::string column = Trim(name);
    if (std::find(known.begin(), known.end(), column) == known.end())
      problems.push_back(file + ": row 1: unknown column '" + column + "'");
    if (!seen.insert(column).second) problems.push_back(file + ": row 1: column '" + column + "' twice");
    header.push_back(column);
  }
  std::vector<RawRow> rows;
  for (std::size_t r = 1; r < records.size(); ++r) {
    const auto& [line, fields] = records[r];
    RawRow row;
    row.line = line;
    if (fields.size() != header.size()) {
      problems.push_back(file + ": row " + std::to_string(line) + ": " + std::to_string(fields.size()) +
                         " fields, the header has " + std::to_string(header.size()));
      continue;
    }
    for (std::size_t c = 0; c < header.size(); ++c) {
      const std::string value = Trim(fields[c]);
      if (!value.empty()) row.fields[header[c]] = value;
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<RawRow> ReadJsonlRows(const std::string& text, const std::string& file, std::vector<std::string>& problems) {
  std::vector<RawRow> rows;
  std::istringstream in(text);
  std::string line_text;
  const auto& known = BatchPlanColumns();
  for (int line = 1; std::getline(in, line_text); ++line) {
    if (Trim(line_text).empty() || Trim(line_text) == "\r") continue;
    const std::string place = file + ": row " + std::to_string(line) + ": ";
    nlohmann::json object;
    try {
      object = nlohmann::json::parse(line_text);
    } catch (const nlohmann::json::parse_error& e) {
      problems.push_back(place + "not JSON (" + std::string(e.what()) + ")");
      continue;
    }
    if (!object.is_object()) {
      problems.push_back(place + "expected a JSON object");
      continue;
    }
    RawRow row;
    row.line = line;
    for (const auto& [key, value] : object.items()) {
      if (std::find(known.begin(), known.end(), key) == known.end()) {
        problems.push_back(place + "unknown column '" + key + "'");
        continue;
      }
      if (value.is_null()) continue;
      if (value.is_string()) {
        row.fields[key] = value.get<std::string>();
      } else if (value.is_number() || value.is_boolean()) {
        row.fields[key] = value.dump();
      } else if (value.is_array() && key == "also") {
        std::string joined;
        for (const auto& v : value) joined.append(joined.empty() ? "" : ";").append(v.is_string() ? v.get<std::string>() : v.dump());
        row.fields[key] = joined;
      } else {
        problems.push_back(place + "column '" + key + "' must be a string or a number");
      }
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

bool ParseNumber(const std::string& text, double& value) {
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end != text.c_str() && *end == '\0' && std::isfinite(value);
}

bool ValidId(const std::string& id) {
  return !id.empty() && id.size() <= 120 && id[0] != '.' &&
         std::all_of(id.begin(), id.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-'; });
}

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  for (char c : text + ";") {
    if (c == ';' || c == ' ' || c == '|') {
      if (!item.empty()) out.push_back(item);
      item.clear();
    } else {
      item += c;
    }
  }
  return out;
}

// Checks one row and fills `item`; each problem is appended with the row's place.
void ParseRow(const RawRow& row, const fs::path& base, const std::string& file, BatchItem& item,
              std::vector<std::string>& problems) {
  const std::string place = file + ": row " + std::to_string(row.line) + ": ";
  auto problem = [&](const std::string& what) { problems.push_back(place + what); };
  auto get = [&](const std::string& key) -> std::string {
    const auto it = row.fields.find(key);
    return it == row.fields.end() ? std::string() : it->second;
  };
  auto path_of = [&](const std::string& key) -> fs::path {
    const std::string value = get(key);
    if (value.empty()) return {};
    fs::path p(value);
    if (p.is_relative()) p = base / p;
    std::error_code error;
    if (!fs::is_regular_file(p, error)) problem(key + " file '" + value + "' does not exist (" + p.string() + ")");
    return p;
  };
  item.row = row.line;
  item.id = get("id");
  if (!ValidId(item.id)) problem(item.id.empty() ? "no id" : "id '" + item.id + "' must be letters, digits, '.', '_' or '-'");
  item.text = get("text");
  if (!item.text.empty() && !base::IsValidUtf8(item.text))
    problem("text is not UTF-8 (at byte " + std::to_string(base::FindInvalidUtf8(item.text)) + ")");
  if (!get("lang").empty()) item.lang = get("lang");
  if (item.lang != "en" && item.lang != "ja" && item.lang != "auto") problem("lang '" + item.lang + "': expected en, ja or auto");
  item.markers = path_of("markers");
  item.audio = path_of("audio");
  item.labels = path_of("labels");
  item.vpt = path_of("vpt");
  const int sources = int(!item.text.empty()) + int(!get("markers").empty()) + int(!get("vpt").empty());
  if (sources == 0) problem("no source: give text, markers or vpt");
  if (sources > 1) problem("more than one source: give only one of text, markers and vpt");
  if (!item.text.empty() && (!get("audio").empty() || !get("labels").empty()))
    problem("audio and labels go with markers or vpt, not with text");
  if (!get("face").empty()) item.face = get("face");
  if (const std::string size = get("size"); !size.empty()) {
    int w = 0, h = 0;
    char x = 0, rest = 0;
    if (std::sscanf(size.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || (x != 'x' && x != 'X') || w < 16 || h < 16 ||
        w > 7680 || h > 4320 || w % 2 || h % 2) {
      problem("size '" + size + "': expected WxH, even, 16…7680 × 16…4320");
    } else {
      item.width = w, item.height = h;
    }
  }
  if (const std::string fps = get("fps"); !fps.empty()) {
    if (!ParseNumber(fps, item.fps) || item.fps < 1 || item.fps > 240) problem("fps '" + fps + "': expected a number in 1…240");
  }
  const std::string condition = get("condition").empty() ? "av" : get("condition");
  static const std::map<std::string, StimulusCondition> kConditions = {
      {"av", StimulusCondition::kAv}, {"audio", StimulusCondition::kAudio}, {"video", StimulusCondition::kVideo},
      {"incongruent", StimulusCondition::kIncongruent}, {"face-audio", StimulusCondition::kFaceAudio}};
  if (const auto it = kConditions.find(condition); it != kConditions.end()) {
    item.condition = it->second;
  } else {
    problem("condition '" + condition + "': expected av, audio, video, incongruent or face-audio");
  }
  item.audio_from = get("audio_from");
  if (item.condition == StimulusCondition::kIncongruent && item.audio_from.empty())
    problem("condition incongruent needs audio_from (the id whose sound it plays)");
  if (item.condition != StimulusCondition::kIncongruent && !item.audio_from.empty())
    problem("audio_from is only for condition incongruent");
  if (!get("align").empty()) item.align = get("align");
  if (item.align != "start" && item.align != "phones") problem("align '" + item.align + "': expected start or phones");
  if (!get("align").empty() && item.condition != StimulusCondition::kIncongruent) problem("align is only for condition incongruent");
  if (item.condition == StimulusCondition::kFaceAudio && !item.from_text() && sources == 1)
    problem("condition face-audio needs a text source (say --audio face)");
  if (const std::string snr = get("snr_db"); !snr.empty()) {
    double value = 0;
    if (!ParseNumber(snr, value)) {
      problem("snr_db '" + snr + "' is not a number");
    } else if (value < -30 || value > 40) {
      problem("snr_db " + snr + " is outside −30…40 dB");
    } else {
      item.snr_db = value;
    }
    if (item.condition == StimulusCondition::kVideo) problem("snr_db with condition video (it has no sound)");
  }
  if (const std::string noise = get("noise"); !noise.empty()) {
    if (noise == "white") item.noise = NoiseKind::kWhite;
    else if (noise == "speech-shaped") item.noise = NoiseKind::kSpeechShaped;
    else if (noise == "babble") item.noise = NoiseKind::kBabble;
    else problem("noise '" + noise + "': expected white, speech-shaped or babble");
    if (get("snr_db").empty()) problem("noise without snr_db");
  }
  if (const std::string talkers = get("talkers"); !talkers.empty()) {
    double value = 0;
    if (!ParseNumber(talkers, value) || value != std::floor(value) || value < 1 || value > 32)
      problem("talkers '" + talkers + "': expected a whole number in 1…32");
    else
      item.talkers = int(value);
  }
  if (!get("head").empty()) item.head = get("head");
  if (item.head != "natural" && item.head != "fixed") {
    double k = 0;
    if (item.head.rfind("scaled:", 0) != 0 || !ParseNumber(item.head.substr(7), k) || k < 0 || k > 10)
      problem("head '" + item.head + "': expected natural, fixed or scaled:K (0 ≤ K ≤ 10)");
  }
  item.view = get("view");
  item.background = get("background");
  if (!item.view.empty()) {
    float yaw = 0, pitch = 0;
    char rest = 0;
    if (std::sscanf(item.view.c_str(), "%f,%f%c", &yaw, &pitch, &rest) != 2 || std::abs(yaw) > 180 || std::abs(pitch) > 90)
      problem("view '" + item.view + "': expected YAW,PITCH in degrees (|yaw| ≤ 180, |pitch| ≤ 90)");
  }
  if (!item.background.empty()) {
    unsigned rgb = 0;
    char rest = 0;
    if (item.background.size() != 7 || std::sscanf(item.background.c_str(), "#%6x%c", &rgb, &rest) != 1)
      problem("background '" + item.background + "': expected #RRGGBB");
  }
  if (const std::string seed = get("seed"); !seed.empty()) {
    char* end = nullptr;
    const unsigned long long value = std::strtoull(seed.c_str(), &end, 10);
    if (end == seed.c_str() || *end != '\0' || seed[0] == '-') problem("seed '" + seed + "': expected a whole number ≥ 0");
    item.seed = value;
  }
  item.also = SplitList(get("also"));
  for (const auto& a : item.also) {
    if (a != "csv" && a != "textgrid" && a != "vpt")
      problem("also '" + a + "': expected csv, textgrid or vpt, separated by ';' (ID.wav is always written)");
  }
}

}  // namespace

std::vector<BatchItem> ReadBatchPlan(const fs::path& plan) {
  const std::string text = base::ReadWholeFile(plan);
  const std::string file = plan.string();
  std::vector<std::string> problems;
  std::string extension = plan.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return std::tolower(c); });
  std::vector<RawRow> rows;
  if (extension == ".csv") {
    rows = ReadCsvRows(text, file, problems);
  } else if (extension == ".jsonl" || extension == ".ndjson") {
    rows = ReadJsonlRows(text, file, problems);
  } else {
    throw InputError(file, "", "a plan is .csv or .jsonl, not '" + extension + "'");
  }
  const fs::path base = plan.has_parent_path() ? plan.parent_path() : fs::path(".");
  std::vector<BatchItem> items(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) ParseRow(rows[r], base, file, items[r], problems);
  std::map<std::string, int> rows_of;
  for (const auto& item : items) {
    if (item.id.empty()) continue;
    const auto [it, added] = rows_of.emplace(item.id, item.row);
    if (!added) problems.push_back(file + ": row " + std::to_string(item.row) + ": id '" + item.id + "' is also row " + std::to_string(it->second));
  }
  for (const auto& item : items) {
    if (item.audio_from.empty()) continue;
    if (item.audio_from == item.id) {
      problems.push_back(file + ": row " + std::to_string(item.row) + ": audio_from is the item itself");
    } else if (!rows_of.count(item.audio_from)) {
      problems.push_back(file + ": row " + std::to_string(item.row) + ": audio_from '" + item.audio_from + "' is no id of the plan");
    }
  }
  if (items.empty() && problems.empty()) throw InputError(file, "", "the plan has no rows");
  if (!problems.empty()) {
    std::sort(problems.begin(), problems.end(), [](const std::string& a, const std::string& b) {
      auto row = [](const std::string& s) {
        const auto p = s.find(": row ");
        return p == std::string::npos ? 0 : std::atoi(s.c_str() + p + 6);
      };
      return row(a) < row(b);
    });
    std::string message = std::to_string(problems.size()) + (problems.size() == 1 ? " problem" : " problems") +
                          " in the plan, nothing was made:";
    for (const auto& p : problems) message.append("\n  ").append(p);
    throw InputError(message);
  }
  return items;
}

std::string BatchItemParameters(const BatchItem& item) {
  nlohmann::json j;  // nlohmann's object keeps its keys sorted: the text is canonical
  j["id"] = item.id;
  if (item.from_text()) j["text"] = item.text, j["lang"] = item.lang;
  if (item.from_markers()) j["markers"] = item.markers.string();
  if (item.from_vpt()) j["vpt"] = item.vpt.string();
  if (!item.audio.empty()) j["audio"] = item.audio.string();
  if (!item.labels.empty()) j["labels"] = item.labels.string();
  j["face"] = item.face;
  j["size"] = std::to_string(item.width) + "x" + std::to_string(item.height);
  j["fps"] = item.fps;
  j["condition"] = ToString(item.condition);
  if (!item.audio_from.empty()) j["audio_from"] = item.audio_from, j["align"] = item.align;
  if (item.snr_db) {
    j["snr_db"] = *item.snr_db;
    j["noise"] = ToString(item.noise);
    if (item.noise == NoiseKind::kBabble) j["talkers"] = item.talkers;
  }
  j["head"] = item.head;
  if (!item.view.empty()) j["view"] = item.view;
  if (!item.background.empty()) j["background"] = item.background;
  j["seed"] = item.seed;
  if (!item.also.empty()) j["also"] = item.also;
  return j.dump();
}

std::uint64_t NoiseSeed(const BatchItem& item) {
  // FNV-1a of the id, mixed with the seed (splitmix64's finaliser): stable across platforms.
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : item.id) h = (h ^ c) * 1099511628211ull;
  std::uint64_t z = h ^ (item.seed + 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

std::string QuoteCsvField(const std::string& value) {
  if (value.find_first_of(",\"\n\r") == std::string::npos) return value;
  std::string out = "\"";
  for (char c : value) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

Shard ParseShard(const std::string& text) {
  Shard shard;
  char slash = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &shard.index, &slash, &shard.count, &rest) != 3 || slash != '/' ||
      shard.count < 1 || shard.index < 0 || shard.index >= shard.count)
    throw UsageError("--shard '" + text + "': expected I/N with 0 ≤ I < N (e.g. 0/8)");
  return shard;
}

std::vector<BatchItem> ShardOf(const std::vector<BatchItem>& items, const Shard& shard) {
  std::vector<BatchItem> out;
  for (std::size_t i = 0; i < items.size(); ++i)
    if (int(i % std::size_t(shard.count)) == shard.index) out.push_back(items[i]);
  return out;
}

namespace {

std::string SnrName(double snr) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", snr);
  std::string s = text;
  std::replace(s.begin(), s.end(), '.', 'p');
  return s;
}

}  // namespace

std::string FormatFactorialPlan(const FactorialPlanOptions& options) {
  if (options.sentences.empty()) throw UsageError("batch plan: no sentences");
  if (options.faces.empty()) throw UsageError("batch plan: no faces");
  static const std::set<std::string> kConditions = {"av", "audio", "video", "incongruent", "face-audio"};
  for (const auto& c : options.conditions)
    if (!kConditions.count(c)) throw UsageError("batch plan: condition '" + c + "': expected av, audio, video, incongruent or face-audio");
  if (options.noise != "white" && options.noise != "speech-shaped" && options.noise != "babble")
    throw UsageError("batch plan: noise '" + options.noise + "': expected white, speech-shaped or babble");
  if (std::count(options.conditions.begin(), options.conditions.end(), "incongruent") &&
      !std::count(options.conditions.begin(), options.conditions.end(), "av"))
    throw UsageError("batch plan: incongruent items play the sound of another sentence's av item: add av to the conditions");
  const auto& columns = BatchPlanColumns();
  std::string csv;
  for (std::size_t c = 0; c < columns.size(); ++c) csv.append(c ? "," : "").append(columns[c]);
  csv += "\n";
  const std::size_t n = options.sentences.size();
  char sentence_id[32];
  for (std::size_t s = 0; s < n; ++s) {
    std::snprintf(sentence_id, sizeof sentence_id, "s%03zu", s + 1);
    for (std::size_t c = 0; c < options.conditions.size(); ++c) {
      const std::string& condition = options.conditions[c];
      const std::string& face = options.faces[(s + c) % options.faces.size()];
      std::vector<std::optional<double>> snrs;
      if (condition == "video" || options.snrs_db.empty()) {
        snrs.push_back(std::nullopt);
      } else {
        for (double snr : options.snrs_db) snrs.push_back(snr);
      }
      for (const auto& snr : snrs) {
        std::string id = std::string(sentence_id) + "-" + condition + (snr ? "-snr" + SnrName(*snr) : "");
        std::string audio_from;
        if (condition == "incongruent") {
          // The speech of the next sentence's av item at the same SNR (its speech, before noise).
          char other[32];
          std::snprintf(other, sizeof other, "s%03zu", (s + 1) % n + 1);
          audio_from = std::string(other) + "-av" + (snr ? "-snr" + SnrName(*snr) : "");
        }
        std::map<std::string, std::string> row = {{"id", id}, {"text", options.sentences[s]}, {"lang", options.lang},
                                                  {"face", face}, {"size", options.size}, {"condition", condition},
                                                  {"audio_from", audio_from}, {"seed", std::to_string(options.seed)}};
        char fps[32];
        std::snprintf(fps, sizeof fps, "%g", options.fps);
        row["fps"] = fps;
        if (snr) {
          char value[32];
          std::snprintf(value, sizeof value, "%g", *snr);
          row["snr_db"] = value;
          row["noise"] = options.noise;
        }
        for (std::size_t k = 0; k < columns.size(); ++k) {
          const auto it = row.find(columns[k]);
          csv.append(k ? "," : "").append(it == row.end() ? "" : QuoteCsvField(it->second));
        }
        csv += "\n";
      }
    }
  }
  return csv;
}

}  // namespace viaface::synth
