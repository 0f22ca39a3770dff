#include "viaface/frontend/japanese_front_end.h"

#include <cassert>
#include <map>
#include <set>
#include <string>

#include "viaface/base/error.h"
#include "viaface/base/utf8.h"

namespace viaface::frontend {
namespace {

struct Syllable {
  const char* romaji;  // Hepburn or Kunrei spelling
  const char* kana;    // hiragana
  const char* consonant;  // "" for a bare vowel
  const char* vowel;
};

// The mora table: every CV and palatalised CyV of modern Japanese, with Kunrei aliases
// (si ti tu hu zi di du sya tya zya …) listed after their Hepburn spelling; the first romaji of a
// kana is the one MoraeToHiragana never needs, the kana is what espeak-ng reads.
constexpr Syllable kSyllables[] = {
    {"a", "あ", "", "a"}, {"i", "い", "", "i"}, {"u", "う", "", "u"}, {"e", "え", "", "e"}, {"o", "お", "", "o"},
    {"ka", "か", "k", "a"}, {"ki", "き", "k", "i"}, {"ku", "く", "k", "u"}, {"ke", "け", "k", "e"}, {"ko", "こ", "k", "o"},
    {"sa", "さ", "s", "a"}, {"shi", "し", "sh", "i"}, {"si", "し", "sh", "i"}, {"su", "す", "s", "u"},
    {"se", "せ", "s", "e"}, {"so", "そ", "s", "o"},
    {"ta", "た", "t", "a"}, {"chi", "ち", "ch", "i"}, {"ti", "ち", "ch", "i"}, {"tsu", "つ", "ts", "u"},
    {"tu", "つ", "ts", "u"}, {"te", "て", "t", "e"}, {"to", "と", "t", "o"},
    {"na", "な", "n", "a"}, {"ni", "に", "n", "i"}, {"nu", "ぬ", "n", "u"}, {"ne", "ね", "n", "e"}, {"no", "の", "n", "o"},
    {"ha", "は", "h", "a"}, {"hi", "ひ", "h", "i"}, {"fu", "ふ", "f", "u"}, {"hu", "ふ", "f", "u"},
    {"he", "へ", "h", "e"}, {"ho", "ほ", "h", "o"},
    {"ma", "ま", "m", "a"}, {"mi", "み", "m", "i"}, {"mu", "む", "m", "u"}, {"me", "め", "m", "e"}, {"mo", "も", "m", "o"},
    {"ya", "や", "y", "a"}, {"yu", "ゆ", "y", "u"}, {"yo", "よ", "y", "o"},
    {"ra", "ら", "r", "a"}, {"ri", "り", "r", "i"}, {"ru", "る", "r", "u"}, {"re", "れ", "r", "e"}, {"ro", "ろ", "r", "o"},
    {"wa", "わ", "w", "a"}, {"wo", "を", "", "o"},
    {"ga", "が", "g", "a"}, {"gi", "ぎ", "g", "i"}, {"gu", "ぐ", "g", "u"}, {"ge", "げ", "g", "e"}, {"go", "ご", "g", "o"},
    {"za", "ざ", "z", "a"}, {"ji", "じ", "j", "i"}, {"zi", "じ", "j", "i"}, {"zu", "ず", "z", "u"},
    {"ze", "ぜ", "z", "e"}, {"zo", "ぞ", "z", "o"},
    {"da", "だ", "d", "a"}, {"di", "ぢ", "j", "i"}, {"du", "づ", "z", "u"}, {"de", "で", "d", "e"}, {"do", "ど", "d", "o"},
    {"ba", "ば", "b", "a"}, {"bi", "び", "b", "i"}, {"bu", "ぶ", "b", "u"}, {"be", "べ", "b", "e"}, {"bo", "ぼ", "b", "o"},
    {"pa", "ぱ", "p", "a"}, {"pi", "ぴ", "p", "i"}, {"pu", "ぷ", "p", "u"}, {"pe", "ぺ", "p", "e"}, {"po", "ぽ", "p", "o"},
    {"kya", "きゃ", "ky", "a"}, {"kyu", "きゅ", "ky", "u"}, {"kyo", "きょ", "ky", "o"},
    {"sha", "しゃ", "sh", "a"}, {"shu", "しゅ", "sh", "u"}, {"sho", "しょ", "sh", "o"}, {"she", "しぇ", "sh", "e"},
    {"sya", "しゃ", "sh", "a"}, {"syu", "しゅ", "sh", "u"}, {"syo", "しょ", "sh", "o"},
    {"cha", "ちゃ", "ch", "a"}, {"chu", "ちゅ", "ch", "u"}, {"cho", "ちょ", "ch", "o"}, {"che", "ちぇ", "ch", "e"},
    {"tya", "ちゃ", "ch", "a"}, {"tyu", "ちゅ", "ch", "u"}, {"tyo", "ちょ", "ch", "o"},
    {"nya", "にゃ", "ny", "a"}, {"nyu", "にゅ", "ny", "u"}, {"nyo", "にょ", "ny", "o"},
    {"hya", "ひゃ", "hy", "a"}, {"hyu", "ひゅ", "hy", "u"}, {"hyo", "ひょ", "hy", "o"},
    {"mya", "みゃ", "my", "a"}, {"myu", "みゅ", "my", "u"}, {"myo", "みょ", "my", "o"},
    {"rya", "りゃ", "ry", "a"}, {"ryu", "りゅ", "ry", "u"}, {"ryo", "りょ", "ry", "o"},
    {"gya", "ぎゃ", "gy", "a"}, {"gyu", "ぎゅ", "gy", "u"}, {"gyo", "ぎょ", "gy", "o"},
    {"ja", "じゃ", "j", "a"}, {"ju", "じゅ", "j", "u"}, {"jo", "じょ", "j", "o"}, {"je", "じぇ", "j", "e"},
    {"zya", "じゃ", "j", "a"}, {"zyu", "じゅ", "j", "u"}, {"zyo", "じょ", "j", "o"},
    {"bya", "びゃ", "by", "a"}, {"byu", "びゅ", "by", "u"}, {"byo", "びょ", "by", "o"},
    {"pya", "ぴゃ", "py", "a"}, {"pyu", "ぴゅ", "py", "u"}, {"pyo", "ぴょ", "py", "o"},
    {"fa", "ふぁ", "f", "a"}, {"fi", "ふぃ", "f", "i"}, {"fe", "ふぇ", "f", "e"}, {"fo", "ふぉ", "f", "o"},
};

const std::map<std::string, const Syllable*>& RomajiTable() {
  static const auto table = [] {
    std::map<std::string, const Syllable*> t;
    for (const Syllable& s : kSyllables) t.emplace(s.romaji, &s);
    return t;
  }();
  return table;
}

const std::map<std::string, const Syllable*>& KanaTable() {
  static const auto table = [] {
    std::map<std::string, const Syllable*> t;
    for (const Syllable& s : kSyllables) t.emplace(s.kana, &s);  // first (Hepburn) entry wins
    return t;
  }();
  return table;
}

// One UTF-8 code point at text[pos] (base::DecodeUtf8); returns its length (0 on invalid UTF-8).
int DecodeUtf8(std::string_view text, size_t pos, char32_t* code) {
  const base::Utf8CodePoint c = base::DecodeUtf8(text, pos);
  *code = c.code;
  return c.length;
}

using base::EncodeUtf8;

bool IsPauseMark(char32_t c) {
  return c == U'、' || c == U'。' || c == U',' || c == U'.' || c == U'!' || c == U'?' || c == U'！' ||
         c == U'？' || c == U'，' || c == U'．' || c == U';' || c == U':';
}
bool IsSpace(char32_t c) { return c == U' ' || c == U'\t' || c == U'\u3000' || c == U'\r' || c == U'\n'; }
bool IsIgnorable(char32_t c) {
  return c == U'"' || c == U'\'' || c == U'-' || c == U'「' || c == U'」' || c == U'『' || c == U'』' ||
         c == U'(' || c == U')' || c == U'・';
}
bool IsSmallKana(char32_t c) {
  return c == U'ゃ' || c == U'ゅ' || c == U'ょ' || c == U'ぁ' || c == U'ぃ' || c == U'ぅ' || c == U'ぇ' || c == U'ぉ';
}

// Macron and circumflex vowels of romaji (Hepburn ō, Kunrei ô): the vowel, or 0.
char MacronVowel(char32_t c) {
  switch (c) {
    case U'ā': case U'â': case U'Ā': case U'Â': return 'a';
    case U'ī': case U'î': case U'Ī': case U'Î': return 'i';
    case U'ū': case U'û': case U'Ū': case U'Û': return 'u';
    case U'ē': case U'ê': case U'Ē': case U'Ê': return 'e';
    case U'ō': case U'ô': case U'Ō': case U'Ô': return 'o';
    default: return 0;
  }
}

bool IsVowel(char c) { return c == 'a' || c == 'i' || c == 'u' || c == 'e' || c == 'o'; }

class Parser {
 public:
  explicit Parser(std::string_view text) : text_(text) {}

