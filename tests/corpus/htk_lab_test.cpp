#include "viaface/corpus/htk_lab.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "test_assets.h"
#include "viaface/base/error.h"

namespace viaface::corpus {
namespace {

namespace fs = std::filesystem;

InputError ParseError(const std::string& text) {
  try {
    ParseHtkLab(text, "bad.lab");
  } catch (const InputError& error) {
    return error;
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return InputError("", "", "");
}

TEST(HtkLabTest, SecondsFileReadsKnownLabels) {
  const LabelTier tier = ParseHtkLab("0 0.25 sil\r\n0.25 0.28 breath\n\n0.28\t0.35  sil\n", "a.lab");
  EXPECT_EQ(tier.name, "phones");
  ASSERT_EQ(tier.labels.size(), 3u);
  EXPECT_EQ(tier.labels[1].start_s, 0.25);
  EXPECT_EQ(tier.labels[1].end_s, 0.28);
  EXPECT_EQ(tier.labels[1].text, "breath");
  EXPECT_EQ(tier.labels[2].start_s, 0.28);
  EXPECT_EQ(tier.labels[2].text, "sil");
}

TEST(HtkLabTest, HundredNanosecondIntegersAreDetectedAndScaled) {
  // HTK: 100-ns units, with an optional score field that is ignored.
  const LabelTier tier = ParseHtkLab("0 2500000 sil\n2500000 2800000 b -53.2\n2800000 35000000 iy\n", "htk.lab");
  ASSERT_EQ(tier.labels.size(), 3u);
  EXPECT_EQ(tier.labels[0].end_s, 0.25);
  EXPECT_EQ(tier.labels[1].start_s, 0.25);
  EXPECT_EQ(tier.labels[1].end_s, 0.28);
  EXPECT_EQ(tier.labels[1].text, "b");
  EXPECT_EQ(tier.labels[2].end_s, 3.5);
}

TEST(HtkLabTest, SmallIntegersAreSecondsAndTheUnitCanBeForced) {
  // All integers but below 1000: seconds by the documented rule.
  EXPECT_EQ(ParseHtkLab("0 3 sil\n", "s.lab").labels.at(0).end_s, 3.0);
  EXPECT_EQ(ParseHtkLab("0 3 sil\n", "s.lab", {.unit = LabTimeUnit::kHundredNanos}).labels.at(0).end_s, 3e-7);
  EXPECT_EQ(ParseHtkLab("0 2500000 sil\n", "s.lab", {.unit = LabTimeUnit::kSeconds}).labels.at(0).end_s, 2500000.0);
  // One decimal point anywhere makes the whole file seconds.
  const LabelTier mixed = ParseHtkLab("0 1500 a\n1500 1500.5 b\n", "m.lab");
  EXPECT_EQ(mixed.labels.at(0).end_s, 1500.0);
}

TEST(HtkLabTest, StrayCarriageReturnSeparatesFieldsSoTheLabelWritesBack) {
  // Found by lab_fuzz: a '\r' inside a line used to end up in the label, which the writer refuses.
  const LabelTier tier = ParseHtkLab("0 1 a\rb\n", "cr.lab");
  ASSERT_EQ(tier.labels.size(), 1u);
  EXPECT_EQ(tier.labels[0].text, "a");
  EXPECT_EQ(ParseHtkLab(FormatHtkLab(tier, "cr.lab"), "back.lab").labels.at(0).text, "a");
}

TEST(HtkLabTest, UnsortedAndOverlappingLabelsAreKeptInFileOrder) {
  const LabelTier tier = ParseHtkLab("1 2 b\n0 1.5 a\n0.5 0.7 c\n", "u.lab");
  ASSERT_EQ(tier.labels.size(), 3u);
  EXPECT_EQ(tier.labels[0].text, "b");
  EXPECT_EQ(tier.labels[1].text, "a");
  EXPECT_EQ(tier.labels[2].text, "c");
}

TEST(HtkLabTest, BadLinesGiveInputErrorWithFileAndLine) {
  struct Case {
    const char* text;
    const char* place;
    const char* cause;
  };
  const Case cases[] = {
      {"0 0.25 sil\n0.25 0.2 a\n", "line 2", "before start"},
      {"0 0.25 sil\n\n0.25 x a\n", "line 3", "not a number"},
      {"0 nan a\n", "line 1", "not finite"},
      {"-1 0 a\n", "line 1", "negative"},
      {"0 0.25\n", "line 1", "expected 'START END LABEL'"},
      {"0 1 a\n///\n0 1 b\n", "line 2", "multi-level"},
      {"#!MLF!#\n", "line 1", "master label file"},
      {"0 1 caf\xe9\n", "line 1", "not UTF-8"},
  };
  for (const Case& c : cases) {
    const InputError error = ParseError(c.text);
    EXPECT_EQ(error.file(), "bad.lab");
    EXPECT_EQ(error.place(), c.place) << c.text;
    EXPECT_NE(error.cause().find(c.cause), std::string::npos) << error.what();
  }
}

TEST(HtkLabTest, WriteThenReadIsIdenticalInSecondsAndExactToHundredNanoseconds) {
  const fs::path dir = testing::ScratchDir("htk-lab-roundtrip");
  LabelTier tier{"phones", {{0.0, 0.1 + 0.2, "sil"}, {0.1 + 0.2, 1.0 / 3.0, "aa"}, {1.0 / 3.0, 1500.0, "z"}, {1500, 1501, ""}}};
  WriteHtkLab(dir / "s.lab", tier);
  const LabelTier seconds = ReadHtkLab(dir / "s.lab");
  ASSERT_EQ(seconds.labels.size(), 3u);  // the empty label is left out
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(seconds.labels[i].start_s, tier.labels[i].start_s);
    EXPECT_EQ(seconds.labels[i].end_s, tier.labels[i].end_s);
    EXPECT_EQ(seconds.labels[i].text, tier.labels[i].text);
  }
  WriteHtkLab(dir / "h.lab", tier, {.unit = LabTimeUnit::kHundredNanos});
  std::ifstream in(dir / "h.lab");
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, "0 3000000 sil");
  const LabelTier htk = ReadHtkLab(dir / "h.lab");
  ASSERT_EQ(htk.labels.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(htk.labels[i].start_s, tier.labels[i].start_s, 0.5e-7);
    EXPECT_NEAR(htk.labels[i].end_s, tier.labels[i].end_s, 0.5e-7);
  }
  EXPECT_THROW(WriteHtkLab(dir / "w.lab", {"p", {{0, 1, "two words"}}}), InputError);
  EXPECT_FALSE(fs::exists(dir / "w.lab"));
  fs::remove_all(dir);
}

TEST(HtkLabDataTest, MochaSampleReadsItsEighteenPhones) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const LabelTier tier = ReadHtkLab(assets / "mocha-timit-sample" / "fsew0_001.lab");
  ASSERT_EQ(tier.labels.size(), 18u);
  EXPECT_EQ(tier.labels.front().start_s, 0.0);
  EXPECT_EQ(tier.labels.front().end_s, 0.25);
  EXPECT_EQ(tier.labels.front().text, "sil");
  EXPECT_EQ(tier.labels[3].text, "dh");
  EXPECT_EQ(tier.labels[3].start_s, 0.35);
  EXPECT_EQ(tier.labels.back().end_s, 2.2);
  // Contiguous: each label starts where the one before ends.
  for (size_t i = 1; i < tier.labels.size(); ++i) EXPECT_EQ(tier.labels[i].start_s, tier.labels[i - 1].end_s);
}

}  // namespace
}  // namespace viaface::corpus
