// JPEG through FFmpeg: a smooth image survives the round trip with a high PSNR, flat colours
// keep their value (the full-range BT.601 matrix on both sides: a range or matrix mix-up shifts
// them by several levels), finer quantisers give larger files, 4:4:4 keeps a chroma edge that
// 4:2:0 blurs; the resizer's area average and its alpha plane; and, on the person face's skin
// (a DataTest), the PSNR and bytes per qscale that chose the default.
#include "viaface/render/jpeg_io.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "test_assets.h"
#include "viaface/base/error.h"
#include "viaface/render/png_io.h"

namespace viaface::render {
namespace {

Image Filled(int width, int height, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  Image image;
  image.width = width;
  image.height = height;
  image.rgb.resize(std::size_t(3) * width * height);
  for (std::size_t i = 0; i < image.rgb.size(); i += 3) image.rgb[i] = r, image.rgb[i + 1] = g, image.rgb[i + 2] = b;
  return image;
}

/// Smooth gradients and a soft blob: what a skin albedo looks like to the encoder.
Image Smooth(int width, int height) {
  Image image = Filled(width, height, 0, 0, 0);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double u = double(x) / width, v = double(y) / height;
      const double blob = std::exp(-((u - 0.4) * (u - 0.4) + (v - 0.6) * (v - 0.6)) * 12);
      std::uint8_t* p = &image.rgb[3 * (std::size_t(y) * width + x)];
      p[0] = std::uint8_t(std::lround(120 + 100 * u * blob + 20 * v));
      p[1] = std::uint8_t(std::lround(80 + 60 * v * blob + 15 * u));
      p[2] = std::uint8_t(std::lround(60 + 40 * blob));
    }
  return image;
}

TEST(JpegIoTest, ASmoothImageSurvivesTheRoundTripAbove45Decibels) {
  const Image image = Smooth(96, 64);  // not a multiple of 16: the encoder pads the last blocks
  const std::vector<std::uint8_t> jpeg = EncodeJpeg(image);
  ASSERT_GE(jpeg.size(), 4u);
  EXPECT_EQ(jpeg[0], 0xFF);
  EXPECT_EQ(jpeg[1], 0xD8);  // SOI
  EXPECT_EQ(jpeg[jpeg.size() - 2], 0xFF);
  EXPECT_EQ(jpeg[jpeg.size() - 1], 0xD9);  // EOI
  const Image decoded = DecodeJpeg(jpeg);
  ASSERT_EQ(decoded.width, 96);
  ASSERT_EQ(decoded.height, 64);
  EXPECT_FALSE(decoded.has_alpha());
  EXPECT_GT(RgbPsnrDb(image, decoded), 45.0);
  EXPECT_EQ(EncodeJpeg(image), jpeg);  // bitexact: the same bytes every time
}

TEST(JpegIoTest, FlatColoursKeepTheirValueThroughTheFullRangeMatrix) {
  // Saturated and dark colours: limited range would lift black to ~16 · 255/219 off, BT.709 in
  // one direction would shift the red by more than 10 levels.
  for (const auto& [r, g, b] : {std::array<int, 3>{0, 0, 0}, {255, 255, 255}, {200, 40, 30}, {30, 160, 90}}) {
    const Image decoded = DecodeJpeg(EncodeJpeg(Filled(32, 32, r, g, b)));
    const std::uint8_t* p = decoded.Pixel(16, 16);
    EXPECT_NEAR(p[0], r, 3) << r << "," << g << "," << b;
    EXPECT_NEAR(p[1], g, 3) << r << "," << g << "," << b;
    EXPECT_NEAR(p[2], b, 3) << r << "," << g << "," << b;
  }
}

TEST(JpegIoTest, AFinerQuantiserGivesALargerCloserFile) {
  const Image image = Smooth(128, 128);
  JpegOptions fine, coarse;
  fine.qscale = 2;
  coarse.qscale = 12;
  const auto a = EncodeJpeg(image, fine), b = EncodeJpeg(image, coarse);
  EXPECT_GT(a.size(), b.size());
  EXPECT_GT(RgbPsnrDb(image, DecodeJpeg(a)), RgbPsnrDb(image, DecodeJpeg(b)));
}

TEST(JpegIoTest, FullChromaKeepsAColourEdgeThatSubsamplingBlurs) {
  // One-texel red/green columns: 4:2:0 averages their chroma pairwise.
  Image image = Filled(64, 64, 0, 0, 0);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      std::uint8_t* p = &image.rgb[3 * (std::size_t(y) * 64 + x)];
      p[0] = x % 2 ? 200 : 60;
      p[1] = x % 2 ? 60 : 160;
      p[2] = 80;
    }
  JpegOptions full, sub;
  full.subsample_chroma = false;
  sub.subsample_chroma = true;
  full.qscale = sub.qscale = 1;
  EXPECT_GT(RgbPsnrDb(image, DecodeJpeg(EncodeJpeg(image, full))), RgbPsnrDb(image, DecodeJpeg(EncodeJpeg(image, sub))) + 6);
}

