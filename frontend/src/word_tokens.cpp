// Space-separated words and their punctuation (word_tokens.h).
#include "word_tokens.h"

#include <cstddef>
#include <utility>

namespace viaface::frontend::detail {

std::vector<Token> Tokenise(std::string_view text) {
  std::vector<Token> tokens;
  std::size_t pos = 0;
  while (pos < text.size()) {
    while (pos < text.size() && text[pos] == ' ') ++pos;
    if (pos == text.size()) break;
    std::size_t end = pos;
    while (end < text.size() && text[end] != ' ') ++end;
    std::string_view word = text.substr(pos, end - pos);
    Token token;
    std::size_t a = 0, b = word.size();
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

}  // namespace viaface::frontend::detail
