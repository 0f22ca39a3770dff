// Internal: text cut into space-separated words, each split into its leading punctuation, its
// core and its trailing punctuation (English normalisation rewrites the cores; language
// detection reads them as romaji).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace viaface::frontend::detail {

struct Token {
  std::string lead, core, trail;  // e.g. "(", "Dr", ")."; lead + core + trail is the word
  bool dropped = false;           // merged into the token before it
};

/// The words between spaces (' ' only: callers turn tabs and newlines into spaces first);
/// lead is a run of " ' ( [ {, trail a run of " ' ) ] } , . ; : ! ?
std::vector<Token> Tokenise(std::string_view text);

}  // namespace viaface::frontend::detail
