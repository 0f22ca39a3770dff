#include "viaface/base/cached_artefact.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "file_contents.h"
#include "scoped_env.h"
#include "scratch_folder.h"
#include "viaface/base/error.h"

namespace viaface::base {
namespace {

namespace fs = std::filesystem;

// Names in a folder, hidden ones included.
std::vector<std::string> Listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Waits (up to 20 s) until `path` exists: how a builder holds the lock until the other party is
// known to be waiting for it, so that "one builds, the other waits" is certain, not a race.
bool AwaitFile(const fs::path& path) {
  for (int i = 0; i < 2000 && !fs::exists(path); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return fs::exists(path);
}

// A build that counts its calls (one line each in `log`) and holds the lock until `go` exists.
struct CountingBuild {
  fs::path log, go;
  void operator()(const fs::path& temp) const {
    std::ofstream(log, std::ios::app) << "built\n";
    AwaitFile(go);
    std::ofstream(temp) << "artefact";
  }
};

int LineCount(const fs::path& path) {
  const std::string text = testing::FileContents(path);
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

TEST(CachedArtefact, AFileIsBuiltOnceThenFound) {
  const testing::ScratchFolder dir("cached-file");
  const fs::path path = dir / "codex" / "default-en.codex";  // the folder does not exist yet
  int builds = 0;
  const auto build = [&](const fs::path& temp) {
    ++builds;
    EXPECT_EQ(temp.parent_path(), path.parent_path());
    EXPECT_FALSE(fs::exists(temp));
    std::ofstream(temp) << "codex bytes";
  };
  const CachedArtefact first = EnsureCachedArtefact(path, build);
  EXPECT_TRUE(first.built);
  EXPECT_FALSE(first.waited);
  EXPECT_EQ(first.path, path);
  EXPECT_EQ(testing::FileContents(path), "codex bytes");
  const CachedArtefact again = EnsureCachedArtefact(path, build);
  EXPECT_FALSE(again.built);
  EXPECT_FALSE(again.waited);
  EXPECT_EQ(builds, 1);
  // Only the artefact and its lock file are left beside it.
  EXPECT_EQ(Listing(path.parent_path()), (std::vector<std::string>{".default-en.codex.lock", "default-en.codex"}));
}

TEST(CachedArtefact, AFolderIsFilledUnderATemporaryNameThenRenamed) {
  const testing::ScratchFolder dir("cached-folder");
  const fs::path path = dir / "default-0123";
  CachedArtefactOptions options;
  options.shape = ArtefactShape::kFolder;
  const CachedArtefact made = EnsureCachedArtefact(
      path,
      [&](const fs::path& temp) {
        ASSERT_TRUE(fs::is_directory(temp));
        EXPECT_TRUE(fs::is_empty(temp));
        EXPECT_NE(temp, path);
        fs::create_directory(temp / "en");
        std::ofstream(temp / "en" / "corpus.json") << "{}";
        EXPECT_FALSE(fs::exists(path));
      },
      options);
  EXPECT_TRUE(made.built);
  EXPECT_EQ(testing::FileContents(path / "en" / "corpus.json"), "{}");
  EXPECT_EQ(Listing(dir.path()), (std::vector<std::string>{".default-0123.lock", "default-0123"}));
}

TEST(CachedArtefact, ABuildThatThrowsLeavesNothingAndTheNextCallBuildsAfresh) {
  const testing::ScratchFolder dir("cached-throws");
  for (const ArtefactShape shape : {ArtefactShape::kFile, ArtefactShape::kFolder}) {
    const fs::path path = dir / (shape == ArtefactShape::kFile ? "model.acm" : "corpus");
    CachedArtefactOptions options;
    options.shape = shape;
    EXPECT_THROW(EnsureCachedArtefact(
                     path,
                     [](const fs::path& temp) {
                       if (fs::is_directory(temp)) std::ofstream(temp / "half") << "half";
                       else std::ofstream(temp) << "half";
                       throw std::runtime_error("out of disk");
                     },
                     options),
                 std::runtime_error);
    EXPECT_FALSE(fs::exists(path));
    const CachedArtefact made = EnsureCachedArtefact(
        path,
        [](const fs::path& temp) {
          if (fs::is_directory(temp)) std::ofstream(temp / "whole") << "whole";
          else std::ofstream(temp) << "whole";
        },
        options);
    EXPECT_TRUE(made.built);
  }
  // No temporary of the failed builds is left: the artefacts and their locks only.
  EXPECT_EQ(Listing(dir.path()), (std::vector<std::string>{".corpus.lock", ".model.acm.lock", "corpus", "model.acm"}));
  EXPECT_EQ(testing::FileContents(dir / "model.acm"), "whole");
  EXPECT_EQ(testing::FileContents(dir / "corpus" / "whole"), "whole");
}

TEST(CachedArtefact, AFolderThatCannotBeMadeIsAnInputErrorNamingIt) {
  const testing::ScratchFolder dir("cached-no-folder");
  std::ofstream(dir / "file") << "not a folder";
  try {
    EnsureCachedArtefact(dir / "file" / "codex" / "x.codex", [](const fs::path&) { FAIL() << "built"; });
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "file" / "codex").string()), std::string::npos) << e.what();
  }
}

// Two processes on a cold cache, started together: the first to take the lock builds (and holds
// the lock until the other reports that it waits); the other waits, then finds the artefact.
TEST(CachedArtefact, TwoProcessesBuildItOnceAndBothSeeIt) {
  const testing::ScratchFolder dir("cached-processes");
  const fs::path path = dir / "cache" / "default-corpus";
  const CountingBuild build{dir / "builds.log", dir / "someone-waits"};
  std::vector<pid_t> children;
  for (int child = 0; child < 2; ++child) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int code = 10;  // 10 + 1 if built, + 2 if waited; 1: an exception; 3: the artefact missing
      try {
        CachedArtefactOptions options;
        options.shape = ArtefactShape::kFile;
        options.on_wait = [&] { std::ofstream(build.go) << "waiting\n"; };
        const CachedArtefact made = EnsureCachedArtefact(path, build, options);
        code += (made.built ? 1 : 0) + (made.waited ? 2 : 0);
        if (testing::FileContents(path) != "artefact") code = 3;
      } catch (...) {
        code = 1;
      }
      ::_exit(code);
    }
    children.push_back(pid);
  }
  std::vector<int> codes;
  for (const pid_t pid : children) {
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    codes.push_back(WEXITSTATUS(status));
  }
  std::sort(codes.begin(), codes.end());
  EXPECT_EQ(codes, (std::vector<int>{11, 12})) << "11: built without waiting; 12: waited, did not build";
  EXPECT_EQ(LineCount(build.log), 1);
  EXPECT_EQ(testing::FileContents(path), "artefact");
}

