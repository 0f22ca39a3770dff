#include "viaface/corpus/textgrid.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "test_assets.h"
#include "viaface/base/error.h"

namespace viaface::corpus {
namespace {

namespace fs = std::filesystem;

// The same grid in Praat's long and short text forms, with a point tier, an escaped quote,
// a non-ASCII label and a comment.
constexpr const char* kLongForm = R"(File type = "ooTextFile"
Object class = "TextGrid"

xmin = 0 
xmax = 1.5 
tiers? <exists> 
size = 3 
item []: 
    item [1]:
        class = "IntervalTier" 
        name = "phones" 
        xmin = 0 
        xmax = 1.5 
        intervals: size = 3 
        intervals [1]:
            xmin = 0 
            xmax = 0.4 
            text = "sil" 
        intervals [2]:
            xmin = 0.4 
            xmax = 0.95 
            text = "a""b" 
        intervals [3]:
            xmin = 0.95 
            xmax = 1.5 
            text = "" 
    item [2]:
        class = "TextTier" 
        name = "tones" 
        xmin = 0 
        xmax = 1.5 
        points: size = 1 
        points [1]:
            number = 0.7 
            mark = "H*" 
    item [3]:
        class = "IntervalTier" 
        name = "words" 
        xmin = 0 
        xmax = 1.5 
        intervals: size = 1 
        intervals [1]:
            xmin = 0 
            xmax = 1.5 
            text = "桃太郎" 
)";

constexpr const char* kShortForm = R"(File type = "ooTextFile"
Object class = "TextGrid"

0
1.5
<exists>
3
"IntervalTier"
"phones"
0
1.5
3
0
0.4
"sil"
0.4
0.95
"a""b"
0.95
1.5
""
"TextTier"
"tones"
0
1.5
1
0.7 ! a comment that the reader skips
"H*"
"IntervalTier"
"words"
0
1.5
1
0
1.5
"桃太郎"
)";

