// The front end's character classes (text_characters.h).
#include "text_characters.h"

#include "viaface/base/error.h"
#include "viaface/base/utf8.h"

namespace viaface::frontend::detail {
namespace {

struct ScriptRange {
  char32_t first, last;
  const char* name;
};
constexpr ScriptRange kOtherScripts[] = {
    {0x0370, 0x03FF, "Greek"},      {0x1F00, 0x1FFF, "Greek"},      {0x0400, 0x052F, "Cyrillic"},
    {0x0530, 0x058F, "Armenian"},   {0x0590, 0x05FF, "Hebrew"},     {0x0600, 0x06FF, "Arabic"},
    {0x0700, 0x074F, "Syriac"},     {0x0750, 0x077F, "Arabic"},     {0x0780, 0x07BF, "Thaana"},
    {0x0900, 0x097F, "Devanagari"}, {0x0980, 0x09FF, "Bengali"},    {0x0A00, 0x0A7F, "Gurmukhi"},
    {0x0A80, 0x0AFF, "Gujarati"},   {0x0B00, 0x0B7F, "Oriya"},      {0x0B80, 0x0BFF, "Tamil"},
    {0x0C00, 0x0C7F, "Telugu"},     {0x0C80, 0x0CFF, "Kannada"},    {0x0D00, 0x0D7F, "Malayalam"},
    {0x0D80, 0x0DFF, "Sinhala"},    {0x0E00, 0x0E7F, "Thai"},       {0x0E80, 0x0EFF, "Lao"},
    {0x0F00, 0x0FFF, "Tibetan"},    {0x1000, 0x109F, "Myanmar"},    {0x10A0, 0x10FF, "Georgian"},
    {0x1100, 0x11FF, "Hangul"},     {0x1200, 0x139F, "Ethiopic"},   {0x13A0, 0x13FF, "Cherokee"},
    {0x1780, 0x17FF, "Khmer"},      {0x1800, 0x18AF, "Mongolian"},  {0x3100, 0x312F, "Bopomofo"},
    {0x3130, 0x318F, "Hangul"},     {0xA960, 0xA97F, "Hangul"},     {0xAC00, 0xD7FF, "Hangul"},
    {0xFB1D, 0xFB4F, "Hebrew"},     {0xFB50, 0xFDFF, "Arabic"},     {0xFE70, 0xFEFF, "Arabic"},
    {0xFF21, 0xFF3A, "full-width Latin"}, {0xFF41, 0xFF5A, "full-width Latin"},
    {0xFF10, 0xFF19, "full-width digit"},
};

}  // namespace

int Decode(std::string_view text, std::size_t pos, char32_t* code) {
  const base::Utf8CodePoint c = base::DecodeUtf8(text, pos);
  if (c.length == 0) throw InputError("text", "byte " + std::to_string(pos), "invalid UTF-8");
  *code = c.code;
  return c.length;
}

std::string Lower(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = Lower(c);
  return out;
}

bool IsKana(char32_t c) {
  return (c >= 0x3041 && c <= 0x309F) || (c >= 0x30A0 && c <= 0x30FF && c != 0x30FB) || (c >= 0xFF66 && c <= 0xFF9F);
}
bool IsKanji(char32_t c) {
  return (c >= 0x3400 && c <= 0x4DBF) || (c >= 0x4E00 && c <= 0x9FFF) || (c >= 0xF900 && c <= 0xFAFF) ||
         (c >= 0x20000 && c <= 0x3134F) || c == 0x3005 || c == 0x3006 || c == 0x3007;
}
bool IsLatinLetter(char32_t c) {
  return (c >= 0xC0 && c <= 0x24F && c != 0xD7 && c != 0xF7) || (c >= 0x1E00 && c <= 0x1EFF);
}
bool IsPunctuationOrSpace(char32_t c) {
  if (c < 0x80) return !IsAsciiAlnum(static_cast<char>(c));
  return (c >= 0xA0 && c <= 0xBF) || c == 0xD7 || c == 0xF7 || (c >= 0x2000 && c <= 0x2BFF) ||
         (c >= 0x3000 && c <= 0x3004) || (c >= 0x3008 && c <= 0x303F) || c == 0x30FB || (c >= 0xFF01 && c <= 0xFF0F) ||
         (c >= 0xFF1A && c <= 0xFF20) || (c >= 0xFF3B && c <= 0xFF40) || (c >= 0xFF5B && c <= 0xFF65) ||
         (c >= 0xFE00 && c <= 0xFE0F) || (c >= 0x1F000 && c <= 0x1FAFF) || (c >= 0xE000 && c <= 0xF8FF);
}
bool IsSilentSymbol(char32_t c) {
  return (c >= 0x2190 && c <= 0x2BFF && c != 0x2212) || (c >= 0xFE00 && c <= 0xFE0F) ||
         (c >= 0x1F000 && c <= 0x1FAFF) || (c >= 0xE000 && c <= 0xF8FF) || c == 0x200B || c == 0x200C ||
         c == 0x200D || c == 0xFEFF || c == 0xAE || c == 0x2122 || c == 0xB7 || c == 0x2022;
}

void RejectUnreadable(std::string_view text, std::size_t pos, int length, char32_t c) {
  const std::string character(text.substr(pos, length));
  const std::string place = "byte " + std::to_string(pos);
  if (IsKanji(c))
    throw InputError("text", place,
                     "'" + character + "' (" + base::CodePointName(c) +
                         ") is a kanji: viaface reads Japanese only in kana or romaji, so write it in kana (e.g. "
                         "むかし) or romaji (mukashi)");
  for (const ScriptRange& range : kOtherScripts)
    if (c >= range.first && c <= range.last)
      throw InputError("text", place,
                       "cannot read '" + character + "' (" + base::CodePointName(c) + ", " + range.name +
                           "): viaface speaks English and Japanese (kana or romaji)");
  throw InputError("text", place,
                   "cannot read '" + character + "' (" + base::CodePointName(c) +
                       "): viaface speaks English and Japanese (kana or romaji)");
}

bool IsReadable(char32_t c) { return c < 0x80 || IsLatinLetter(c) || IsKana(c) || IsPunctuationOrSpace(c); }

bool HasSomethingToSay(std::string_view text) {
  for (std::size_t pos = 0; pos < text.size();) {
    char32_t c = 0;
    pos += Decode(text, pos, &c);
    if (!IsPunctuationOrSpace(c)) return true;
  }
  return false;
}

}  // namespace viaface::frontend::detail
