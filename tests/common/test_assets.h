// Where tests find third-party data (../shared/data): the VIAFACE_ASSETS environment variable.
// Only a test of a suite named *DataTest may ask for it (the `data` label follows that name, so
// the rule is what keeps the label true). When the folder is absent such a test skips, with a
// message; with VIAFACE_REQUIRE_ASSETS=1 (as .ci/run sets it) it fails instead, so that a CI
// run without the data cannot pass silently.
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

/// VIAFACE_REQUIRE_ASSETS is set (and not "0"): a missing data folder fails a data test.
inline bool AssetsRequired() {
  const char* value = std::getenv("VIAFACE_REQUIRE_ASSETS");
  return value != nullptr && *value != '\0' && std::string(value) != "0";
}

/// Why the running test may not ask for the data (its suite's name does not end in DataTest),
/// or empty when it may.
inline std::string DataSuiteProblem() {
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string suite = test != nullptr ? test->test_suite_name() : "";
  if (suite.ends_with("DataTest")) return {};
  return "suite '" + suite + "' reads ../shared/data, so its name must end in DataTest (the `data` label follows it)";
}

/// A fresh scratch directory under the build tree's temp area, removed by the caller if wanted.
inline std::filesystem::path ScratchDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("viaface-test-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace viaface::testing

/// Declares `var`, the third-party data folder; fails a test outside a *DataTest suite; skips the
/// test when the folder is not available, or fails it when VIAFACE_REQUIRE_ASSETS is set.
#define VIAFACE_REQUIRE_ASSETS(var)                                                                         \
  if (const std::string var##_problem = ::viaface::testing::DataSuiteProblem(); !var##_problem.empty())     \
    FAIL() << var##_problem;                                                                                \
  auto var##_opt = ::viaface::testing::AssetsDir();                                                         \
  if (!var##_opt && ::viaface::testing::AssetsRequired())                                                   \
    FAIL() << "VIAFACE_REQUIRE_ASSETS is set, but VIAFACE_ASSETS is not the ../shared/data folder";         \
  if (!var##_opt) GTEST_SKIP() << "VIAFACE_ASSETS is not set to the ../shared/data folder";                \
  const std::filesystem::path var = *var##_opt