  std::vector<Mora> Run() {
    size_t pos = 0;
    while (pos < text_.size()) {
      char32_t c = 0;
      const int length = DecodeUtf8(text_, pos, &c);
      if (length == 0) Fail(pos, "invalid UTF-8");
      if (IsSpace(c)) {
        previous_vowel_.clear();  // no long vowel across a word boundary
        word_start_ = true;
        pos += length;
      } else if (IsPauseMark(c)) {
        if (morae_.empty() || !morae_.back().pause()) morae_.push_back({"、", {"pau"}});
        previous_vowel_.clear();
        pos += length;
      } else if (IsIgnorable(c)) {
        pos += length;
      } else if (c < 0x80) {
        pos = ParseRomaji(pos);
      } else if (const char v = MacronVowel(c)) {
        AddSyllable(RomajiTable().at(std::string(1, v)), pos);
        AddLong(pos);
        pos += length;
      } else if ((c >= 0x3041 && c <= 0x3096) || (c >= 0x30A1 && c <= 0x30F6) || c == U'ー') {
        pos = ParseKana(pos);
      } else {
        Fail(pos, "cannot read '" + std::string(text_.substr(pos, length)) + "' (kanji are not supported; use kana or romaji)");
      }
    }
    return morae_;
  }

 private:
  [[noreturn]] void Fail(size_t pos, const std::string& cause) const {
    throw InputError("japanese text", "byte " + std::to_string(pos), cause);
  }

