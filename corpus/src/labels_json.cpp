#include "viaface/corpus/labels_json.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "label_text.h"
#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"
#include "viaface/base/file_reading.h"
#include "viaface/base/json_reading.h"
#include "viaface/base/utf8.h"

namespace viaface::corpus {
namespace {

using nlohmann::json;

constexpr const char* kMagic = "viaface-labels";
constexpr int kVersion = 1;
constexpr double kToleranceS = 1e-9;

const json& Member(const json& object, const char* key, const std::string& name, const std::string& place) {
  const auto found = object.find(key);
  if (found == object.end()) throw InputError(name, place, std::string("missing key \"") + key + "\"");
  return *found;
}

double Time(const json& value, const std::string& name, const std::string& place) {
  if (!value.is_number()) throw InputError(name, place, "not a number");
  const double time = value.get<double>();
  if (!std::isfinite(time)) throw InputError(name, place, "not finite");
  return time;
}

std::string Text(const json& value, const std::string& name, const std::string& place) {
  if (!value.is_string()) throw InputError(name, place, "not a string");
  return value.get<std::string>();
}

}  // namespace

Labels ParseLabelsJson(std::string_view text, const std::string& name) {
  const json root = base::ParseJson(text, name);
  if (!root.is_object()) throw InputError(name, "", "the top level is not a JSON object");
  if (Text(Member(root, "format", name, "format"), name, "format") != kMagic) {
    throw InputError(name, "format", std::string("not a viaface labels file (format must be \"") + kMagic + "\")");
  }
  const json& version = Member(root, "version", name, "version");
  if (!version.is_number_integer() || version.get<long long>() != kVersion) {
    throw InputError(name, "version", "unsupported version " + version.dump() + " (this reader knows version 1)");
  }
  const json& tiers = Member(root, "tiers", name, "tiers");
  if (!tiers.is_array()) throw InputError(name, "tiers", "not an array");

  Labels labels;
  double smallest_s = 0.0;
  double largest_s = 0.0;
  for (size_t t = 0; t < tiers.size(); ++t) {
    const std::string tier_place = "tiers[" + std::to_string(t) + "]";
    const json& tier_json = tiers[t];
    if (!tier_json.is_object()) throw InputError(name, tier_place, "not an object");
    LabelTier tier;
    tier.name = Text(Member(tier_json, "name", name, tier_place), name, tier_place + ".name");
    const json& entries = Member(tier_json, "labels", name, tier_place);
    if (!entries.is_array()) throw InputError(name, tier_place + ".labels", "not an array");
    tier.labels.reserve(entries.size());
    for (size_t i = 0; i < entries.size(); ++i) {
      const std::string place = tier_place + ".labels[" + std::to_string(i) + "]";
      const json& entry = entries[i];
      if (!entry.is_object()) throw InputError(name, place, "not an object");
      Label label;
      label.start_s = Time(Member(entry, "start_s", name, place), name, place + ".start_s");
      label.end_s = Time(Member(entry, "end_s", name, place), name, place + ".end_s");
      label.text = Text(Member(entry, "text", name, place), name, place + ".text");
      if (label.start_s > label.end_s) throw InputError(name, place, "start_s is after end_s");
      smallest_s = std::min(smallest_s, label.start_s);
      largest_s = std::max(largest_s, label.end_s);
      tier.labels.push_back(std::move(label));
    }
    labels.tiers.push_back(std::move(tier));
  }
  labels.start_s = root.contains("start_s") ? Time(root["start_s"], name, "start_s") : smallest_s;
  labels.end_s = root.contains("end_s") ? Time(root["end_s"], name, "end_s") : largest_s;
  if (labels.start_s > labels.end_s) throw InputError(name, "start_s", "start_s is after end_s");
  for (size_t t = 0; t < labels.tiers.size(); ++t) {
    const auto& tier_labels = labels.tiers[t].labels;
    for (size_t i = 0; i < tier_labels.size(); ++i) {
      if (tier_labels[i].start_s < labels.start_s - kToleranceS || tier_labels[i].end_s > labels.end_s + kToleranceS) {
        throw InputError(name, "tiers[" + std::to_string(t) + "].labels[" + std::to_string(i) + "]",
                         "outside the domain start_s … end_s");
      }
    }
  }
  return labels;
}

Labels ReadLabelsJson(const std::filesystem::path& path) {
  return ParseLabelsJson(base::ReadWholeFile(path), path.string());
}

std::string FormatLabelsJson(const Labels& labels) {
  auto number = [](double value) {
    assert(std::isfinite(value) && "FormatLabelsJson: non-finite time");
    return detail::FormatExact(value);
  };
  // Texts are escaped by nlohmann; invalid UTF-8 is replaced rather than thrown on.
  auto string = [](const std::string& text) { return json(text).dump(-1, ' ', false, json::error_handler_t::replace); };
  std::string out = "{\n  \"format\": \"" + std::string(kMagic) + "\",\n  \"version\": " + std::to_string(kVersion) +
                    ",\n  \"start_s\": " + number(labels.start_s) + ",\n  \"end_s\": " + number(labels.end_s) +
                    ",\n  \"tiers\": [";
  for (size_t t = 0; t < labels.tiers.size(); ++t) {
    const LabelTier& tier = labels.tiers[t];
    out += t == 0 ? "\n" : ",\n";
    out += "    {\"name\": " + string(tier.name) + ", \"labels\": [";
    for (size_t i = 0; i < tier.labels.size(); ++i) {
      const Label& label = tier.labels[i];
      out += i == 0 ? "\n" : ",\n";
      out += "      {\"start_s\": " + number(label.start_s) + ", \"end_s\": " + number(label.end_s) +
             ", \"text\": " + string(label.text) + "}";
    }
    out += tier.labels.empty() ? "]}" : "\n    ]}";
  }
  out += labels.tiers.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return out;
}

void WriteLabelsJson(const std::filesystem::path& path, const Labels& labels) {
  base::WriteFileAtomically(path, FormatLabelsJson(labels));
}

}  // namespace viaface::corpus
