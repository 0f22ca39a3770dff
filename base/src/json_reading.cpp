#include "viaface/base/json_reading.h"

#include <algorithm>

#include "viaface/base/error.h"
#include "viaface/base/file_reading.h"

namespace viaface::base {
namespace {

// "line L, column C" of a byte offset (1-based; nlohmann's offsets point just past the fault).
std::string PlaceOfOffset(std::string_view text, std::size_t offset) {
  offset = std::min(offset, text.size());
  const std::string_view before = text.substr(0, offset);
  const std::size_t line = 1 + static_cast<std::size_t>(std::count(before.begin(), before.end(), '\n'));
  const std::size_t line_start = before.rfind('\n');
  const std::size_t column = offset - (line_start == std::string_view::npos ? 0 : line_start + 1) + 1;
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

}  // namespace

nlohmann::json ParseJson(std::string_view text, const std::string& name) {
  try {
    return nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& error) {
    const std::size_t fault = error.byte > 0 ? error.byte - 1 : 0;
    throw InputError(name, PlaceOfOffset(text, fault), std::string("not valid JSON: ") + error.what());
  } catch (const nlohmann::json::exception& error) {  // e.g. out_of_range.406: a number overflows
    throw InputError(name, "", std::string("not valid JSON: ") + error.what());
  }
}

nlohmann::json ReadJsonFile(const std::filesystem::path& path) { return ParseJson(ReadWholeFile(path), path.string()); }

}  // namespace viaface::base
