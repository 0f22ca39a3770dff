// Helpers shared by the label readers and writers (TextGrid, .lab, JSON): whole-file reading,
// exact number formatting, UTF-8 checks, atomic text output. Internal to corpus.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace viaface::corpus::detail {

/// The bytes of a file; InputError naming it if it is missing, a folder or unreadable.
std::string ReadWholeFile(const std::filesystem::path& path);

/// The shortest decimal that reads back as the same double (std::to_chars).
std::string FormatExact(double value);

/// The byte offset of the first invalid UTF-8 sequence (or NUL byte) in text, or npos.
size_t FindInvalidUtf8(std::string_view text);

/// The 1-based line of a byte offset.
int LineOfOffset(std::string_view text, size_t offset);

/// Writes text to path through AtomicOutputFile; InputError naming the path on failure.
void WriteTextAtomically(const std::filesystem::path& path, const std::string& text);

}  // namespace viaface::corpus::detail
