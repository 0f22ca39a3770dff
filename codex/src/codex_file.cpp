// The .codex file (docs/codex.md) on the binary container: the codex's structure in the JSON
// header, its numbers in typed arrays; and the JSON dump.
#include "viaface/codex/codex_file.h"

#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "viaface/base/atomic_output_file.h"
#include "viaface/base/binary_container.h"
#include "viaface/base/error.h"
#include "viaface/base/file_reading.h"
#include "viaface/codex/phone_classes.h"

namespace viaface::codex {

namespace {

using nlohmann::json;

constexpr std::array<base::LegacyMagic, 1> kLegacyFormats{{{"VIAFCODX", 1}}};
constexpr base::ContainerKind kCodexKind{
    .tag = "VIACODEX",
    .what = "codex file",
    .version = kCodexFileVersion,
    .oldest_version = kCodexFileVersion,
    .rebuild_hint = "rebuild it with `viaface codex build CORPUS -o FILE`; the default codex rebuilds itself",
    .legacy = kLegacyFormats};
constexpr const char* kFormatName = "viaface codex";

// ---------------------------------------------------------------------------------------------
// Writing

float ToF32(double v, const char* what) {
  const auto f = static_cast<float>(v);
  if (!std::isfinite(f)) throw std::invalid_argument(std::string("EncodeCodex: ") + what + " does not fit a float32");
  return f;
}

/// The channels' names and scalars: the header's "channels", and the JSON dump's without the maps.
json ChannelFields(const CodexChannels& ch) {
  return {{"basis", std::string(ToString(ch.basis))},
          {"model_name", ch.model_name},
          {"model_fingerprint", ch.model_fingerprint},
          {"channel_names", ch.channel_names},
          {"marker_names", ch.marker_names},
          {"rate_hz", ch.rate_hz},
          {"error_bound_mm", ch.error_bound_mm}};
}

json ChannelsHeader(const CodexChannels& ch, base::ContainerWriter& w) {
  if (ch.output_map.size() == 0) {
    w.Add<double>("output_map", {}, {0, 0});  // empty is 0 × 0 only
  } else {
    w.AddMatrix("output_map", ch.output_map);
  }
  w.AddVector("output_offset", ch.output_offset);
  w.AddVector("neutral_markers", ch.neutral_markers);
  return ChannelFields(ch);
}

/// The header's "provenance", and the JSON dump's.
json ProvenanceHeader(const CodexProvenance& p) {
  return {{"corpus_kind", p.corpus_kind},
          {"corpus_generator", p.corpus_generator},
          {"corpus_version", p.corpus_version},
          {"corpus_seed", p.corpus_seed ? json(*p.corpus_seed) : json(nullptr)},
          {"corpus_source", p.corpus_source},
          {"speaker", p.speaker},
          {"language", p.language},
          {"builder", p.builder},
          {"build_options", p.build_options}};
}

/// Times are float32 offsets from the utterance's origin (its first phone's start, float64),
/// so their precision is that of the utterance's length, not of its place in the recording.
json UtterancesHeader(const CodexContents& c, base::ContainerWriter& w) {
  if (c.phones.size() > 0xFFFF) throw std::invalid_argument("EncodeCodex: more than 65535 phones");
  std::vector<double> origins;
  std::vector<std::uint16_t> phone_indices;
  std::vector<float> phone_ends, via_times, via_positions;
  json list = json::array();
  for (const CodexUtterance& u : c.utterances) {
    const double origin = u.phones.front().start_s;
    origins.push_back(origin);
    for (const CodexPhone& p : u.phones) {
      phone_indices.push_back(static_cast<std::uint16_t>(p.phone));
      phone_ends.push_back(ToF32(p.end_s - origin, "a phone end"));
    }
    const int n = u.via.via_point_count();
    float previous = -std::numeric_limits<float>::infinity();
    for (int i = 0; i < n; ++i) {
      const float t = ToF32(u.via.times[i] - origin, "a via-point time");
      if (!(t > previous)) {
        throw std::invalid_argument("EncodeCodex: utterance " + u.id + ": via points " + std::to_string(i) + " and " +
                                    std::to_string(i + 1) + " round to the same float32 time");
      }
      previous = t;
      via_times.push_back(t);
      for (Eigen::Index ch = 0; ch < u.via.positions.cols(); ++ch)
        via_positions.push_back(ToF32(u.via.positions(i, ch), "a via-point position"));
    }
    list.push_back({{"id", u.id}, {"text", u.text}, {"phone_count", u.phones.size()}, {"via_point_count", n}});
  }
  const std::uint64_t channels = c.channels.channel_names.size();
  w.Add<double>("utterance_origins", origins, {origins.size()});
  w.Add<std::uint16_t>("phone_indices", phone_indices, {phone_indices.size()});
  w.Add<float>("phone_ends", phone_ends, {phone_ends.size()});
  w.Add<float>("via_times", via_times, {via_times.size()});
  w.Add<float>("via_positions", via_positions, {via_times.size(), channels}, base::ArrayOrder::kRowMajor);
  return list;
}

json HeadMotionHeader(const CodexHeadMotion& h, base::ContainerWriter& w) {
  const Eigen::Index frames = h.pose.size() == 0 ? 0 : h.pose.rows();
  std::vector<float> pose;
  for (Eigen::Index f = 0; f < frames; ++f) {
    for (Eigen::Index k = 0; k < 6; ++k) pose.push_back(ToF32(h.pose(f, k), "a head pose value"));
  }
  w.Add<float>("head_pose", pose, {static_cast<std::uint64_t>(frames), 6}, base::ArrayOrder::kRowMajor);
  return {{"rate_hz", h.rate_hz}};
}

// ---------------------------------------------------------------------------------------------
// Reading: the container checks the file; here, what the codex's own fields must be

/// A float32 that must be finite (place: the array, cause: which value).
float Finite(const base::ContainerReader& r, const char* array, float v, const std::string& what) {
  if (!std::isfinite(v)) r.Fail(std::string("array '") + array + "'", what + " is not a finite number");
  return v;
}

/// A float32 offset from a float64 origin, as the encoder writes it: the origin + offset, which
/// must give back the same offset bits (so that re-encoding reproduces the file).
double Time(const base::ContainerReader& r, const char* array, double origin, float offset, const std::string& what) {
  const double t = origin + static_cast<double>(Finite(r, array, offset, what));
  if (std::bit_cast<std::uint32_t>(static_cast<float>(t - origin)) != std::bit_cast<std::uint32_t>(offset)) {
    r.Fail(std::string("array '") + array + "'", what + " " + std::to_string(offset) + " s is finer than its origin " +
                                                     std::to_string(origin) + " s can hold");
  }
  return t;
}

/// The stored length of a one-dimensional array.
std::uint64_t Length(const base::ContainerReader& r, const char* array) {
  const std::vector<std::uint64_t> shape = r.ArrayShape(array);
  if (shape.size() != 1) r.Fail(std::string("array '") + array + "'", "is not one-dimensional");
  return shape[0];
}

CodexChannels ReadChannels(base::ContainerReader& r, const base::HeaderFields& h) {
  CodexChannels ch;
  const auto basis = h.Get<std::string>("basis");
  if (basis != "markers" && basis != "coefficients") h.Fail("basis", "is '" + basis + "', neither markers nor coefficients");
  ch.basis = basis == "markers" ? ChannelBasis::kMarkers : ChannelBasis::kFaceCoefficients;
  ch.model_name = h.Get<std::string>("model_name");
  ch.model_fingerprint = h.Get<std::string>("model_fingerprint");
  ch.channel_names = h.Get<std::vector<std::string>>("channel_names");
  ch.marker_names = h.Get<std::vector<std::string>>("marker_names");
  const std::vector<std::uint64_t> map = r.ArrayShape("output_map");
  // Empty is 0 × 0 only: a 4·10⁹ × 0 matrix would hold nothing yet cost a loop over its rows.
  if (map.size() != 2 || (map[0] == 0) != (map[1] == 0)) {
    r.Fail("array 'output_map'", "is not a matrix, or an empty one that is not 0 × 0");
  }
  ch.output_map = r.ReadMatrix("output_map", static_cast<std::int64_t>(map[0]), static_cast<std::int64_t>(map[1]));
  ch.output_offset = r.ReadVector("output_offset", static_cast<std::int64_t>(Length(r, "output_offset")));
  ch.neutral_markers = r.ReadVector("neutral_markers", static_cast<std::int64_t>(Length(r, "neutral_markers")));
  ch.rate_hz = h.Get<double>("rate_hz");
  ch.error_bound_mm = h.Get<double>("error_bound_mm");
  return ch;
}

CodexProvenance ReadProvenance(const base::HeaderFields& h) {
  CodexProvenance p;
  p.corpus_kind = h.Get<std::string>("corpus_kind");
  p.corpus_generator = h.Get<std::string>("corpus_generator");
  p.corpus_version = h.Get<std::string>("corpus_version");
  if (!h.IsNull("corpus_seed")) p.corpus_seed = h.Get<std::uint64_t>("corpus_seed");
  p.corpus_source = h.Get<std::string>("corpus_source");
  p.speaker = h.Get<std::string>("speaker");
  p.language = h.Get<std::string>("language");
  p.builder = h.Get<std::string>("builder");
  p.build_options = h.Get<std::string>("build_options");
  return p;
}

/// The utterances' ids, texts and counts from the header; their origins, phones and via points
/// from the arrays, utterance after utterance.
std::vector<CodexUtterance> ReadUtterances(base::ContainerReader& r, const base::HeaderFields& h,
                                           std::size_t phone_count, std::size_t channel_count) {
  const std::vector<base::HeaderFields> items = h.Objects("utterances");
  const std::uint64_t phones_stored = Length(r, "phone_indices"), via_stored = Length(r, "via_times");
  std::vector<CodexUtterance> utterances(items.size());
  std::vector<std::size_t> phone_counts, via_counts;
  std::uint64_t phones_total = 0, via_total = 0;
  for (std::size_t k = 0; k < items.size(); ++k) {
    utterances[k].id = items[k].Get<std::string>("id");
    utterances[k].text = items[k].Get<std::string>("text");
    const auto phones = items[k].Get<std::uint64_t>("phone_count");
    const auto via = items[k].Get<std::uint64_t>("via_point_count");
    if (phones > phones_stored - phones_total) items[k].Fail("phone_count", "runs past array 'phone_indices'");
    if (via > via_stored - via_total) items[k].Fail("via_point_count", "runs past array 'via_times'");
    phones_total += phones;
    via_total += via;
    phone_counts.push_back(static_cast<std::size_t>(phones));
    via_counts.push_back(static_cast<std::size_t>(via));
  }
  const auto utterance_count = static_cast<std::int64_t>(items.size());
  const auto p_total = static_cast<std::int64_t>(phones_total), v_total = static_cast<std::int64_t>(via_total);
  const auto origins = r.ReadArray<double>("utterance_origins", {utterance_count});
  const auto indices = r.ReadArray<std::uint16_t>("phone_indices", {p_total});
  const auto ends = r.ReadArray<float>("phone_ends", {p_total});
  const auto times = r.ReadArray<float>("via_times", {v_total});
  const auto positions = r.ReadArray<float>("via_positions", {v_total, static_cast<std::int64_t>(channel_count)},
                                            base::ArrayOrder::kRowMajor);
  std::size_t phone_at = 0, via_at = 0;
  for (std::size_t k = 0; k < utterances.size(); ++k) {
    CodexUtterance& u = utterances[k];
    const std::string of = "utterance " + u.id;
    const double origin = origins[k];
    if (!std::isfinite(origin)) r.Fail("array 'utterance_origins'", of + ": the origin is not a finite number");
    u.phones.resize(phone_counts[k]);
    double start = origin;
    for (CodexPhone& phone : u.phones) {
      const std::uint16_t index = indices[phone_at];
      if (index >= phone_count) {
        r.Fail("array 'phone_indices'", of + ": phone index " + std::to_string(index) + " is outside the phone set of " +
                                            std::to_string(phone_count));
      }
      const double end = Time(r, "phone_ends", origin, ends[phone_at++], of + ": a phone end");
      phone = {index, start, end};
      start = end;
    }
    u.via.times.resize(via_counts[k]);
    u.via.positions.resize(static_cast<Eigen::Index>(via_counts[k]), static_cast<Eigen::Index>(channel_count));
    for (std::size_t i = 0; i < via_counts[k]; ++i, ++via_at) {
      u.via.times[i] = Time(r, "via_times", origin, times[via_at], of + ": a via-point time");
      for (std::size_t c = 0; c < channel_count; ++c) {
        u.via.positions(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(c)) =
            Finite(r, "via_positions", positions[via_at * channel_count + c], of + ": a via-point position");
      }
    }
  }
  return utterances;
}

CodexHeadMotion ReadHeadMotion(base::ContainerReader& r, const base::HeaderFields& h) {
  CodexHeadMotion head;
  head.rate_hz = h.Get<double>("rate_hz");
  const std::vector<std::uint64_t> shape = r.ArrayShape("head_pose");
  if (shape.size() != 2 || shape[1] != 6) r.Fail("array 'head_pose'", "is not F × 6 (rx ry rz tx ty tz per frame)");
  const auto frames = static_cast<Eigen::Index>(shape[0]);
  const auto pose = r.ReadArray<float>("head_pose", {frames, 6}, base::ArrayOrder::kRowMajor);
  head.pose.resize(frames, frames == 0 ? 0 : 6);
  for (Eigen::Index f = 0; f < frames; ++f) {
    for (Eigen::Index k = 0; k < 6; ++k) head.pose(f, k) = Finite(r, "head_pose", pose[6 * f + k], "a head pose value");
  }
  return head;
}

nlohmann::json ToJson(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(std::move(row));
  }
  return rows;
}
nlohmann::json ToJson(const Eigen::VectorXd& v) {
  nlohmann::json list = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) list.push_back(v[i]);
  return list;
}
nlohmann::json ToJson(const ViaPointArrays& via, const char* time_key) {
  return {{time_key, via.times}, {"positions", ToJson(via.positions)}};
}

}  // namespace

