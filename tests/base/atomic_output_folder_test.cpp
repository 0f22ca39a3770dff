#include "viaface/base/atomic_output_folder.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <string>

#include "error_of.h"
#include "file_contents.h"
#include "scratch_folder.h"
#include "viaface/base/error.h"

namespace viaface::base {
namespace {

namespace fs = std::filesystem;

using testing::ErrorOf;

TEST(AtomicOutputFolder, TemporaryIsAnEmptyHiddenSiblingAndCommitRenamesIt) {
  const testing::ScratchFolder dir("atomic-folder");
  const fs::path path = dir / "corpus";
  AtomicOutputFolder out(path);
  EXPECT_EQ(out.temp_path().parent_path(), dir.path());
  const std::string name = out.temp_path().filename().string();
  EXPECT_EQ(name.rfind(".corpus.tmp-" + std::to_string(::getpid()) + "-", 0), 0u) << name;
  ASSERT_TRUE(fs::is_directory(out.temp_path()));
  EXPECT_TRUE(fs::is_empty(out.temp_path()));
  fs::create_directory(out.temp_path() / "audio");
  std::ofstream(out.temp_path() / "audio" / "a.wav") << "RIFF";
  EXPECT_FALSE(fs::exists(path));
  out.Commit();
  EXPECT_TRUE(out.committed());
  EXPECT_EQ(testing::FileContents(path / "audio" / "a.wav"), "RIFF");
  EXPECT_FALSE(fs::exists(out.temp_path()));
}

TEST(AtomicOutputFolder, UncommittedFolderIsRemovedWithEverythingInIt) {
  const testing::ScratchFolder dir("atomic-folder-uncommitted");
  fs::path temp;
  {
    AtomicOutputFolder out(dir / "corpus");
    temp = out.temp_path();
    fs::create_directories(temp / "markers" / "deep");
    std::ofstream(temp / "markers" / "deep" / "half.c3d") << "half";
  }  // no Commit: as if the build had thrown
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_FALSE(fs::exists(dir / "corpus"));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(AtomicOutputFolder, AnExistingFolderIsNeverOverwritten) {
  const testing::ScratchFolder dir("atomic-folder-existing");
  fs::create_directory(dir / "corpus");
  std::ofstream(dir / "corpus" / "keep.txt") << "old";
  EXPECT_NE(ErrorOf([&] { AtomicOutputFolder out(dir / "corpus"); }).find("already exists (not overwritten)"),
            std::string::npos);
  // One that appears while the temporary is being filled is not replaced either.
  AtomicOutputFolder late(dir / "late");
  std::ofstream(late.temp_path() / "new.txt") << "new";
  fs::create_directory(dir / "late");
  std::ofstream(dir / "late" / "keep.txt") << "theirs";
  const std::string error = ErrorOf([&] { late.Commit(); });
  EXPECT_NE(error.find((dir / "late").string()), std::string::npos) << error;
  EXPECT_NE(error.find("appeared"), std::string::npos) << error;
  EXPECT_FALSE(late.committed());
  EXPECT_EQ(testing::FileContents(dir / "late" / "keep.txt"), "theirs");
  EXPECT_EQ(testing::FileContents(dir / "corpus" / "keep.txt"), "old");
}

TEST(AtomicOutputFolder, MissingParentIsAnInputErrorNamingTheFolder) {
  const testing::ScratchFolder dir("atomic-folder-parent");
  const std::string error = ErrorOf([&] { AtomicOutputFolder out(dir / "nowhere" / "corpus"); });
  EXPECT_NE(error.find((dir / "nowhere" / "corpus").string()), std::string::npos) << error;
  EXPECT_NE(error.find("does not exist"), std::string::npos) << error;
}

TEST(AtomicOutputFolder, ATrailingSlashNamesTheSameFolder) {
  const testing::ScratchFolder dir("atomic-folder-slash");
  AtomicOutputFolder out((dir / "corpus").string() + "/");
  EXPECT_EQ(out.final_path(), dir / "corpus");
  EXPECT_EQ(out.temp_path().parent_path(), dir.path());
  out.Commit();
  EXPECT_TRUE(fs::is_directory(dir / "corpus"));
}

TEST(AtomicOutputFolder, TwoFoldersForOnePathGetDistinctTemporaries) {
  const testing::ScratchFolder dir("atomic-folder-two");
  AtomicOutputFolder a(dir / "x"), b(dir / "x");
  EXPECT_NE(a.temp_path(), b.temp_path());
  a.Commit();
  EXPECT_NE(ErrorOf([&] { b.Commit(); }), "no error");
  EXPECT_TRUE(fs::is_directory(dir / "x"));
}

}  // namespace
}  // namespace viaface::base
