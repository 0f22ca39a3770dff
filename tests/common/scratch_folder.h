// A scratch folder that removes itself: what a test suite holds from SetUpTestSuite to
// TearDownTestSuite instead of a bare path it must remember to delete.
#pragma once

#include <filesystem>
#include <string>
#include <system_error>

#include "test_assets.h"

namespace viaface::testing {

class ScratchFolder {
 public:
  /// A fresh ScratchDir(name).
  explicit ScratchFolder(const std::string& name) : path_(ScratchDir(name)) {}
  ~ScratchFolder() {
    std::error_code ignored;  // a destructor must not throw; a leftover temp folder is harmless
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::filesystem::path& child) const { return path_ / child; }

 private:
  std::filesystem::path path_;
};

}  // namespace viaface::testing
