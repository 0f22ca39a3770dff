// The inputs of a CLI suite (a simulated corpus, a codex, posed markers), made once per ctest run
// by running viaface: a test fixture (test_fixture.h) the suite's tests read, beside a scratch
// folder of their own for what they write.
#pragma once

#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "run_viaface.h"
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
class CliFixture : public FixtureWithScratch {
 public:
  CliFixture(const std::string& name, const std::function<void(const std::filesystem::path& folder)>& make)
      : FixtureWithScratch(EnsureFixture(name, "viaface " + FileStamp(VIAFACE_BINARY), make), name) {}
};

/// The script of the corpus and codex CLI suites' corpora.
inline constexpr const char* kThreeEnglishSentences =
    "The birch canoe slid on the smooth planks.\n"
    "Please bring me my blue umbrella.\n"
    "A big map of the world hung by the window.\n";

/// In fixture `folder`: `sentences` (one a line) as FOLDER/script_en.txt and the corpus
/// `viaface corpus simulate` makes of them with `seed` as FOLDER/sim-en.
inline void SimulateEnglishScript(const std::filesystem::path& folder, const std::string& sentences, int seed) {
  std::ofstream(folder / "script_en.txt") << sentences;
  RunViafaceOrThrow("corpus simulate --face builtin --script " + Quote(folder / "script_en.txt") + " --out " +
                    Quote(folder / "sim-en") + " --seed " + std::to_string(seed));
}

/// A suite over the CliFixture that kMake makes.
template <std::unique_ptr<CliFixture> (*kMake)()>
using CliSuite = SuiteWithFixture<CliFixture, kMake>;

}  // namespace viaface::testing