  void AddSyllable(const Syllable* s, size_t pos) {
    // A bare vowel repeating the previous one (aa, ii, おお …) or u after o (ou, おう) lengthens it.
    if (s->consonant[0] == '\0' && !previous_vowel_.empty() && std::string(s->romaji) != "wo" &&
        (previous_vowel_ == s->vowel || (previous_vowel_ == "o" && std::string(s->vowel) == "u"))) {
      Push({s->kana, {":"}});
      previous_vowel_.clear();  // ooo is o: + o
      return;
    }
    (void)pos;
    Mora mora{s->kana, {}};
    if (s->consonant[0] != '\0') mora.phonemes.emplace_back(s->consonant);
    mora.phonemes.emplace_back(s->vowel);
    Push(std::move(mora));
    previous_vowel_ = s->vowel;
  }

  void AddLong(size_t pos) {
    if (morae_.empty() || morae_.back().phonemes.empty() || !IsVowel(morae_.back().phonemes.back()[0]) ||
        morae_.back().phonemes.back().size() != 1)
      Fail(pos, "a long-vowel mark with no vowel before it");
    Push({"ー", {":"}});
    previous_vowel_.clear();
  }

  size_t ParseRomaji(size_t pos) {
    // Up to 4 letters, a macron vowel (ō) read as its base letter plus a long mark.
    std::string lower;
    std::vector<size_t> ends;  // byte offset after each letter of `lower`
    int macron_at = -1;
    for (size_t i = pos; i < text_.size() && lower.size() < 4;) {
      const char ch = text_[i];
      if (static_cast<unsigned char>(ch) >= 0x80) {
        char32_t c = 0;
        const int length = DecodeUtf8(text_, i, &c);
        const char v = length > 0 ? MacronVowel(c) : 0;
        if (v == 0) break;
        macron_at = static_cast<int>(lower.size());
        lower += v;
        ends.push_back(i + length);
        break;
      }
      lower += static_cast<char>(ch >= 'A' && ch <= 'Z' ? ch - 'A' + 'a' : ch);
      ends.push_back(++i);
    }
    if (lower.empty() || !(lower[0] >= 'a' && lower[0] <= 'z'))
      Fail(pos, "unexpected character '" + std::string(text_.substr(pos, 1)) + "'");
    // Moraic n: "n'" or n not followed by a vowel or y (Hepburn and Kunrei agree).
    if (lower[0] == 'n') {
      if (lower.size() >= 2 && lower[1] == '\'') {
        AddN();
        return pos + 2;
      }
      if (lower.size() == 1 || !(IsVowel(lower[1]) || lower[1] == 'y')) {
        AddN();
        return pos + 1;
      }
    }
    // Geminate: a doubled consonant (kk, ss, tt, pp …) or "tch" (Hepburn matcha).
    if (lower.size() >= 2 && !IsVowel(lower[0]) && lower[0] != 'n' &&
        (lower[1] == lower[0] || (lower[0] == 't' && lower[1] == 'c'))) {
      Push({"っ", {"Q"}});
      previous_vowel_.clear();
      return pos + 1;
    }
    for (size_t length = std::min<size_t>(3, lower.size()); length >= 1; --length) {
      const auto it = RomajiTable().find(lower.substr(0, length));
      if (it != RomajiTable().end()) {
        AddSyllable(it->second, pos);
        if (macron_at == static_cast<int>(length) - 1) AddLong(pos);
        return ends[length - 1];
      }
    }
    Fail(pos, "no romaji syllable starts with '" + lower.substr(0, std::min<size_t>(3, lower.size())) + "'");
  }

