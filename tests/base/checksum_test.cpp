#include "viaface/base/checksum.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "scratch_folder.h"
#include "viaface/base/error.h"

namespace viaface::base {
namespace {

TEST(Crc32, MatchesTheStandardCheckValue) {
  EXPECT_EQ(Crc32(std::string_view("123456789")), 0xCBF43926u);
  EXPECT_EQ(Crc32(std::span<const std::uint8_t>()), 0u);
}

TEST(Crc32, BytesAndTextGiveTheSameChecksum) {
  const std::string text = "The quick brown fox jumps over the lazy dog";
  const std::vector<std::uint8_t> bytes(text.begin(), text.end());
  EXPECT_EQ(Crc32(bytes), 0x414FA339u);  // the value every CRC-32 table lists for this sentence
  EXPECT_EQ(Crc32(text), Crc32(bytes));
}

// FIPS 180-2 appendix B.1 and the empty message.
TEST(Sha256, MatchesThePublishedTestVectors) {
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Sha256, PiecesHashAsTheirConcatenation) {
  Sha256 hash;
  hash.Add("a");
  hash.Add("bc");
  EXPECT_EQ(hash.Hex(), Sha256Hex("abc"));
}

TEST(Sha256, AFileHashesAsItsBytesAndAMissingFileIsNamed) {
  testing::ScratchFolder dir("sha256");
  const std::string bytes(200000, 'x');  // more than one 64 KiB read
  std::ofstream(dir / "f.bin", std::ios::binary) << bytes;
  EXPECT_EQ(Sha256OfFile(dir / "f.bin"), Sha256Hex(bytes));
  try {
    Sha256OfFile(dir / "absent.bin");
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), (dir / "absent.bin").string());
  }
}

}  // namespace
}  // namespace viaface::base
