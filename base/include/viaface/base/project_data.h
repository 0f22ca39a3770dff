// Where the project's own data lives (face recipes, marker placements, the asset manifest, the
// recording scripts): the folder every library that reads it asks.
#pragma once

#include <filesystem>

namespace viaface::base {

/// The folder of the running executable (/proc/self/exe), or empty if it cannot be read.
std::filesystem::path ExecutableDir();

/// `../share/viaface` beside the running executable if it holds faces/ (an installed copy), else
/// the source tree's data/ (compiled in).
std::filesystem::path ProjectDataDir();

}  // namespace viaface::base
