#include "delimited_text.h"

#include <charconv>
#include <cmath>
#include <sstream>
#include <system_error>

#include "viaface/base/error.h"

namespace viaface::corpus::detail {

std::string_view Trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

std::vector<std::string_view> SplitCells(std::string_view line, char separator) {
  std::vector<std::string_view> cells;
  size_t begin = 0;
  while (true) {
    const size_t end = line.find(separator, begin);
    cells.push_back(Trim(line.substr(begin, end == std::string_view::npos ? std::string_view::npos : end - begin)));
    if (end == std::string_view::npos) break;
    begin = end + 1;
  }
  return cells;
}

std::vector<std::string> SplitWords(std::string_view text) {
  std::vector<std::string> words;
  std::istringstream stream{std::string(text)};
  for (std::string word; stream >> word;) words.push_back(word);
  return words;
}

bool ParseFinite(std::string_view text, double& value) {
  if (text.empty()) return false;
  if (text.front() == '+') text.remove_prefix(1);  // from_chars refuses a leading '+'
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  return result.ec == std::errc() && result.ptr == text.data() + text.size() && std::isfinite(value);
}

std::string Quoted(std::string_view text) {
  std::string quoted(1, '\'');  // built by appending: GCC 12 warns falsely on "'" + string (PR 105329)
  quoted += text;
  quoted += '\'';
  return quoted;
}

std::string Line(int line_number) { return "line " + std::to_string(line_number); }

double UniformRateHz(const std::vector<double>& times_s, const std::vector<int>& row_lines, const std::string& file,
                     double declared_rate_hz, int declared_rate_line) {
  // Steps may differ from the mean step by this fraction: absorbs the %.6f rounding of written
  // times and clock jitter, while catching a dropped or duplicated frame.
  constexpr double kTimeStepTolerance = 0.01;
  const int frames = static_cast<int>(times_s.size());
  if (frames < 2) {
    if (declared_rate_hz > 0) return declared_rate_hz;
    throw InputError(file, frames == 1 ? Line(row_lines[0]) : "",
                     "one frame: the rate cannot be found from the time column; add a '# rate_hz: R' line");
  }
  const double step_s = (times_s.back() - times_s.front()) / (frames - 1);
  for (int f = 1; f < frames; ++f) {
    const double delta_s = times_s[f] - times_s[f - 1];
    if (delta_s <= 0) {
      throw InputError(file, Line(row_lines[f]), "time " + std::to_string(times_s[f]) + " s does not increase");
    }
    if (std::abs(delta_s - step_s) > kTimeStepTolerance * step_s) {
      throw InputError(file, Line(row_lines[f]),
                       "time step " + std::to_string(delta_s) + " s differs from the mean step " + std::to_string(step_s) +
                           " s by more than 1 % (times must be uniformly spaced)");
    }
  }
  const double measured_rate_hz = 1.0 / step_s;
  if (declared_rate_hz <= 0) return measured_rate_hz;
  if (std::abs(measured_rate_hz - declared_rate_hz) > kTimeStepTolerance * declared_rate_hz) {
    throw InputError(file, Line(declared_rate_line),
                     "declared rate " + std::to_string(declared_rate_hz) + " Hz disagrees with the time column (" +
                         std::to_string(measured_rate_hz) + " Hz)");
  }
  return declared_rate_hz;
}

}  // namespace viaface::corpus::detail
