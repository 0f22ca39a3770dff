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

}  // namespace
}  // namespace viaface::render
