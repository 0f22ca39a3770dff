// The inputs of a CLI suite (a simulated corpus, a codex, posed markers), made once per ctest run
// by running viaface: a test fixture (test_fixture.h) the suite's tests read, beside a scratch
// folder of their own for what they write.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "run_viaface.h"
#include "scratch_folder.h"
#include "suite_fixture.h"
#include "test_fixture.h"

namespace viaface::testing {

/// `viaface --quiet ARGS` for a fixture: throws (so that no half-made fixture is kept) unless it
/// exits 0; returns what it printed.
inline std::string RunViafaceOrThrow(const std::string& args) {
  const RunResult run = RunViaface(args);
  if (run.exit_code != 0) throw std::runtime_error("viaface " + args + ": exit " + std::to_string(run.exit_code) + "\n" + run.output);
  return run.output;
}

/// The fixture `name`, filled by `make(folder)` when missing (keyed also by the viaface binary's
/// stamp, as it is viaface that makes it), and this process's scratch folder.
class CliFixture {
 public:
  CliFixture(const std::string& name, const std::function<void(const std::filesystem::path& folder)>& make)
      : fixture_(EnsureFixture(name, "viaface " + FileStamp(VIAFACE_BINARY), make)), scratch_(name) {}

  /// The fixture's folder: read it, never write into it (other tests read it meanwhile).
  const std::filesystem::path& FixtureDir() const { return fixture_; }
  /// This process's scratch folder (removed with the object), for what a test writes.
  const std::filesystem::path& Dir() const { return scratch_.path(); }

 private:
  std::filesystem::path fixture_;
  ScratchFolder scratch_;
};

/// A suite over the CliFixture that kMake makes.
template <std::unique_ptr<CliFixture> (*kMake)()>
using CliSuite = SuiteWithFixture<CliFixture, kMake>;

}  // namespace viaface::testing
