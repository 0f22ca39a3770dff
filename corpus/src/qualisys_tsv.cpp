#include "viaface/corpus/qualisys_tsv.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <string_view>

#include "delimited_text.h"
#include "viaface/base/error.h"

namespace viaface::corpus {
namespace {

using detail::Line;
using detail::ParseFinite;
using detail::Quoted;
using detail::SplitCells;
using detail::Trim;

// Header keys are upper case with underscores and digits; the first data row starts with a number.
bool IsHeaderKey(std::string_view cell) {
  if (cell.empty()) return false;
  for (char c : cell) {
    if (!((c >= 'A' && c <= 'Z') || c == '_' || (c >= '0' && c <= '9'))) return false;
  }
  return cell.front() >= 'A' && cell.front() <= 'Z';
}

std::string_view StripLineEnd(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

}  // namespace

bool LooksLikeQualisysTsv(const std::filesystem::path& path) {
  std::ifstream stream(path, std::ios::binary);
  for (std::string line; std::getline(stream, line);) {
    std::string_view text = Trim(line);
    if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF) text.remove_prefix(3);  // UTF-8 BOM
    if (text.empty()) continue;
    return text.substr(0, 12) == "NO_OF_FRAMES";
  }
  return false;
}

MarkerTrack ReadQualisysTsv(const std::filesystem::path& path, const QualisysTsvOptions& options) {
  const std::string file = path.string();
  std::error_code error;
  if (!std::filesystem::exists(path, error)) throw InputError(file, "", "no such file");
  if (std::filesystem::is_directory(path, error)) throw InputError(file, "", "is a folder, not a marker file");
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw InputError(file, "", "cannot open for reading");

  std::map<std::string, std::pair<std::vector<std::string>, int>> keys;  // key → (values, line)
  int line_number = 0;
  std::vector<std::string> names;
  int columns_before = -1;  // Frame/Time columns before the coordinates, once known
  bool has_time = false;
  std::vector<double> values;
  std::optional<double> first_time_s;
  int rows = 0;
  double frequency_hz = 0.0;
  long declared_frames = -1;
  const auto fail = [&](const std::string& cause) -> void { throw InputError(file, Line(line_number), cause); };

  // Reads an integer or positive-number header value.
  const auto number_of = [&](const std::string& key, bool required) -> std::optional<double> {
    const auto it = keys.find(key);
    if (it == keys.end()) {
      if (required) throw InputError(file, Line(line_number), "header has no " + key + " line before the data");
      return std::nullopt;
    }
    double value = 0.0;
    if (it->second.first.empty() || !ParseFinite(it->second.first[0], value) || value < 0) {
      throw InputError(file, Line(it->second.second), key + " must be a non-negative number");
    }
    return value;
  };

  // Called at the first row that is not a header key: validates the header.
  const auto finish_header = [&] {
    // Counts must be whole numbers of a sane size (a cast of 5e43 to an integer is undefined).
    const auto count_of = [&](const std::string& key, double limit) {
      const double value = *number_of(key, true);
      if (value > limit || value != std::floor(value))
        throw InputError(file, Line(keys[key].second), key + " must be a whole number up to " +
                                                           std::to_string(static_cast<long>(limit)));
      return value;
    };
    declared_frames = static_cast<long>(count_of("NO_OF_FRAMES", 1e9));
    const int markers = static_cast<int>(count_of("NO_OF_MARKERS", 1e5));
    frequency_hz = *number_of("FREQUENCY", true);
    if (frequency_hz <= 0) throw InputError(file, Line(keys["FREQUENCY"].second), "FREQUENCY must be positive");
    const auto it = keys.find("MARKER_NAMES");
    if (it == keys.end()) fail("header has no MARKER_NAMES line before the data");
    names = it->second.first;
    while (!names.empty() && names.back().empty()) names.pop_back();
    if (static_cast<int>(names.size()) != markers) {
      throw InputError(file, Line(it->second.second), "MARKER_NAMES lists " + std::to_string(names.size()) +
                                                          " names but NO_OF_MARKERS is " + std::to_string(markers));
    }
    for (size_t i = 0; i < names.size(); ++i) {
      for (size_t j = 0; j < i; ++j) {
        if (names[i] == names[j]) throw InputError(file, Line(it->second.second), "duplicate marker name '" + names[i] + "'");
      }
    }
  };

  for (std::string raw_line; std::getline(stream, raw_line);) {
    ++line_number;
    std::string_view raw = StripLineEnd(raw_line);
    if (line_number == 1 && raw.size() >= 3 && static_cast<unsigned char>(raw[0]) == 0xEF) raw.remove_prefix(3);
    if (Trim(raw).empty()) continue;
    auto cells = SplitCells(raw, '\t');
    if (names.empty() && IsHeaderKey(cells[0])) {
      std::vector<std::string> key_values;
      for (size_t i = 1; i < cells.size(); ++i) key_values.emplace_back(cells[i]);
      keys[std::string(cells[0])] = {key_values, line_number};
      continue;
    }
    if (names.empty()) finish_header();
    const size_t coordinates = 3 * names.size();
    if (columns_before < 0) {
      // A column-header row ("Frame\tTime\tNAME X…") or the first data row.
      double ignored = 0.0;
      if (!ParseFinite(cells[0], ignored) && !cells[0].empty()) {
        const size_t extra = cells.size() >= coordinates ? cells.size() - coordinates : 0;
        if (cells.size() < coordinates || extra > 2) {
          fail("column header has " + std::to_string(cells.size()) + " columns, expected " + std::to_string(coordinates) +
               " coordinates plus optional Frame and Time");
        }
        columns_before = static_cast<int>(extra);
        has_time = extra == 2 || (extra == 1 && (cells[0] == "Time" || cells[0] == "TIME"));
        continue;
      }
      // No column header: infer Frame/Time from the cell count.
      if (cells.size() < coordinates || cells.size() > coordinates + 2) {
        fail("data row has " + std::to_string(cells.size()) + " cells, expected " + std::to_string(coordinates) +
             " coordinates (3 × NO_OF_MARKERS) plus optional Frame and Time");
      }
      columns_before = static_cast<int>(cells.size() - coordinates);
      has_time = columns_before == 2;
    }
    // QTM sometimes ends rows with a tab: drop one trailing empty cell.
    if (cells.size() == coordinates + columns_before + 1 && cells.back().empty()) cells.pop_back();
    if (cells.size() != coordinates + columns_before) {
      fail("row has " + std::to_string(cells.size()) + " cells, expected " + std::to_string(coordinates + columns_before));
    }
    if (has_time && !first_time_s) {
      double time_s = 0.0;
      if (!ParseFinite(cells[columns_before - 1], time_s)) fail("time " + Quoted(cells[columns_before - 1]) + " is not a number");
      first_time_s = time_s;
    }
    for (size_t m = 0; m < names.size(); ++m) {
      const size_t c = columns_before + 3 * m;
      const int empty = static_cast<int>(cells[c].empty()) + cells[c + 1].empty() + cells[c + 2].empty();
      double xyz[3] = {0, 0, 0};
      if (empty != 0 && empty != 3) fail("marker '" + names[m] + "' is partly empty");
      if (empty == 0) {
        for (int k = 0; k < 3; ++k) {
          if (!ParseFinite(cells[c + k], xyz[k])) {
            fail("column " + std::to_string(c + k + 1) + " (marker '" + names[m] + "'): " + Quoted(cells[c + k]) +
                 " is not a finite number");
          }
        }
      }
      const bool gap = empty == 3 || (options.zero_is_gap && xyz[0] == 0 && xyz[1] == 0 && xyz[2] == 0);
      for (int k = 0; k < 3; ++k) values.push_back(gap ? std::numeric_limits<double>::quiet_NaN() : xyz[k]);
    }
    ++rows;
  }
  if (stream.bad()) throw InputError(file, Line(line_number), "read error");
  if (names.empty()) {
    if (keys.empty()) throw InputError(file, "", "empty file (expected a Qualisys header starting NO_OF_FRAMES)");
    finish_header();
  }
  if (rows != declared_frames) {
    throw InputError(file, Line(keys["NO_OF_FRAMES"].second),
                     "NO_OF_FRAMES says " + std::to_string(declared_frames) + " but the file has " + std::to_string(rows) +
                         " data rows (truncated?)");
  }
  if (rows == 0) throw InputError(file, "", "no frames");

  MarkerTrack track;
  track.rate_hz = frequency_hz;
  track.start_time_s = first_time_s.value_or(0.0);
  for (const auto& name : names) track.markers.push_back({name, MarkerRole::kFace});
  track.positions = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      values.data(), rows, static_cast<Eigen::Index>(3 * names.size()));
  for (const auto& head : options.head_markers) {
    const int index = track.IndexOf(head);
    if (index < 0) throw InputError(file, "", "head marker '" + head + "' is not in MARKER_NAMES");
    track.markers[index].role = MarkerRole::kHead;
  }
  return track;
}

}  // namespace viaface::corpus
