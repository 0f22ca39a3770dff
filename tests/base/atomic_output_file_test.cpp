#include "viaface/base/atomic_output_file.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <string>

#include "file_contents.h"
#include "test_assets.h"
#include "viaface/base/error.h"

namespace viaface::base {
namespace {

namespace fs = std::filesystem;

using testing::FileContents;

class AtomicOutputFileTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = viaface::testing::ScratchDir("atomic"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(AtomicOutputFileTest, TemporaryIsAHiddenSiblingAndCommitRenamesIt) {
  const fs::path path = dir_ / "movie.mp4";
  AtomicOutputFile output(path);
  EXPECT_EQ(output.temp_path().parent_path(), dir_);
  const std::string name = output.temp_path().filename().string();
  EXPECT_EQ(name.rfind(".movie.mp4.tmp-" + std::to_string(::getpid()) + "-", 0), 0u) << name;
  std::ofstream(output.temp_path()) << "new";
  EXPECT_FALSE(fs::exists(path));
  output.Commit();
  EXPECT_TRUE(output.committed());
  EXPECT_EQ(FileContents(path), "new");
  EXPECT_FALSE(fs::exists(output.temp_path()));
}

// What a SIGKILLed run of this host left beside an output goes when the next run writes it; a
// live process's temporaries, another host's (a shared folder) and other names' stay.
TEST_F(AtomicOutputFileTest, StaleTemporariesOfDeadProcessesOfThisHostAreRemoved) {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  ASSERT_GT(child, 0);
  waitpid(child, nullptr, 0);  // now a pid that no process has
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  const std::string dead = std::to_string(child) + "-" + host + "-0";
  const std::string live = std::to_string(::getppid()) + "-" + host + "-0";
  std::ofstream(dir_ / (".movie.mp4.tmp-" + dead)) << "half";
  fs::create_directory(dir_ / (".movie.mp4.tmp-" + std::to_string(child) + "-" + host + "-7"));
  std::ofstream(dir_ / (".movie.mp4.tmp-" + live)) << "running";
  std::ofstream(dir_ / (".movie.mp4.tmp-" + std::to_string(child) + "-elsewhere-0")) << "other host";
  std::ofstream(dir_ / (".other.mp4.tmp-" + dead)) << "other name";
  { AtomicOutputFile output(dir_ / "movie.mp4"); }
  EXPECT_FALSE(fs::exists(dir_ / (".movie.mp4.tmp-" + dead)));
  EXPECT_FALSE(fs::exists(dir_ / (".movie.mp4.tmp-" + std::to_string(child) + "-" + host + "-7")));
  EXPECT_TRUE(fs::exists(dir_ / (".movie.mp4.tmp-" + live)));
  EXPECT_TRUE(fs::exists(dir_ / (".movie.mp4.tmp-" + std::to_string(child) + "-elsewhere-0")));
  EXPECT_TRUE(fs::exists(dir_ / (".other.mp4.tmp-" + dead)));
}

TEST_F(AtomicOutputFileTest, UncommittedOutputIsRemovedAndTheOldFileKept) {
  const fs::path path = dir_ / "take.csv";
  std::ofstream(path) << "old";
  fs::path temp;
  {
    AtomicOutputFile output(path);
    temp = output.temp_path();
    std::ofstream(temp) << "half-writ";
  }  // no Commit: as if the writer had thrown
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_EQ(FileContents(path), "old");
}

TEST_F(AtomicOutputFileTest, CommitReplacesAnExistingFile) {
  const fs::path path = dir_ / "take.csv";
  std::ofstream(path) << "old";
  AtomicOutputFile output(path);
  std::ofstream(output.temp_path()) << "new";
  output.Commit();
  EXPECT_EQ(FileContents(path), "new");
}

TEST_F(AtomicOutputFileTest, TwoOutputsToOnePathGetDistinctTemporaries) {
  AtomicOutputFile a(dir_ / "x.wav"), b(dir_ / "x.wav");
  EXPECT_NE(a.temp_path(), b.temp_path());
}

TEST_F(AtomicOutputFileTest, MissingFolderOrUnwrittenTemporaryIsAnInputError) {
  try {
    AtomicOutputFile output(dir_ / "nowhere" / "x.csv");
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("x.csv"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("does not exist"), std::string::npos) << error.what();
  }
  AtomicOutputFile output(dir_ / "y.csv");
  EXPECT_THROW(output.Commit(), InputError);
  EXPECT_FALSE(fs::exists(dir_ / "y.csv"));
}

}  // namespace
}  // namespace viaface::base
