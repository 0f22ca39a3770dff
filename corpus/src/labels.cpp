#include "viaface/corpus/labels.h"

#include <algorithm>
#include <cctype>
#include <string>

#include "viaface/base/error.h"
#include "viaface/corpus/htk_lab.h"
#include "viaface/corpus/labels_json.h"
#include "viaface/corpus/textgrid.h"

namespace viaface::corpus {
namespace {

enum class LabelFormat { kTextGrid, kLab, kJson };

LabelFormat FormatOf(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == ".textgrid") return LabelFormat::kTextGrid;
  if (extension == ".lab") return LabelFormat::kLab;
  if (extension == ".json") return LabelFormat::kJson;
  throw InputError(path.string(), "",
                   "unknown label format '" + extension + "' (expected .TextGrid, .lab or .json)");
}

}  // namespace

const LabelTier* Labels::Find(std::string_view name) const {
  for (const LabelTier& tier : tiers) {
    if (tier.name == name) return &tier;
  }
  return nullptr;
}

Labels ReadLabels(const std::filesystem::path& path) {
  switch (FormatOf(path)) {
    case LabelFormat::kTextGrid:
      return ReadTextGrid(path);
    case LabelFormat::kJson:
      return ReadLabelsJson(path);
    case LabelFormat::kLab: {
      Labels labels;
      labels.tiers.push_back(ReadHtkLab(path));
      const LabelTier& tier = labels.tiers.front();
      for (const Label& label : tier.labels) {
        labels.start_s = std::min(labels.start_s, label.start_s);
        labels.end_s = std::max(labels.end_s, label.end_s);
      }
      return labels;
    }
  }
  return {};
}

void WriteLabels(const std::filesystem::path& path, const Labels& labels) {
  switch (FormatOf(path)) {
    case LabelFormat::kTextGrid:
      WriteTextGrid(path, labels);
      return;
    case LabelFormat::kJson:
      WriteLabelsJson(path, labels);
      return;
    case LabelFormat::kLab: {
      const LabelTier* tier = labels.Find(kPhoneTierName);
      if (tier == nullptr && !labels.tiers.empty()) tier = &labels.tiers.front();
      if (tier == nullptr) throw InputError(path.string(), "", "no tier to write: a .lab file holds one tier");
      WriteHtkLab(path, *tier);
      return;
    }
  }
}

}  // namespace viaface::corpus
