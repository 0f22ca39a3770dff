// Heavy test fixtures (simulated corpora, codexes, trained models) made once per ctest run, not
// once per test: ctest runs every test in its own process, so a SetUpTestSuite would run for each.
//
// Under ctest, `PREFIX.fixtures` (the MakeFixtures.* tests of a test executable, a FIXTURES_SETUP
// test; tests/CMakeLists.txt) makes them into $VIAFACE_TEST_FIXTURES after `fixtures.clear` has
// emptied it, and the suites that read them start after it. A test executable run by hand makes
// what is missing itself, through the same call. Header-only; needs the base library.
#pragma once

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>

#include "scratch_folder.h"
#include "viaface/base/cached_artefact.h"

namespace viaface::testing {

/// $VIAFACE_TEST_FIXTURES, else the build tree's test-fixtures folder (the same one).
inline std::filesystem::path FixturesDir() {
  const char* dir = std::getenv("VIAFACE_TEST_FIXTURES");
  return dir != nullptr && *dir != '\0' ? std::filesystem::path(dir) : std::filesystem::path(VIAFACE_TEST_FIXTURES_DIR);
}

/// "size mtime_ns" of a file: changes whenever the file is rebuilt (empty when it is missing).
inline std::string FileStamp(const std::filesystem::path& path) {
  struct stat s {};
  if (::stat(path.c_str(), &s) != 0) return {};
  return std::to_string(s.st_size) + " " + std::to_string(s.st_mtim.tv_sec) + "." + std::to_string(s.st_mtim.tv_nsec);
}

/// The folder of fixture `name`, filled by `make(folder)` (given an empty folder) unless it is
/// there already: FixturesDir()/NAME-KEY, KEY the base::KeyDigest of `recipe` (what the fixture
/// is made from, as text) and of this test executable's stamp (the code that makes it,
/// so that a rebuilt executable never reads a fixture its old code made). Made under
/// base::EnsureCachedArtefact's lock: tests started together make it once and all see it whole.
/// Tests only read a fixture (others read it at the same time); their outputs go to a ScratchFolder.
inline std::filesystem::path EnsureFixture(const std::string& name, const std::string& recipe,
                                           const std::function<void(const std::filesystem::path& folder)>& make) {
  const std::string key = base::KeyDigest(recipe + "\n" + FileStamp("/proc/self/exe"));
  base::CachedArtefactOptions options;
  options.shape = base::ArtefactShape::kFolder;
  return base::EnsureCachedArtefact(FixturesDir() / (name + "-" + key), make, options).path;
}

/// A fixture's folder, which tests read (never write: others read it at the same time), and a
/// scratch folder of this process, removed with the object, for what a test writes.
class FixtureWithScratch {
 public:
  FixtureWithScratch(std::filesystem::path fixture, const std::string& scratch_name)
      : fixture_(std::move(fixture)), scratch_(scratch_name) {}

  const std::filesystem::path& FixtureDir() const { return fixture_; }
  const std::filesystem::path& Dir() const { return scratch_.path(); }

 private:
  std::filesystem::path fixture_;
  ScratchFolder scratch_;
};

}  // namespace viaface::testing
