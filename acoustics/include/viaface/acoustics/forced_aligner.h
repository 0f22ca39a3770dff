// Forced alignment of speech to a known text with PocketSphinx (CMU en-us acoustic model and
// dictionary): word and phone labels for utterances that have audio and text but no labels.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "viaface/corpus/audio.h"
#include "viaface/corpus/labels.h"

namespace viaface::acoustics {

struct AlignmentOptions {
  std::string acoustic_model_dir = "/usr/share/pocketsphinx/model/en-us/en-us";
  std::string dictionary_path = "/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict";
  /// Extra or overriding pronunciations: lower-case word → ARPAbet phones ("ah l ow"), for
  /// words the CMU dictionary lacks (there is no letter-to-sound fallback: see Align).
  std::map<std::string, std::string> extra_pronunciations;
  /// Optional pause between words (and at both ends): the grammar lets silence in there.
  bool optional_pauses = true;
  /// Search beams (PocketSphinx log-probability ratios); wide because the grammar is tiny.
  double beam = 1e-60, word_beam = 1e-50;
  /// Written to PocketSphinx's log; empty: /dev/null (PocketSphinx is very chatty).
  std::string log_path;
};

struct Alignment {
  corpus::LabelTier phones;  // name "phones": ARPAbet lower case without stress ("ah"), pauses "pau"
  corpus::LabelTier words;   // name "words": the text's words, lower case; pauses "pau"
  double score = 0;          // PocketSphinx path score, log base e, per 10 ms frame (higher: better)
  double frame_shift_s = 0.01;
};

/// The alignment as an utterance's labels: domain [0, end of the phone tier], tiers "phones"
/// then "words" — what WriteLabels stores beside the audio (e.g. `viaface corpus align`).
corpus::Labels AlignmentLabels(const Alignment& alignment);

/// Holds one loaded PocketSphinx decoder (loading takes about a second: share one per program).
/// Not thread-safe; one Align at a time.
class ForcedAligner {
 public:
  /// Throws InputError naming the model folder or dictionary when they cannot be loaded.
  explicit ForcedAligner(const AlignmentOptions& options = {});
  ~ForcedAligner();
  ForcedAligner(const ForcedAligner&) = delete;
  ForcedAligner& operator=(const ForcedAligner&) = delete;

  /// Aligns `text` to `audio` (any rate: resampled to the model's 16 kHz with
  /// corpus::ResampleAudio). Case is ignored; apostrophes inside words are kept ("it's"); every
  /// other character that is not a letter or digit, hyphens included, separates words.
  /// The model is wideband: narrowband audio (8 kHz) aligns, but less accurately.
  /// Label times are in seconds from the start of `audio`; the phone tier covers the whole
  /// audio contiguously (leading, trailing and inter-word silence as "pau").
  /// Throws InputError when a word is in neither the dictionary nor extra_pronunciations
  /// (naming every such word), when the text has no words, or when the search finds no path
  /// through the grammar (audio too short for the text, or not that text). The errors name the
  /// text as the place and no file: the caller knows the audio file and adds it.
  Alignment Align(const corpus::Audio& audio, const std::string& text);

  /// Dictionary pronunciations of `word` in the aligner's phone names (lower case ARPAbet),
  /// first the main one then alternatives; empty when the word is unknown.
  std::vector<std::vector<std::string>> Pronunciations(const std::string& word) const;

  /// Words of `text` as Align would see them (lower case, punctuation stripped).
  static std::vector<std::string> Words(const std::string& text);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace viaface::acoustics
