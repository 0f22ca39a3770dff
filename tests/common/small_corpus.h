// A small simulated corpus of the built-in face, made once per ctest run (a test fixture,
// test_fixture.h): what the codex-training, say and face-acoustics suites share (each with its
// own sentences and seed). Header-only; needs the synth library (link synth with viaface_test_common).
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "suite_fixture.h"
#include "test_fixture.h"
#include "viaface/corpus/corpus_manifest.h"
#include "viaface/face/builtin_head.h"
#include "viaface/face/face_model.h"
#include "viaface/synth/corpus_simulation.h"

namespace viaface::testing {

/// The built-in face, built once per test binary (building it takes a moment).
inline const face::FaceModel& BuiltinFace() {
  static const face::FaceModel model = face::FaceModel::Build(face::MakeBuiltinHeadSource());
  return model;
}

/// Simulation options of a test corpus: the seed, and no CSV copies of the C3D markers (the
/// suites read the corpus through its manifest, so the copies would only cost time).
inline synth::SimulationOptions SmallCorpusOptions(unsigned long long seed) {
  synth::SimulationOptions options;
  options.seed = seed;
  options.write_csv = false;
  return options;
}

/// What a simulated corpus is made from, as the text of a fixture recipe (the options beyond the
/// seed are code, and so in the test executable's stamp).
inline std::string SimulationRecipe(const synth::SimulationScript& script, const synth::SimulationOptions& options) {
  std::string recipe = "simulated corpus, seed " + std::to_string(options.seed) + "\n";
  for (const auto& s : script.sentences) recipe += s.id + "\t" + s.language + "\t" + s.text + "\n";
  return recipe;
}

/// The built-in face speaking `script`: the fixture `name` (its folder holds the corpus in
/// "corpus" and whatever `also(folder)` adds beside it, made once with it), plus a scratch folder
/// of this process for what a test writes. A suite holds one (SmallCorpusSuite); a MakeFixtures
/// test makes one to have the fixture ready before the suite starts.
class SmallCorpus : public FixtureWithScratch {
 public:
  SmallCorpus(const std::string& name, const synth::SimulationScript& script, const synth::SimulationOptions& options,
              const std::function<void(const std::filesystem::path& folder)>& also = {})
      : FixtureWithScratch(EnsureFixture(name, SimulationRecipe(script, options),
                                         [&](const std::filesystem::path& folder) {
                                           synth::SimulateCorpus(BuiltinFace(), script, folder / "corpus", options);
                                           if (also) also(folder);
                                         }),
                           name) {}

  std::filesystem::path CorpusDir() const { return FixtureDir() / "corpus"; }
  corpus::Corpus Load() const { return corpus::LoadCorpus(CorpusDir()); }
};

/// A suite over the SmallCorpus that kMake makes.
template <std::unique_ptr<SmallCorpus> (*kMake)()>
using SmallCorpusSuite = SuiteWithFixture<SmallCorpus, kMake>;

}  // namespace viaface::testing
