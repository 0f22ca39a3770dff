#include "viaface/corpus/marker_csv.h"

#include <algorithm>
#include <cassert>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <string_view>

#include "delimited_text.h"
#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"

namespace viaface::corpus {
namespace {

using detail::Line;
using detail::ParseFinite;
using detail::Quoted;
using detail::SplitCells;
using detail::SplitWords;
using detail::Trim;

constexpr std::string_view kMagic = "viaface-markers";
constexpr int kVersion = 1;

struct ParseContext {
  std::string file;
  int line = 0;
  [[noreturn]] void Fail(const std::string& cause) const { throw InputError(file, Line(line), cause); }
  [[noreturn]] void FailAtColumn(int column, std::string_view header, const std::string& cause) const {
    throw InputError(file, Line(line) + ", column " + std::to_string(column) + " '" + std::string(header) + "'", cause);
  }
};

struct HeadName {
  std::string name;
  std::string source;  // "FILE: line N" or "options", for the error when the name is unknown
};

void ReadHeadSideFile(const std::filesystem::path& path, std::vector<HeadName>& names) {
  std::ifstream stream(path);
  if (!stream) throw InputError(path.string(), "", "cannot open head-marker side file");
  int line_number = 0;
  for (std::string line; std::getline(stream, line);) {
    ++line_number;
    std::string_view text = Trim(line);
    if (text.empty() || text.front() == '#') continue;
    const auto words = SplitWords(text);
    if (words.size() != 1) {
      throw InputError(path.string(), Line(line_number), "expected one head-marker name per line");
    }
    names.push_back({words[0], path.string() + ": " + Line(line_number)});
  }
}

// Tabs for `.tsv` (any case), commas for anything else.
char SeparatorFor(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension == ".tsv" ? '\t' : ',';
}

}  // namespace

MarkerTrack ReadMarkerCsv(const std::filesystem::path& path, const MarkerCsvOptions& options) {
  ParseContext context{path.string()};
  const char separator = SeparatorFor(path);
  std::error_code error;
  if (!std::filesystem::exists(path, error)) throw InputError(context.file, "", "no such file");
  if (std::filesystem::is_directory(path, error)) throw InputError(context.file, "", "is a folder, not a marker file");
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw InputError(context.file, "", "cannot open for reading");

  double unit_to_mm = 1.0;
  double declared_rate_hz = 0.0;
  int declared_rate_line = 0;
  std::vector<HeadName> head_names;
  std::vector<std::string> column_names;
  MarkerTrack track;
  std::vector<double> times;
  std::vector<double> values;  // row-major, 3M per frame, in mm
  std::vector<int> row_lines;

  for (std::string line; std::getline(stream, line);) {
    ++context.line;
    // Only the line end is stripped before splitting: a trailing tab in TSV is an empty cell.
    std::string_view raw = line;
    if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
    const std::string_view text = Trim(raw);
    if (text.empty()) continue;

    if (column_names.empty() && text.front() == '#') {
      const std::string_view directive = Trim(text.substr(1));
      const auto words = SplitWords(directive);
      if (words.empty()) continue;
      if (words[0] == kMagic) {
        if (words.size() != 2 || words[1] != std::to_string(kVersion)) {
          context.Fail("unsupported format version '" + std::string(directive) + "' (this reader knows version 1)");
        }
      } else if (words[0] == "units:") {
        if (words.size() != 2) context.Fail("expected '# units: mm', '# units: cm' or '# units: m'");
        if (words[1] == "mm") unit_to_mm = 1.0;
        else if (words[1] == "cm") unit_to_mm = 10.0;
        else if (words[1] == "m") unit_to_mm = 1000.0;
        else context.Fail("unknown unit '" + words[1] + "' (expected mm, cm or m)");
      } else if (words[0] == "rate_hz:") {
        if (words.size() != 2 || !ParseFinite(words[1], declared_rate_hz) || declared_rate_hz <= 0) {
          context.Fail("expected '# rate_hz: R' with a positive rate");
        }
        declared_rate_line = context.line;
      } else if (words[0] == "head:") {
        for (size_t i = 1; i < words.size(); ++i) head_names.push_back({words[i], context.file + ": " + Line(context.line)});
      }
      continue;  // any other '#' line is a comment
    }

    const auto cells = SplitCells(raw, separator);
    if (column_names.empty()) {
      // The column header.
      if (cells[0] != "time_s") {
        context.FailAtColumn(1, cells[0], "the first column must be 'time_s' (is the separator right? this file is read as " +
                                              std::string(separator == '\t' ? "TSV" : "CSV") + ")");
      }
      if ((cells.size() - 1) % 3 != 0) {
        context.Fail("expected time_s then x,y,z triples, but there are " + std::to_string(cells.size() - 1) +
                     " coordinate columns (not a multiple of 3)");
      }
      std::set<std::string> seen;
      for (size_t c = 1; c < cells.size(); c += 3) {
        const std::string_view first = cells[c];
        const auto dot = first.rfind('.');
        const std::string name(first.substr(0, dot == std::string_view::npos ? 0 : dot));
        static constexpr const char* kAxes[] = {".x", ".y", ".z"};
        for (int axis = 0; axis < 3; ++axis) {
          const std::string expected = name + kAxes[axis];
          if (name.empty() || cells[c + axis] != expected) {
            context.FailAtColumn(static_cast<int>(c + axis + 1), cells[c + axis],
                                 name.empty() ? "expected a column named NAME.x"
                                              : "expected '" + expected + "' (columns come in NAME.x,NAME.y,NAME.z triples)");
          }
        }
        if (!seen.insert(name).second) context.FailAtColumn(static_cast<int>(c + 1), first, "duplicate marker '" + name + "'");
        track.markers.push_back({name, MarkerRole::kFace});
      }
      for (const auto& cell : cells) column_names.emplace_back(cell);
      continue;
    }

    // A data row.
    if (cells.size() != column_names.size()) {
      context.Fail("row has " + std::to_string(cells.size()) + " cells, the header has " + std::to_string(column_names.size()));
    }
    double time_s = 0.0;
    if (!ParseFinite(cells[0], time_s)) {
      context.FailAtColumn(1, column_names[0],
                           cells[0].empty() ? "time is empty" : Quoted(cells[0]) + " is not a finite number");
    }
    for (size_t c = 1; c < cells.size(); c += 3) {
      const int empty = static_cast<int>(cells[c].empty()) + cells[c + 1].empty() + cells[c + 2].empty();
      if (empty == 3) {
        values.insert(values.end(), 3, std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      for (size_t k = c; k < c + 3; ++k) {
        if (empty != 0 && cells[k].empty()) {
          context.FailAtColumn(static_cast<int>(k + 1), column_names[k],
                               "marker '" + track.markers[(c - 1) / 3].name +
                                   "' is partly empty (a gap must leave all three coordinates empty)");
        }
        double value = 0.0;
        if (!ParseFinite(cells[k], value)) {
          context.FailAtColumn(static_cast<int>(k + 1), column_names[k],
                               Quoted(cells[k]) + " is not a finite number");
        }
        values.push_back(value * unit_to_mm);
      }
    }
    times.push_back(time_s);
    row_lines.push_back(context.line);
  }
  if (stream.bad()) throw InputError(context.file, Line(context.line), "read error");
  if (column_names.empty()) throw InputError(context.file, "", "no column header (expected a line starting 'time_s')");
  if (times.empty()) throw InputError(context.file, "", "no frames (the file has a header but no data rows)");

  const int frames = static_cast<int>(times.size());
  const double rate_hz = detail::UniformRateHz(times, row_lines, context.file, declared_rate_hz, declared_rate_line);
  track.rate_hz = rate_hz;
  track.start_time_s = times.front();
  const Eigen::Index columns = 3 * static_cast<Eigen::Index>(track.markers.size());
  track.positions = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      values.data(), frames, columns);

  // Head roles: the header line, the side files, the options.
  for (const auto& side : {std::filesystem::path(path.string() + ".head"), std::filesystem::path(path).replace_extension(".head")}) {
    if (side != path && std::filesystem::is_regular_file(side, error)) ReadHeadSideFile(side, head_names);
    if (path.extension().empty()) break;  // both spellings are the same file
  }
  for (const auto& name : options.head_markers) head_names.push_back({name, "head-marker options"});
  for (const auto& head : head_names) {
    const int index = track.IndexOf(head.name);
    if (index < 0) throw InputError(head.source, "", "head marker '" + head.name + "' is not a column of " + context.file);
    track.markers[index].role = MarkerRole::kHead;
  }
  return track;
}

struct MarkerCsvWriter::State {
  std::filesystem::path path;
  base::AtomicOutputFile output;
  std::FILE* file = nullptr;
  char separator = ',';
  std::size_t values = 0;  // 3M
  bool ok = true;
  std::string line;

  explicit State(const std::filesystem::path& final_path) : path(final_path), output(final_path) {}
  ~State() {
    if (file != nullptr) std::fclose(file);
  }
  void Write(const std::string& text) { ok = ok && std::fwrite(text.data(), 1, text.size(), file) == text.size(); }
};

MarkerCsvWriter::MarkerCsvWriter(const std::filesystem::path& path, const std::vector<MarkerInfo>& markers,
                                 double rate_hz, const std::vector<std::string>& comments) {
  assert(rate_hz > 0 && "MarkerCsvWriter: rate must be positive");
  std::set<std::string> seen;
  for (const auto& marker : markers) {
    const bool bad_char = marker.name.find_first_of(" \t\r\n,#") != std::string::npos;
    if (marker.name.empty() || bad_char || !seen.insert(marker.name).second) {
      throw InputError(path.string(), "", "marker name '" + marker.name +
                                              "' cannot be written (empty, duplicate, or holds a separator, whitespace or '#')");
    }
  }
  state_ = std::make_unique<State>(path);
  State& s = *state_;
  s.separator = SeparatorFor(path);
  s.values = 3 * markers.size();
  s.file = std::fopen(s.output.temp_path().c_str(), "wb");
  if (s.file == nullptr) throw InputError(path.string(), "", "cannot create temporary file '" + s.output.temp_path().string() + "'");
  std::string text = "# " + std::string(kMagic) + " " + std::to_string(kVersion) + "\n# units: mm\n";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "# rate_hz: %.9g\n", rate_hz);
  text += buffer;
  std::string head;
  for (const auto& marker : markers)
    if (marker.role == MarkerRole::kHead) head += " " + marker.name;
  if (!head.empty()) text += "# head:" + head + "\n";
  for (const auto& comment : comments) text += "# " + comment + "\n";
  text += "time_s";
  for (const auto& marker : markers) {
    for (const char* axis : {".x", ".y", ".z"}) text += s.separator + marker.name + axis;
  }
  text += "\n";
  s.Write(text);
}

MarkerCsvWriter::~MarkerCsvWriter() = default;

void MarkerCsvWriter::Add(double time_s, const Eigen::Ref<const Eigen::VectorXd>& positions) {
  State& s = *state_;
  assert(s.file != nullptr && "MarkerCsvWriter::Add after Close");
  assert(static_cast<std::size_t>(positions.size()) == s.values && "MarkerCsvWriter::Add: wrong row size");
  char buffer[64];
  s.line.clear();
  std::snprintf(buffer, sizeof buffer, "%.6f", time_s);
  s.line += buffer;
  for (Eigen::Index m = 0; m < positions.size() / 3; ++m) {
    const bool present = positions.segment<3>(3 * m).allFinite();
    for (int axis = 0; axis < 3; ++axis) {
      s.line += s.separator;
      if (!present) continue;
      std::snprintf(buffer, sizeof buffer, "%.4f", positions[3 * m + axis]);
      s.line += buffer;
    }
  }
  s.line += '\n';
  s.Write(s.line);
}

void MarkerCsvWriter::Close() {
  State& s = *state_;
  if (s.file == nullptr) return;
  s.ok = (std::fclose(s.file) == 0) && s.ok;
  s.file = nullptr;
  if (!s.ok) throw InputError(s.path.string(), "", "write failed (disk full?)");
}

void MarkerCsvWriter::Commit() {
  Close();
  state_->output.Commit();
}

void WriteMarkerCsv(const std::filesystem::path& path, const MarkerTrack& track) {
  assert(track.positions.cols() == 3 * track.marker_count() && "WriteMarkerCsv: positions do not match markers");
  assert(track.rate_hz > 0 && "WriteMarkerCsv: rate must be positive");
  MarkerCsvWriter writer(path, track.markers, track.rate_hz);
  for (int f = 0; f < track.frame_count(); ++f) writer.Add(track.time_of_frame(f), track.positions.row(f).transpose());
  writer.Commit();
}

}  // namespace viaface::corpus
