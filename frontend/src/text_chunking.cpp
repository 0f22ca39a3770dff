// Sentence chunking for streaming (text_chunking.h): the text is cut into pieces (words, or 3
// kana of a kana run) that know whether a comma or a sentence end follows them; chunks are
// runs of pieces.
#include "viaface/frontend/text_chunking.h"

#include <cstddef>
#include <set>
#include <utility>

#include "text_characters.h"
#include "viaface/base/error.h"

namespace viaface::frontend {

using detail::Decode;
using detail::HasSomethingToSay;
using detail::IsAsciiDigit;
using detail::IsAsciiLetter;
using detail::IsKana;
using detail::Lower;

namespace {

/// A unit of word counting: a whitespace-separated word, or 3 kana of a kana run (Japanese is
/// written without spaces), as a byte range of the text.
struct Piece {
  std::size_t begin = 0, end = 0;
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
std::string WordBefore(std::string_view text, std::size_t dot) {
  std::size_t start = dot;
  while (start > 0 && !IsSpaceChar(static_cast<unsigned char>(text[start - 1]))) --start;
  while (start < dot && std::string_view("\"'([{").find(text[start]) != std::string_view::npos) ++start;
  return Lower(text.substr(start, dot - start));
}

/// The first non-space character after `pos` (0 at the end) and whether it starts a number.
char NextVisible(std::string_view text, std::size_t pos) {
  while (pos < text.size() && IsSpaceChar(static_cast<unsigned char>(text[pos]))) ++pos;
  while (pos < text.size() && std::string_view("\"'([{").find(text[pos]) != std::string_view::npos) ++pos;
  return pos < text.size() ? text[pos] : '\0';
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

bool IsComma(char32_t c) {
  return c == ',' || c == ';' || c == ':' || c == U'、' || c == U'，' || c == U'；' || c == U'：';
}

/// Cuts a text into its Pieces, marking the commas and the sentence ends.
class PieceCutter {
 public:
  explicit PieceCutter(std::string_view text) : text_(text) {}
  std::vector<Piece> Cut();

 private:
  void Close(std::size_t end);
  /// A space character at pos: the open piece ends there; a blank line ends the sentence.
  void Space(std::size_t pos, char32_t c);
  /// The end of the run of stops and closing quotes from pos ("?!", "...", ".\"").
  std::size_t StopRunEnd(std::size_t pos) const;
  /// Whether the Latin stop c just before pos, its run ending at `after`, ends a sentence.
  bool LatinStopEndsSentence(char32_t c, std::size_t pos, std::size_t after) const;

  std::string_view text_;
  std::vector<Piece> pieces_;
  bool open_ = false;
  int kana_in_piece_ = 0;
};

std::vector<Piece> PieceCutter::Cut() {
  for (std::size_t pos = 0; pos < text_.size();) {
    char32_t c = 0;
    const int length = Decode(text_, pos, &c);
    if (IsSpaceChar(c)) {
      Space(pos, c);
      pos += length;
      continue;
    }
    // A kana run is cut every 3 kana, never before a small kana or the long mark (they belong
    // to the kana before them).
    if (open_ && IsKana(c) && kana_in_piece_ >= 3 && !IsSmallOrLong(c)) Close(pos);
    if (!open_) {
      pieces_.push_back({pos, pos, false, false});
      open_ = true;
    }
    if (IsKana(c)) ++kana_in_piece_;
    pos += length;
    pieces_.back().end = pos;
    pieces_.back().comma = IsComma(c);
    const bool full_stop = c == U'。' || c == U'！' || c == U'？' || c == U'．';
    const bool latin_stop = c == '.' || c == '!' || c == '?';
    if (!full_stop && !latin_stop) continue;
    const std::size_t after = StopRunEnd(pos);
    if (latin_stop && !LatinStopEndsSentence(c, pos, after)) continue;
    pos = after;
    pieces_.back().end = pos;
    pieces_.back().comma = false;
    pieces_.back().sentence_end = true;
    Close(pos);
  }
  Close(text_.size());
  return std::move(pieces_);
}

void PieceCutter::Close(std::size_t end) {
  if (!open_) return;
  pieces_.back().end = end;
  open_ = false;
  kana_in_piece_ = 0;
}

void PieceCutter::Space(std::size_t pos, char32_t c) {
  Close(pos);
  if (c != '\n') return;
  std::size_t next = pos + 1;
  while (next < text_.size() && (text_[next] == ' ' || text_[next] == '\t' || text_[next] == '\r')) ++next;
  if (next < text_.size() && text_[next] == '\n' && !pieces_.empty()) pieces_.back().sentence_end = true;
}

std::size_t PieceCutter::StopRunEnd(std::size_t pos) const {
  while (pos < text_.size()) {
    char32_t d = 0;
    const int length = Decode(text_, pos, &d);
    if (d != '.' && d != '!' && d != '?' && d != U'。' && d != U'！' && d != U'？' && !IsClosing(d)) break;
    pos += length;
  }
  return pos;
}

bool PieceCutter::LatinStopEndsSentence(char32_t c, std::size_t pos, std::size_t after) const {
  // Only before a space or the end ("3.14", "U.S.A" go on), and not after an abbreviation.
  if (after < text_.size()) {
    char32_t d = 0;
    Decode(text_, after, &d);
    if (!IsSpaceChar(d)) return false;
  }
  if (c != '.' || after != pos) return true;
  const std::string word = WordBefore(text_, pos - 1);
  const char next = NextVisible(text_, after);
  if (word.size() == 1 && IsAsciiLetter(word[0])) return false;       // an initial: "J. Smith"
  if (word.size() >= 3 && word[word.size() - 2] == '.') return false;  // "U.S.A."
  if (NeverEndsSentence(word, IsAsciiDigit(next) || next == '#')) return false;
  return !(MayEndSentence(word) && next != '\0' && !(next >= 'A' && next <= 'Z'));
}

}  // namespace

std::vector<std::string> SplitIntoChunks(std::string_view text, int max_words) {
  if (max_words < 1) throw UsageError("chunk length " + std::to_string(max_words) + ": must be at least 1 word");
  const std::vector<Piece> pieces = PieceCutter(text).Cut();
  std::vector<std::string> chunks;
  const auto emit = [&](std::size_t first, std::size_t last) {  // pieces [first, last]
    std::string chunk(text.substr(pieces[first].begin, pieces[last].end - pieces[first].begin));
    if (HasSomethingToSay(chunk)) chunks.push_back(std::move(chunk));
  };
  std::size_t first = 0;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const std::size_t count = i - first + 1;
    if (pieces[i].sentence_end || i + 1 == pieces.size()) {
      emit(first, i);
      first = i + 1;
    } else if (count == static_cast<std::size_t>(max_words)) {
      // Over-long sentence: cut after its last comma within the limit, else at the limit.
      std::size_t cut = i;
      for (std::size_t k = i; k > first; --k)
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

}  // namespace viaface::frontend
