#include "viaface/frontend/text_chunking.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "viaface/base/error.h"
#include "viaface/frontend/japanese_front_end.h"

namespace viaface::frontend {
namespace {

TEST(Chunking, SplitsAtSentenceEndsAndBlankLines) {
  const auto chunks = frontend::SplitIntoChunks("One two. Three four! Five six? Seven\n\nEight\nnine.  \"Ten.\" Eleven");
  const std::vector<std::string> expected = {"One two.", "Three four!", "Five six?", "Seven", "Eight\nnine.",
                                             "\"Ten.\"", "Eleven"};
  EXPECT_EQ(chunks, expected);
}

TEST(Chunking, AbbreviationsInitialsAndDecimalsDoNotEndASentence) {
  const auto chunks = frontend::SplitIntoChunks(
      "Dr. Smith met Mr. Jones at 3.14 p.m. on St. Paul's Rd. He left. J. R. R. Tolkien wrote e.g. this, "
      "No. 5 etc. and more etc. Then the U.S.A. grew. Well... Yes.");
  const std::vector<std::string> expected = {"Dr. Smith met Mr. Jones at 3.14 p.m. on St. Paul's Rd.", "He left.",
                                             "J. R. R. Tolkien wrote e.g. this, No. 5 etc. and more etc.",
                                             "Then the U.S.A. grew.", "Well...", "Yes."};
  EXPECT_EQ(chunks, expected);
}

TEST(Chunking, JapaneseFullStopsEndSentences) {
  EXPECT_EQ(frontend::SplitIntoChunks("むかしむかし。あるところに！おじいさん？"),
            (std::vector<std::string>{"むかしむかし。", "あるところに！", "おじいさん？"}));
  EXPECT_EQ(frontend::SplitIntoChunks("mukashi mukashi. aru tokoro ni."),
            (std::vector<std::string>{"mukashi mukashi.", "aru tokoro ni."}));
}

TEST(Chunking, LongSentencesAreCutAtTheirLastCommaWithinTheLimit) {
  std::string text;
  for (int i = 1; i <= 50; ++i) text.append("w").append(std::to_string(i)).append(i == 12 || i == 30 ? ", " : " ");
  const auto chunks = frontend::SplitIntoChunks(text, 40);
  ASSERT_EQ(chunks.size(), 2u);
  EXPECT_TRUE(chunks[0].starts_with("w1 ")) << chunks[0];
  EXPECT_TRUE(chunks[0].ends_with(" w30,")) << chunks[0];
  EXPECT_TRUE(chunks[1].starts_with("w31 ")) << chunks[1];
  // Without commas: at the limit.
  std::string plain;
  for (int i = 1; i <= 100; ++i) plain += "word ";
  const auto cut = frontend::SplitIntoChunks(plain, 40);
  ASSERT_EQ(cut.size(), 3u);
  EXPECT_EQ(std::count(cut[0].begin(), cut[0].end(), ' '), 39);
  EXPECT_EQ(std::count(cut[2].begin(), cut[2].end(), ' '), 19);
  EXPECT_THROW(frontend::SplitIntoChunks("a b", 0), UsageError);
}

TEST(Chunking, KanaWithoutSpacesIsCutOnlyBeforeAFullSizeKana) {
  std::string text;
  for (int i = 0; i < 60; ++i) text += "きょうはがっこうへいきましょう";
  const auto chunks = frontend::SplitIntoChunks(text, 10);
  ASSERT_GT(chunks.size(), 10u);
  std::string joined;
  for (const std::string& chunk : chunks) {
    joined += chunk;
    EXPECT_LE(chunk.size(), 3u * 5u * 10u);  // 10 pieces of 3 kana (and a small kana or ー after) of 3 bytes
    EXPECT_NO_THROW(frontend::ParseJapanese(chunk)) << chunk;                // no chunk starts with ょ or ー
  }
  EXPECT_EQ(joined, text);
}

TEST(Chunking, PiecesWithNothingToSayAreDropped) {
  EXPECT_EQ(frontend::SplitIntoChunks("Hello. ... World. !?"), (std::vector<std::string>{"Hello.", "World."}));
  EXPECT_TRUE(frontend::SplitIntoChunks("").empty());
  EXPECT_TRUE(frontend::SplitIntoChunks("  ... !!\n\n 。、").empty());
}

}  // namespace
}  // namespace viaface::frontend
