// Language names and detection (language.h).
#include "viaface/frontend/language.h"

#include <algorithm>
#include <cstddef>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "text_characters.h"
#include "viaface/base/error.h"
#include "viaface/frontend/flite_speech.h"
#include "viaface/frontend/japanese_front_end.h"
#include "word_tokens.h"

namespace viaface::frontend {

using detail::Decode;
using detail::IsKana;
using detail::IsReadable;
using detail::Lower;
using detail::RejectUnreadable;
using detail::Token;
using detail::Tokenise;

namespace {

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
    std::size_t end = line.find_first_of(" \t(");
    if (end == std::string::npos) end = line.size();
    const std::string word = Lower(std::string_view(line).substr(0, end));
    if (words.count(word)) found.insert(word);
  }
  return found;
}

}  // namespace

std::string_view ToString(Language language) { return language == Language::kEnglish ? "en" : "ja"; }

Language LanguageFromString(std::string_view text) {
  if (text == "en") return Language::kEnglish;
  if (text == "ja") return Language::kJapanese;
  throw UsageError("--lang " + std::string(text) + ": expected en, ja or auto");
}

Language DetectLanguage(std::string_view text) {
  bool kana = false;
  for (std::size_t pos = 0; pos < text.size();) {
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

}  // namespace viaface::frontend
