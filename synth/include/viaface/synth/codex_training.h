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
#include "viaface/face/face_model.h"

namespace viaface::synth {

/// Bumped whenever the codex built from the same corpus and options changes (cache key).
inline constexpr const char* kCodexBuilderVersion = "1";

/// The extraction bound of the default codexes (worst-marker RMS through the output map, mm):
/// the bound the codex core recommends; kept here once, for EnsureDefaultCodex and bench codex.
inline constexpr double kDefaultCodexErrorBoundMm = 0.5;

struct CodexTrainingOptions {
  codex::ChannelBasis basis = codex::ChannelBasis::kFaceCoefficients;
  const face::FaceModel* model = nullptr;   // required for the coefficient basis; optional for markers
  codex::CodexBuildOptions build;
  std::vector<std::string> exclude;   // utterance ids left out (held-out evaluation)
  double head_motion_s = 30.0;        // natural head motion kept for synthesis (from the longest utterances)
};

/// The options of the default codexes: coefficient basis of `model`, kDefaultCodexErrorBoundMm,
/// no time refinement, 2 threads, 30 s of head motion.
CodexTrainingOptions DefaultCodexTrainingOptions(const face::FaceModel& model);

/// The options as the free text kept in CodexProvenance::build_options (and in the default
/// codex's cache key): basis, bound, refinement, smallest interval, head motion, excluded ids.
/// Thread count and progress are left out: they do not change the codex.
std::string DescribeCodexTrainingOptions(const CodexTrainingOptions& options);

/// The training utterance of corpus utterance `index`: channels as ChannelsFromTrack makes
/// them (head motion removed, registered to the model), phones from the "phones" tier.
/// Throws InputError naming the utterance (no markers, no phone tier, …).
codex::TrainingUtterance LoadTrainingUtterance(const corpus::Corpus& corpus, int index,
                                               const CodexTrainingOptions& options);

/// Builds the codex of a whole corpus (utterances with markers and a phone tier; others are
/// skipped with a note). Provenance from the manifest.
///
/// - Channels (basis, model, fingerprint, names, output map, marker names) come from the first
///   usable utterance; every utterance is loaded on demand, so memory stays at one utterance
///   per thread plus the via points.
/// - options.exclude: ids left out entirely (training, head motion, neutral pose); an id the
///   corpus does not have is an InputError (a typo would silently spoil a held-out evaluation).
/// - Head motion: the longest usable utterances with at least 3 head markers, longest first,
///   until options.head_motion_s is filled (0: none). Each stretch is corpus::EstimateHeadMotion
///   (Horn), carried into the face model's frame when a model is given (the registration of
///   animate: Horn from the recording's reference head markers onto the model's), and expressed
///   relative to its own mean pose, smoothed by a Gaussian of σ = 50 ms (the markers' noise
///   would otherwise be a jitter of about 0.2 degrees from frame to frame); stretches are
///   cross-faded over 0.5 s where they meet, and the whole is centred once more on its mean pose.
///   The mean pose: the translation is the arithmetic mean; the rotation is the quaternion
///   average of Markley, Cheng, Crassidis & Oshman (2007), "Averaging quaternions", J. Guidance,
///   Control, and Dynamics 30(4):1193–1197: the unit eigenvector of the largest eigenvalue of
///   Σ q qᵀ (sign-free, so q and −q agree).
///   Each frame's pose relative to the mean M is M⁻¹ ∘ P (the pose seen from the mean head
///   frame), so the relative translations average to exactly zero.
/// - Provenance: kind, generator, version, seed, speaker and language from the manifest;
///   source "<corpus folder name>: <manifest source>"; builder "viaface codex build " +
///   kCodexBuilderVersion; build_options DescribeCodexTrainingOptions.
/// Throws InputError when no utterance is usable, for an unknown excluded id, and from loading.
codex::Codex BuildCodexFromCorpus(const corpus::Corpus& corpus, const CodexTrainingOptions& options,
                                  codex::CodexBuildSummary* summary = nullptr);

struct DefaultCodex {
  std::filesystem::path path;     // cache file, e.g. …/codex/default-en-<key>.codex
  bool generated = false;         // this call built the codex
  bool corpus_generated = false;  // this call made the default corpus it was built from
};
/// Where codexes are cached: base::CacheDir("codex").
std::filesystem::path CodexCacheDir();

/// The default codex of a language ("en" | "ja"; UsageError otherwise) for this model: built
/// from EnsureDefaultCorpus on first use (DefaultCodexTrainingOptions), cached in
/// CodexCacheDir() as default-<language>-<key>.codex, key = the first 16 hex digits of SHA-256
/// over the corpus root's name (itself a hash of scripts, model and simulator), the language,
/// kCodexBuilderVersion, codex::kCodexFileVersion, FaceModelFingerprint(model) and the options
/// text. Made by base::EnsureCachedArtefact (temporary file + rename, under a lock: two processes
/// on a cold cache build it once, the second waiting for the first).
/// progress (may be empty) is called with stage "corpus" (0 / 1, 1 / 1), "codex" (utterances) and
/// kWaitingStage while another process makes the corpus or the codex.
DefaultCodex EnsureDefaultCodex(const face::FaceModel& model, const std::string& language,
                                const std::function<void(const std::string& stage, int done, int total)>& progress = {});

}  // namespace viaface::synth