void ExpectSameLabels(const Labels& a, const Labels& b) {
  EXPECT_EQ(a.start_s, b.start_s);
  EXPECT_EQ(a.end_s, b.end_s);
  ASSERT_EQ(a.tiers.size(), b.tiers.size());
  for (size_t t = 0; t < a.tiers.size(); ++t) {
    EXPECT_EQ(a.tiers[t].name, b.tiers[t].name);
    ASSERT_EQ(a.tiers[t].labels.size(), b.tiers[t].labels.size()) << a.tiers[t].name;
    for (size_t i = 0; i < a.tiers[t].labels.size(); ++i) {
      EXPECT_EQ(a.tiers[t].labels[i].start_s, b.tiers[t].labels[i].start_s);
      EXPECT_EQ(a.tiers[t].labels[i].end_s, b.tiers[t].labels[i].end_s);
      EXPECT_EQ(a.tiers[t].labels[i].text, b.tiers[t].labels[i].text);
    }
  }
}

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// The InputError a parse throws, or a failure if it throws none.
InputError ParseError(const std::string& text) {
  try {
    ParseTextGrid(text, "bad.TextGrid");
  } catch (const InputError& error) {
    return error;
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return InputError("", "", "");
}

TEST(TextGridTest, LongFormReadsKnownContent) {
  const Labels labels = ParseTextGrid(kLongForm, "long.TextGrid");
  EXPECT_EQ(labels.start_s, 0.0);
  EXPECT_EQ(labels.end_s, 1.5);
  ASSERT_EQ(labels.tiers.size(), 2u);
  const LabelTier* phones = labels.Find("phones");
  ASSERT_NE(phones, nullptr);
  ASSERT_EQ(phones->labels.size(), 3u);
  EXPECT_EQ(phones->labels[0].text, "sil");
  EXPECT_EQ(phones->labels[1].start_s, 0.4);
  EXPECT_EQ(phones->labels[1].end_s, 0.95);
  EXPECT_EQ(phones->labels[1].text, "a\"b");
  EXPECT_EQ(phones->labels[2].text, "");
  ASSERT_NE(labels.Find("words"), nullptr);
  EXPECT_EQ(labels.Find("words")->labels.at(0).text, "桃太郎");
  EXPECT_EQ(labels.Find("tones"), nullptr);
  ASSERT_EQ(labels.notes.size(), 1u);
  EXPECT_NE(labels.notes[0].find("'tones' (line 28): point tier skipped"), std::string::npos) << labels.notes[0];
}

TEST(TextGridTest, LongAndShortFormsReadIdentically) {
  const Labels long_form = ParseTextGrid(kLongForm, "long.TextGrid");
  const Labels short_form = ParseTextGrid(kShortForm, "short.TextGrid");
  ExpectSameLabels(long_form, short_form);
  EXPECT_EQ(short_form.notes.size(), 1u);
}

TEST(TextGridTest, Utf16WithAndWithoutByteOrderMarkDecodes) {
  const std::string utf8 = kShortForm;
  // Encode to UTF-16 (every code point here is in the BMP).
  std::u16string units;
  for (size_t i = 0; i < utf8.size();) {
    const auto c = static_cast<unsigned char>(utf8[i]);
    char32_t code = c;
    int length = 1;
    if (c >= 0xe0) code = c & 0x0f, length = 3;
    else if (c >= 0xc0) code = c & 0x1f, length = 2;
    for (int k = 1; k < length; ++k) code = (code << 6) | (static_cast<unsigned char>(utf8[i + k]) & 0x3f);
    units.push_back(static_cast<char16_t>(code));
    i += length;
  }
  auto encode = [&](bool big_endian, bool bom) {
    std::string bytes;
    if (bom) bytes += big_endian ? "\xfe\xff" : "\xff\xfe";
    for (char16_t unit : units) {
      const char hi = static_cast<char>(unit >> 8), lo = static_cast<char>(unit & 0xff);
      bytes += big_endian ? hi : lo;
      bytes += big_endian ? lo : hi;
    }
    return bytes;
  };
  const Labels expected = ParseTextGrid(kShortForm, "utf8.TextGrid");
  ExpectSameLabels(ParseTextGrid(encode(true, true), "be.TextGrid"), expected);
  ExpectSameLabels(ParseTextGrid(encode(false, true), "le.TextGrid"), expected);
  ExpectSameLabels(ParseTextGrid(encode(false, false), "le-nobom.TextGrid"), expected);
  ExpectSameLabels(ParseTextGrid("\xef\xbb\xbf" + utf8, "bom.TextGrid"), expected);
  // An odd byte count is a truncated UTF-16 file.
  std::string odd = encode(true, true);
  odd.pop_back();
  EXPECT_THROW(ParseTextGrid(odd, "odd.TextGrid"), InputError);
}

TEST(TextGridTest, WriteThenReadIsIdenticalInBothForms) {
  const fs::path dir = testing::ScratchDir("textgrid-roundtrip");
  Labels labels;
  labels.start_s = 0.0;
  labels.end_s = 2.2;
  labels.tiers.push_back({"phones", {{0.0, 0.1 + 0.2, "sil"}, {0.1 + 0.2, 1.0 / 3.0, "p\"q"}, {1.0 / 3.0, 2.2, "ā"}}});
  labels.tiers.push_back({"words", {{0.0, 2.2, "word with spaces"}}});
  for (bool short_form : {false, true}) {
    const fs::path path = dir / (short_form ? "short.TextGrid" : "long.TextGrid");
    WriteTextGrid(path, labels, {.short_form = short_form});
    const Labels back = ReadTextGrid(path);
    ExpectSameLabels(back, labels);
    EXPECT_TRUE(back.notes.empty());
  }
  fs::remove_all(dir);
}

TEST(TextGridTest, WriterFillsGapsWithEmptyIntervalsAndKeepsOrder) {
  Labels labels;
  labels.start_s = 0.0;
  labels.end_s = 3.0;
  labels.tiers.push_back({"phones", {{0.5, 1.0, "a"}, {2.0, 2.5, "b"}}});
  const Labels back = ParseTextGrid(FormatTextGrid(labels), "gaps.TextGrid");
  ASSERT_EQ(back.tiers.size(), 1u);
  const auto& got = back.tiers[0].labels;
  ASSERT_EQ(got.size(), 5u);
  const double expected[][2] = {{0, 0.5}, {0.5, 1}, {1, 2}, {2, 2.5}, {2.5, 3}};
  const char* texts[] = {"", "a", "", "b", ""};
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].start_s, expected[i][0]);
    EXPECT_EQ(got[i].end_s, expected[i][1]);
    EXPECT_EQ(got[i].text, texts[i]);
  }
  // Without gap filling the labels come back alone.
  EXPECT_EQ(ParseTextGrid(FormatTextGrid(labels, {.fill_gaps = false}), "x.TextGrid").tiers[0].labels.size(), 2u);
}

TEST(TextGridTest, UnsortedAndOverlappingIntervalsAreKeptInFileOrder) {
  const std::string text =
      "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n0\n2\n<exists>\n1\n\"IntervalTier\"\n\"p\"\n0\n2\n3\n"
      "1\n2\n\"late\"\n0\n1.5\n\"early\"\n0.5\n1\n\"inside\"\n";
  const Labels labels = ParseTextGrid(text, "unsorted.TextGrid");
  ASSERT_EQ(labels.tiers.at(0).labels.size(), 3u);
  EXPECT_EQ(labels.tiers[0].labels[0].text, "late");
  EXPECT_EQ(labels.tiers[0].labels[1].text, "early");
  EXPECT_EQ(labels.tiers[0].labels[2].text, "inside");
}

