// A file's bytes as a string, for tests that compare what was written (empty when unreadable).
#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace viaface::testing {

inline std::string FileContents(const std::filesystem::path& path) {
  std::ifstream stream(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(stream), std::istreambuf_iterator<char>());
}

}  // namespace viaface::testing
