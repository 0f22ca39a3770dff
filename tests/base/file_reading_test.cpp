#include "viaface/base/file_reading.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "scratch_folder.h"
#include "viaface/base/error.h"

namespace viaface::base {
namespace {

namespace fs = std::filesystem;

// The error ReadWholeFile throws for `path`, or "no error".
std::string ErrorOf(const fs::path& path) {
  try {
    ReadWholeFile(path);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path.string());
    return e.what();
  }
  return "no error";
}

TEST(ReadWholeFile, GivesEveryByteBackAcrossItsReadBuffer) {
  const testing::ScratchFolder dir("read-whole-file");
  // 200 000 bytes (three 64 KiB reads and a part), every byte value, NULs and CR LF included.
  std::string bytes;
  for (int i = 0; i < 200000; ++i) bytes += static_cast<char>((i * 31 + i / 256) & 0xFF);
  std::ofstream(dir / "data.bin", std::ios::binary) << bytes;
  EXPECT_EQ(ReadWholeFile(dir / "data.bin"), bytes);
  std::ofstream(dir / "empty.txt").close();
  EXPECT_EQ(ReadWholeFile(dir / "empty.txt"), "");
}

TEST(ReadWholeFile, MissingFileAndFolderAreInputErrorsNamingThePath) {
  const testing::ScratchFolder dir("read-whole-file-errors");
  EXPECT_EQ(ErrorOf(dir / "absent.csv"), (dir / "absent.csv").string() + ": no such file");
  EXPECT_EQ(ErrorOf(dir.path()), dir.path().string() + ": is a folder, not a file");
}

}  // namespace
}  // namespace viaface::base
