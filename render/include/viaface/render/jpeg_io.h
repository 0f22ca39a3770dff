// JPEG images through FFmpeg's mjpeg encoder and decoder (libavcodec, libswscale) — baseline
// JFIF, full-range BT.601 YCbCr, as browsers and glTF loaders decode it — for files that embed
// opaque textures (glTF's image/jpeg); and the PSNR that chooses their quality.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "viaface/render/mesh.h"

namespace viaface::render {

struct JpegOptions {
  /// FFmpeg's quantiser scale (ffmpeg -q:v), 1–31: lower is finer and larger. The default 2 with
  /// full chroma keeps the person face's 2048² skin albedo at 44.7 dB PSNR against its PNG
  /// (388 KB for 4.2 MB; q 1: 46.6 dB, 802 KB; q 3: 43.4 dB, 264 KB), and the viewer's face at
  /// 49.9 dB against the PNG-textured one, by eye the same (JpegIoDataTest prints the table).
  int qscale = 2;
  /// 4:2:0 chroma (yuvj420p, half the chroma resolution each way: 23 % smaller, 0.6 dB lower on
  /// the skin, its finest grain a little softer); false: 4:4:4 (yuvj444p).
  bool subsample_chroma = false;
};

/// The bytes of a JPEG file of the image's RGB (its alpha, if any, is dropped). Deterministic
/// (FFmpeg's bitexact mode: no encoder version in the file). `name` names the image in errors
/// (InputError). Asserts a non-empty image whose rgb holds width × height × 3 bytes and a qscale
/// in 1..31.
std::vector<std::uint8_t> EncodeJpeg(const Image& image, const JpegOptions& options = {},
                                     const std::string& name = "JPEG image");

/// Decodes a JPEG file's bytes to 8-bit RGB (no alpha). Throws InputError naming `name` for
/// bytes that are not a decodable JPEG.
Image DecodeJpeg(const std::vector<std::uint8_t>& bytes, const std::string& name = "JPEG image");

/// Peak signal-to-noise ratio of b against a over their RGB bytes, 10 log10(255² / MSE) dB;
/// +infinity when they are equal. Asserts equal sizes.
double RgbPsnrDb(const Image& a, const Image& b);

/// The image scaled to width × height (area averaging when it shrinks, bicubic when it grows),
/// its alpha plane too. Asserts positive sizes.
Image ResizeImage(const Image& image, int width, int height);

}  // namespace viaface::render
