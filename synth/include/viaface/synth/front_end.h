// The text front end of `say`: language choice, text normalisation, sentence chunking for
// streaming, and phones with durations (English by flite, Japanese by the mora front end),
// optionally with the text-to-speech waveform whose timing they are; and the mapping from a
// front end's phones onto a codex's phone set.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "viaface/corpus/audio.h"
#include "viaface/synth/flite_speech.h"

namespace viaface::codex {
class Codex;
}

namespace viaface::synth {

enum class Language { kEnglish, kJapanese };
std::string_view ToString(Language language);          // "en" | "ja"
/// "en", "ja" (UsageError otherwise; "auto" is handled by the caller through DetectLanguage).
Language LanguageFromString(std::string_view text);

/// auto: Japanese when the text has kana, or when every word reads as romaji and fewer than half
/// of the words are in flite's CMU lexicon; English otherwise. Throws InputError("text",
/// "byte N", …) for a script neither front end reads (kanji, Cyrillic, …), naming the character.
Language DetectLanguage(std::string_view text);

/// English text normalisation before flite: numbers (cardinals, ordinals "3rd", decimals,
/// years, "$5", "10%"), common abbreviations (Dr. Mr. Mrs. St. e.g. etc. vs. …), symbols (&, +),
/// spelled-out initialisms kept for flite; punctuation kept so flite phrases at , ; : . ! ?
std::string NormaliseEnglishText(std::string_view text);

/// Splits text into chunks at sentence ends (. ! ? 。！？ and blank lines), each at most
/// max_words words (a longer sentence is cut at its last comma, else at max_words), so a long
/// text is synthesised in a stream. Empty pieces are dropped.
std::vector<std::string> SplitIntoChunks(std::string_view text, int max_words = 40);

struct FrontEndOptions {
  double rate = 1.0;          // speaking-rate factor (> 1 faster), 0.25 … 4
  bool waveform = true;       // also make the text-to-speech audio (flite / espeak-ng)
};

/// Phones (front-end names: flite's ARPAbet, the Japanese front end's phonemes; "pau" for
/// pauses), contiguous from 0, framed by "pau"; words with their spans; the TTS waveform when
/// asked (then the phones are its timing).
struct SpokenChunk {
  Language language = Language::kEnglish;
  std::string text;
  std::vector<PhoneSegment> phones;
  std::vector<PhoneSegment> words;
  std::optional<corpus::Audio> audio;
  bool espeak_aligned = true;  // Japanese with waveform: espeak's timing used phone by phone
};

/// Throws InputError("text", …) for a chunk with nothing to say (empty, only punctuation) or that
/// the front end cannot read.
SpokenChunk SpeakChunk(std::string_view chunk, Language language, const FrontEndOptions& options = {});

/// Every phone a front end can produce (for the load-time check against a codex).
std::vector<std::string> FrontEndPhoneInventory(Language language);

/// Front-end phone → codex phone. Built by CheckPhoneMapping: the identity where the codex has
/// the phone (after codex::NormalisePhoneName), an explicit entry from a mapping file, else a
/// documented fallback: another phone of the same viseme class that the codex has (reported).
struct PhoneMapping {
  std::map<std::string, std::string> map;     // every inventory phone
  std::vector<std::string> fallbacks;         // "zh → sh (same viseme class)" for the record
  const std::string& Map(const std::string& front_end_phone) const;  // InputError if unmapped
};

/// Reads an optional mapping file (JSON object {"front-end phone": "codex phone", …}; empty path:
/// none) and checks the whole inventory of `language` against the codex. Throws InputError
/// naming the codex and the phone when a phone has no mapping and no same-class fallback, or
/// when the file maps to a phone the codex lacks.
PhoneMapping CheckPhoneMapping(const codex::Codex& codex, const std::string& codex_name, Language language,
                               const std::string& mapping_file = "");

}  // namespace viaface::synth
