#include "viaface/base/project_data.h"

#include <system_error>

namespace viaface::base {

std::filesystem::path ExecutableDir() {
  std::error_code error;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? std::filesystem::path() : self.parent_path();
}

std::filesystem::path ProjectDataDir() {
  const auto installed = ExecutableDir() / ".." / "share" / "viaface";
  std::error_code error;
  if (std::filesystem::is_directory(installed / "faces", error)) return installed.lexically_normal();
  return std::filesystem::path(VIAFACE_SOURCE_DATA_DIR);
}

}  // namespace viaface::base
