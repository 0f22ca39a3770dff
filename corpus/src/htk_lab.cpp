#include "viaface/corpus/htk_lab.h"

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>
#include <string>
#include <vector>

#include "label_text.h"
#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"
#include "viaface/base/file_reading.h"
#include "viaface/base/utf8.h"

namespace viaface::corpus {
namespace {

constexpr double kHundredNanosPerSecond = 1e7;
// The smallest largest-time for which an all-integer file is read as HTK units (see htk_lab.h).
constexpr double kHtkIntegerThreshold = 1000.0;

struct RawLine {
  int line = 0;
  std::string start, end, text;
  double start_value = 0.0, end_value = 0.0;
};

bool IsIntegerLiteral(std::string_view field) {
  if (!field.empty() && (field.front() == '+' || field.front() == '-')) field.remove_prefix(1);
  return !field.empty() && std::all_of(field.begin(), field.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// Whitespace as the writer refuses it in a label (fuzzing found a stray '\r' mid-line read into a
// label that could then not be written back).
constexpr const char* kFieldSeparators = " \t\r\v\f";
bool IsSeparator(char c) { return std::string_view(kFieldSeparators).find(c) != std::string_view::npos; }

std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsSeparator(line[i])) ++i;
    const size_t begin = i;
    while (i < line.size() && !IsSeparator(line[i])) ++i;
    if (i > begin) fields.push_back(line.substr(begin, i - begin));
  }
  return fields;
}

double ParseTime(std::string_view field, const std::string& name, int line, const char* which) {
  std::string_view digits = field;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  double value = 0.0;
  const auto result = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  const std::string place = "line " + std::to_string(line);
  if (result.ec != std::errc() || result.ptr != digits.data() + digits.size()) {
    throw InputError(name, place, std::string(which) + " time '" + std::string(field) + "' is not a number");
  }
  if (!std::isfinite(value)) throw InputError(name, place, std::string(which) + " time '" + std::string(field) + "' is not finite");
  if (value < 0) throw InputError(name, place, std::string(which) + " time '" + std::string(field) + "' is negative");
  return value;
}

}  // namespace

LabelTier ParseHtkLab(std::string_view text, const std::string& name, const HtkLabOptions& options) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xef\xbb\xbf") text.remove_prefix(3);
  std::vector<RawLine> lines;
  bool all_integer = true;
  double largest = 0.0;
  int line_number = 0;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::string place = "line " + std::to_string(line_number);
    const size_t bad = base::FindInvalidUtf8(line, /*nul_is_invalid=*/true);
    if (bad != std::string_view::npos) {
      throw InputError(name, place, "not UTF-8 text (invalid byte at column " + std::to_string(bad + 1) + ")");
    }
    const std::vector<std::string_view> fields = SplitFields(line);
    if (fields.empty()) continue;
    if (fields.front() == "///") throw InputError(name, place, "multi-level HTK label files ('///') are not supported");
    if (fields.front() == "#!MLF!#") throw InputError(name, place, "an HTK master label file (MLF), not a .lab file");
    if (fields.size() < 3) {
      throw InputError(name, place, "expected 'START END LABEL', found " + std::to_string(fields.size()) + " field(s)");
    }
    RawLine raw;
    raw.line = line_number;
    raw.start = fields[0];
    raw.end = fields[1];
    raw.text = fields[2];
    raw.start_value = ParseTime(fields[0], name, line_number, "start");
    raw.end_value = ParseTime(fields[1], name, line_number, "end");
    all_integer = all_integer && IsIntegerLiteral(fields[0]) && IsIntegerLiteral(fields[1]);
    largest = std::max({largest, raw.start_value, raw.end_value});
    lines.push_back(std::move(raw));
  }

  LabTimeUnit unit = options.unit;
  if (unit == LabTimeUnit::kAuto) {
    unit = all_integer && largest >= kHtkIntegerThreshold ? LabTimeUnit::kHundredNanos : LabTimeUnit::kSeconds;
  }
  const double scale = unit == LabTimeUnit::kHundredNanos ? 1.0 / kHundredNanosPerSecond : 1.0;

  LabelTier tier;
  tier.name = options.tier_name;
  tier.labels.reserve(lines.size());
  for (RawLine& raw : lines) {
    Label label;
    // Divided rather than multiplied by 1e-7, so 2500000 gives exactly the double nearest 0.25.
    label.start_s = unit == LabTimeUnit::kHundredNanos ? raw.start_value / kHundredNanosPerSecond : raw.start_value * scale;
    label.end_s = unit == LabTimeUnit::kHundredNanos ? raw.end_value / kHundredNanosPerSecond : raw.end_value * scale;
    if (label.end_s < label.start_s) {
      throw InputError(name, "line " + std::to_string(raw.line),
                       "end time " + raw.end + " is before start time " + raw.start);
    }
    label.text = std::move(raw.text);
    tier.labels.push_back(std::move(label));
  }
  return tier;
}

LabelTier ReadHtkLab(const std::filesystem::path& path, const HtkLabOptions& options) {
  return ParseHtkLab(base::ReadWholeFile(path), path.string(), options);
}

std::string FormatHtkLab(const LabelTier& tier, const std::string& name, const HtkLabWriteOptions& options) {
  const bool htk_units = options.unit == LabTimeUnit::kHundredNanos;
  auto format_time = [&](double time_s) {
    assert(std::isfinite(time_s) && "FormatHtkLab: non-finite time");
    if (htk_units) return std::to_string(std::llround(time_s * kHundredNanosPerSecond));
    std::string text = detail::FormatExact(time_s);
    // A '.' (or an exponent) keeps the kAuto rule from taking a whole number of seconds for HTK units.
    if (text.find_first_of(".e") == std::string::npos) text += ".0";
    return text;
  };
  std::string out;
  for (size_t i = 0; i < tier.labels.size(); ++i) {
    const Label& label = tier.labels[i];
    if (label.text.empty()) continue;
    if (label.text.find_first_of(std::string(kFieldSeparators) + "\n") != std::string::npos) {
      throw InputError(name, "label " + std::to_string(i + 1),
                       "text '" + label.text + "' holds whitespace, which a .lab line cannot");
    }
    if (label.start_s < 0 || label.end_s < 0) {
      throw InputError(name, "label " + std::to_string(i + 1), "negative time, which a .lab file cannot hold");
    }
    out += format_time(label.start_s) + " " + format_time(label.end_s) + " " + label.text + "\n";
  }
  return out;
}

void WriteHtkLab(const std::filesystem::path& path, const LabelTier& tier, const HtkLabWriteOptions& options) {
  base::WriteFileAtomically(path, FormatHtkLab(tier, path.string(), options));
}

}  // namespace viaface::corpus
