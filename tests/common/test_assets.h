// Where tests find third-party data (../shared/data): the VIAFACE_ASSETS environment
// variable. Tests that need it skip with a clear message when it is unset or absent.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <unistd.h>

namespace viaface::testing {

inline std::optional<std::filesystem::path> AssetsDir() {
  const char* dir = std::getenv("VIAFACE_ASSETS");
  if (dir == nullptr || *dir == '\0' || !std::filesystem::is_directory(dir)) return std::nullopt;
  return std::filesystem::path(dir);
}

/// A fresh scratch directory under the build tree's temp area, removed by the caller if wanted.
inline std::filesystem::path ScratchDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("viaface-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace viaface::testing

/// Skips the current test when the third-party data folder is not available.
#define VIAFACE_REQUIRE_ASSETS(var)                                                        \
  auto var##_opt = ::viaface::testing::AssetsDir();                                        \
  if (!var##_opt) GTEST_SKIP() << "VIAFACE_ASSETS is not set to the ../shared/data folder"; \
  const std::filesystem::path var = *var##_opt
