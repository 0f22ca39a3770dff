// The text front end of `say`: language choice, text normalisation, sentence chunking for
// streaming, and phones with durations (English by flite, Japanese by the mora front end),
// optionally with the text-to-speech waveform whose timing they are.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "viaface/corpus/audio.h"
#include "viaface/frontend/flite_speech.h"

namespace viaface::frontend {

enum class Language { kEnglish, kJapanese };
std::string_view ToString(Language language);          // "en" | "ja"
/// "en", "ja" (UsageError otherwise; "auto" is handled by the caller through DetectLanguage).
Language LanguageFromString(std::string_view text);

/// The English word list DetectLanguage consults: CMUdict as Debian's pocketsphinx-en-us ships
/// it (a package viaface installs for `corpus align`). flite's own compiled lexicon cannot serve:
/// it keeps only the words its letter-to-sound rules get wrong ("the", "canoe" are not in it).
/// When the file is missing, flite's lexicon is used instead (InFliteLexicon), which leans to
/// Japanese for all-romaji text.
inline constexpr const char* kEnglishWordListPath = "/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict";

/// auto: Japanese when the text has kana, or when every word reads as romaji (ParseJapanese)
/// and at most half of its words of 3 or more letters (all words when none is that long) are in
/// the English word list; English otherwise (also for text with no words). Throws
/// InputError("text", "byte N", …) for invalid UTF-8 and for a character neither front end reads:
/// a kanji (telling the user to write kana or romaji), a letter of another script (named, e.g.
/// "'П' (U+041F, Cyrillic)"), or an unknown character (its code point).
Language DetectLanguage(std::string_view text);

/// English text normalisation before flite, only where flite's own text analysis reads wrongly
/// (probed; front_end_test.cpp keeps the evidence). flite already reads as a person would:
/// cardinals, "1,234", decimals, ordinals "3rd", "$25.50", "$1 million", "10%", fractions "1/2",
/// times "10:30", "1990s", "Dr." / "St." (doctor / drive, saint / street by context), "Mr."
/// "Mrs." "vs." "etc.", "+", "=", initialisms (FBI, U.S.A.), and it pauses at , ; : . ! ?
/// Added here: e.g. i.e. Prof. Jr. Sr. Mt. Ave. Inc. Ltd. Co. approx. … (flite spells them or
/// reads "Co." as Colorado), "No. 5", "Jan. 5"; years 1000–2099 after a cue ("in 1492", "since
/// 1066", "the summer of 1969", "May 5, 1998", "1500 BC": flite's number model reads some as
/// cardinals, "one thousand four hundred ninety two", depending on the context); "£20" "€5"
/// "¥100" (flite drops the sign), "$0.99" → 99 cents; "#1" → number one; "&" → and (flite:
/// "ampersand"); units after a number (km kg cm mm m g mg ml mph km/h ft lb oz Hz °C °F °);
/// "6 x 7" → times, "2x" → 2 times, "1920x1080" → by; typographic quotes and dashes, letters with
/// diacritics folded to ASCII (é → e), an em dash read as a comma. Punctuation is kept.
/// Throws InputError("text", "byte N", …) for kana, kanji or letters of other scripts.
std::string NormaliseEnglishText(std::string_view text);

/// Splits text into chunks at sentence ends (. ! ? 。！？ and blank lines), each at most
/// max_words words (a longer sentence is cut at its last comma, else at max_words), so a long
/// text is synthesised in a stream. A '.' ends a sentence only before a space or the end, and
/// not after an abbreviation that never ends one (Dr. Mr. Mrs. Ms. Prof. St. Mt. e.g. i.e. vs.,
/// No. / Jan. … before a number, initials "J." and "U.S.A."); etc. Inc. Jr. … end one when the
/// next word is capitalised. Kana written without spaces count one word per 3 kana (cut only
/// before a full-size kana). Chunks with nothing to say (only spaces or punctuation) are
/// dropped, so an empty result means the text has nothing to say. Throws InputError for invalid
/// UTF-8, UsageError for max_words < 1.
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

/// English: NormaliseEnglishText, then flite (SpeakWithFlite; its duration model scaled by
/// 1/rate; the audio dropped when !waveform). Japanese: ParseJapanese, then with waveform
/// espeak-ng at 175·rate words per minute (clamped to espeak's 80–450) aligned to the morae,
/// without it MoraTimedPhones at 340·rate morae per minute (pauses scaled by 1/rate).
/// Guarantees: phones contiguous from 0, none shorter than 1 ms (merged into the one before),
/// no two pauses in a row, "pau" first and last (a 50 ms pause, with silence in the audio, is
/// added if the synthesiser left none), the audio as long as the phones, words inside them.
/// Throws UsageError for a rate outside [0.25, 4]; InputError("text", …) for a chunk with
/// nothing to say (empty, only spaces or punctuation) or that the front end cannot read.
SpokenChunk SpeakChunk(std::string_view chunk, Language language, const FrontEndOptions& options = {});

/// Enforces SpeakChunk's guarantees on timed phones (SpeakChunk calls it; public for callers
/// that time phones themselves, and for tests): each phone starts where the one before ends
/// (the first at 0); a phone shorter than 1 ms gives its time to the one before (the first to
/// the next); a pause after a pause merges into it; a 50 ms "pau" is put first or last when the
/// phones do not begin or end with one, with as much silence added to the audio; the audio is
/// padded with silence to the phones' end, or the last pause stretched to the audio's end; words
/// are clipped to the phones, in order, and dropped when nothing of them is left.
void FrameSpokenChunk(SpokenChunk& chunk);

/// Every phone a front end can produce (for the load-time check against a codex), sorted:
/// English FlitePhoneInventory() (read from flite: 39 ARPAbet phones, "ax" and "pau"), Japanese
/// JapanesePhonemeInventory() (the mora table's phonemes, long vowels, N, Q and "pau").
std::vector<std::string> FrontEndPhoneInventory(Language language);

}  // namespace viaface::frontend