TEST(CachedArtefact, TwoThreadsBuildItOnceAndBothSeeIt) {
  const testing::ScratchFolder dir("cached-threads");
  const fs::path path = dir / "default-en.codex";
  const CountingBuild build{dir / "builds.log", dir / "someone-waits"};
  std::atomic<int> waits{0};
  CachedArtefact results[2];
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      CachedArtefactOptions options;
      options.on_wait = [&] {
        ++waits;
        std::ofstream(build.go) << "waiting\n";
      };
      results[t] = EnsureCachedArtefact(path, build, options);
    });
  }
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(LineCount(build.log), 1);
  EXPECT_EQ(waits.load(), 1);  // on_wait: once, by the one that waited
  EXPECT_NE(results[0].built, results[1].built);
  EXPECT_NE(results[0].waited, results[1].waited);
  for (const CachedArtefact& r : results) {
    EXPECT_EQ(r.path, path);
    EXPECT_EQ(r.built, !r.waited);
  }
  EXPECT_EQ(testing::FileContents(path), "artefact");
}

TEST(CacheDir, IsViafaceCacheThenXdgCacheHomeThenHome) {
  using testing::ScopedEnv;
  const ScopedEnv cache("VIAFACE_CACHE", "/c"), xdg("XDG_CACHE_HOME", "/x"), home("HOME", "/h");
  EXPECT_EQ(CacheDir("codex"), fs::path("/c/codex"));
  const ScopedEnv no_cache("VIAFACE_CACHE", nullptr);
  EXPECT_EQ(CacheDir("codex"), fs::path("/x/viaface/codex"));
  const ScopedEnv no_xdg("XDG_CACHE_HOME", nullptr);
  EXPECT_EQ(CacheDir("corpus"), fs::path("/h/.cache/viaface/corpus"));
  const ScopedEnv no_home("HOME", nullptr);
  EXPECT_THROW(CacheDir("corpus"), InputError);
}

}  // namespace
}  // namespace viaface::base
