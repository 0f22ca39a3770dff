// The text front end of `say` (front_end.h): language detection, English normalisation,
// chunking, timed phones from flite / the mora front end / espeak-ng.
#include "viaface/frontend/front_end.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "viaface/base/error.h"
#include "viaface/base/utf8.h"
#include "viaface/frontend/espeak_speech.h"
#include "viaface/frontend/japanese_front_end.h"

namespace viaface::frontend {
namespace {

// ---------------------------------------------------------------------------------------------
// UTF-8 and character classes

/// Decodes the code point at text[pos] (base::DecodeUtf8, strict); returns its length in bytes.
/// Throws InputError("text", "byte N", "invalid UTF-8") otherwise.
int Decode(std::string_view text, size_t pos, char32_t* code) {
  const base::Utf8CodePoint c = base::DecodeUtf8(text, pos);
  if (c.length == 0) throw InputError("text", "byte " + std::to_string(pos), "invalid UTF-8");
  *code = c.code;
  return c.length;
}


bool IsAsciiLetter(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
bool IsAsciiDigit(char c) { return c >= '0' && c <= '9'; }
bool IsAsciiAlnum(char c) { return IsAsciiLetter(c) || IsAsciiDigit(c); }
char Lower(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }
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
/// Latin letters beyond ASCII: Latin-1 letters, Latin Extended-A/B, IPA, Latin Extended Additional.
bool IsLatinLetter(char32_t c) {
  return (c >= 0xC0 && c <= 0x24F && c != 0xD7 && c != 0xF7) || (c >= 0x1E00 && c <= 0x1EFF);
}
/// Spaces, punctuation and symbols: what a reader passes over or reads as a pause.
bool IsPunctuationOrSpace(char32_t c) {
  if (c < 0x80) return !IsAsciiAlnum(static_cast<char>(c));
  return (c >= 0xA0 && c <= 0xBF) || c == 0xD7 || c == 0xF7 || (c >= 0x2000 && c <= 0x2BFF) ||
         (c >= 0x3000 && c <= 0x3004) || (c >= 0x3008 && c <= 0x303F) || c == 0x30FB || (c >= 0xFF01 && c <= 0xFF0F) ||
         (c >= 0xFF1A && c <= 0xFF20) || (c >= 0xFF3B && c <= 0xFF40) || (c >= 0xFF5B && c <= 0xFF65) ||
         (c >= 0xFE00 && c <= 0xFE0F) || (c >= 0x1F000 && c <= 0x1FAFF) || (c >= 0xE000 && c <= 0xF8FF);
}
/// Symbols neither front end reads aloud (arrows, dingbats, emoji, …): dropped.
bool IsSilentSymbol(char32_t c) {
  return (c >= 0x2190 && c <= 0x2BFF && c != 0x2212) || (c >= 0xFE00 && c <= 0xFE0F) ||
         (c >= 0x1F000 && c <= 0x1FAFF) || (c >= 0xE000 && c <= 0xF8FF) || c == 0x200B || c == 0x200C ||
         c == 0x200D || c == 0xFEFF || c == 0xAE || c == 0x2122 || c == 0xB7 || c == 0x2022;
}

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

/// Throws for a character neither front end reads: kanji (with the hint to write kana or romaji)
/// and letters of other scripts or unknown characters (named with their code point).
void RejectUnreadable(std::string_view text, size_t pos, int length, char32_t c) {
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

/// Whether the character is one some front end reads (ASCII, Latin, kana, punctuation, symbols).
bool IsReadable(char32_t c) { return c < 0x80 || IsLatinLetter(c) || IsKana(c) || IsPunctuationOrSpace(c); }

bool HasSomethingToSay(std::string_view text) {
  for (size_t pos = 0; pos < text.size();) {
    char32_t c = 0;
    pos += Decode(text, pos, &c);
    if (!IsPunctuationOrSpace(c)) return true;
  }
  return false;
}

std::string Excerpt(std::string_view text) {
  std::string out;
  for (size_t pos = 0; pos < text.size() && out.size() < 60;) {
    char32_t c = 0;
    const int length = Decode(text, pos, &c);
    out += c == '\n' || c == '\t' || c == '\r' ? std::string(" ") : std::string(text.substr(pos, length));
    pos += length;
  }
  return out.size() < text.size() ? out + "…" : out;
}

// ---------------------------------------------------------------------------------------------
// English word list for language detection

/// The set of `words` (lower case) found in the English word list, or in flite's lexicon when
/// the list is missing.
std::set<std::string> EnglishWordsAmong(const std::set<std::string>& words) {
  std::set<std::string> found;
  std::ifstream list(kEnglishWordListPath);
  if (!list) {
    for (const std::string& word : words)
      if (InFliteLexicon(word)) found.insert(word);
    return found;
  }
  // CMUdict lines: "word PHONES" or "word(2) PHONES"; streamed, so nothing is held.
  std::string line;
  while (found.size() < words.size() && std::getline(list, line)) {
    size_t end = line.find_first_of(" \t(");
    if (end == std::string::npos) end = line.size();
    const std::string word = Lower(std::string_view(line).substr(0, end));
    if (words.count(word)) found.insert(word);
  }
  return found;
}

// ---------------------------------------------------------------------------------------------
// English normalisation

/// Latin letters with diacritics → ASCII (é → e, ß → ss, æ → ae); "" for none known.
std::string FoldLatin(char32_t c) {
  // Latin-1 Supplement letters U+00C0–U+00FF.
  static constexpr const char* kLatin1[64] = {
      "A", "A", "A", "A", "A", "A", "AE", "C", "E", "E", "E", "E", "I", "I", "I", "I",
      "D", "N", "O", "O", "O", "O", "O", "",  "O", "U", "U", "U", "U", "Y", "TH", "ss",
      "a", "a", "a", "a", "a", "a", "ae", "c", "e", "e", "e", "e", "i", "i", "i", "i",
      "d", "n", "o", "o", "o", "o", "o", "",  "o", "u", "u", "u", "u", "y", "th", "y"};
  if (c >= 0xC0 && c <= 0xFF) return kLatin1[c - 0xC0];
  // Latin Extended-A U+0100–U+017F: pairs of capital and small letters of one base letter.
  static constexpr const char* kExtendedA =
      "AaAaAaCcCcCcCcDdDdEeEeEeEeEeGgGgGgGgHhHhIiIiIiIiIiJjJjKkkLlLlLlLlLlNnNnNnnNnOoOoOoOoRrRrRrSsSsSsSsTtTtTtUuUuUuUuUuUuWwYyYZzZzZzs";
  if (c >= 0x100 && c <= 0x17F) {
    if (c == 0x132) return "IJ";
    if (c == 0x133) return "ij";
    if (c == 0x152) return "OE";
    if (c == 0x153) return "oe";
    return std::string(1, kExtendedA[c - 0x100]);
  }
  return "";
}

/// Characters replaced before tokenising: typographic punctuation by ASCII, symbols by words.
/// Currency signs and ° stay as they are (the token rules read them with their number).
std::string FoldForFlite(std::string_view text) {
  std::string out;
  for (size_t pos = 0; pos < text.size();) {
    char32_t c = 0;
    const int length = Decode(text, pos, &c);
    const std::string_view raw = text.substr(pos, length);
    if (c < 0x80) {
      out += static_cast<char>(c < 0x20 || c == 0x7F ? ' ' : c);  // tabs, newlines, control characters
    } else if (c == U'£' || c == U'€' || c == U'¥' || c == U'¢' || c == U'°') {
      out += raw;
    } else if (c == U'℃') {
      out += "°C";
    } else if (c == U'℉') {
      out += "°F";
    } else if (IsLatinLetter(c) && !FoldLatin(c).empty()) {
      out += FoldLatin(c);
    } else if (c == 0x2018 || c == 0x2019 || c == 0x201A || c == 0x201B || c == 0x2032 || c == 0xB4) {
      out += '\'';
    } else if (c == 0x201C || c == 0x201D || c == 0x201E || c == 0x201F || c == 0x2033 || c == 0xAB || c == 0xBB) {
      out += '"';
    } else if (c == 0x2010 || c == 0x2011 || c == 0x2012 || c == 0x2013 || c == 0x2212) {
      out += '-';  // hyphens, the en dash of ranges (flite reads "3-5" as "three to five"), minus
    } else if (c == 0x2014 || c == 0x2015) {
      out += ", ";  // an em dash is read as a pause
    } else if (c == 0x2026) {
      out += "...";
    } else if (c == 0xA0 || (c >= 0x2000 && c <= 0x200A) || c == 0x202F || c == 0x205F || c == 0x3000) {
      out += ' ';
    } else if (c == 0xD7) {
      out += " times ";
    } else if (c == 0xF7) {
      out += " divided by ";
    } else if (c == 0xB1) {
      out += " plus or minus ";
    } else if (c == 0xA9) {
      out += " copyright ";
    } else if (c == 0xA7) {
      out += " section ";
    } else if (c == 0xBD) {
      out += " and a half ";
    } else if (c == 0xBC) {
      out += " and a quarter ";
    } else if (c == 0xBE) {
      out += " and three quarters ";
    } else if (c == 0xA1 || c == 0xBF) {
      // inverted ! and ?: nothing to read
    } else if (IsSilentSymbol(c) || IsPunctuationOrSpace(c)) {
      out += ' ';
    } else if (IsKana(c)) {
      throw InputError("text", "byte " + std::to_string(pos),
                       "'" + std::string(raw) + "' (" + base::CodePointName(c) + ") is Japanese kana in English text (use --lang ja or auto)");
    } else {
      RejectUnreadable(text, pos, length, c);
    }
    pos += length;
  }
  return out;
}

struct Token {
  std::string lead, core, trail;
  bool dropped = false;
};

std::vector<Token> Tokenise(std::string_view text) {
  std::vector<Token> tokens;
  size_t pos = 0;
  while (pos < text.size()) {
    while (pos < text.size() && text[pos] == ' ') ++pos;
    if (pos == text.size()) break;
    size_t end = pos;
    while (end < text.size() && text[end] != ' ') ++end;
    std::string_view word = text.substr(pos, end - pos);
    Token token;
    size_t a = 0, b = word.size();
    while (a < b && std::string_view("\"'([{").find(word[a]) != std::string_view::npos) ++a;
    while (b > a && std::string_view("\"')]},.;:!?").find(word[b - 1]) != std::string_view::npos) --b;
    token.lead = word.substr(0, a);
    token.core = word.substr(a, b - a);
    token.trail = word.substr(b);
    tokens.push_back(std::move(token));
    pos = end;
  }
  return tokens;
}

/// "12", "1,234", "3.5", "-5", ".5".
bool IsNumber(std::string_view s) {
  size_t i = 0;
  if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
  bool digit = false, point = false;
  for (; i < s.size(); ++i) {
    if (IsAsciiDigit(s[i])) {
      digit = true;
    } else if (s[i] == ',' && digit && !point && i + 1 < s.size() && IsAsciiDigit(s[i + 1])) {
    } else if (s[i] == '.' && !point && i + 1 < s.size() && IsAsciiDigit(s[i + 1])) {
      point = true;
    } else {
      return false;
    }
  }
  return digit;
}
bool IsInteger(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return IsAsciiDigit(c); });
}
bool IsOne(std::string_view number) { return number == "1" || number == "-1" || number == "+1"; }

const char* const kOnes[] = {"zero",    "one",     "two",       "three",    "four",     "five",    "six",
                             "seven",   "eight",   "nine",      "ten",      "eleven",   "twelve",  "thirteen",
                             "fourteen", "fifteen", "sixteen",  "seventeen", "eighteen", "nineteen"};
const char* const kTens[] = {"", "", "twenty", "thirty", "forty", "fifty", "sixty", "seventy", "eighty", "ninety"};

std::string TwoDigits(int n) {
  if (n < 20) return kOnes[n];
  return std::string(kTens[n / 10]) + (n % 10 != 0 ? std::string(" ") + kOnes[n % 10] : "");
}

/// A year as people read it: 1998 "nineteen ninety eight", 1905 "nineteen oh five", 1900
/// "nineteen hundred", 2000 "two thousand", 2005 "two thousand five", 2021 "twenty twenty one".
std::string YearWords(int year) {
  const int high = year / 100, low = year % 100;
  if (low == 0 && high % 10 == 0) return TwoDigits(high / 10) + " thousand";
  if (year >= 2000 && year <= 2009) return "two thousand " + TwoDigits(low);
  if (low == 0) return TwoDigits(high) + " hundred";
  if (low < 10) return TwoDigits(high) + " oh " + TwoDigits(low);
  return TwoDigits(high) + " " + TwoDigits(low);
}

const std::set<std::string>& Months() {
  static const std::set<std::string> months = {"january", "february", "march",     "april",   "may",      "june",
                                               "july",    "august",   "september", "october", "november", "december"};
  return months;
}
std::string MonthOfAbbreviation(std::string_view core) {
  static const std::map<std::string, std::string> months = {
      {"jan", "January"}, {"feb", "February"}, {"mar", "March"},     {"apr", "April"},    {"jun", "June"},
      {"jul", "July"},    {"aug", "August"},   {"sep", "September"}, {"sept", "September"}, {"oct", "October"},
      {"nov", "November"}, {"dec", "December"}};
  const auto it = months.find(Lower(core));
  return it == months.end() || !(core[0] >= 'A' && core[0] <= 'Z') ? "" : it->second;
}

/// Words after which a four-digit number is a year ("in 1998", "since 1066", "May 1998").
bool IsYearCue(std::string_view core) {
  static const std::set<std::string> cues = {"in",     "since", "by",    "from",   "until",  "till",   "year",
                                             "circa",  "c",     "before", "after", "during", "around", "spring",
                                             "summer", "autumn", "fall", "winter", "early",  "late",   "mid"};
  const std::string lower = Lower(core);
  return cues.count(lower) || Months().count(lower);
}

enum class AbbreviationKind {
  kTitle,        // before a name (Prof. Lee): never ends a sentence
  kPhrase,       // e.g. i.e.: never ends a sentence
  kBeforeNumber, // No. 5, Jan. 5: only an abbreviation when a number follows
  kCanEnd,       // Inc. Jr. Ave.: ends a sentence when the next word is capitalised or there is none
};
struct Abbreviation {
  const char* written;  // as written, without the final period (matched case-sensitively)
  const char* spoken;
  AbbreviationKind kind;
};
// Only what flite reads wrongly (probed with TranscribeWithFlite; front_end_test.cpp keeps
// the evidence): flite already reads Dr. Mr. Mrs. Ms. St. vs. etc. as a person would (doctor /
// drive and saint / street by context), so they are not here. flite spells out Jr. Sr. Mt.
// Ltd. letter by letter, reads Co. as "Colorado", e.g. as "e g", i.e. as "i e" and leaves
// Prof. Ave. No. approx. Inc. Jan. … as words.
constexpr Abbreviation kAbbreviations[] = {
    {"e.g", "for example", AbbreviationKind::kPhrase},    {"i.e", "that is", AbbreviationKind::kPhrase},
    {"E.g", "for example", AbbreviationKind::kPhrase},    {"I.e", "that is", AbbreviationKind::kPhrase},
    {"eg", "for example", AbbreviationKind::kPhrase},     {"ie", "that is", AbbreviationKind::kPhrase},
    {"approx", "approximately", AbbreviationKind::kPhrase}, {"Approx", "approximately", AbbreviationKind::kPhrase},
    {"cf", "compare", AbbreviationKind::kPhrase},
    {"Prof", "professor", AbbreviationKind::kTitle},       {"Mt", "mount", AbbreviationKind::kTitle},
    {"Capt", "captain", AbbreviationKind::kTitle},         {"Sgt", "sergeant", AbbreviationKind::kTitle},
    {"Gov", "governor", AbbreviationKind::kTitle},         {"Sen", "senator", AbbreviationKind::kTitle},
    {"Rep", "representative", AbbreviationKind::kTitle},   {"Fr", "father", AbbreviationKind::kTitle},
    {"No", "number", AbbreviationKind::kBeforeNumber},
    {"Nos", "numbers", AbbreviationKind::kBeforeNumber},   {"Fig", "figure", AbbreviationKind::kBeforeNumber},
    {"fig", "figure", AbbreviationKind::kBeforeNumber},    {"Vol", "volume", AbbreviationKind::kBeforeNumber},
    {"vol", "volume", AbbreviationKind::kBeforeNumber},    {"pp", "pages", AbbreviationKind::kBeforeNumber},
    {"Jr", "junior", AbbreviationKind::kCanEnd},           {"Sr", "senior", AbbreviationKind::kCanEnd},
    {"Ave", "avenue", AbbreviationKind::kCanEnd},          {"Blvd", "boulevard", AbbreviationKind::kCanEnd},
    {"Rd", "road", AbbreviationKind::kCanEnd},             {"Inc", "incorporated", AbbreviationKind::kCanEnd},
    {"Ltd", "limited", AbbreviationKind::kCanEnd},         {"Co", "company", AbbreviationKind::kCanEnd},
    {"Corp", "corporation", AbbreviationKind::kCanEnd},    {"Dept", "department", AbbreviationKind::kCanEnd},
    {"Univ", "university", AbbreviationKind::kCanEnd},
};

const Abbreviation* FindAbbreviation(std::string_view core) {
  for (const Abbreviation& a : kAbbreviations)
    if (core == a.written) return &a;
  return nullptr;
}

/// Abbreviations that never end a sentence, for SplitIntoChunks (lower case, no final period);
/// flite's own (Dr. Mr. …) included.
bool NeverEndsSentence(std::string_view word_lower, bool number_follows) {
  static const std::set<std::string> titles = {"dr", "mr", "mrs", "ms", "prof", "st", "mt", "capt", "sgt", "gov",
                                               "sen", "rep", "fr", "e.g", "i.e", "eg", "ie", "vs", "approx", "cf"};
  static const std::set<std::string> before_number = {"no", "nos", "fig", "vol", "pp", "jan", "feb", "mar", "apr",
                                                      "jun", "jul", "aug", "sep", "sept", "oct", "nov", "dec"};
  if (titles.count(std::string(word_lower))) return true;
  return number_follows && before_number.count(std::string(word_lower));
}
bool MayEndSentence(std::string_view word_lower) {
  static const std::set<std::string> can_end = {"etc", "inc", "ltd", "co", "corp", "dept", "jr", "sr", "ave",
                                                "blvd", "rd", "univ"};
  return can_end.count(std::string(word_lower)) > 0;
}

struct Unit {
  const char* written;
  const char* one;
  const char* many;
};
// Units read after a number (flite spells them letter by letter: "70 kg" → "seventy k g").
constexpr Unit kUnits[] = {
    {"km", "kilometer", "kilometers"},  {"m", "meter", "meters"},         {"cm", "centimeter", "centimeters"},
    {"mm", "millimeter", "millimeters"}, {"kg", "kilogram", "kilograms"}, {"g", "gram", "grams"},
    {"mg", "milligram", "milligrams"},  {"ml", "milliliter", "milliliters"}, {"mph", "mile per hour", "miles per hour"},
    {"km/h", "kilometer per hour", "kilometers per hour"}, {"kph", "kilometer per hour", "kilometers per hour"},
    {"ft", "foot", "feet"},             {"lb", "pound", "pounds"},        {"lbs", "pound", "pounds"},
    {"oz", "ounce", "ounces"},          {"Hz", "hertz", "hertz"},         {"kHz", "kilohertz", "kilohertz"},
    {"MHz", "megahertz", "megahertz"},  {"GHz", "gigahertz", "gigahertz"}, {"kW", "kilowatt", "kilowatts"},
    {"°C", "degree Celsius", "degrees Celsius"}, {"°F", "degree Fahrenheit", "degrees Fahrenheit"},
    {"°", "degree", "degrees"},
};
const Unit* FindUnit(std::string_view core) {
  for (const Unit& u : kUnits)
    if (core == u.written) return &u;
  return nullptr;
}

struct Currency {
  const char* sign;
  const char* one;
  const char* many;
  const char* minor_one;
  const char* minor_many;
};
// flite reads "$" itself ("$25.50" → twenty five dollars fifty cents) but drops £, € and ¥.
constexpr Currency kCurrencies[] = {
    {"£", "pound", "pounds", "penny", "pence"},
    {"€", "euro", "euros", "cent", "cents"},
    {"¥", "yen", "yen", "", ""},
};

bool IsScale(std::string_view core) {
  const std::string lower = Lower(core);
  return lower == "thousand" || lower == "million" || lower == "billion" || lower == "trillion";
}

std::string StripLeadingZeros(std::string digits) {
  const size_t first = digits.find_first_not_of('0');
  return first == std::string::npos ? "0" : digits.substr(first);
}

/// Rewrites tokens in place; see NormaliseEnglishText.
void NormaliseTokens(std::vector<Token>& tokens) {
  const auto core = [&](size_t i) -> std::string_view { return i < tokens.size() ? std::string_view(tokens[i].core) : ""; };
  const auto starts_upper = [&](size_t i) {
    if (i >= tokens.size()) return true;  // end of text
    const std::string& s = tokens[i].lead.empty() ? tokens[i].core : tokens[i].lead + tokens[i].core;
    const auto first = std::find_if(s.begin(), s.end(), [](char c) { return IsAsciiAlnum(c); });
    return first != s.end() && *first >= 'A' && *first <= 'Z';
  };
  const auto starts_number = [&](size_t i) {
    const std::string_view c = core(i);
    return !c.empty() && (IsAsciiDigit(c[0]) || (c[0] == '#' && c.size() > 1));
  };
  for (size_t i = 0; i < tokens.size(); ++i) {
    Token& t = tokens[i];
    if (t.dropped) continue;
    const std::string_view c = t.core;
    const bool period = !t.trail.empty() && t.trail[0] == '.';
    const bool phrase_ends_here = !t.trail.empty();

    // Abbreviations with their period.
    if (period) {
      if (const Abbreviation* a = FindAbbreviation(c)) {
        const bool applies = a->kind != AbbreviationKind::kBeforeNumber || (t.trail == "." && starts_number(i + 1));
        if (applies) {
          t.core = a->spoken;
          const bool keeps_period = a->kind == AbbreviationKind::kCanEnd && starts_upper(i + 1) && t.trail == ".";
          if (!keeps_period) t.trail.erase(0, 1);
          continue;
        }
      }
      if (const std::string month = MonthOfAbbreviation(c); !month.empty() && t.trail == "." && starts_number(i + 1)) {
        t.core = month;
        t.trail.clear();
        continue;
      }
    }
    // e.g and i.e written without the final period ("e.g," ).
    if (c == "e.g" || c == "i.e") {
      t.core = c == "e.g" ? "for example" : "that is";
      continue;
    }
    // Currencies flite drops: "£20" → "20 pounds", "€3.50" → "3 euros 50", "£5 million".
    bool handled = false;
    for (const Currency& money : kCurrencies) {
      const std::string_view sign = money.sign;
      if (c.substr(0, sign.size()) != sign) continue;
      const std::string_view amount = c.substr(sign.size());
      if (amount.empty()) {
        t.core = money.many;
      } else if (IsNumber(amount)) {
        const size_t point = amount.find('.');
        const std::string whole(amount.substr(0, point));
        const std::string name = IsOne(whole) ? money.one : money.many;
        if (IsScale(core(i + 1)) && !phrase_ends_here) {
          t.core = std::string(amount);
          tokens[i + 1].core += std::string(" ") + money.many;
        } else if (point != std::string::npos && amount.size() - point == 3 && *money.minor_many != '\0') {
          const std::string minor = StripLeadingZeros(std::string(amount.substr(point + 1)));
          t.core = (whole == "0" ? "" : whole + " " + name + " ") + minor + " " +
                   (minor == "1" ? money.minor_one : money.minor_many);
        } else {
          t.core = std::string(amount) + " " + name;
        }
      } else {
        continue;
      }
      handled = true;
      break;
    }
    if (handled) continue;
    // "$0.99" → "99 cents" (flite says "zero dollars ninety nine cents").
    if (c.size() == 5 && c.substr(0, 3) == "$0." && IsInteger(c.substr(3))) {
      const std::string cents = StripLeadingZeros(std::string(c.substr(3)));
      t.core = cents + (cents == "1" ? " cent" : " cents");
      continue;
    }
    // "#1" → "number 1" (flite: "hash one").
    if (c.size() > 1 && c[0] == '#' && IsInteger(c.substr(1))) {
      t.core = "number " + std::string(c.substr(1));
      continue;
    }
    // "&" → "and" (flite: "ampersand"); "R&D" → "R and D".
    if (c == "&") {
      t.core = "and";
      continue;
    }
    if (const size_t amp = c.find('&'); amp != std::string::npos && amp > 0 && amp + 1 < c.size() &&
                                        IsAsciiLetter(c[amp - 1]) && IsAsciiLetter(c[amp + 1])) {
      std::string out;
      for (char ch : c) out += ch == '&' ? std::string(" and ") : std::string(1, ch);
      t.core = out;
      continue;
    }
    // Units after a number, apart ("70 kg", "30 ° C") or attached ("70kg", "25°C").
    if (i > 0 && IsNumber(core(i - 1)) && tokens[i - 1].trail.empty()) {
      std::string unit(c);
      if ((unit == "°" || unit == "º") && !phrase_ends_here && (core(i + 1) == "C" || core(i + 1) == "F")) {
        unit += core(i + 1);
        tokens[i + 1].dropped = true;
        t.trail = tokens[i + 1].trail;
      }
      if (const Unit* u = FindUnit(unit)) {
        t.core = IsOne(core(i - 1)) ? u->one : u->many;
        continue;
      }
    }
    {
      size_t split = 0;
      while (split < c.size() && (IsAsciiDigit(c[split]) || c[split] == '.' || c[split] == ',' ||
                                  (split == 0 && (c[0] == '-' || c[0] == '+'))))
        ++split;
      if (split > 0 && split < c.size() && IsNumber(c.substr(0, split))) {
        if (const Unit* u = FindUnit(c.substr(split))) {
          t.core = std::string(c.substr(0, split)) + " " + (IsOne(c.substr(0, split)) ? u->one : u->many);
          continue;
        }
      }
    }
    // "6 x 7", "3 * 4" → "times"; "2x" → "2 times"; "1920x1080" → "1920 by 1080".
    if ((c == "x" || c == "*" || c == "X") && i > 0 && i + 1 < tokens.size() && IsNumber(core(i - 1)) &&
        IsNumber(core(i + 1)) && tokens[i - 1].trail.empty() && !phrase_ends_here) {
      t.core = "times";
      continue;
    }
    if (c.size() >= 2 && (c.back() == 'x' || c.back() == 'X') && IsInteger(c.substr(0, c.size() - 1))) {
      t.core = std::string(c.substr(0, c.size() - 1)) + " times";
      continue;
    }
    if (const size_t x = c.find('x'); x != std::string::npos && x > 0 && IsInteger(c.substr(0, x)) &&
                                      IsInteger(c.substr(x + 1))) {
      t.core = std::string(c.substr(0, x)) + " by " + std::string(c.substr(x + 1));
      continue;
    }
    // Years after a cue ("in 1492", "since 1066", "May 1998") or before AD / BC: flite's number
    // model reads some as cardinals ("In 1492 Columbus sailed." → "one thousand four hundred …").
    if (c.size() == 4 && IsInteger(c) && c[0] != '0') {
      const int value = std::stoi(std::string(c));
      const std::string next = Lower(core(i + 1));
      // "May 5, 1998": a day and its comma after a month.
      const bool dated = i > 1 && tokens[i - 1].trail == "," && IsInteger(core(i - 1)) && core(i - 1).size() <= 2 &&
                         tokens[i - 2].trail.empty() && Months().count(Lower(core(i - 2)));
      // "the summer of 1969", but not "a total of 1500".
      const bool of_a_time = i > 1 && Lower(core(i - 1)) == "of" && tokens[i - 1].trail.empty() &&
                             tokens[i - 2].trail.empty() && IsYearCue(core(i - 2)) && Lower(core(i - 2)) != "by";
      const bool cue = dated || of_a_time || (i > 0 && tokens[i - 1].trail.empty() && IsYearCue(core(i - 1))) ||
                       next == "ad" ||
                       next == "bc" || next == "bce" || next == "ce" || next == "a.d" || next == "b.c";
      if (cue && value >= 1000 && value <= 2099) {
        t.core = YearWords(value);
        continue;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Chunking

/// A unit of word counting: a whitespace-separated word, or 3 kana of a kana run (Japanese is
/// written without spaces), as a byte range of the text.
struct Piece {
  size_t begin = 0, end = 0;
  bool comma = false;         // ends with , ; : 、 ，
  bool sentence_end = false;  // a sentence ends after it
};

bool IsSmallOrLong(char32_t c) {
  return c == U'ー' || c == U'ゃ' || c == U'ゅ' || c == U'ょ' || c == U'ぁ' || c == U'ぃ' || c == U'ぅ' || c == U'ぇ' ||
         c == U'ぉ' || c == U'ャ' || c == U'ュ' || c == U'ョ' || c == U'ァ' || c == U'ィ' || c == U'ゥ' || c == U'ェ' ||
         c == U'ォ' || c == U'ゎ' || c == U'ヮ';
}
bool IsClosing(char32_t c) {
  return c == '"' || c == '\'' || c == ')' || c == ']' || c == '}' || c == U'」' || c == U'』' || c == U'）' ||
         c == 0x2019 || c == 0x201D;
}
bool IsSpaceChar(char32_t c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == 0x3000 || c == 0xA0; }

/// The word before a '.' at `dot` (from the last space), lower case, without leading punctuation.
std::string WordBefore(std::string_view text, size_t dot) {
  size_t start = dot;
  while (start > 0 && !IsSpaceChar(static_cast<unsigned char>(text[start - 1]))) --start;
  while (start < dot && std::string_view("\"'([{").find(text[start]) != std::string_view::npos) ++start;
  return Lower(text.substr(start, dot - start));
}

/// The first non-space character after `pos` (0 at the end) and whether it starts a number.
char NextVisible(std::string_view text, size_t pos) {
  while (pos < text.size() && IsSpaceChar(static_cast<unsigned char>(text[pos]))) ++pos;
  while (pos < text.size() && std::string_view("\"'([{").find(text[pos]) != std::string_view::npos) ++pos;
  return pos < text.size() ? text[pos] : '\0';
}

std::vector<Piece> Pieces(std::string_view text) {
  std::vector<Piece> pieces;
  bool open = false;
  int kana_in_piece = 0;
  const auto close = [&](size_t end) {
    if (!open) return;
    pieces.back().end = end;
    open = false;
    kana_in_piece = 0;
  };
  const auto mark_end = [&] {
    if (!pieces.empty()) pieces.back().sentence_end = true;
  };
  for (size_t pos = 0; pos < text.size();) {
    char32_t c = 0;
    const int length = Decode(text, pos, &c);
    if (IsSpaceChar(c)) {
      close(pos);
      if (c == '\n') {  // a blank line ends a sentence
        size_t next = pos + 1;
        while (next < text.size() && (text[next] == ' ' || text[next] == '\t' || text[next] == '\r')) ++next;
        if (next < text.size() && text[next] == '\n') mark_end();
      }
      pos += length;
      continue;
    }
    // A kana run is cut every 3 kana, never before a small kana or the long mark (they belong
    // to the kana before them).
    if (open && IsKana(c) && kana_in_piece >= 3 && !IsSmallOrLong(c)) close(pos);
    if (!open) {
      pieces.push_back({pos, pos, false, false});
      open = true;
    }
    if (IsKana(c)) ++kana_in_piece;
    pos += length;
    pieces.back().end = pos;
    pieces.back().comma = c == ',' || c == ';' || c == ':' || c == U'、' || c == U'，' || c == U'；' || c == U'：';
    const bool full_stop = c == U'。' || c == U'！' || c == U'？' || c == U'．';
    const bool latin_stop = c == '.' || c == '!' || c == '?';
    if (!full_stop && !latin_stop) continue;
    // Take the rest of a run of stops and closing quotes ("?!", "...", ".\"").
    size_t after = pos;
    while (after < text.size()) {
      char32_t d = 0;
      const int l = Decode(text, after, &d);
      if (d == '.' || d == '!' || d == '?' || d == U'。' || d == U'！' || d == U'？' || IsClosing(d)) {
        after += l;
      } else {
        break;
      }
    }
    if (latin_stop) {
      // Only before a space or the end ("3.14", "U.S.A" go on), and not after an abbreviation.
      if (after < text.size()) {
        char32_t d = 0;
        Decode(text, after, &d);
        if (!IsSpaceChar(d)) continue;
      }
      if (c == '.' && after == pos) {
        const std::string word = WordBefore(text, pos - 1);
        const char next = NextVisible(text, after);
        if (word.size() == 1 && IsAsciiLetter(word[0])) continue;  // an initial: "J. Smith"
        if (word.size() >= 3 && word[word.size() - 2] == '.') continue;  // "U.S.A."
        if (NeverEndsSentence(word, IsAsciiDigit(next) || next == '#')) continue;
        if (MayEndSentence(word) && next != '\0' && !(next >= 'A' && next <= 'Z')) continue;
      }
    }
    pos = after;
    pieces.back().end = pos;
    pieces.back().comma = false;
    pieces.back().sentence_end = true;
    close(pos);
  }
  close(text.size());
  return pieces;
}

// ---------------------------------------------------------------------------------------------
// Speaking

void CheckRate(double rate) {
  if (!(rate >= 0.25 && rate <= 4.0)) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%g", rate);
    throw UsageError(std::string("--rate ") + buffer + ": the speaking rate must be between 0.25 and 4");
  }
}

[[noreturn]] void NothingToSay(std::string_view chunk) {
  throw InputError("text", "", "nothing to say in '" + Excerpt(chunk) + "' (only spaces or punctuation)");
}

/// Drops what the Japanese front end would misread as kanji: symbols and emoji.
std::string JapaneseReadable(std::string_view text) {
  std::string out;
  for (size_t pos = 0; pos < text.size();) {
    char32_t c = 0;
    const int length = Decode(text, pos, &c);
    if (IsSilentSymbol(c)) {
      out += ' ';
    } else if (!IsReadable(c)) {
      RejectUnreadable(text, pos, length, c);
    } else {
      out += text.substr(pos, length);
    }
    pos += length;
  }
  return out;
}

/// Word spans from the morae: each word's phones are found by walking the phones' non-pause
/// entries alongside the morae's phonemes (both TimeJapanese paths keep that order).
std::vector<PhoneSegment> JapaneseWordSegments(std::string_view text, const std::vector<Mora>& morae,
                                               const std::vector<PhoneSegment>& phones) {
  // Slot = index among non-pause phonemes; per mora its first and last slot (-1: none).
  std::vector<int> first_slot(morae.size(), -1), last_slot(morae.size(), -1);
  int slot = 0;
  for (size_t m = 0; m < morae.size(); ++m) {
    const Mora& mora = morae[m];
    if (mora.pause()) continue;
    if (mora.phonemes.size() == 1 && mora.phonemes[0] == ":") {
      first_slot[m] = last_slot[m] = slot - 1;  // lengthens the vowel before
      continue;
    }
    first_slot[m] = slot;
    slot += static_cast<int>(mora.phonemes.size());
    last_slot[m] = slot - 1;
  }
  std::vector<int> phone_of_slot;
  for (size_t p = 0; p < phones.size(); ++p)
    if (phones[p].phone != "pau") phone_of_slot.push_back(static_cast<int>(p));
  const bool consistent = static_cast<int>(phone_of_slot.size()) == slot;
  std::vector<PhoneSegment> words;
  const double speech_start = phones.empty() ? 0.0 : phones.front().end_s;
  const double speech_end = phones.empty() ? 0.0 : phones.back().start_s;
  for (const JapaneseWord& word : JapaneseWords(text)) {
    int first = -1, last = -1;
    for (int m = word.first_mora; m < word.first_mora + word.mora_count && m < static_cast<int>(morae.size()); ++m) {
      if (first_slot[m] < 0) continue;
      if (first < 0) first = first_slot[m];
      last = last_slot[m];
    }
    if (first < 0) continue;
    double start = 0, end = 0;
    if (consistent) {
      start = phones[phone_of_slot[first]].start_s;
      end = phones[phone_of_slot[last]].end_s;
    } else {
      // Defensive: spread by phoneme position over the speech when the sequences disagree.
      start = speech_start + (speech_end - speech_start) * first / std::max(1, slot);
      end = speech_start + (speech_end - speech_start) * (last + 1) / std::max(1, slot);
    }
    words.push_back({word.text, start, end});
  }
  return words;
}

}  // namespace

void FrameSpokenChunk(SpokenChunk& chunk) {
  constexpr double kMinimumPhone_s = 0.001, kEdgePause_s = 0.05;
  std::vector<PhoneSegment>& phones = chunk.phones;
  std::vector<PhoneSegment> clean;
  for (PhoneSegment p : phones) {
    p.start_s = clean.empty() ? 0.0 : clean.back().end_s;
    p.end_s = std::max(p.end_s, p.start_s);
    if (!clean.empty() && (p.end_s - p.start_s < kMinimumPhone_s || (p.phone == "pau" && clean.back().phone == "pau"))) {
      clean.back().end_s = p.end_s;  // too short, or a second pause: its time goes to the one before
      continue;
    }
    clean.push_back(p);
  }
  // A first phone shorter than 1 ms goes to the next.
  if (clean.size() > 1 && clean.front().end_s - clean.front().start_s < kMinimumPhone_s) {
    clean[1].start_s = 0.0;
    clean.erase(clean.begin());
  }
  const double sample_s = chunk.audio ? 1.0 / chunk.audio->rate_hz : 0.0;  // the pad is whole samples
  const auto silence = [&](double seconds) {
    return std::vector<float>(static_cast<size_t>(std::lround(seconds * chunk.audio->rate_hz)), 0.0f);
  };
  if (clean.empty() || clean.front().phone != "pau") {
    const double shift = chunk.audio ? silence(kEdgePause_s).size() * sample_s : kEdgePause_s;
    for (std::vector<PhoneSegment>* segments : {&clean, &chunk.words}) {
      for (PhoneSegment& p : *segments) {
        p.start_s += shift;
        p.end_s += shift;
      }
    }
    if (!clean.empty()) clean.front().start_s = shift;
    clean.insert(clean.begin(), PhoneSegment{"pau", 0.0, shift});
    if (chunk.audio) {
      const std::vector<float> pad = silence(kEdgePause_s);
      chunk.audio->samples.insert(chunk.audio->samples.begin(), pad.begin(), pad.end());
    }
  }
  if (clean.back().phone != "pau") {
    const double start = clean.back().end_s;
    clean.push_back({"pau", start, start + kEdgePause_s});
  }
  if (chunk.audio) {
    // The audio and the phones end together: silence pads the audio, the last pause the phones.
    const size_t target = static_cast<size_t>(std::lround(clean.back().end_s * chunk.audio->rate_hz));
    if (chunk.audio->samples.size() < target) chunk.audio->samples.resize(target, 0.0f);
    clean.back().end_s = chunk.audio->duration_s();
  }
  const double end_s = clean.back().end_s;
  std::vector<PhoneSegment> words;
  for (PhoneSegment w : chunk.words) {
    w.start_s = std::clamp(w.start_s, words.empty() ? 0.0 : words.back().end_s, end_s);
    w.end_s = std::clamp(w.end_s, w.start_s, end_s);
    if (w.end_s > w.start_s) words.push_back(std::move(w));
  }
  phones = std::move(clean);
  chunk.words = std::move(words);
}

// ---------------------------------------------------------------------------------------------

std::string_view ToString(Language language) { return language == Language::kEnglish ? "en" : "ja"; }

Language LanguageFromString(std::string_view text) {
  if (text == "en") return Language::kEnglish;
  if (text == "ja") return Language::kJapanese;
  throw UsageError("--lang " + std::string(text) + ": expected en, ja or auto");
}

Language DetectLanguage(std::string_view text) {
  bool kana = false;
  for (size_t pos = 0; pos < text.size();) {
    char32_t c = 0;
    const int length = Decode(text, pos, &c);
    if (!IsReadable(c)) RejectUnreadable(text, pos, length, c);
    kana = kana || IsKana(c);
    pos += length;
  }
  if (kana) return Language::kJapanese;
  // Latin text: Japanese only when every word reads as romaji and it is mostly not English.
  std::string spaced(text);
  for (char& c : spaced)
    if (c == '\t' || c == '\r' || c == '\n') c = ' ';
  std::vector<std::string> words;
  for (const Token& token : Tokenise(spaced)) {
    if (token.core.empty()) continue;
    try {
      if (ParseJapanese(token.core).empty()) return Language::kEnglish;
    } catch (const InputError&) {
      return Language::kEnglish;
    }
    words.push_back(token.core);
  }
  if (words.empty()) return Language::kEnglish;
  // Words of one or two letters are left out of the count: particles (wa, ni, o, to, no) and
  // English function words (a, I, to, no) are all in the word list, so they only blur it.
  std::vector<std::string> counted;
  for (const std::string& word : words)
    if (word.size() >= 3) counted.push_back(Lower(word));
  if (counted.empty())
    for (const std::string& word : words) counted.push_back(Lower(word));
  const std::set<std::string> english = EnglishWordsAmong({counted.begin(), counted.end()});
  const auto in_list = std::count_if(counted.begin(), counted.end(), [&](const std::string& w) { return english.count(w) > 0; });
  // At most half: a sentence whose every word is also romaji is rare in English, so a tie
  // ("sushi o tabemasu": sushi is in CMUdict, tabemasu not) goes to Japanese.
  return 2 * in_list <= static_cast<long>(counted.size()) ? Language::kJapanese : Language::kEnglish;
}

std::string NormaliseEnglishText(std::string_view text) {
  std::vector<Token> tokens = Tokenise(FoldForFlite(text));
  NormaliseTokens(tokens);
  std::string out;
  for (const Token& t : tokens) {
    if (t.dropped) continue;
    const std::string word = t.lead + t.core + t.trail;
    if (word.empty()) continue;
    // Punctuation standing alone (", " from an em dash, " ." ) joins the word before.
    if (!out.empty() && (!t.core.empty() || !t.lead.empty())) out += ' ';
    out += word;
  }
  // Currency signs and degrees the rules did not attach to a number.
  std::string spoken;
  for (size_t pos = 0; pos < out.size();) {
    char32_t c = 0;
    const int length = Decode(out, pos, &c);
    if (c == U'£') spoken += " pounds ";
    else if (c == U'€') spoken += " euros ";
    else if (c == U'¥') spoken += " yen ";
    else if (c == U'¢') spoken += " cents ";
    else if (c == U'°') spoken += " degrees ";
    else spoken += out.substr(pos, length);
    pos += length;
  }
  // One space between words, none at the ends.
  std::string result;
  for (char c : spoken) {
    if (c == ' ' && (result.empty() || result.back() == ' ')) continue;
    result += c;
  }
  while (!result.empty() && result.back() == ' ') result.pop_back();
  return result;
}

std::vector<std::string> SplitIntoChunks(std::string_view text, int max_words) {
  if (max_words < 1) throw UsageError("chunk length " + std::to_string(max_words) + ": must be at least 1 word");
  const std::vector<Piece> pieces = Pieces(text);
  std::vector<std::string> chunks;
  const auto emit = [&](size_t first, size_t last) {  // pieces [first, last]
    std::string chunk(text.substr(pieces[first].begin, pieces[last].end - pieces[first].begin));
    if (HasSomethingToSay(chunk)) chunks.push_back(std::move(chunk));
  };
  size_t first = 0;
  for (size_t i = 0; i < pieces.size(); ++i) {
    const size_t count = i - first + 1;
    if (pieces[i].sentence_end || i + 1 == pieces.size()) {
      emit(first, i);
      first = i + 1;
    } else if (count == static_cast<size_t>(max_words)) {
      // Over-long sentence: cut after its last comma within the limit, else at the limit.
      size_t cut = i;
      for (size_t k = i; k > first; --k)
        if (pieces[k - 1].comma) {
          cut = k - 1;
          break;
        }
      if (pieces[i].comma) cut = i;
      emit(first, cut);
      first = cut + 1;
    }
  }
  return chunks;
}

SpokenChunk SpeakChunk(std::string_view chunk, Language language, const FrontEndOptions& options) {
  CheckRate(options.rate);
  SpokenChunk out;
  out.language = language;
  out.text = std::string(chunk);
  if (language == Language::kEnglish) {
    const std::string text = NormaliseEnglishText(chunk);
    if (!HasSomethingToSay(text)) NothingToSay(chunk);
    Speech speech = SpeakWithFlite(text, options.rate);
    if (std::none_of(speech.phones.begin(), speech.phones.end(), [](const PhoneSegment& p) { return p.phone != "pau"; }))
      NothingToSay(chunk);
    out.phones = std::move(speech.phones);
    out.words = std::move(speech.words);
    if (options.waveform) out.audio = std::move(speech.audio);
  } else {
    const std::string text = JapaneseReadable(chunk);
    if (!HasSomethingToSay(text)) NothingToSay(chunk);
    const std::vector<Mora> morae = ParseJapanese(text);
    if (std::all_of(morae.begin(), morae.end(), [](const Mora& m) { return m.pause(); })) NothingToSay(chunk);
    if (options.waveform) {
      EspeakOptions espeak;
      // espeak-ng's rate is in words per minute, 175 by default, within 80–450: rates outside
      // 0.46–2.57 are clamped there.
      espeak.rate_wpm = std::clamp(static_cast<int>(std::lround(175.0 * options.rate)), 80, 450);
      JapaneseSpeech speech = SpeakJapaneseWithEspeak(morae, espeak);
      out.phones = std::move(speech.speech.phones);
      out.audio = std::move(speech.speech.audio);
      out.espeak_aligned = speech.aligned;
    } else {
      MoraTimingOptions timing;
      timing.morae_per_minute *= options.rate;
      timing.pause_s /= options.rate;
      timing.edge_pause_s /= options.rate;
      out.phones = MoraTimedPhones(morae, timing);
    }
    out.words = JapaneseWordSegments(text, morae, out.phones);
  }
  FrameSpokenChunk(out);
  return out;
}

std::vector<std::string> FrontEndPhoneInventory(Language language) {
  return language == Language::kEnglish ? FlitePhoneInventory() : JapanesePhonemeInventory();
}

}  // namespace viaface::frontend
