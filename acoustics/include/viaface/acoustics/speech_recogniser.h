// Free speech recognition with PocketSphinx (the en-us acoustic model, its trigram language model
// and the CMU dictionary): the intelligibility proxy of synthesised speech, and word accuracy.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "viaface/corpus/audio.h"

namespace viaface::acoustics {

struct RecogniserOptions {
  std::string acoustic_model_dir = "/usr/share/pocketsphinx/model/en-us/en-us";
  std::string language_model_path = "/usr/share/pocketsphinx/model/en-us/en-us.lm.bin";
  std::string dictionary_path = "/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict";
  std::string log_path;  // PocketSphinx's own log; empty: discarded
};

/// One decoder, reused across utterances (loading the model takes about a second). Not
/// thread-safe: one per thread.
class SpeechRecogniser {
 public:
  /// Throws InputError naming the folder or file when the model, language model or dictionary
  /// is missing or PocketSphinx rejects them.
  explicit SpeechRecogniser(const RecogniserOptions& options = {});
  ~SpeechRecogniser();
  SpeechRecogniser(const SpeechRecogniser&) = delete;
  SpeechRecogniser& operator=(const SpeechRecogniser&) = delete;

  /// The recognised words, lower case, fillers and silences left out (audio at any rate;
  /// resampled to the model's 16 kHz). Throws InputError(name, …) when decoding fails.
  std::vector<std::string> Recognise(const corpus::Audio& audio, const std::string& name = "audio");

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Words of a text for scoring: lower case, split at white space, punctuation removed (an
/// apostrophe inside a word is kept: "don't"), empty tokens dropped.
std::vector<std::string> NormaliseWords(const std::string& text);

/// Word accuracy 1 − (S + D + I) / N (N = reference words), S, D, I from the Levenshtein
/// alignment over words (unit costs). Can be negative (many insertions). With N = 0 it is
/// 1 − I (1 for an empty hypothesis) rather than NaN.
struct WordErrors {
  int substitutions = 0, deletions = 0, insertions = 0, reference_words = 0;
  double accuracy() const {
    const int e = substitutions + deletions + insertions;
    return reference_words > 0 ? 1.0 - static_cast<double>(e) / reference_words : 1.0 - e;
  }
};
WordErrors AlignWords(const std::vector<std::string>& reference, const std::vector<std::string>& hypothesis);
double WordAccuracy(const std::string& reference, const std::string& hypothesis);

}  // namespace viaface::acoustics