  void AddN() {
    Push({"ん", {"N"}});
    previous_vowel_.clear();
  }

  size_t ParseKana(size_t pos) {
    char32_t c = 0;
    int length = DecodeUtf8(text_, pos, &c);
    if (c == U'ー') {
      AddLong(pos);
      return pos + length;
    }
    if (c >= 0x30A1 && c <= 0x30F6) c -= 0x60;  // katakana → hiragana
    if (c == U'っ') {
      Push({"っ", {"Q"}});
      previous_vowel_.clear();
      return pos + length;
    }
    if (c == U'ん') {
      AddN();
      return pos + length;
    }
    std::string kana = EncodeUtf8(c);
    size_t next = pos + length;
    char32_t small = 0;
    if (next < text_.size()) {
      const int small_length = DecodeUtf8(text_, next, &small);
      if (small_length > 0) {
        if (small >= 0x30A1 && small <= 0x30F6) small -= 0x60;
        if (IsSmallKana(small) && KanaTable().count(kana + EncodeUtf8(small))) {
          kana += EncodeUtf8(small);
          next += small_length;
        }
      }
    }
    const auto it = KanaTable().find(kana);
    if (it == KanaTable().end()) Fail(pos, "cannot read the kana '" + kana + "'");
    AddSyllable(it->second, pos);
    return next;
  }

  void Push(Mora mora) {
    mora.word_start = word_start_ && !morae_.empty();
    word_start_ = false;
    morae_.push_back(std::move(mora));
  }

