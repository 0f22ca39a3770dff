// From a corpus on disk to a codex: each utterance's markers through the face model (or as
// markers), its phone labels, a stretch of its head motion; and the cached default codexes
// built from the default corpora.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "viaface/codex/codex.h"
#include "viaface/codex/codex_building.h"
#include "viaface/corpus/corpus_manifest.h"
#include "viaface/synth/face_model.h"

namespace viaface::synth {

/// Bumped whenever the codex built from the same corpus and options changes (cache key).
inline constexpr const char* kCodexBuilderVersion = "1";

struct CodexTrainingOptions {
  codex::ChannelBasis basis = codex::ChannelBasis::kFaceCoefficients;
  const FaceModel* model = nullptr;   // required for the coefficient basis; optional for markers
  codex::CodexBuildOptions build;
  std::vector<std::string> exclude;   // utterance ids left out (held-out evaluation)
  double head_motion_s = 30.0;        // natural head motion kept for synthesis (from the longest utterances)
};

/// The training utterance of corpus utterance `index`: channels as ChannelsFromTrack makes
/// them (head motion removed, registered to the model), phones from the "phones" tier.
/// Throws InputError naming the utterance (no markers, no phone tier, …).
codex::TrainingUtterance LoadTrainingUtterance(const corpus::Corpus& corpus, int index,
                                               const CodexTrainingOptions& options);

/// Builds the codex of a whole corpus (utterances with markers and a phone tier; others are
/// skipped with a note). Provenance from the manifest.
codex::Codex BuildCodexFromCorpus(const corpus::Corpus& corpus, const CodexTrainingOptions& options,
                                  codex::CodexBuildSummary* summary = nullptr);

struct DefaultCodex {
  std::filesystem::path path;  // cache file, e.g. …/codex/default-en-<key>.codex
  bool generated = false;
};
/// The default codex of a language ("en" | "ja") for this model: built from EnsureDefaultCorpus
/// on first use (coefficient basis, default options), cached beside the corpora (key: the corpus
/// key, kCodexBuilderVersion and the options), written atomically. progress may be empty.
DefaultCodex EnsureDefaultCodex(const FaceModel& model, const std::string& language,
                                const std::function<void(const std::string& stage, int done, int total)>& progress = {});

}  // namespace viaface::synth