TEST(TextGridTest, TruncatedFileAtEveryLineGivesInputErrorWithFileAndLine) {
  const std::string full = kLongForm;
  // Cut after each line in turn (every prefix that is not the whole file): never a crash,
  // always "bad.TextGrid: line N: …" — except prefixes that are complete grids.
  size_t pos = 0;
  int errors = 0;
  while ((pos = full.find('\n', pos + 1)) != std::string::npos && pos + 1 < full.size()) {
    const std::string prefix = full.substr(0, pos + 1);
    try {
      ParseTextGrid(prefix, "bad.TextGrid");
    } catch (const InputError& error) {
      ++errors;
      EXPECT_EQ(error.file(), "bad.TextGrid");
      EXPECT_EQ(error.place().rfind("line ", 0), 0u) << error.what();
      EXPECT_NE(std::string(error.what()).find("bad.TextGrid: line "), std::string::npos);
    }
  }
  EXPECT_GT(errors, 40);
}

TEST(TextGridTest, CorruptContentNamesTheLineAndCause) {
  const std::string head = "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n";
  {
    const InputError error = ParseError(head + "0\n1\n<exists>\n1\n\"IntervalTier\"\n\"p\"\n0\n1\n1\n0.5\n0.2\n\"x\"\n");
    EXPECT_EQ(error.place(), "line 13");
    EXPECT_NE(error.cause().find("xmin is after xmax"), std::string::npos) << error.what();
  }
  {
    const InputError error = ParseError(head + "0\n1\n<exists>\n1\n\"IntervalTier\"\n\"p\"\n0\n1\n1\n0.5\n1.5\n\"x\"\n");
    EXPECT_NE(error.cause().find("outside its tier"), std::string::npos) << error.what();
  }
  {
    const InputError error = ParseError(head + "0\n1\n<exists>\n1\n\"IntervalTier\"\n\"p\"\n0\n2\n0\n");
    EXPECT_EQ(error.place(), "line 10");
    EXPECT_NE(error.cause().find("outside the grid"), std::string::npos) << error.what();
  }
  {
    const InputError error = ParseError(head + "0\n1\n<exists>\n1\n\"IntervalTier\"\n\"p\"\n0\n1\n1\n--undefined--\n1\n\"x\"\n");
    EXPECT_EQ(error.place(), "line 12");
    EXPECT_NE(error.cause().find("not a number"), std::string::npos) << error.what();
  }
  {
    const InputError error = ParseError(head + "-inf\n1\n<exists>\n0\n");
    EXPECT_NE(error.cause().find("not finite"), std::string::npos) << error.what();
  }
  {
    const InputError error = ParseError(head + "0\n1\n<exists>\n999999999\n");
    EXPECT_EQ(error.place(), "line 6");
    EXPECT_NE(error.cause().find("more than the file holds"), std::string::npos) << error.what();
  }
  {
    const InputError error = ParseError(head + "0\n1\n<exists>\n1\n\"IntervalTier\"\n\"p\"\n0\n1\n1\n0\n1\n\"unterminated\n");
    EXPECT_EQ(error.place(), "line 14");
    EXPECT_NE(error.cause().find("unterminated string"), std::string::npos) << error.what();
  }
  {
    const InputError error = ParseError(head + "0\n1\n<exists>\n1\n\"PitchTier\"\n\"p\"\n0\n1\n0\n");
    EXPECT_NE(error.cause().find("unknown tier class"), std::string::npos) << error.what();
  }
  {
    const InputError error = ParseError("File type = \"ooTextFile\"\nObject class = \"Sound\"\n");
    EXPECT_EQ(error.place(), "line 2");
    EXPECT_NE(error.cause().find("expected \"TextGrid\""), std::string::npos) << error.what();
  }
  {
    const InputError error = ParseError(head + "0\n1\n<exists>\n1\n\"IntervalTier\"\n\"caf\xe9\"\n");
    EXPECT_EQ(error.place(), "line 8");
    EXPECT_NE(error.cause().find("not UTF-8"), std::string::npos) << error.what();
  }
  EXPECT_NE(ParseError("ooBinaryFile\x08TextGrid").cause().find("binary"), std::string::npos);
  EXPECT_NE(ParseError("\"Praat chronological TextGrid text file\"\n0 1\n").cause().find("chronological"),
            std::string::npos);
  EXPECT_NE(ParseError("").cause().find("ends early"), std::string::npos);
}

TEST(TextGridTest, AbsentTiersGiveAnEmptyGrid) {
  const Labels labels = ParseTextGrid("File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n0\n3\n<absent>\n", "x");
  EXPECT_EQ(labels.end_s, 3.0);
  EXPECT_TRUE(labels.tiers.empty());
}

TEST(TextGridTest, MissingFileNamesTheFile) {
  try {
    ReadTextGrid("/nonexistent/none.TextGrid");
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), "/nonexistent/none.TextGrid");
  }
}

TEST(TextGridTest, FailedWriteLeavesExistingFileUntouched) {
  const fs::path dir = testing::ScratchDir("textgrid-atomic");
  const fs::path path = dir / "x.TextGrid";
  WriteBytes(path, "old");
  EXPECT_THROW(WriteTextGrid(dir / "missing-folder" / "y.TextGrid", Labels{}), InputError);
  std::ifstream in(path);
  std::string content;
  std::getline(in, content);
  EXPECT_EQ(content, "old");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace viaface::corpus
