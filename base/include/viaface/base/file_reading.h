// Reading a whole file into memory, with the errors every reader of ours gives.
#pragma once

#include <filesystem>
#include <string>

namespace viaface::base {

/// The file's bytes. Throws InputError(file, "", cause): "no such file", "is a folder, not a
/// file", "cannot open for reading: <errno text>", "read failed".
std::string ReadWholeFile(const std::filesystem::path& path);

}  // namespace viaface::base
