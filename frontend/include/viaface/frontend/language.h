// The languages viaface speaks, their names on the command line, and telling them apart in a
// text (kana, or romaji that is mostly not English).
#pragma once

#include <string_view>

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

}  // namespace viaface::frontend
