// English text normalisation for flite (english_normalisation.h): characters folded, then token
// rules for what flite misreads, then the signs no rule attached to a number.
#include "viaface/frontend/english_normalisation.h"

#include <algorithm>
#include <cstddef>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "text_characters.h"
#include "viaface/base/error.h"
#include "viaface/base/utf8.h"
#include "word_tokens.h"

namespace viaface::frontend {

using detail::Decode;
using detail::IsAsciiAlnum;
using detail::IsAsciiDigit;
using detail::IsAsciiLetter;
using detail::IsKana;
using detail::IsLatinLetter;
using detail::IsPunctuationOrSpace;
using detail::IsSilentSymbol;
using detail::Lower;
using detail::RejectUnreadable;
using detail::Token;
using detail::Tokenise;

namespace {

// ---------------------------------------------------------------------------------------------
// Characters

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

/// What FoldForFlite writes for a typographic or symbol character it reads as ASCII or words;
/// nullptr for any other character.
const char* FoldedSymbol(char32_t c) {
  switch (c) {
    case U'℃': return "°C";
    case U'℉': return "°F";
    case 0x2018: case 0x2019: case 0x201A: case 0x201B: case 0x2032: case 0xB4: return "'";
    case 0x201C: case 0x201D: case 0x201E: case 0x201F: case 0x2033: case 0xAB: case 0xBB: return "\"";
    // Hyphens, the en dash of ranges (flite reads "3-5" as "three to five"), minus.
    case 0x2010: case 0x2011: case 0x2012: case 0x2013: case 0x2212: return "-";
    case 0x2014: case 0x2015: return ", ";  // an em dash is read as a pause
    case 0x2026: return "...";
    case 0xA0: case 0x202F: case 0x205F: case 0x3000: return " ";
    case 0xD7: return " times ";
    case 0xF7: return " divided by ";
    case 0xB1: return " plus or minus ";
    case 0xA9: return " copyright ";
    case 0xA7: return " section ";
    case 0xBD: return " and a half ";
    case 0xBC: return " and a quarter ";
    case 0xBE: return " and three quarters ";
    case 0xA1: case 0xBF: return "";  // inverted ! and ?: nothing to read
    default: return c >= 0x2000 && c <= 0x200A ? " " : nullptr;  // the typographic spaces
  }
}

/// Characters replaced before tokenising: typographic punctuation by ASCII, symbols by words.
/// Currency signs and ° stay as they are (the token rules read them with their number).
std::string FoldForFlite(std::string_view text) {
  std::string out;
  for (std::size_t pos = 0; pos < text.size();) {
    char32_t c = 0;
    const int length = Decode(text, pos, &c);
    const std::string_view raw = text.substr(pos, length);
    if (c < 0x80) {
      out += static_cast<char>(c < 0x20 || c == 0x7F ? ' ' : c);  // tabs, newlines, control characters
    } else if (c == U'£' || c == U'€' || c == U'¥' || c == U'¢' || c == U'°') {
      out += raw;
    } else if (IsLatinLetter(c) && !FoldLatin(c).empty()) {
      out += FoldLatin(c);
    } else if (const char* folded = FoldedSymbol(c)) {
      out += folded;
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

// ---------------------------------------------------------------------------------------------
// Numbers, dates, abbreviations, units and currencies

/// "12", "1,234", "3.5", "-5", ".5".
bool IsNumber(std::string_view s) {
  std::size_t i = 0;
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

/// The entry of `table` written exactly as `core` (matched case-sensitively), or nullptr.
template <typename Entry, std::size_t N>
const Entry* FindWritten(const Entry (&table)[N], std::string_view core) {
  for (const Entry& entry : table)
    if (core == entry.written) return &entry;
  return nullptr;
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
// Only what flite reads wrongly (probed with TranscribeWithFlite; english_normalisation_test.cpp
// keeps the evidence): flite already reads Dr. Mr. Mrs. Ms. St. vs. etc. as a person would (doctor /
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
  const std::size_t first = digits.find_first_not_of('0');
  return first == std::string::npos ? "0" : digits.substr(first);
}

// ---------------------------------------------------------------------------------------------
// Token rules: each looks at token i (and its neighbours) and returns whether it rewrote it;
// NormaliseTokens gives a token to the first rule that does.

std::string_view CoreAt(const std::vector<Token>& tokens, std::size_t i) {
  return i < tokens.size() ? std::string_view(tokens[i].core) : "";
}
/// Whether token i starts with a capital letter (true past the end of the text).
bool StartsUpper(const std::vector<Token>& tokens, std::size_t i) {
  if (i >= tokens.size()) return true;
  const std::string s = tokens[i].lead + tokens[i].core;
  const auto first = std::find_if(s.begin(), s.end(), [](char c) { return IsAsciiAlnum(c); });
  return first != s.end() && *first >= 'A' && *first <= 'Z';
}
bool StartsNumber(const std::vector<Token>& tokens, std::size_t i) {
  const std::string_view c = CoreAt(tokens, i);
  return !c.empty() && (IsAsciiDigit(c[0]) || (c[0] == '#' && c.size() > 1));
}

/// Abbreviations with their period ("Prof." → professor, "No. 5" → number 5, "Jan. 5" → January 5).
bool ExpandAbbreviation(std::vector<Token>& tokens, std::size_t i) {
  Token& t = tokens[i];
  const std::string_view c = t.core;
  if (t.trail.empty() || t.trail[0] != '.') return false;
  if (const Abbreviation* a = FindWritten(kAbbreviations, c)) {
    const bool applies = a->kind != AbbreviationKind::kBeforeNumber || (t.trail == "." && StartsNumber(tokens, i + 1));
    if (applies) {
      t.core = a->spoken;
      const bool keeps_period = a->kind == AbbreviationKind::kCanEnd && StartsUpper(tokens, i + 1) && t.trail == ".";
      if (!keeps_period) t.trail.erase(0, 1);
      return true;
    }
  }
  if (const std::string month = MonthOfAbbreviation(c); !month.empty() && t.trail == "." && StartsNumber(tokens, i + 1)) {
    t.core = month;
    t.trail.clear();
    return true;
  }
  return false;
}

/// e.g and i.e written without the final period ("e.g," ).
bool ExpandLatinPhrase(std::vector<Token>& tokens, std::size_t i) {
  Token& t = tokens[i];
  if (t.core != "e.g" && t.core != "i.e") return false;
  t.core = t.core == "e.g" ? "for example" : "that is";
  return true;
}

/// Currencies flite drops: "£20" → "20 pounds", "€3.50" → "3 euros 50 cents", "£5 million".
bool ExpandCurrency(std::vector<Token>& tokens, std::size_t i) {
  Token& t = tokens[i];
  const std::string_view c = t.core;
  const bool phrase_ends_here = !t.trail.empty();
  for (const Currency& money : kCurrencies) {
    const std::string_view sign = money.sign;
    if (c.substr(0, sign.size()) != sign) continue;
    const std::string_view amount = c.substr(sign.size());
    if (amount.empty()) {
      t.core = money.many;
      return true;
    }
    if (!IsNumber(amount)) continue;
    const std::size_t point = amount.find('.');
    const std::string whole(amount.substr(0, point));
    const std::string name = IsOne(whole) ? money.one : money.many;
    if (IsScale(CoreAt(tokens, i + 1)) && !phrase_ends_here) {
      t.core = std::string(amount);
      tokens[i + 1].core += std::string(" ") + money.many;
    } else if (point != std::string::npos && amount.size() - point == 3 && *money.minor_many != '\0') {
      const std::string minor = StripLeadingZeros(std::string(amount.substr(point + 1)));
      t.core = (whole == "0" ? "" : whole + " " + name + " ") + minor + " " +
               (minor == "1" ? money.minor_one : money.minor_many);
    } else {
      t.core = std::string(amount) + " " + name;
    }
    return true;
  }
  return false;
}

/// "$0.99" → "99 cents" (flite says "zero dollars ninety nine cents").
bool ExpandCents(std::vector<Token>& tokens, std::size_t i) {
  const std::string_view c = tokens[i].core;
  if (c.size() != 5 || c.substr(0, 3) != "$0." || !IsInteger(c.substr(3))) return false;
  const std::string cents = StripLeadingZeros(std::string(c.substr(3)));
  tokens[i].core = cents + (cents == "1" ? " cent" : " cents");
  return true;
}

/// "#1" → "number 1" (flite: "hash one").
bool ExpandNumberSign(std::vector<Token>& tokens, std::size_t i) {
  const std::string_view c = tokens[i].core;
  if (c.size() <= 1 || c[0] != '#' || !IsInteger(c.substr(1))) return false;
  tokens[i].core = "number " + std::string(c.substr(1));
  return true;
}

/// "&" → "and" (flite: "ampersand"); "R&D" → "R and D".
bool ExpandAmpersand(std::vector<Token>& tokens, std::size_t i) {
  Token& t = tokens[i];
  const std::string_view c = t.core;
  if (c == "&") {
    t.core = "and";
    return true;
  }
  const std::size_t amp = c.find('&');
  if (amp == std::string::npos || amp == 0 || amp + 1 >= c.size() || !IsAsciiLetter(c[amp - 1]) ||
      !IsAsciiLetter(c[amp + 1]))
    return false;
  std::string out;
  for (char ch : c) out += ch == '&' ? std::string(" and ") : std::string(1, ch);
  t.core = out;
  return true;
}

/// Units after a number, apart ("70 kg", "30 ° C") or attached ("70kg", "25°C").
bool ExpandUnit(std::vector<Token>& tokens, std::size_t i) {
  Token& t = tokens[i];
  const std::string_view c = t.core;
  if (i > 0 && IsNumber(CoreAt(tokens, i - 1)) && tokens[i - 1].trail.empty()) {
    std::string unit(c);
    if ((unit == "°" || unit == "º") && t.trail.empty() && (CoreAt(tokens, i + 1) == "C" || CoreAt(tokens, i + 1) == "F")) {
      unit += CoreAt(tokens, i + 1);
      tokens[i + 1].dropped = true;
      t.trail = tokens[i + 1].trail;
    }
    if (const Unit* u = FindWritten(kUnits, unit)) {
      t.core = IsOne(CoreAt(tokens, i - 1)) ? u->one : u->many;
      return true;
    }
  }
  std::size_t split = 0;
  while (split < c.size() && (IsAsciiDigit(c[split]) || c[split] == '.' || c[split] == ',' ||
                              (split == 0 && (c[0] == '-' || c[0] == '+'))))
    ++split;
  if (split == 0 || split == c.size() || !IsNumber(c.substr(0, split))) return false;
  const Unit* u = FindWritten(kUnits, c.substr(split));
  if (u == nullptr) return false;
  t.core = std::string(c.substr(0, split)) + " " + (IsOne(c.substr(0, split)) ? u->one : u->many);
  return true;
}

/// "6 x 7", "3 * 4" → "times"; "2x" → "2 times"; "1920x1080" → "1920 by 1080".
bool ExpandTimes(std::vector<Token>& tokens, std::size_t i) {
  Token& t = tokens[i];
  const std::string_view c = t.core;
  if ((c == "x" || c == "*" || c == "X") && i > 0 && i + 1 < tokens.size() && IsNumber(CoreAt(tokens, i - 1)) &&
      IsNumber(CoreAt(tokens, i + 1)) && tokens[i - 1].trail.empty() && t.trail.empty()) {
    t.core = "times";
    return true;
  }
  if (c.size() >= 2 && (c.back() == 'x' || c.back() == 'X') && IsInteger(c.substr(0, c.size() - 1))) {
    t.core = std::string(c.substr(0, c.size() - 1)) + " times";
    return true;
  }
  if (const std::size_t x = c.find('x'); x != std::string::npos && x > 0 && IsInteger(c.substr(0, x)) &&
                                         IsInteger(c.substr(x + 1))) {
    t.core = std::string(c.substr(0, x)) + " by " + std::string(c.substr(x + 1));
    return true;
  }
  return false;
}

/// Years after a cue ("in 1492", "since 1066", "May 1998") or before AD / BC: flite's number
/// model reads some as cardinals ("In 1492 Columbus sailed." → "one thousand four hundred …").
bool ExpandYear(std::vector<Token>& tokens, std::size_t i) {
  const std::string_view c = tokens[i].core;
  if (c.size() != 4 || !IsInteger(c) || c[0] == '0') return false;
  const int value = std::stoi(std::string(c));
  if (value < 1000 || value > 2099) return false;
  const auto core = [&](std::size_t k) { return CoreAt(tokens, k); };
  const std::string next = Lower(core(i + 1));
  // "May 5, 1998": a day and its comma after a month.
  const bool dated = i > 1 && tokens[i - 1].trail == "," && IsInteger(core(i - 1)) && core(i - 1).size() <= 2 &&
                     tokens[i - 2].trail.empty() && Months().count(Lower(core(i - 2)));
  // "the summer of 1969", but not "a total of 1500".
  const bool of_a_time = i > 1 && Lower(core(i - 1)) == "of" && tokens[i - 1].trail.empty() &&
                         tokens[i - 2].trail.empty() && IsYearCue(core(i - 2)) && Lower(core(i - 2)) != "by";
  const bool cue = dated || of_a_time || (i > 0 && tokens[i - 1].trail.empty() && IsYearCue(core(i - 1))) ||
                   next == "ad" || next == "bc" || next == "bce" || next == "ce" || next == "a.d" || next == "b.c";
  if (!cue) return false;
  tokens[i].core = YearWords(value);
  return true;
}

/// Rewrites tokens in place; see NormaliseEnglishText.
void NormaliseTokens(std::vector<Token>& tokens) {
  using Rule = bool (*)(std::vector<Token>&, std::size_t);
  constexpr Rule kRules[] = {ExpandAbbreviation, ExpandLatinPhrase, ExpandCurrency, ExpandCents, ExpandNumberSign,
                             ExpandAmpersand,    ExpandUnit,        ExpandTimes,    ExpandYear};
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    if (tokens[i].dropped) continue;
    for (const Rule rule : kRules)
      if (rule(tokens, i)) break;
  }
}

}  // namespace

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
  for (std::size_t pos = 0; pos < out.size();) {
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

}  // namespace viaface::frontend