std::vector<std::uint8_t> EncodeCodex(const Codex& codex) {
  const CodexContents& c = codex.contents();
  base::ContainerWriter w;
  json header = {{"format", kFormatName}, {"phones", c.phones}};
  header["channels"] = ChannelsHeader(c.channels, w);
  header["provenance"] = ProvenanceHeader(c.provenance);
  header["utterances"] = UtterancesHeader(c, w);
  header["head_motion"] = HeadMotionHeader(c.head_motion, w);
  return w.Encode(kCodexKind, std::move(header));
}

Codex DecodeCodex(std::span<const std::uint8_t> bytes, const std::string& name) {
  base::ContainerReader r(bytes, name, kCodexKind);
  const base::HeaderFields h = r.Header();
  if (h.Get<std::string>("format") != kFormatName) h.Fail("format", std::string("is not '") + kFormatName + "'");
  CodexContents contents;
  contents.phones = h.Get<std::vector<std::string>>("phones");
  if (contents.phones.size() > 0xFFFF) h.Fail("phones", "more than 65535 phones");
  contents.channels = ReadChannels(r, h.Object("channels"));
  contents.provenance = ReadProvenance(h.Object("provenance"));
  contents.utterances = ReadUtterances(r, h, contents.phones.size(), contents.channels.channel_names.size());
  contents.head_motion = ReadHeadMotion(r, h.Object("head_motion"));
  r.Finish();
  return Codex::FromContents(std::move(contents), name);
}

