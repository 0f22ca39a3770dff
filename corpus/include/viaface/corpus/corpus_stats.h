// Corpus statistics (`viaface corpus info`): durations, utterances, phone inventory, and
// coverage of phones, diphones and triphones, including the share of a text's triphone tokens.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "viaface/corpus/corpus_manifest.h"
#include "viaface/corpus/labels.h"

namespace viaface::corpus {

/// Phone normalisation and silence handling, shared by the stats and by coverage, so that
/// corpus phones and text phones are compared alike.
struct PhoneNormalisation {
  /// Labels that are silence or pauses. They are not phones: they are counted apart
  /// (CorpusStats::silence_tokens) and they split a sequence, so no diphone or triphone spans a
  /// pause. Compared after case folding.
  std::vector<std::string> silence_labels = {"sil", "sp", "pau", "spn", "#", "h#", "breath", "<sil>", "sil0"};
  bool fold_case = true;           // "AA" and "aa" are one phone
  bool strip_stress_digits = true;  // CMUdict "AH0" → "ah"
};

/// A phone sequence split into runs of non-silence phones, each phone normalised.
std::vector<std::vector<std::string>> NormalisePhones(const std::vector<std::string>& phones,
                                                      const PhoneNormalisation& options = {});

/// The tier holding phones: the first named "phones", "phone", "phonemes", "segments" or
/// "phn" (case-insensitive), else the only tier, else the first tier not named like words.
/// nullptr when there is none.
const LabelTier* FindPhoneTier(const Labels& labels);
/// The tier holding words ("words", "word", "wrd"), or nullptr.
const LabelTier* FindWordTier(const Labels& labels);

struct CorpusStats {
  int utterances = 0;
  int utterances_with_labels = 0;
  double audio_duration_s = 0;   // sum over utterances with audio
  double marker_duration_s = 0;  // sum over utterances with markers
  /// Per utterance the audio duration, else the marker duration, else the last label's end.
  double total_duration_s = 0;
  int phone_tokens = 0;
  int silence_tokens = 0;
  std::map<std::string, int> phone_counts;     // the inventory
  std::map<std::string, int> diphone_counts;   // key "a b"
  std::map<std::string, int> triphone_counts;  // key "a b c"

  int distinct_phones() const { return static_cast<int>(phone_counts.size()); }
  int distinct_diphones() const { return static_cast<int>(diphone_counts.size()); }
  int distinct_triphones() const { return static_cast<int>(triphone_counts.size()); }
};

/// Adds one phone sequence (silences included; they split it) to the counts.
void AddPhoneSequence(CorpusStats& stats, const std::vector<std::string>& phones,
                      const PhoneNormalisation& options = {});

/// Reads every utterance's audio header and marker file for the durations and its labels' phone
/// tier for the counts. Throws InputError from the readers (run CheckCorpus first).
CorpusStats ComputeCorpusStats(const Corpus& corpus, const PhoneNormalisation& options = {});

/// Share (0…1) of the triphone tokens of the given phone sequences (a text's, through the front
/// end; silences split them as above) whose triphone occurs in the corpus. 1 when there are none.
double TriphoneTokenCoverage(const CorpusStats& stats, const std::vector<std::vector<std::string>>& phone_sequences,
                             const PhoneNormalisation& options = {});

}  // namespace viaface::corpus
