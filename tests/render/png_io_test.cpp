#include "viaface/render/png_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "test_assets.h"
#include "viaface/base/error.h"

namespace viaface::render {
namespace {

namespace fs = std::filesystem;

Image RandomImage(int width, int height, unsigned seed) {
  Image image;
  image.width = width;
  image.height = height;
  image.rgb.resize(std::size_t(3) * width * height);
  std::mt19937 rng(seed);
  for (auto& byte : image.rgb) byte = std::uint8_t(rng());
  return image;
}

std::vector<char> ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteBytes(const fs::path& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

int FileCount(const fs::path& dir) {
  return int(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

TEST(PngIoTest, WriteThenReadGivesIdenticalPixels) {
  const fs::path dir = testing::ScratchDir("png-roundtrip");
  for (const auto& [w, h] : {std::pair{37, 23}, std::pair{1, 1}, std::pair{640, 480}}) {
    const Image image = RandomImage(w, h, unsigned(w * 1000 + h));
    const fs::path path = dir / ("still_" + std::to_string(w) + ".png");
    WritePng(path, image);
    const auto bytes = ReadBytes(path);
    ASSERT_GE(bytes.size(), 8u);
    EXPECT_EQ(bytes[1], 'P');  // PNG signature
    const Image back = ReadPng(path);
    EXPECT_EQ(back.width, w);
    EXPECT_EQ(back.height, h);
    EXPECT_EQ(back.rgb, image.rgb);
  }
  fs::remove_all(dir);
}

TEST(PngIoTest, WriteReplacesAnExistingFileAndLeavesNoTemporary) {
  const fs::path dir = testing::ScratchDir("png-replace");
  const fs::path path = dir / "frame.png";
  WritePng(path, RandomImage(8, 8, 1));
  const Image second = RandomImage(5, 9, 2);
  WritePng(path, second);
  EXPECT_EQ(ReadPng(path).rgb, second.rgb);
  EXPECT_EQ(FileCount(dir), 1);
  fs::remove_all(dir);
}

TEST(PngIoTest, WriteIntoAMissingFolderThrowsNamingTheFile) {
  const fs::path dir = testing::ScratchDir("png-missing-folder");
  const fs::path path = dir / "no" / "such" / "folder" / "frame.png";
  try {
    WritePng(path, RandomImage(4, 4, 3));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame.png"), std::string::npos) << e.what();
  }
  EXPECT_EQ(FileCount(dir), 0);
  fs::remove_all(dir);
}

TEST(PngIoTest, ReadingAMissingFileThrowsNamingIt) {
  try {
    ReadPng("/nonexistent/viaface/missing.png");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.png"), std::string::npos) << e.what();
  }
}

TEST(PngIoTest, ReadingACorruptOrTruncatedOrForeignFileThrows) {
  const fs::path dir = testing::ScratchDir("png-corrupt");
  const fs::path good = dir / "good.png";
  WritePng(good, RandomImage(64, 48, 4));
  const std::vector<char> bytes = ReadBytes(good);

  std::vector<char> flipped = bytes;  // damage the compressed data (CRC no longer matches)
  for (std::size_t i = bytes.size() / 2; i < bytes.size() / 2 + 16; ++i) flipped[i] = char(~flipped[i]);
  WriteBytes(dir / "flipped.png", flipped);
  WriteBytes(dir / "truncated.png", std::vector<char>(bytes.begin(), bytes.begin() + long(bytes.size() / 3)));
  WriteBytes(dir / "text.png", std::vector<char>{'h', 'e', 'l', 'l', 'o', '\n'});
  WriteBytes(dir / "empty.png", {});
  for (const char* name : {"flipped.png", "truncated.png", "text.png", "empty.png"}) {
    try {
      ReadPng(dir / name);
      ADD_FAILURE() << name << ": expected InputError";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}

Image WithRandomAlpha(Image image, unsigned seed) {
  std::mt19937 rng(seed);
  image.alpha.resize(std::size_t(image.width) * image.height);
  for (auto& byte : image.alpha) byte = std::uint8_t(rng());
  return image;
}

TEST(PngIoTest, AlphaSurvivesWriteThenRead) {
  const fs::path dir = testing::ScratchDir("png-alpha");
  const Image image = WithRandomAlpha(RandomImage(33, 17, 5), 6);
  const fs::path path = dir / "rgba.png";
  WritePng(path, image);
  const std::vector<char> bytes = ReadBytes(path);
  ASSERT_GE(bytes.size(), 26u);
  EXPECT_EQ(bytes[25], 6) << "IHDR colour type: RGBA";
  const Image back = ReadPng(path);
  EXPECT_EQ(back.width, 33);
  EXPECT_EQ(back.height, 17);
  EXPECT_EQ(back.rgb, image.rgb);
  EXPECT_EQ(back.alpha, image.alpha);
  fs::remove_all(dir);
}

TEST(PngIoTest, RgbPngHasNoAlpha) {
  const fs::path dir = testing::ScratchDir("png-no-alpha");
  WritePng(dir / "rgb.png", RandomImage(9, 7, 8));
  EXPECT_EQ(ReadBytes(dir / "rgb.png")[25], 2) << "IHDR colour type: RGB";
  EXPECT_FALSE(ReadPng(dir / "rgb.png").has_alpha());
  fs::remove_all(dir);
}

// Hand-made PNGs of the colour types our encoder never writes (grey + alpha, palette with
// tRNS, palette without): zlib stream of stored deflate blocks, CRC-32 and Adler-32 computed
// here (PNG spec, RFC 1950/1951).
std::uint32_t Crc32(const std::string& bytes) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (unsigned char c : bytes) {
    crc ^= c;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

std::string BigEndian(std::uint32_t v) {
  return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
}

std::string Chunk(const std::string& type, const std::string& data) {
  return BigEndian(std::uint32_t(data.size())) + type + data + BigEndian(Crc32(type + data));
}

/// scanlines: each row already starts with its filter byte (0). One stored block (< 64 KiB).
std::string StoredZlib(const std::string& raw) {
  std::uint32_t a = 1, b = 0;
  for (unsigned char c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  const auto len = std::uint16_t(raw.size());
  std::string out = {char(0x78), char(0x01), char(1), char(len & 0xFF), char(len >> 8), char(~len & 0xFF),
                     char((~len >> 8) & 0xFF)};
  return out + raw + BigEndian((b << 16) | a);
}

std::string HandMadePng(int width, int height, char colour_type, const std::string& scanlines,
                        const std::string& extra_chunks) {
  const std::string ihdr = BigEndian(std::uint32_t(width)) + BigEndian(std::uint32_t(height)) +
                           std::string{char(8), colour_type, char(0), char(0), char(0)};
  return std::string("\x89PNG\r\n\x1a\n", 8) + Chunk("IHDR", ihdr) + extra_chunks +
         Chunk("IDAT", StoredZlib(scanlines)) + Chunk("IEND", "");
}

void WriteText(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

TEST(PngIoTest, GreyAlphaAndPaletteTransparencyBecomeAnAlphaPlane) {
  const fs::path dir = testing::ScratchDir("png-alpha-kinds");
  // 2 × 1 grey + alpha: (grey 10, alpha 200), (grey 250, alpha 0).
  WriteText(dir / "la.png", HandMadePng(2, 1, 4, std::string{0, 10, char(200), char(250), 0}, ""));
  const Image la = ReadPng(dir / "la.png");
  ASSERT_TRUE(la.has_alpha());
  EXPECT_EQ(la.alpha, (std::vector<std::uint8_t>{200, 0}));
  EXPECT_EQ(la.rgb, (std::vector<std::uint8_t>{10, 10, 10, 250, 250, 250}));

  // 3 × 1 palette: red, green, blue; tRNS makes green half and blue fully transparent.
  const std::string plte = Chunk("PLTE", std::string{char(255), 0, 0, 0, char(255), 0, 0, 0, char(255)});
  const std::string pixels{0, 0, 1, 2};
  WriteText(dir / "pal_trns.png", HandMadePng(3, 1, 3, pixels, plte + Chunk("tRNS", std::string{char(255), char(128), 0})));
  const Image pal = ReadPng(dir / "pal_trns.png");
  ASSERT_TRUE(pal.has_alpha());
  EXPECT_EQ(pal.alpha, (std::vector<std::uint8_t>{255, 128, 0}));
  EXPECT_EQ(pal.rgb, (std::vector<std::uint8_t>{255, 0, 0, 0, 255, 0, 0, 0, 255}));

  // The same palette without tRNS is opaque: no alpha plane.
  WriteText(dir / "pal.png", HandMadePng(3, 1, 3, pixels, plte));
  const Image opaque = ReadPng(dir / "pal.png");
  EXPECT_FALSE(opaque.has_alpha());
  EXPECT_EQ(opaque.rgb, pal.rgb);
  fs::remove_all(dir);
}

TEST(PngIoTest, TruncatedRgbaPngThrowsNamingTheFile) {
  const fs::path dir = testing::ScratchDir("png-rgba-truncated");
  WritePng(dir / "good.png", WithRandomAlpha(RandomImage(40, 30, 9), 10));
  const std::vector<char> bytes = ReadBytes(dir / "good.png");
  WriteBytes(dir / "cut.png", std::vector<char>(bytes.begin(), bytes.begin() + long(bytes.size() / 2)));
  try {
    ReadPng(dir / "cut.png");
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cut.png"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace viaface::render
