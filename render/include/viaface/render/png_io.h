// PNG stills through FFmpeg's own PNG encoder and decoder (libavcodec; no libpng needed).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "viaface/render/mesh.h"

namespace viaface::render {

/// Writes an 8-bit RGB PNG, or RGBA when the image has an alpha plane. Atomic: the bytes go to a temporary file beside `path`
/// ("./.<name>.tmp-XXXXXX") renamed onto `path` on success; on failure it is removed and an
/// existing `path` is untouched. Throws InputError naming the file and the cause.
/// Asserts a non-empty image whose rgb holds width × height × 3 bytes (and alpha, when not
/// empty, width × height).
void WritePng(const std::filesystem::path& path, const Image& image);

/// The bytes of the PNG file WritePng would write (RGB, or RGBA with an alpha plane), for files
/// that embed PNGs (glTF). `name` names the image in errors (InputError); same asserts as WritePng.
std::vector<std::uint8_t> EncodePng(const Image& image, const std::filesystem::path& name = "PNG image");

/// Reads a PNG of any bit depth and colour type, converted to 8-bit RGB (16-bit channels
/// rounded). When the PNG has transparency — an alpha channel (RGBA, grey + alpha), a tRNS
/// chunk (on a palette, grey or RGB image) — Image::alpha gets it (straight, 8-bit); otherwise
/// alpha is left empty (opaque). Throws InputError naming the file for a missing, truncated or
/// corrupt file.
Image ReadPng(const std::filesystem::path& path);

/// ReadPng of a PNG file's bytes (e.g. one embedded in a glTF); `path` names it in errors.
Image DecodePng(const std::vector<std::uint8_t>& bytes, const std::filesystem::path& path = "PNG image");

}  // namespace viaface::render
