// Helpers shared by the label readers and writers (TextGrid, .lab, JSON): exact number
// formatting, line numbers. Internal to corpus.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace viaface::corpus::detail {

/// The shortest decimal that reads back as the same double (std::to_chars).
std::string FormatExact(double value);

/// The 1-based line of a byte offset.
int LineOfOffset(std::string_view text, size_t offset);


}  // namespace viaface::corpus::detail
