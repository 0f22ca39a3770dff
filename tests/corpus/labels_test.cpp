#include "viaface/corpus/labels.h"

#include <gtest/gtest.h>

#include "test_assets.h"
#include "viaface/base/error.h"

namespace viaface::corpus {
namespace {

namespace fs = std::filesystem;

Labels Example() {
  Labels labels;
  labels.start_s = 0.0;
  labels.end_s = 1.25;
  labels.tiers.push_back({"words", {{0.0, 1.25, "hello"}}});
  labels.tiers.push_back({"phones", {{0.0, 0.5, "hh"}, {0.5, 0.75, "ah"}, {0.75, 1.25, "l"}}});
  return labels;
}

TEST(LabelsTest, FindReturnsTheNamedTierOrNull) {
  const Labels labels = Example();
  ASSERT_NE(labels.Find("phones"), nullptr);
  EXPECT_EQ(labels.Find("phones")->labels.size(), 3u);
  EXPECT_EQ(labels.Find("nothing"), nullptr);
}

TEST(LabelsTest, EveryFormatRoundTripsThroughWriteLabelsAndReadLabels) {
  const fs::path dir = testing::ScratchDir("labels-dispatch");
  const Labels labels = Example();
  for (const char* name : {"u.TextGrid", "u.textgrid", "u.json", "u.lab"}) {
    WriteLabels(dir / name, labels);
    const Labels back = ReadLabels(dir / name);
    const bool lab = fs::path(name).extension() == ".lab";
    ASSERT_EQ(back.tiers.size(), lab ? 1u : 2u) << name;
    const LabelTier* phones = back.Find("phones");
    ASSERT_NE(phones, nullptr) << name;
    ASSERT_EQ(phones->labels.size(), 3u) << name;
    EXPECT_EQ(phones->labels[1].text, "ah") << name;
    EXPECT_EQ(phones->labels[2].end_s, 1.25) << name;
    EXPECT_EQ(back.start_s, 0.0) << name;
    EXPECT_EQ(back.end_s, 1.25) << name;
  }
  EXPECT_THROW(ReadLabels(dir / "u.txt"), InputError);
  EXPECT_THROW(WriteLabels(dir / "u.txt", labels), InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace viaface::corpus