  std::string_view text_;
  bool word_start_ = false;
  std::vector<Mora> morae_;
  std::string previous_vowel_;
};

}  // namespace

std::vector<Mora> ParseJapanese(std::string_view text) { return Parser(text).Run(); }

std::string MoraeToHiragana(const std::vector<Mora>& morae) {
  std::string out;
  for (const Mora& mora : morae) {
    if (mora.word_start) out += ' ';
    out += mora.kana;
  }
  return out;
}

std::vector<std::string> MoraePhonemes(const std::vector<Mora>& morae) {
  std::vector<std::string> phonemes;
  for (const Mora& mora : morae) {
    if (mora.phonemes.size() == 1 && mora.phonemes[0] == ":") {
      assert(!phonemes.empty() && phonemes.back().size() == 1);
      phonemes.back() += ":";
      continue;
    }
    for (const std::string& p : mora.phonemes) phonemes.push_back(p);
  }
  return phonemes;
}

std::vector<std::string> JapanesePhonemeInventory() {
  std::set<std::string> phonemes{"N", "Q", "pau"};
  for (const Syllable& s : kSyllables) {
    if (s.consonant[0] != '\0') phonemes.insert(s.consonant);
    phonemes.insert(s.vowel);
    phonemes.insert(std::string(s.vowel) + ":");
  }
  return {phonemes.begin(), phonemes.end()};
}

std::vector<PhoneSegment> MoraTimedPhones(const std::vector<Mora>& morae, const MoraTimingOptions& options) {
  assert(options.morae_per_minute > 0 && options.consonant_share > 0 && options.consonant_share < 1);
  const double mora_s = 60.0 / options.morae_per_minute;
  std::vector<PhoneSegment> phones;
  double t = 0.0;
  const auto add = [&](const std::string& phone, double duration_s) {
    phones.push_back({phone, t, t + duration_s});
    t += duration_s;
  };
  add("pau", options.edge_pause_s);
  for (const Mora& mora : morae) {
    if (mora.pause()) {
      if (phones.back().phone == "pau") continue;
      add("pau", options.pause_s);
    } else if (mora.phonemes.size() == 1 && mora.phonemes[0] == ":") {
      phones.back().phone += ":";
      phones.back().end_s += mora_s;
      t += mora_s;
    } else if (mora.phonemes.size() == 2) {
      add(mora.phonemes[0], mora_s * options.consonant_share);
      add(mora.phonemes[1], mora_s * (1.0 - options.consonant_share));
    } else {
      add(mora.phonemes[0], mora_s);
    }
  }
  if (phones.back().phone == "pau") {
    phones.back().end_s = phones.back().start_s + options.edge_pause_s;
  } else {
    add("pau", options.edge_pause_s);
  }
  return phones;
}

std::vector<JapaneseWord> JapaneseWords(std::string_view text) {
  std::vector<JapaneseWord> words;
  int mora = 0;
  const std::vector<Mora> all = ParseJapanese(text);
  // Re-parse word by word (spaces and punctuation split words); pauses count as morae.
  size_t pos = 0;
  while (pos < text.size()) {
    size_t end = pos;
    std::string word;
    char32_t c = 0;
    while (end < text.size()) {
      const int length = DecodeUtf8(text, end, &c);
      if (length == 0) break;
      if (IsSpace(c) || IsPauseMark(c)) break;
      end += length;
    }
    if (end > pos) {
      const std::string piece(text.substr(pos, end - pos));
      const int count = static_cast<int>(ParseJapanese(piece).size());
      if (count > 0) words.push_back({piece, mora, count});
      mora += count;
      pos = end;
    } else {
      const int length = std::max(1, DecodeUtf8(text, pos, &c));
      if (IsPauseMark(c) && mora < static_cast<int>(all.size()) && all[mora].pause()) ++mora;
      pos += length;
    }
  }
  return words;
}

}  // namespace viaface::frontend
