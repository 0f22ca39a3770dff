// Internal: the character classes the front end's modules share (what a reader passes over, what
// no front end reads), strict UTF-8 decoding that names the byte, and "nothing to say".
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace viaface::frontend::detail {

/// Decodes the code point at text[pos] (base::DecodeUtf8, strict); returns its length in bytes.
/// Throws InputError("text", "byte N", "invalid UTF-8") otherwise.
int Decode(std::string_view text, std::size_t pos, char32_t* code);

inline bool IsAsciiLetter(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
inline bool IsAsciiDigit(char c) { return c >= '0' && c <= '9'; }
inline bool IsAsciiAlnum(char c) { return IsAsciiLetter(c) || IsAsciiDigit(c); }
inline char Lower(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }
std::string Lower(std::string_view text);  // ASCII letters only

/// Hiragana, katakana (not the middle dot ・) and half-width katakana.
bool IsKana(char32_t c);
/// CJK ideographs and the iteration marks 々 〆 〇.
bool IsKanji(char32_t c);
/// Latin letters beyond ASCII: Latin-1 letters, Latin Extended-A/B, IPA, Latin Extended Additional.
bool IsLatinLetter(char32_t c);
/// Spaces, punctuation and symbols: what a reader passes over or reads as a pause.
bool IsPunctuationOrSpace(char32_t c);
/// Symbols neither front end reads aloud (arrows, dingbats, emoji, …): dropped.
bool IsSilentSymbol(char32_t c);
/// Whether the character is one some front end reads (ASCII, Latin, kana, punctuation, symbols).
bool IsReadable(char32_t c);

/// Throws for a character neither front end reads: kanji (with the hint to write kana or romaji)
/// and letters of other scripts or unknown characters (named with their code point). The
/// character is text.substr(pos, length), code point c.
[[noreturn]] void RejectUnreadable(std::string_view text, std::size_t pos, int length, char32_t c);

/// Whether the text holds anything but spaces and punctuation. Throws for invalid UTF-8 (Decode).
bool HasSomethingToSay(std::string_view text);

}  // namespace viaface::frontend::detail
