// One PocketSphinx aligner per test process (loading the model and dictionary is slow), and a
// skip when the Debian model package is absent.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "viaface/acoustics/forced_aligner.h"

namespace viaface::acoustics::testing {

inline bool ModelInstalled() {
  const AlignmentOptions defaults;
  return std::filesystem::is_regular_file(std::filesystem::path(defaults.acoustic_model_dir) / "mdef") &&
         std::filesystem::is_regular_file(defaults.dictionary_path);
}

/// The default options with extra pronunciations (assigned: GCC 12 warns on a designated
/// initializer that leaves members out, -Wmissing-field-initializers).
inline AlignmentOptions WithPronunciations(std::map<std::string, std::string> extra) {
  AlignmentOptions options;
  options.extra_pronunciations = std::move(extra);
  return options;
}

inline ForcedAligner& SharedAligner() {
  static ForcedAligner aligner{WithPronunciations({{"zorblat", "z ao r b l ae t"}})};
  return aligner;
}

}  // namespace viaface::acoustics::testing

/// Skips the current test when pocketsphinx-en-us is not installed.
#define VIAFACE_REQUIRE_POCKETSPHINX_MODEL()                                                  \
  if (!::viaface::acoustics::testing::ModelInstalled())                                        \
  GTEST_SKIP() << "the PocketSphinx en-us model is not installed (Debian package pocketsphinx-en-us)"
