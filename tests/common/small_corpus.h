// A small simulated corpus of the built-in face, made once per test suite: the fixture the
// codex-training, say and face-acoustics suites share (each with its own sentences and seed).
// Header-only; needs the synth library (link synth with viaface_test_common).
#pragma once

#include <filesystem>
#include <string>

#include "scratch_folder.h"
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

/// The built-in face speaking `script` into ScratchDir(name)/corpus; the scratch folder is
/// removed with the object. A suite holds one from SetUpTestSuite to TearDownTestSuite.
class SmallCorpus {
 public:
  SmallCorpus(const std::string& name, const synth::SimulationScript& script, const synth::SimulationOptions& options)
      : dir_(name) {
    synth::SimulateCorpus(BuiltinFace(), script, CorpusDir(), options);
  }

  /// The scratch folder (the corpus is its "corpus" subfolder; suites may put more beside it).
  const std::filesystem::path& Dir() const { return dir_.path(); }
  std::filesystem::path CorpusDir() const { return dir_ / "corpus"; }
  corpus::Corpus Load() const { return corpus::LoadCorpus(CorpusDir()); }

 private:
  ScratchFolder dir_;
};

}  // namespace viaface::testing
