// Text cut into chunks of whole sentences, a few dozen words at most, so that a text of any
// length is spoken and rendered as a stream.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace viaface::frontend {

/// Splits text into chunks at sentence ends (. ! ? 。！？ and blank lines), each at most
/// max_words words (a longer sentence is cut at its last comma, else at max_words), so a long
/// text is synthesised in a stream. A '.' ends a sentence only before a space or the end, and
/// not after an abbreviation that never ends one (Dr. Mr. Mrs. Ms. Prof. St. Mt. e.g. i.e. vs.,
/// No. / Jan. … before a number, initials "J." and "U.S.A."); etc. Inc. Jr. … end one when the
/// next word is capitalised. Kana written without spaces count one word per 3 kana (cut only
/// before a full-size kana). Chunks with nothing to say (only spaces or punctuation) are
/// dropped, so an empty result means the text has nothing to say. Throws InputError for invalid
/// UTF-8, UsageError for max_words < 1.
std::vector<std::string> SplitIntoChunks(std::string_view text, int max_words = 40);

}  // namespace viaface::frontend
