// End-to-end: the defaults `say` makes on first use (the default corpus, codex and acoustic
// model, cached): two processes on an empty cache make them once between them; and the test
// cache made ready before the suites that use the defaults.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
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

// Two `viaface say` started together on an empty cache (a fresh VIAFACE_CACHE): both make a
// movie; the default corpus is made once, by one of them, while the other says it waits; the
// cache then holds one corpus and no temporary.
TEST(FirstUseCliTest, TwoSayProcessesOnAnEmptyCacheBothSucceedAndMakeTheCorpusOnce) {
  const viaface::testing::ScratchFolder dir("first-use");
  const fs::path cache = dir / "cache";
  std::string script = "export VIAFACE_CACHE=";
  script += Quote(cache) + "\n";
  for (const char* run : {"1", "2"}) {
    const fs::path base = dir / (std::string("run") + run);
    std::string line = "(";
    line += std::string(VIAFACE_BINARY) + " say 'The birch canoe slid on the smooth planks.' --size 160x120 -o " +
            Quote(base.string() + ".mp4") + " > " + Quote(base.string() + ".out") + " 2> " +
            Quote(base.string() + ".err") + "; echo $? > " + Quote(base.string() + ".rc") + ") &\n";
    script += line;
  }
  script += "wait\n";
  std::ofstream(dir / "two.sh") << script;
  ASSERT_EQ(std::system(("sh " + Quote(dir / "two.sh")).c_str()), 0);

  std::vector<std::string> errors;
  for (const char* run : {"1", "2"}) {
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
  // The one that did not make the corpus waited for it.
  const std::string& other = Says(errors[0], "made the default corpus") ? errors[1] : errors[0];
  EXPECT_TRUE(Says(other, "viaface: waiting for another viaface process to make the default corpus")) << other;

  std::vector<std::string> corpora;
  for (const auto& entry : fs::directory_iterator(cache / "corpus"))
    if (entry.path().filename().string()[0] != '.') corpora.push_back(entry.path().filename().string());
  EXPECT_EQ(corpora.size(), 1u);
  for (const auto& entry : fs::recursive_directory_iterator(cache))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
}

}  // namespace
