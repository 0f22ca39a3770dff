#include "viaface/base/utf8.h"

#include <gtest/gtest.h>

#include <string>
#include <string_view>

namespace viaface::base {
namespace {

Utf8CodePoint Decode(std::string_view bytes) { return DecodeUtf8(bytes, 0); }

// Known answers at both ends of every length (RFC 3629 table 3.1).
TEST(Utf8, EveryLengthDecodesAtItsSmallestAndLargestCodePoint) {
  struct Case {
    std::string_view bytes;
    char32_t code;
  };
  const Case cases[] = {{std::string_view("\x00", 1), 0x0},  {"\x7F", 0x7F},
                        {"\xC2\x80", 0x80},                  {"\xDF\xBF", 0x7FF},
                        {"\xE0\xA0\x80", 0x800},             {"\xEF\xBF\xBF", 0xFFFF},
                        {"\xF0\x90\x80\x80", 0x10000},       {"\xF4\x8F\xBF\xBF", 0x10FFFF},
                        {"A", 'A'},                          {"\xC3\xA9", 0xE9},
                        {"\xE2\x82\xAC", 0x20AC},            {"\xF0\x9D\x84\x9E", 0x1D11E}};
  for (const Case& c : cases) {
    const Utf8CodePoint decoded = Decode(c.bytes);
    EXPECT_EQ(decoded.code, c.code) << CodePointName(c.code);
    EXPECT_EQ(decoded.length, static_cast<int>(c.bytes.size())) << CodePointName(c.code);
    EXPECT_EQ(EncodeUtf8(c.code), c.bytes) << CodePointName(c.code);
  }
}

TEST(Utf8, OverlongFormsAreRefused) {
  for (std::string_view overlong : {"\xC0\x80", "\xC1\xBF", "\xE0\x80\x80", "\xE0\x9F\xBF", "\xF0\x80\x80\x80",
                                    "\xF0\x8F\xBF\xBF"}) {
    EXPECT_EQ(Decode(overlong).length, 0) << overlong.size() << "-byte overlong form";
    EXPECT_EQ(FindInvalidUtf8(overlong), 0u);
  }
}

TEST(Utf8, Utf16SurrogatesAreRefusedAndTheirNeighboursKept) {
  EXPECT_EQ(Decode("\xED\xA0\x80").length, 0);  // U+D800
  EXPECT_EQ(Decode("\xED\xBF\xBF").length, 0);  // U+DFFF
  EXPECT_EQ(Decode("\xED\xA0\xBD\xED\xB8\x80").length, 0);  // CESU-8 pair for U+1F600
  EXPECT_EQ(Decode("\xED\x9F\xBF").code, 0xD7FFu);
  EXPECT_EQ(Decode("\xEE\x80\x80").code, 0xE000u);
}

TEST(Utf8, NothingPastU10FFFFDecodes) {
  EXPECT_EQ(Decode("\xF4\x90\x80\x80").length, 0);  // U+110000
  EXPECT_EQ(Decode("\xF7\xBF\xBF\xBF").length, 0);  // U+1FFFFF, the largest 4-byte pattern
  for (int lead = 0xF5; lead <= 0xFF; ++lead) {
    const std::string bytes = std::string(1, static_cast<char>(lead)) + "\x80\x80\x80\x80\x80";
    EXPECT_EQ(Decode(bytes).length, 0) << "lead byte " << lead;
  }
}

TEST(Utf8, TruncatedSequencesAndStrayContinuationBytesAreRefused) {
  EXPECT_EQ(Decode("\xC3").length, 0);
  EXPECT_EQ(Decode("\xE2\x82").length, 0);
  EXPECT_EQ(Decode("\xF0\x9D\x84").length, 0);
  EXPECT_EQ(Decode("\xE2\x82" "A").length, 0);  // a continuation byte replaced by ASCII
  EXPECT_EQ(Decode("\x80").length, 0);
  EXPECT_EQ(Decode("\xBF").length, 0);
  // FindInvalidUtf8 names the byte where the bad sequence starts.
  EXPECT_EQ(FindInvalidUtf8("caf\xC3\xA9 cr\xC3"), 8u);
  EXPECT_EQ(FindInvalidUtf8("ab\x80" "cd"), 2u);
  EXPECT_EQ(FindInvalidUtf8("\xE2\x82\xAC\xE2\x82"), 3u);
}

TEST(Utf8, ValidTextHasNoInvalidByteAndNulIsRefusedOnlyWhenAsked) {
  const std::string text = "na\xC3\xAFve \xE6\x97\xA5\xE6\x9C\xAC \xF0\x9F\x98\x80";
  EXPECT_EQ(FindInvalidUtf8(text), std::string_view::npos);
  EXPECT_TRUE(IsValidUtf8(text));
  EXPECT_TRUE(IsValidUtf8(""));
  const std::string_view with_nul("ab\0c", 4);
  EXPECT_EQ(FindInvalidUtf8(with_nul), std::string_view::npos);
  EXPECT_EQ(FindInvalidUtf8(with_nul, /*nul_is_invalid=*/true), 2u);
  EXPECT_FALSE(IsValidUtf8("ok \xFF"));
}

TEST(Utf8, EveryScalarValueSurvivesEncodeThenDecode) {
  int checked = 0;
  for (char32_t code = 0; code <= 0x10FFFF; ++code) {
    if (code >= 0xD800 && code <= 0xDFFF) continue;
    const std::string bytes = EncodeUtf8(code);
    const int expected_length = code < 0x80 ? 1 : code < 0x800 ? 2 : code < 0x10000 ? 3 : 4;
    const Utf8CodePoint decoded = Decode(bytes);
    if (decoded.code != code || decoded.length != expected_length || static_cast<int>(bytes.size()) != expected_length) {
      ADD_FAILURE() << CodePointName(code) << " came back as " << CodePointName(decoded.code) << ", length "
                    << decoded.length;
      break;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 0x110000 - 0x800);
  std::string appended = "x";
  AppendUtf8(appended, 0x1F600);
  EXPECT_EQ(appended, "x\xF0\x9F\x98\x80");
}

TEST(Utf8, CodePointsAreNamedWithAtLeastFourHexDigits) {
  EXPECT_EQ(CodePointName(0xE9), "U+00E9");
  EXPECT_EQ(CodePointName(0x20AC), "U+20AC");
  EXPECT_EQ(CodePointName(0x1F600), "U+1F600");
}

}  // namespace
}  // namespace viaface::base
