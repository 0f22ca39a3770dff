#include "viaface/corpus/labels_json.h"

#include <gtest/gtest.h>

#include <string>

#include "test_assets.h"
#include "viaface/base/error.h"

namespace viaface::corpus {
namespace {

namespace fs = std::filesystem;

InputError ParseError(const std::string& text) {
  try {
    ParseLabelsJson(text, "bad.json");
  } catch (const InputError& error) {
    return error;
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return InputError("", "", "");
}

TEST(LabelsJsonTest, DocumentedExampleReads) {
  const Labels labels = ParseLabelsJson(R"({
    "format": "viaface-labels", "version": 1, "start_s": 0, "end_s": 2.2,
    "tiers": [{"name": "phones", "labels": [
      {"start_s": 0, "end_s": 0.25, "text": "sil"},
      {"start_s": 0.25, "end_s": 0.28, "text": "breath"}]}]})",
                                        "a.json");
  EXPECT_EQ(labels.end_s, 2.2);
  ASSERT_NE(labels.Find("phones"), nullptr);
  ASSERT_EQ(labels.Find("phones")->labels.size(), 2u);
  EXPECT_EQ(labels.Find("phones")->labels[1].start_s, 0.25);
  EXPECT_EQ(labels.Find("phones")->labels[1].text, "breath");
}

TEST(LabelsJsonTest, DomainDefaultsToTheLabels) {
  const Labels labels = ParseLabelsJson(
      R"({"format": "viaface-labels", "version": 1, "tiers": [{"name": "w", "labels": [{"start_s": 0.5, "end_s": 1.75, "text": "x"}]}]})",
      "d.json");
  EXPECT_EQ(labels.start_s, 0.0);
  EXPECT_EQ(labels.end_s, 1.75);
}

TEST(LabelsJsonTest, WriteThenReadIsIdentical) {
  const fs::path dir = testing::ScratchDir("labels-json");
  Labels labels;
  labels.start_s = -0.5;
  labels.end_s = 2.0 / 3.0;
  labels.tiers.push_back({"phones", {{-0.5, 0.1 + 0.2, "\"q\"\n"}, {0.0, 1e-300, ""}, {0.3, 2.0 / 3.0, "桃"}}});
  labels.tiers.push_back({"empty", {}});
  WriteLabelsJson(dir / "l.json", labels);
  const Labels back = ReadLabelsJson(dir / "l.json");
  EXPECT_EQ(back.start_s, labels.start_s);
  EXPECT_EQ(back.end_s, labels.end_s);
  ASSERT_EQ(back.tiers.size(), 2u);
  EXPECT_EQ(back.tiers[1].name, "empty");
  EXPECT_TRUE(back.tiers[1].labels.empty());
  ASSERT_EQ(back.tiers[0].labels.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back.tiers[0].labels[i].start_s, labels.tiers[0].labels[i].start_s);
    EXPECT_EQ(back.tiers[0].labels[i].end_s, labels.tiers[0].labels[i].end_s);
    EXPECT_EQ(back.tiers[0].labels[i].text, labels.tiers[0].labels[i].text);
  }
  fs::remove_all(dir);
}

TEST(LabelsJsonTest, BadContentNamesThePlace) {
  const std::string head = R"({"format": "viaface-labels", "version": 1, )";
  EXPECT_EQ(ParseError("{\n\"format\": \n").place(), "line 3, column 1");
  EXPECT_EQ(ParseError(R"({"format": "other", "version": 1, "tiers": []})").place(), "format");
  EXPECT_EQ(ParseError(R"({"format": "viaface-labels", "version": 2, "tiers": []})").place(), "version");
  EXPECT_EQ(ParseError(head + R"("tiers": [{"name": "p", "labels": [{"start_s": 0, "end_s": "1", "text": "a"}]}]})").place(),
            "tiers[0].labels[0].end_s");
  EXPECT_EQ(ParseError(head + R"("tiers": [{"name": "p", "labels": [{"start_s": 2, "end_s": 1, "text": "a"}]}]})").place(),
            "tiers[0].labels[0]");
  EXPECT_EQ(ParseError(head + R"("end_s": 1, "tiers": [{"name": "p", "labels": [{"start_s": 0, "end_s": 2, "text": "a"}]}]})")
                .place(),
            "tiers[0].labels[0]");
  EXPECT_EQ(ParseError(head + R"("tiers": [{"name": "p", "labels": [{"start_s": 0, "end_s": 1}]}]})").cause(),
            "missing key \"text\"");
}

}  // namespace
}  // namespace viaface::corpus
