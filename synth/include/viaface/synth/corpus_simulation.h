// The simulated recording session: speaks a script (English with flite, Japanese with the mora
// front end and espeak-ng), moves the face model's markers with the gestural model, adds speaker
// variability, rigid head motion, measurement noise and dropouts, and writes a corpus marked
// `simulated` (C3D + CSV at 60 Hz, WAV, TextGrid, manifest). Also the cached default corpus.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "viaface/base/cached_artefact.h"
#include "viaface/face/face_model.h"
#include "viaface/synth/gestural_model.h"

namespace viaface::synth {

/// Bumped whenever the simulator's output for a given seed changes (part of the cache key).
inline constexpr const char* kCorpusSimulatorVersion = "1";

struct ScriptSentence {
  std::string id;        // utterance id stem, e.g. "en_0001"
  std::string language;  // "en" | "ja"
  std::string text;
};

struct SimulationScript {
  std::vector<ScriptSentence> sentences;
};

/// A script file: UTF-8, one sentence per line; blank lines and lines starting with '#' are
/// skipped; an optional "ID<TAB>text" gives the id (otherwise "<language>_<NNNN>", 1-based).
/// Throws InputError "FILE: line N: cause" for a missing file, duplicate ids or invalid UTF-8.
SimulationScript ReadSimulationScript(const std::filesystem::path& path, const std::string& language);

struct SimulationOptions {
  unsigned long long seed = 1;
  int repetitions = 1;                   // takes per sentence (ids get "_r1", "_r2", … when > 1)
  std::vector<std::string> languages{"en", "ja"};  // sentences of other languages are skipped
  std::string speaker = "simulated";
  double rate_hz = 60.0;
  double noise_mm = 0.1;                 // Gaussian measurement noise, σ per coordinate
  double dropouts_per_minute = 4.0;      // short gaps (one face marker each), Poisson
  double dropout_min_s = 0.03, dropout_max_s = 0.2;
  double head_rotation_deg = 1.5;        // amplitude of the slow head rotation (per axis)
  double head_translation_mm = 2.0;      // amplitude of the slow head translation (per axis)
  double head_frequency_hz = 0.3;        // upper end of the head-motion frequencies
  double tempo_jitter = 0.05;            // speaking rate × U(1 − j, 1 + j) per repetition
  double target_jitter = 0.04;           // σ of per-repetition posture-weight offsets per phone
  bool write_c3d = true;
  bool write_csv = true;
  GesturalModelOptions gestures;
};

struct SimulatedUtterance {
  std::string id, language, text;
  double duration_s = 0;
  int frames = 0;
  int dropouts = 0;
  int closures_fixed = 0;
};

struct SimulationSummary {
  std::filesystem::path out_dir;
  std::vector<SimulatedUtterance> utterances;
  double total_duration_s = 0;
  int bilabial_phones = 0, closures_fixed = 0;
};

/// Writes out_dir/{markers,audio,labels}/ID.{c3d,csv,wav,TextGrid} and out_dir/corpus.json
/// (the manifest, provenance simulated / "viaface corpus simulate" / kCorpusSimulatorVersion /
/// seed). out_dir is made all or nothing (a temporary folder beside it, renamed at the end); an
/// existing out_dir that is not empty is refused (InputError), never overwritten.
/// Deterministic: the same model, script and options give byte-identical files. Throws
/// InputError for a sentence a front end cannot read (naming the sentence id).
SimulationSummary SimulateCorpus(const face::FaceModel& model, const SimulationScript& script,
                                 const std::filesystem::path& out_dir, const SimulationOptions& options = {});

struct DefaultCorpusOptions {
  /// Where corpora are cached; empty: $VIAFACE_CACHE/corpus, else $XDG_CACHE_HOME/viaface/corpus,
  /// else ~/.cache/viaface/corpus.
  std::filesystem::path cache_dir;
  /// Folder holding script_en.txt and script_ja.txt; empty: the installed data/corpus beside the
  /// binary, else the source tree's data/corpus.
  std::filesystem::path script_dir;
  SimulationOptions simulation;  // seed etc.; `languages` chooses which corpora are made
  /// Called when another process is making the same corpus and this one waits for it.
  std::function<void()> on_wait;
};

struct DefaultCorpus {
  std::filesystem::path root;  // cache_dir/<key>; key = SHA-256 of scripts, model, version, options
  std::filesystem::path en;    // root/en: a corpus (empty path if "en" not requested)
  std::filesystem::path ja;    // root/ja
  bool generated = false;      // false: found in the cache
};

/// Returns the default corpus for this model, generating it on first use (base::EnsureCachedArtefact:
/// into a temporary folder renamed into place, so a failed run leaves no half corpus, under a lock,
/// so two processes on a cold cache make it once). The English script is
/// data/corpus/script_en.txt (≥ 300 sentences), the Japanese data/corpus/script_ja.txt (≥ 50).
DefaultCorpus EnsureDefaultCorpus(const face::FaceModel& model, const DefaultCorpusOptions& options = {});

/// The stage a (stage, done, total) progress callback is given while this process waits for
/// another one that is making the same cached artefact.
inline constexpr const char* kWaitingStage = "waiting for another viaface process";

/// Cache options that report a wait for another process to `progress` (may be empty) as
/// kWaitingStage 0 / 1.
base::CachedArtefactOptions WaitReportedTo(
    const std::function<void(const std::string& stage, int done, int total)>& progress);

/// EnsureDefaultCorpus (default options) reporting to a progress callback (may be empty): stage
/// "corpus" 0 / 1 before and 1 / 1 after, kWaitingStage while another process makes it.
DefaultCorpus EnsureDefaultCorpusWithProgress(
    const face::FaceModel& model, const std::function<void(const std::string& stage, int done, int total)>& progress);

/// The folder of the project's corpus scripts (see DefaultCorpusOptions::script_dir).
std::filesystem::path DefaultScriptDir();

}  // namespace viaface::synth
