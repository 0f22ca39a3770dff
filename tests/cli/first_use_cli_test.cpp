// End-to-end: the defaults `say` makes on first use (the default corpus, codex and acoustic
// model, cached): two processes on an empty cache make them once between them; and the test
// cache made ready before the suites that use the defaults.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "cli_fixture.h"
#include "file_contents.h"
#include "run_viaface.h"
#include "scratch_folder.h"
#include "viaface/face/face_catalog.h"
#include "viaface/face/face_model.h"
#include "viaface/synth/face_acoustics.h"

namespace fs = std::filesystem;

namespace {

using viaface::testing::Quote;
using viaface::testing::RunViafaceOrThrow;

using viaface::testing::FileContents;

bool Says(const std::string& output, const std::string& what) { return output.find(what) != std::string::npos; }

// The default English corpus and codex, and the default English acoustic model of the built-in
// face, in the test cache ($VIAFACE_CACHE, kept between runs: its artefacts are keyed by what they
// are made from), before the suites that use them (SayDefaultCodexCliTest, AnimateAudioCliTest)
// start, so that none of them waits on a cold cache within its own timeout.
TEST(MakeFixtures, TheDefaultCorpusCodexAndAcousticModelAreInTheTestCache) {
  const std::string codex = RunViafaceOrThrow("codex default --lang en");
  EXPECT_TRUE(fs::is_regular_file(codex.substr(0, codex.find('\n')))) << codex;
  const viaface::face::FaceModel builtin =
      viaface::face::FaceModel::Load(viaface::face::ResolveFaceModel("builtin", {}));
  EXPECT_TRUE(fs::is_regular_file(viaface::synth::EnsureDefaultAcousticModel(builtin, "en").path));
}

// Three `viaface say --audio face` started together on an empty cache (a fresh VIAFACE_CACHE):
// each makes a movie; the default corpus, codex and acoustic model are each made once, by one of
// them, while the others say they wait; the cache then holds one of each and no temporary.
TEST(FirstUseCliTest, ThreeSayProcessesOnAnEmptyCacheAllSucceedAndMakeEachDefaultOnce) {
  const viaface::testing::ScratchFolder dir("first-use");
  const fs::path cache = dir / "cache";
  std::string script = "export VIAFACE_CACHE=";
  script += Quote(cache) + "\n";
  for (const char* run : {"1", "2", "3"}) {
    const fs::path base = dir / (std::string("run") + run);
    std::string line = "(";
    line += std::string(VIAFACE_BINARY) + " say 'The birch canoe slid on the smooth planks.' --audio face --size 160x120 -o " +
            Quote(base.string() + ".mp4") + " > " + Quote(base.string() + ".out") + " 2> " +
            Quote(base.string() + ".err") + "; echo $? > " + Quote(base.string() + ".rc") + ") &\n";
    script += line;
  }
  script += "wait\n";
  std::ofstream(dir / "two.sh") << script;
  ASSERT_EQ(std::system(("sh " + Quote(dir / "two.sh")).c_str()), 0);

  std::vector<std::string> errors;
  for (const char* run : {"1", "2", "3"}) {
    const fs::path base = dir / (std::string("run") + run);
    errors.push_back(FileContents(base.string() + ".err"));
    EXPECT_EQ(FileContents(base.string() + ".rc"), "0\n") << "run " << run << ":\n" << errors.back();
    EXPECT_TRUE(fs::is_regular_file(base.string() + ".mp4")) << "run " << run;
    std::printf("run %s:\n%s", run, errors.back().c_str());
  }
  const auto count = [&](const std::string& what) {
    return std::count_if(errors.begin(), errors.end(), [&](const std::string& e) { return Says(e, what); });
  };
  EXPECT_EQ(count("viaface: made the default corpus (first use, "), 1);
  EXPECT_EQ(count("viaface: made the default en codex (first use, "), 1);
  EXPECT_EQ(count("viaface: made the default en acoustic model (first use, "), 1);
  // The ones that did not make the corpus waited for it.
  EXPECT_EQ(count("viaface: waiting for another viaface process to make the default corpus"), 2);

  // Each artefact once in the cache: one corpus (it holds the English and Japanese ones), one
  // codex, one acoustic model, and one model of each face used (the said face and the built-in
  // one the corpus is simulated with) — an artefact is NAME-KEY, so a second build of the same
  // thing would be a second NAME.
  for (const auto& kind : fs::directory_iterator(cache)) {
    std::map<std::string, int> made;
    for (const auto& entry : fs::directory_iterator(kind.path())) {
      const std::string file = entry.path().filename().string();
      if (file[0] == '.' || entry.path().extension() == ".lock") continue;
      ++made[file.substr(0, file.rfind('-'))];
    }
    if (kind.path().filename() != "faces") {
      EXPECT_EQ(made.size(), 1u) << kind.path() << ": " << ::testing::PrintToString(made);
    }
    for (const auto& [name, n] : made) EXPECT_EQ(n, 1) << kind.path() / name << " was made " << n << " times";
  }
  for (const auto& entry : fs::recursive_directory_iterator(cache))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
}

}  // namespace