void WriteCodexFile(const std::filesystem::path& path, const Codex& codex) {
  const std::vector<std::uint8_t> bytes = EncodeCodex(codex);
  base::WriteFileAtomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

Codex ReadCodexFile(const std::filesystem::path& path) {
  const std::string bytes = base::ReadWholeFile(path);
  return DecodeCodex(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), path.string());
}

std::string CodexToJson(const Codex& codex, bool tokens) {
  using nlohmann::json;
  const CodexContents& c = codex.contents();
  const CodexProvenance& p = c.provenance;
  const CodexChannels& ch = c.channels;
  json out;
  out["format"] = kFormatName;
  out["version"] = kCodexJsonVersion;
  out["provenance"] = ProvenanceHeader(p);
  json channels = ChannelFields(ch);
  channels["output_map"] = ToJson(ch.output_map);
  channels["output_offset"] = ToJson(ch.output_offset);
  channels["neutral_markers"] = ToJson(ch.neutral_markers);
  out["channels"] = std::move(channels);
  std::size_t via_points = 0;
  for (const CodexUtterance& u : c.utterances) via_points += static_cast<std::size_t>(u.via.via_point_count());
  out["counts"] = {{"phones", c.phones.size()},
                   {"utterances", c.utterances.size()},
                   {"triphones", codex.triphone_count()},
                   {"tokens", codex.tokens().size()},
                   {"via_points", via_points}};
  json phones = json::array();
  for (std::size_t i = 0; i < c.phones.size(); ++i) {
    const PhoneDurationStats& s = codex.durations()[i];
    phones.push_back({{"phone", c.phones[i]},
                      {"class", VisemeClass(c.phones[i], p.language)},
                      {"tokens", s.count},
                      {"mean_s", s.mean_s},
                      {"sd_s", s.sd_s},
                      {"min_s", s.min_s},
                      {"max_s", s.max_s}});
  }
  out["phones"] = std::move(phones);
  json utterances = json::array();
  for (const CodexUtterance& u : c.utterances) {
    json labels = json::array();
    for (const CodexPhone& ph : u.phones)
      labels.push_back({{"phone", c.phones[ph.phone]}, {"start_s", ph.start_s}, {"end_s", ph.end_s}});
    utterances.push_back(
        {{"id", u.id}, {"text", u.text}, {"phones", std::move(labels)}, {"via_points", ToJson(u.via, "times_s")}});
  }
  out["utterances"] = std::move(utterances);
  out["head_motion"] = {
      {"rate_hz", c.head_motion.rate_hz}, {"frames", c.head_motion.pose.rows()}, {"pose", ToJson(c.head_motion.pose)}};
  if (tokens) {
    auto name = [&](int phone) { return phone < 0 ? std::string(kEdgePhone) : c.phones[phone]; };
    json list = json::array();
    for (const CodexToken& t : codex.tokens()) {
      const TriphoneKey key = codex.KeyOf(t);
      const Eigen::Vector3d d = codex.TokenPhoneDurations(t);
      list.push_back({{"utterance", c.utterances[t.utterance].id},
                      {"phone_index", t.phone},
                      {"triphone", {name(key.left), name(key.centre), name(key.right)}},
                      {"durations_s", {d[0], d[1], d[2]}},
                      {"start_s", c.utterances[t.utterance].phones[t.phone].start_s},
                      {"via_points", ToJson(codex.NormalisedTokenViaPoints(t), "u")}});
    }
    out["tokens"] = std::move(list);
  }
  // Invalid UTF-8 (a corpus text in another encoding) is replaced rather than refused.
  return out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace viaface::codex
