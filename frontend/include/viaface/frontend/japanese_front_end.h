// Japanese front end: romaji (Hepburn and Kunrei), hiragana and katakana → morae → phonemes,
// with mora-timed durations. Phonemes: vowels a i u e o, long vowels a: i: u: e: o:, consonants
// k g s z t d n h b p m y r w f sh ch j ts, palatalised ky gy ny hy by py my ry, moraic N,
// geminate Q, and "pau" for pauses (punctuation, sentence ends).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "viaface/frontend/speech.h"

namespace viaface::frontend {

/// One mora (the timing unit): its hiragana spelling and its phonemes. Special morae: "N"
/// (ん), "Q" (っ, the closure before a geminate), ":" (the second mora of a long vowel, ー),
/// "pau" (a pause from punctuation; kana empty).
struct Mora {
  std::string kana;                   // hiragana, e.g. "きょ"; "、" for a pause
  std::vector<std::string> phonemes;  // e.g. {"ky", "o"}; {"N"}; {"Q"}; {":"}; {"pau"}
  bool word_start = false;            // follows a space in the text (kept in MoraeToHiragana)
  bool pause() const { return phonemes.size() == 1 && phonemes[0] == "pau"; }
};

/// Parses romaji (Hepburn: shi chi tsu fu ji sha cha ja, n' or n before a consonant, doubled
/// consonant for Q, macrons ā ō / circumflexes â ô for long vowels; Kunrei: si ti tu hu zi sya
/// tya zya) and/or kana (hiragana, katakana, ー, small ゃゅょっぁぃぅぇぉ) into morae. Long vowels:
/// aa ii uu ee oo ou, kana おう/おお/ー and macrons become a ":" mora. Spaces separate words
/// and are not pauses; 、。,.!?！？ become pause morae. Throws InputError("japanese text",
/// "byte N", cause) for anything it cannot read (e.g. kanji, "xq").
std::vector<Mora> ParseJapanese(std::string_view text);

/// The hiragana spelling of the morae (pauses as "、", word starts after a space), to feed
/// espeak-ng's Japanese voice.
std::string MoraeToHiragana(const std::vector<Mora>& morae);

/// The phoneme sequence (a vowel and its ":" mora merge into one long vowel, e.g. "o:").
std::vector<std::string> MoraePhonemes(const std::vector<Mora>& morae);

struct MoraTimingOptions {
  double morae_per_minute = 340.0;  // the paper's-language reading rate (≈ 320–360 reads well)
  double pause_s = 0.25;            // a punctuation pause
  double edge_pause_s = 0.15;       // "pau" before and after the utterance
  double consonant_share = 0.4;     // share of a CV mora taken by its consonant
};

/// Every phoneme MoraePhonemes and MoraTimedPhones can produce, "pau" included, sorted: the
/// consonants and vowels of the mora table, each vowel long ("o:"), "N" and "Q".
std::vector<std::string> JapanesePhonemeInventory();

/// Mora-timed phones: every mora lasts 60 / morae_per_minute s (a long vowel two morae, N and
/// Q one mora each), split between consonant and vowel; contiguous from 0, framed by "pau".
std::vector<PhoneSegment> MoraTimedPhones(const std::vector<Mora>& morae, const MoraTimingOptions& options = {});

/// Words for the words tier: the text's space-separated pieces, each with its mora span;
/// times from `phones` as returned by MoraTimedPhones or TimeJapanesePhones.
struct JapaneseWord {
  std::string text;
  int first_mora = 0, mora_count = 0;
};
std::vector<JapaneseWord> JapaneseWords(std::string_view text);

}  // namespace viaface::frontend
