// JSON files of ours (manifests, recipes, mappings, labels) parsed with one error form: the file,
// the line and column of the fault, and nlohmann/json's cause.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace viaface::base {

/// Parses JSON text read from `name`. Throws InputError(name, "line L, column C", "not valid JSON:
/// CAUSE") for a syntax error, and for a number too large for a double (nlohmann throws
/// out_of_range for those, which a reader catching only parse_error lets escape).
nlohmann::json ParseJson(std::string_view text, const std::string& name);

/// ParseJson of a whole file (ReadWholeFile's errors for a missing or unreadable one).
nlohmann::json ReadJsonFile(const std::filesystem::path& path);

}  // namespace viaface::base