TEST(JpegIoTest, BytesThatAreNotAJpegAreAnInputError) {
  EXPECT_THROW(DecodeJpeg({1, 2, 3, 4, 5}, "x.jpg"), InputError);
  std::vector<std::uint8_t> truncated = EncodeJpeg(Smooth(32, 32));
  truncated.resize(20);
  EXPECT_THROW(DecodeJpeg(truncated, "x.jpg"), InputError);
}

TEST(JpegIoTest, ResizingHalvesByAveragingAndKeepsTheAlphaPlane) {
  Image image = Filled(4, 2, 0, 0, 0);
  image.alpha = {0, 255, 255, 255, 0, 255, 255, 255};
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 2; ++y) image.rgb[3 * (y * 4 + x)] = x < 2 ? 100 : 200;  // red: 100 | 200
  const Image half = ResizeImage(image, 2, 1);
  ASSERT_EQ(half.width, 2);
  ASSERT_EQ(half.height, 1);
  ASSERT_TRUE(half.has_alpha());
  EXPECT_NEAR(half.Pixel(0, 0)[0], 100, 1);
  EXPECT_NEAR(half.Pixel(1, 0)[0], 200, 1);
  EXPECT_NEAR(half.alpha[0], 128, 1);  // (0 + 255 + 0 + 255) / 4
  EXPECT_NEAR(half.alpha[1], 255, 1);
  const Image same = ResizeImage(Smooth(40, 30), 40, 30);
  EXPECT_GT(RgbPsnrDb(Smooth(40, 30), same), 50.0);
}

/// The figures that chose JpegOptions' default: PSNR and bytes of the person face's skin albedo
/// (MakeHuman's young_lightskinned_female_diffuse3, 2048²) per qscale, 4:2:0 and 4:4:4, and at
/// 1024² (the area-averaged half compared with itself).
TEST(JpegIoDataTest, ThePersonSkinKeepsOver40DecibelsAtTheDefaultQuality) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const Image skin = ReadPng(assets / "makehuman-kit/skins/young_lightskinned_female_diffuse3.png");
  const std::size_t png = EncodePng(skin).size();
  std::printf("skin %dx%d: PNG %zu bytes\n", skin.width, skin.height, png);
  const Image half = ResizeImage(skin, skin.width / 2, skin.height / 2);
  for (int q : {1, 2, 3, 4, 6, 8}) {
    for (bool subsample : {true, false}) {
      JpegOptions options;
      options.qscale = q;
      options.subsample_chroma = subsample;
      const auto start = std::chrono::steady_clock::now();
      const std::vector<std::uint8_t> jpeg = EncodeJpeg(skin, options);
      const double ms = 1000 * std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const std::vector<std::uint8_t> small = EncodeJpeg(half, options);
      std::printf("  q %d %s: %zu bytes, %.2f dB, %.0f ms; at %d²: %zu bytes, %.2f dB\n", q,
                  subsample ? "4:2:0" : "4:4:4", jpeg.size(), RgbPsnrDb(skin, DecodeJpeg(jpeg)), ms, half.width,
                  small.size(), RgbPsnrDb(half, DecodeJpeg(small)));
    }
  }
  const std::vector<std::uint8_t> jpeg = EncodeJpeg(skin);
  EXPECT_GT(RgbPsnrDb(skin, DecodeJpeg(jpeg)), 40.0);
  EXPECT_LT(jpeg.size(), png / 4);
}

}  // namespace
}  // namespace viaface::render
