// Internal: small helpers shared by the delimited-text readers (marker CSV/TSV, head-motion CSV).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace viaface::corpus::detail {

/// Removes spaces, tabs and carriage returns at both ends.
std::string_view Trim(std::string_view text);
/// Splits at every separator; each cell is trimmed.
std::vector<std::string_view> SplitCells(std::string_view line, char separator);
/// Whitespace-separated words.
std::vector<std::string> SplitWords(std::string_view text);
/// Parses a whole cell as a finite decimal number; false for anything else (nan, inf, "1.2x", "").
bool ParseFinite(std::string_view text, double& value);
/// 'text' in single quotes.
std::string Quoted(std::string_view text);
/// The rate of a uniformly sampled time column (times_s[i] read on line row_lines[i]): times must
/// increase and each step lie within 1 % of the mean step. A declared rate (> 0, from line
/// declared_rate_line) must agree within 1 % and is then returned exactly; it is required for a
/// single row. Throws InputError naming the file and the offending line.
double UniformRateHz(const std::vector<double>& times_s, const std::vector<int>& row_lines, const std::string& file,
                     double declared_rate_hz, int declared_rate_line);

/// "line N".
std::string Line(int line_number);

}  // namespace viaface::corpus::detail
