// UTF-8, strictly (RFC 3629): the one decoder every reader and front end of ours uses, so that
// "valid text" means the same everywhere (no overlong forms, no UTF-16 surrogates, nothing past
// U+10FFFF).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace viaface::base {

/// One code point read at a byte offset: its value and its length in bytes (1–4); length 0
/// when the bytes there are not a well-formed UTF-8 sequence (or are cut off by the end).
struct Utf8CodePoint {
  char32_t code = 0;
  int length = 0;
};

/// Decodes the code point starting at text[pos] (pos < text.size()).
Utf8CodePoint DecodeUtf8(std::string_view text, std::size_t pos);

/// Byte offset of the first byte that does not start a well-formed sequence (with nul_is_invalid,
/// also of the first NUL, which no text format of ours allows); npos when the text is valid.
std::size_t FindInvalidUtf8(std::string_view text, bool nul_is_invalid = false);
inline bool IsValidUtf8(std::string_view text) { return FindInvalidUtf8(text) == std::string_view::npos; }

/// Appends code point `code` (at most U+10FFFF, not a surrogate) encoded as UTF-8.
void AppendUtf8(std::string& out, char32_t code);
std::string EncodeUtf8(char32_t code);

/// "U+00E9": how messages name a code point.
std::string CodePointName(char32_t code);

}  // namespace viaface::base
