// Batch plans: CSV (quoted fields) and JSON Lines read to the same items; every bad row named
// with its number in one error; shards partition a plan; the factorial plan's counts and Latin
// square; item parameters are canonical.
#include "viaface/synth/batch_plan.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>

#include "scratch_folder.h"
#include "viaface/base/error.h"

namespace viaface::synth {
namespace {

namespace fs = std::filesystem;

class BatchPlanTest : public ::testing::Test {
 protected:
  fs::path Write(const std::string& name, const std::string& text) {
    const fs::path path = scratch_ / name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  std::string ErrorOf(const fs::path& plan) {
    try {
      ReadBatchPlan(plan);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  testing::ScratchFolder scratch_{"batch-plan"};
};

TEST_F(BatchPlanTest, CsvWithQuotedFieldsAndJsonLinesGiveTheSameItems) {
  Write("take.csv", "x");
  const auto csv = ReadBatchPlan(Write("plan.csv",
                                       "id,text,condition,snr_db,noise,seed,markers,audio_from\r\n"
                                       "a,\"Hello, \"\"world\"\".\",av,-6,babble,7,,\r\n"
                                       "\r\n"
                                       "b,,video,,,,take.csv,\r\n"
                                       "c,\"Two\nlines\",incongruent,,,,,a\r\n"));
  const auto jsonl = ReadBatchPlan(Write("plan.jsonl",
                                         "{\"id\":\"a\",\"text\":\"Hello, \\\"world\\\".\",\"condition\":\"av\",\"snr_db\":-6,"
                                         "\"noise\":\"babble\",\"seed\":7}\n\n"
                                         "{\"id\":\"b\",\"markers\":\"take.csv\",\"condition\":\"video\"}\n"
                                         "{\"id\":\"c\",\"text\":\"Two\\nlines\",\"condition\":\"incongruent\",\"audio_from\":\"a\"}\n"));
  ASSERT_EQ(csv.size(), 3u);
  ASSERT_EQ(jsonl.size(), 3u);
  EXPECT_EQ(csv[0].text, "Hello, \"world\".");
  EXPECT_EQ(csv[0].snr_db.value(), -6);
  EXPECT_EQ(csv[0].noise, NoiseKind::kBabble);
  EXPECT_EQ(csv[0].seed, 7u);
  EXPECT_EQ(csv[1].row, 4) << "rows are the plan's lines";
  EXPECT_EQ(csv[1].markers, scratch_.path() / "take.csv") << "paths are relative to the plan";
  EXPECT_EQ(csv[2].text, "Two\nlines");
  EXPECT_EQ(csv[2].condition, StimulusCondition::kIncongruent);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(BatchItemParameters(csv[i]), BatchItemParameters(jsonl[i])) << i;
}

TEST_F(BatchPlanTest, EveryBadRowIsOneLineOfOneErrorInRowOrder) {
  const std::string error = ErrorOf(Write("bad.jsonl",
                                          "{\"id\":\"a\",\"text\":\"x\",\"snr_db\":\"-3\",\"noise\":\"pink\"}\n"
                                          "{\"id\":\"b\",\"text\":\"x\",\"markers\":\"nowhere.c3d\"}\n"
                                          "{\"id\":\"c\",\"condition\":\"incongruent\",\"audio_from\":\"zz\",\"text\":\"x\"}\n"
                                          "not json\n"
                                          "{\"id\":\"d e\",\"text\":\"x\",\"size\":\"641x480\",\"fps\":0,\"head\":\"wobbly\",\"shape\":1}\n"
                                          "{\"id\":\"f\",\"text\":\"x\",\"condition\":\"video\",\"snr_db\":0}\n"));
  for (const char* expected : {"row 1: noise 'pink'", "row 2: more than one source", "row 2: markers file 'nowhere.c3d' does not exist",
                               "row 3: audio_from 'zz' is no id", "row 4: not JSON", "row 5: unknown column 'shape'",
                               "row 5: id 'd e' must be", "row 5: size '641x480'", "row 5: fps '0'", "row 5: head 'wobbly'",
                               "row 6: snr_db with condition video"}) {
    EXPECT_NE(error.find(expected), std::string::npos) << expected << "\n" << error;
  }
  EXPECT_LT(error.find("row 2:"), error.find("row 5:"));
  EXPECT_NE(error.find("11 problems in the plan, nothing was made"), std::string::npos) << error;
}

TEST_F(BatchPlanTest, SnrBoundsAndBadCsvShapes) {
  EXPECT_NE(ErrorOf(Write("a.csv", "id,text,snr_db\na,x,-31\nb,x,40\n")).find("row 2: snr_db -31 is outside"), std::string::npos);
  EXPECT_NE(ErrorOf(Write("b.csv", "id,text\na,x,y\n")).find("row 2: 3 fields, the header has 2"), std::string::npos);
  EXPECT_NE(ErrorOf(Write("c.csv", "id,text\na,\"open\n")).find("not closed"), std::string::npos);
  EXPECT_NE(ErrorOf(Write("d.txt", "id\n")).find(".csv or .jsonl"), std::string::npos);
  EXPECT_NE(ErrorOf(Write("e.csv", "")).find("empty"), std::string::npos);
  EXPECT_EQ(ErrorOf(Write("f.csv", "id,text,snr_db\na,x,-30\nb,x,40\n")), "");
  const std::string look = ErrorOf(Write("g.csv", "id,text,view,background\na,x,\"30\",#7a808a\nb,x,\"30,0\",grey\nc,x,\"-30,10\",#204080\n"));
  EXPECT_NE(look.find("row 2: view '30'"), std::string::npos) << look;
  EXPECT_NE(look.find("row 3: background 'grey'"), std::string::npos) << look;
  EXPECT_EQ(look.find("row 4"), std::string::npos) << look;
}

TEST(BatchShardTest, ShardsPartitionThePlanDeterministically) {
  std::vector<BatchItem> items(11);
  for (int i = 0; i < 11; ++i) items[i].id = "i" + std::to_string(i);
  std::multiset<std::string> seen;
  for (int s = 0; s < 3; ++s)
    for (const auto& item : ShardOf(items, {s, 3})) seen.insert(item.id);
  EXPECT_EQ(seen.size(), 11u);
  for (const auto& item : items) EXPECT_EQ(seen.count(item.id), 1u) << item.id;
  EXPECT_EQ(ShardOf(items, ParseShard("2/3")).front().id, "i2");
  EXPECT_THROW(ParseShard("3/3"), UsageError);
  EXPECT_THROW(ParseShard("1"), UsageError);
  EXPECT_THROW(ParseShard("-1/2"), UsageError);
}

TEST(BatchShardTest, NoiseSeedsDependOnIdAndSeedOnly) {
  BatchItem a, b;
  a.id = b.id = "s001-av";
  b.row = 40;
  EXPECT_EQ(NoiseSeed(a), NoiseSeed(b));
  b.id = "s002-av";
  EXPECT_NE(NoiseSeed(a), NoiseSeed(b));
  b = a;
  b.seed = 2;
  EXPECT_NE(NoiseSeed(a), NoiseSeed(b));
}

TEST_F(BatchPlanTest, TheFactorialPlanCrossesEverythingAndBalancesTheFaces) {
  FactorialPlanOptions options;
  for (int i = 0; i < 4; ++i) options.sentences.push_back("Sentence number " + std::to_string(i) + ", with a comma.");
  options.conditions = {"av", "audio", "video", "incongruent"};
  options.snrs_db = {-9, -6, -3};
  options.faces = {"builtin", "person"};
  const auto items = ReadBatchPlan(Write("factorial.csv", FormatFactorialPlan(options)));
  // 4 sentences × (av, audio, incongruent: 3 SNRs each; video: clean) = 4 × 10.
  EXPECT_EQ(items.size(), 40u);
  std::map<std::pair<std::string, std::string>, int> faces_per_condition;
  for (const auto& item : items) {
    ++faces_per_condition[{ToString(item.condition), item.face}];
    if (item.condition == StimulusCondition::kVideo) {
      EXPECT_FALSE(item.snr_db.has_value()) << item.id;
    }
  }
  for (const char* c : {"av", "audio", "incongruent"}) {
    EXPECT_EQ((faces_per_condition[{c, "builtin"}]), 6) << c;
    EXPECT_EQ((faces_per_condition[{c, "person"}]), 6) << c;
  }
  EXPECT_EQ(items[0].id, "s001-av-snr-9");
  EXPECT_EQ(items[0].text, "Sentence number 0, with a comma.");
  const auto incongruent = std::find_if(items.begin(), items.end(), [](const BatchItem& i) { return i.id == "s004-incongruent-snr-6"; });
  ASSERT_NE(incongruent, items.end());
  EXPECT_EQ(incongruent->audio_from, "s001-av-snr-6");
  options.conditions = {"incongruent"};
  EXPECT_THROW(FormatFactorialPlan(options), UsageError);
}

}  // namespace
}  // namespace viaface::synth
