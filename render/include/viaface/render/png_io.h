// PNG stills through FFmpeg's own PNG encoder and decoder (libavcodec; no libpng needed).
#pragma once

#include <filesystem>

#include "viaface/render/mesh.h"

namespace viaface::render {

/// Writes an 8-bit RGB PNG. Atomic: the bytes go to a temporary file beside `path`
/// ("./.<name>.tmp-XXXXXX") renamed onto `path` on success; on failure it is removed and an
/// existing `path` is untouched. Throws InputError naming the file and the cause.
/// Asserts a non-empty image whose rgb holds width × height × 3 bytes.
void WritePng(const std::filesystem::path& path, const Image& image);

/// Reads a PNG of any bit depth and colour type, converted to 8-bit RGB (alpha dropped,
/// 16-bit channels rounded). Throws InputError naming the file for a missing, truncated or
/// corrupt file.
Image ReadPng(const std::filesystem::path& path);

}  // namespace viaface::render
