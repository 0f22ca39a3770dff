#include "viaface/corpus/textgrid.h"

#include <algorithm>
#include <cassert>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "label_text.h"
#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"
#include "viaface/base/file_reading.h"
#include "viaface/base/utf8.h"

namespace viaface::corpus {
namespace {

constexpr double kToleranceS = 1e-9;

// UTF-16 (BOM given or detected) to UTF-8. `begin` skips the BOM.
std::string DecodeUtf16(std::string_view bytes, size_t begin, bool big_endian, const std::string& name) {
  if ((bytes.size() - begin) % 2 != 0) {
    throw InputError(name, "byte " + std::to_string(bytes.size() - 1), "UTF-16 text ends in half a character (truncated)");
  }
  auto unit_at = [&](size_t i) {
    const auto hi = static_cast<unsigned char>(bytes[big_endian ? i : i + 1]);
    const auto lo = static_cast<unsigned char>(bytes[big_endian ? i + 1 : i]);
    return static_cast<uint32_t>(hi << 8 | lo);
  };
  std::string out;
  out.reserve((bytes.size() - begin) / 2);
  for (size_t i = begin; i < bytes.size(); i += 2) {
    uint32_t code = unit_at(i);
    if (code >= 0xd800 && code <= 0xdbff) {
      if (i + 3 >= bytes.size() || unit_at(i + 2) < 0xdc00 || unit_at(i + 2) > 0xdfff) {
        throw InputError(name, "byte " + std::to_string(i), "invalid UTF-16: unpaired high surrogate");
      }
      code = 0x10000 + ((code - 0xd800) << 10) + (unit_at(i + 2) - 0xdc00);
      i += 2;
    } else if (code >= 0xdc00 && code <= 0xdfff) {
      throw InputError(name, "byte " + std::to_string(i), "invalid UTF-16: unpaired low surrogate");
    } else if (code == 0) {
      throw InputError(name, "byte " + std::to_string(i), "NUL character in UTF-16 text");
    }
    base::AppendUtf8(out, code);
  }
  return out;
}

// The file's text as UTF-8, whatever of UTF-8 / UTF-16 LE / UTF-16 BE it was written in.
std::string DecodeText(std::string_view bytes, const std::string& name) {
  auto byte = [&](size_t i) { return static_cast<unsigned char>(bytes[i]); };
  if (bytes.size() >= 2 && byte(0) == 0xfe && byte(1) == 0xff) return DecodeUtf16(bytes, 2, true, name);
  if (bytes.size() >= 2 && byte(0) == 0xff && byte(1) == 0xfe) return DecodeUtf16(bytes, 2, false, name);
  // No BOM: ASCII text in UTF-16 has a NUL in every other byte.
  if (bytes.size() >= 2 && byte(0) == 0 && byte(1) != 0) return DecodeUtf16(bytes, 0, true, name);
  if (bytes.size() >= 2 && byte(0) != 0 && byte(1) == 0) return DecodeUtf16(bytes, 0, false, name);
  size_t begin = 0;
  if (bytes.size() >= 3 && byte(0) == 0xef && byte(1) == 0xbb && byte(2) == 0xbf) begin = 3;
  std::string_view text = bytes.substr(begin);
  const size_t bad = base::FindInvalidUtf8(text, /*nul_is_invalid=*/true);
  if (bad != std::string_view::npos) {
    throw InputError(name, "line " + std::to_string(detail::LineOfOffset(text, bad)),
                     "not UTF-8 or UTF-16 text (invalid byte at offset " + std::to_string(bad + begin) + ")");
  }
  return std::string(text);
}

struct Token {
  enum Kind { kNumber, kString, kFlag } kind;
  std::string text;  // string contents (unescaped), flag name, or the number as written
  int line = 0;
};

bool IsNumberStart(char c) { return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.'; }
bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

// Praat's text reader: numbers, "strings" and <flags> in order; the rest is decoration.
std::vector<Token> Tokenize(const std::string& text, const std::string& name) {
  std::vector<Token> tokens;
  int line = 1;
  size_t i = 0;
  const size_t n = text.size();
  while (i < n) {
    const char c = text[i];
    if (c == '\n') {
      ++line, ++i;
    } else if (IsSpace(c)) {
      ++i;
    } else if (c == '!') {  // comment to the end of the line
      while (i < n && text[i] != '\n') ++i;
    } else if (c == '"') {
      const int start_line = line;
      std::string value;
      ++i;
      for (;;) {
        if (i >= n) throw InputError(name, "line " + std::to_string(start_line), "unterminated string (truncated file?)");
        if (text[i] == '"') {
          if (i + 1 < n && text[i + 1] == '"') {
            value += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        if (text[i] == '\n') ++line;
        value += text[i++];
      }
      tokens.push_back({Token::kString, std::move(value), start_line});
    } else if (c == '<') {
      const size_t close = text.find('>', i);
      const size_t eol = text.find('\n', i);
      if (close == std::string::npos || (eol != std::string::npos && eol < close)) {
        throw InputError(name, "line " + std::to_string(line), "unterminated <flag>");
      }
      tokens.push_back({Token::kFlag, text.substr(i + 1, close - i - 1), line});
      i = close + 1;
    } else if (c == '[') {  // an index such as `item [1]:`
      while (i < n && text[i] != ']' && text[i] != '\n') ++i;
      if (i < n && text[i] == ']') ++i;
    } else if (IsNumberStart(c)) {
      const size_t begin = i;
      while (i < n && !IsSpace(text[i])) ++i;
      tokens.push_back({Token::kNumber, text.substr(begin, i - begin), line});
    } else {  // a word of decoration (`xmin`, `=`, `tiers?`, `item`)
      if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
        while (i < n && (std::isalnum(static_cast<unsigned char>(text[i])) || text[i] == '_')) ++i;
      } else {
        ++i;
      }
    }
  }
  return tokens;
}

class TokenReader {
 public:
  TokenReader(const std::vector<Token>& tokens, const std::string& name, int last_line)
      : tokens_(tokens), name_(name), last_line_(last_line) {}

  const Token& Next(const std::string& what) {
    if (pos_ >= tokens_.size()) {
      throw InputError(name_, "line " + std::to_string(last_line_), "file ends early (truncated?): expected " + what);
    }
    return tokens_[pos_++];
  }

  std::string String(const std::string& what) {
    const Token& token = Next(what);
    if (token.kind != Token::kString) Fail(token, "expected " + what + " (a \"string\"), found '" + token.text + "'");
    return token.text;
  }

  // A finite number.
  double Number(const std::string& what) {
    const Token& token = Next(what);
    if (token.kind != Token::kNumber) Fail(token, "expected " + what + " (a number), found '" + token.text + "'");
    std::string_view digits = token.text;
    if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
    double value = 0.0;
    const auto result = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (result.ec != std::errc() || result.ptr != digits.data() + digits.size()) {
      Fail(token, what + " '" + token.text + "' is not a number");
    }
    if (!std::isfinite(value)) Fail(token, what + " '" + token.text + "' is not finite");
    return value;
  }

  // A count of items, each at least `tokens_per_item` tokens long (so a corrupt count cannot
  // make us reserve more than the file holds).
  size_t Count(const std::string& what, size_t tokens_per_item) {
    const double value = Number(what);
    const Token& token = tokens_[pos_ - 1];
    if (value < 0 || value != std::floor(value)) Fail(token, what + " '" + token.text + "' is not a count");
    const size_t remaining = tokens_.size() - pos_;
    if (value > static_cast<double>(remaining / tokens_per_item)) {
      throw InputError(name_, "line " + std::to_string(token.line),
                       what + " " + token.text + " is more than the file holds (truncated?)");
    }
    return static_cast<size_t>(value);
  }

  const Token& Peek(const std::string& what) {
    const Token& token = Next(what);
    --pos_;
    return token;
  }

  int LineOfPrevious() const { return pos_ == 0 ? 1 : tokens_[pos_ - 1].line; }

  [[noreturn]] void Fail(const Token& token, const std::string& cause) const {
    throw InputError(name_, "line " + std::to_string(token.line), cause);
  }

 private:
  const std::vector<Token>& tokens_;
  const std::string& name_;
  int last_line_;
  size_t pos_ = 0;
};

std::string Quote(std::string_view text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

}  // namespace

Labels ParseTextGrid(std::string_view bytes, const std::string& name) {
  if (bytes.substr(0, 12) == "ooBinaryFile") {
    throw InputError(name, "byte 0", "binary TextGrid (ooBinaryFile): save it from Praat as a text file");
  }
  const std::string text = DecodeText(bytes, name);
  const std::vector<Token> tokens = Tokenize(text, name);
  TokenReader reader(tokens, name, detail::LineOfOffset(text, text.size()));

  const std::string file_type = reader.String("File type = \"ooTextFile\"");
  if (file_type == "Praat chronological TextGrid text file") {
    throw InputError(name, "line 1", "Praat's chronological TextGrid is not supported: save as a text file");
  }
  if (file_type != "ooTextFile" && file_type != "ooTextFile short") {
    throw InputError(name, "line " + std::to_string(reader.LineOfPrevious()),
                     "not a Praat text file: file type is \"" + file_type + "\", expected \"ooTextFile\"");
  }
  const std::string object_class = reader.String("Object class = \"TextGrid\"");
  if (object_class != "TextGrid") {
    throw InputError(name, "line " + std::to_string(reader.LineOfPrevious()),
                     "object class is \"" + object_class + "\", expected \"TextGrid\"");
  }

  Labels labels;
  labels.start_s = reader.Number("the grid's xmin");
  labels.end_s = reader.Number("the grid's xmax");
  if (labels.start_s > labels.end_s) {
    throw InputError(name, "line " + std::to_string(reader.LineOfPrevious()), "the grid's xmin is after its xmax");
  }
  const Token& tiers_flag = reader.Next("tiers? <exists> or <absent>");
  if (tiers_flag.kind != Token::kFlag || (tiers_flag.text != "exists" && tiers_flag.text != "absent")) {
    reader.Fail(tiers_flag, "expected tiers? <exists> or <absent>, found '" + tiers_flag.text + "'");
  }
  if (tiers_flag.text == "absent") return labels;

  const size_t tier_count = reader.Count("the number of tiers", 5);
  for (size_t t = 0; t < tier_count; ++t) {
    const std::string tier_what = "tier " + std::to_string(t + 1);
    const std::string tier_class = reader.String("the class of " + tier_what);
    const int tier_line = reader.LineOfPrevious();
    const std::string tier_name = reader.String("the name of " + tier_what);
    const std::string tier_label = "tier '" + tier_name + "'";
    const double tier_start_s = reader.Number("the xmin of " + tier_label);
    const double tier_end_s = reader.Number("the xmax of " + tier_label);
    const std::string tier_place = "line " + std::to_string(reader.LineOfPrevious());
    if (tier_start_s > tier_end_s) throw InputError(name, tier_place, tier_label + ": xmin is after xmax");
    if (tier_start_s < labels.start_s - kToleranceS || tier_end_s > labels.end_s + kToleranceS) {
      throw InputError(name, tier_place, tier_label + " reaches outside the grid's xmin … xmax");
    }
    if (tier_class == "IntervalTier") {
      const size_t count = reader.Count("the number of intervals of " + tier_label, 3);
      LabelTier tier;
      tier.name = tier_name;
      tier.labels.reserve(count);
      for (size_t i = 0; i < count; ++i) {
        const std::string what = tier_label + " interval " + std::to_string(i + 1);
        Label label;
        label.start_s = reader.Number("the xmin of " + what);
        label.end_s = reader.Number("the xmax of " + what);
        const std::string place = "line " + std::to_string(reader.LineOfPrevious());
        label.text = reader.String("the text of " + what);
        if (label.start_s > label.end_s) throw InputError(name, place, what + ": xmin is after xmax");
        if (label.start_s < tier_start_s - kToleranceS || label.end_s > tier_end_s + kToleranceS) {
          throw InputError(name, place, what + " reaches outside its tier's xmin … xmax");
        }
        tier.labels.push_back(std::move(label));
      }
      labels.tiers.push_back(std::move(tier));
    } else if (tier_class == "TextTier") {
      const size_t count = reader.Count("the number of points of " + tier_label, 2);
      for (size_t i = 0; i < count; ++i) {
        const std::string what = tier_label + " point " + std::to_string(i + 1);
        reader.Number("the time of " + what);
        reader.String("the mark of " + what);
      }
      labels.notes.push_back(tier_label + " (line " + std::to_string(tier_line) + "): point tier skipped");
    } else {
      throw InputError(name, "line " + std::to_string(tier_line),
                       tier_what + ": unknown tier class \"" + tier_class + "\" (expected IntervalTier or TextTier)");
    }
  }
  return labels;
}

Labels ReadTextGrid(const std::filesystem::path& path) {
  return ParseTextGrid(base::ReadWholeFile(path), path.string());
}

std::string FormatTextGrid(const Labels& labels, const TextGridWriteOptions& options) {
  double start_s = labels.start_s;
  double end_s = labels.end_s;
  for (const LabelTier& tier : labels.tiers) {
    for (const Label& label : tier.labels) {
      assert(std::isfinite(label.start_s) && std::isfinite(label.end_s) && "FormatTextGrid: non-finite time");
      start_s = std::min({start_s, label.start_s, label.end_s});
      end_s = std::max({end_s, label.start_s, label.end_s});
    }
  }
  assert(std::isfinite(start_s) && std::isfinite(end_s) && "FormatTextGrid: non-finite domain");
  const bool is_short = options.short_form;
  const std::string start = detail::FormatExact(start_s);
  const std::string end = detail::FormatExact(end_s);

  std::string out = "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n";
  auto field = [&](const char* indent, const char* key, const std::string& value) {
    if (is_short) {
      out += value + "\n";
    } else {
      out += std::string(indent) + key + " = " + value + " \n";
    }
  };
  field("", "xmin", start);
  field("", "xmax", end);
  out += is_short ? "<exists>\n" : "tiers? <exists> \n";
  field("", "size", std::to_string(labels.tiers.size()));
  if (!is_short) out += "item []: \n";
  for (size_t t = 0; t < labels.tiers.size(); ++t) {
    const LabelTier& tier = labels.tiers[t];
    std::vector<Label> intervals;
    double cursor_s = start_s;
    for (const Label& label : tier.labels) {
      if (options.fill_gaps && label.start_s > cursor_s) intervals.push_back({cursor_s, label.start_s, ""});
      intervals.push_back(label);
      cursor_s = std::max(cursor_s, label.end_s);
    }
    if (options.fill_gaps && cursor_s < end_s) intervals.push_back({cursor_s, end_s, ""});

    if (!is_short) out += "    item [" + std::to_string(t + 1) + "]:\n";
    field("        ", "class", "\"IntervalTier\"");
    field("        ", "name", Quote(tier.name));
    field("        ", "xmin", start);
    field("        ", "xmax", end);
    if (is_short) {
      out += std::to_string(intervals.size()) + "\n";
    } else {
      out += "        intervals: size = " + std::to_string(intervals.size()) + " \n";
    }
    for (size_t i = 0; i < intervals.size(); ++i) {
      if (!is_short) out += "        intervals [" + std::to_string(i + 1) + "]:\n";
      field("            ", "xmin", detail::FormatExact(intervals[i].start_s));
      field("            ", "xmax", detail::FormatExact(intervals[i].end_s));
      field("            ", "text", Quote(intervals[i].text));
    }
  }
  return out;
}

void WriteTextGrid(const std::filesystem::path& path, const Labels& labels, const TextGridWriteOptions& options) {
  base::WriteFileAtomically(path, FormatTextGrid(labels, options));
}

}  // namespace viaface::corpus
