// For fuzzing readers that take a path: each input is written to one scratch file per process.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace viaface::fuzz {

/// Writes the bytes to a scratch file with the given extension and returns its path.
inline std::filesystem::path WriteFuzzInput(const std::uint8_t* data, std::size_t size, const std::string& extension) {
  static const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("viaface-fuzz-" + std::to_string(::getpid()) + extension);
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) __builtin_trap();
  if (size > 0 && std::fwrite(data, 1, size, file) != size) __builtin_trap();
  std::fclose(file);
  return path;
}

}  // namespace viaface::fuzz
