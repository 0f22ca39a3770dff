#include "viaface/frontend/script_selection.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

#include "test_assets.h"
#include "viaface/base/error.h"

namespace viaface::frontend {
namespace {

using Phones = std::vector<std::string>;

TEST(ScriptSelection, TriphonesAreTriplesInsidePauseFreeStretches) {
  EXPECT_EQ(frontend::Triphones({"a", "b", "c", "d", "e", "pau", "x", "y", "z"}),
            (std::vector<std::string>{"a-b+c", "b-c+d", "c-d+e", "x-y+z"}));
  EXPECT_TRUE(frontend::Triphones({"a", "b", "pau", "c", "d"}).empty());
  EXPECT_TRUE(frontend::Triphones({}).empty());
}

TEST(ScriptSelection, FliteTriphonesOfAWord) {
  // flite (CMU lexicon): "map" is m ae p, between pauses.
  const auto triphones = frontend::Triphones(frontend::EnglishPhones("map"));
  EXPECT_EQ(triphones, (std::vector<std::string>{"m-ae+p"}));
}

TEST(ScriptSelection, CountsAndWeightedCoverage) {
  const frontend::TriphoneWeights w = frontend::CountTriphones({{"a", "b", "c", "a", "b", "c"}, {"a", "b", "c"}});
  // a-b+c three times, b-c+a and c-a+b once each.
  EXPECT_EQ(w.at("a-b+c"), 3);
  EXPECT_EQ(w.at("b-c+a"), 1);
  EXPECT_EQ(w.at("c-a+b"), 1);
  EXPECT_DOUBLE_EQ(frontend::WeightedCoverage(w, {"a-b+c"}), 0.6);
  EXPECT_DOUBLE_EQ(frontend::WeightedCoverage(w, {"a-b+c", "c-a+b", "q-q+q"}), 0.8);
  EXPECT_DOUBLE_EQ(frontend::WeightedCoverage({}, {"a-b+c"}), 0.0);
}

// A pool worked by hand. Weights: a-b+c 5, b-c+d 3, x-y+z 4, c-d+e 1 (total 13).
//   0: a b c d          4 phones, new weight 8  -> 8/4 = 2.0
//   1: x y z            3 phones, new weight 4  -> 4/3 = 1.33
//   2: a b c d e | x y z  8 phones, new weight 13 -> 13/8 = 1.625
//   3: q r s t          no weighted triphone    -> never taken
// Per phone: 0 first (2.0); then 1 (4/3) beats 2 (only c-d+e and x-y+z are new: 5/8); then 2
// (c-d+e: 1/8). Coverage 8/13, 12/13, 13/13. Without normalisation 2 (13) covers everything at once.
class HandWorkedPool : public ::testing::Test {
 protected:
  std::vector<frontend::Candidate> pool{{"zero", {"a", "b", "c", "d"}},
                              {"one", {"x", "y", "z"}},
                              {"two", {"a", "b", "c", "d", "e", "pau", "x", "y", "z"}},
                              {"three", {"q", "r", "s", "t"}}};
  frontend::TriphoneWeights weights{{"a-b+c", 5}, {"b-c+d", 3}, {"x-y+z", 4}, {"c-d+e", 1}};
};

TEST_F(HandWorkedPool, GreedyOrderPerPhone) {
  const frontend::ScriptSelection s = frontend::SelectScript(pool, {}, weights);
  EXPECT_EQ(s.selected, (std::vector<int>{0, 1, 2}));
  ASSERT_EQ(s.coverage.size(), 3u);
  EXPECT_DOUBLE_EQ(s.coverage[0], 8.0 / 13);
  EXPECT_DOUBLE_EQ(s.coverage[1], 12.0 / 13);
  EXPECT_DOUBLE_EQ(s.coverage[2], 1.0);
  EXPECT_DOUBLE_EQ(s.final_coverage, 1.0);
  EXPECT_DOUBLE_EQ(s.kept_coverage, 0.0);
  EXPECT_EQ(s.final_triphone_types, 4);
}

TEST_F(HandWorkedPool, LengthNormalisationMakesShortDenseSentencesWin) {
  frontend::ScriptSelectionOptions raw;
  raw.normalise_by_length = false;
  const frontend::ScriptSelection s = frontend::SelectScript(pool, {}, weights, raw);
  EXPECT_EQ(s.selected, (std::vector<int>{2}));  // the long one covers all 13 at once
  EXPECT_DOUBLE_EQ(s.final_coverage, 1.0);
}

TEST_F(HandWorkedPool, KeptSentencesCountAsCoveredFromTheStart) {
  const frontend::ScriptSelection s = frontend::SelectScript({pool[1], pool[2]}, {pool[0]}, weights);
  EXPECT_DOUBLE_EQ(s.kept_coverage, 8.0 / 13);
  EXPECT_EQ(s.kept_triphone_types, 2);
  EXPECT_EQ(s.selected, (std::vector<int>{0, 1}));  // x y z, then the long one for c-d+e
}

TEST_F(HandWorkedPool, StopsAtTheCountAndAtTheTarget) {
  frontend::ScriptSelectionOptions count;
  count.count = 2;  // kept sentences included
  EXPECT_EQ(frontend::SelectScript(pool, {}, weights, count).selected, (std::vector<int>{0, 1}));
  EXPECT_EQ(frontend::SelectScript({pool[1], pool[2]}, {pool[0]}, weights, count).selected, (std::vector<int>{0}));
  frontend::ScriptSelectionOptions target;
  target.target_coverage = 0.9;  // 12/13 = 0.923 after two sentences
  const frontend::ScriptSelection s = frontend::SelectScript(pool, {}, weights, target);
  EXPECT_EQ(s.selected, (std::vector<int>{0, 1}));
  EXPECT_TRUE(s.target_reached);
  target.target_coverage = 1.0;
  EXPECT_TRUE(frontend::SelectScript(pool, {}, weights, target).target_reached);
}

TEST_F(HandWorkedPool, ProgressIsReportedForEachSentence) {
  std::vector<std::pair<int, double>> calls;
  frontend::ScriptSelectionOptions options;
  options.progress = [&](int size, double coverage) { calls.emplace_back(size, coverage); };
  frontend::SelectScript(pool, {pool[3]}, weights, options);
  ASSERT_EQ(calls.size(), 3u);
  EXPECT_EQ(calls[0].first, 2);  // one kept sentence + the first selected
  EXPECT_DOUBLE_EQ(calls[2].second, 1.0);
}

TEST(ScriptSelection, TiesGoToTheLowerIndexAndTheResultIsDeterministic) {
  const std::vector<frontend::Candidate> pool{{"b", {"p", "q", "r", "s"}}, {"a", {"x", "y", "z", "w"}}, {"c", {"x", "y", "z"}}};
  const frontend::TriphoneWeights weights{{"p-q+r", 1}, {"q-r+s", 1}, {"x-y+z", 1}, {"y-z+w", 1}};
  // 0 and 1 both gain 2/4; 2 gains 1/3. 0 first (lower index), then 1 (2/4 > 1/3); 2 adds nothing.
  const frontend::ScriptSelection first = frontend::SelectScript(pool, {}, weights);
  EXPECT_EQ(first.selected, (std::vector<int>{0, 1}));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(frontend::SelectScript(pool, {}, weights).selected, first.selected);
}

TEST(ScriptSelection, LazyGreedyEqualsPlainGreedyOnARealPool) {
  const std::vector<std::string> texts = {
      "The birch canoe slid on the smooth planks.", "Glue the sheet to the dark blue background.",
      "It is easy to tell the depth of a well.",    "These days a chicken leg is a rare dish.",
      "Rice is often served in round bowls.",       "The juice of lemons makes fine punch.",
      "The box was thrown beside the parked truck.", "The hogs were fed chopped corn and garbage.",
      "Four hours of steady work faced us.",        "A large size in stockings is hard to sell."};
  std::vector<frontend::Candidate> pool;
  std::vector<std::vector<std::string>> all;
  for (const auto& t : texts) {
    pool.push_back({t, frontend::EnglishPhones(t)});
    all.push_back(pool.back().phones);
  }
  const frontend::TriphoneWeights weights = frontend::CountTriphones(all);
  // Plain greedy: recompute every gain at every step.
  std::vector<int> expected;
  std::set<std::string> covered;
  std::vector<bool> used(pool.size(), false);
  for (;;) {
    int best = -1;
    double best_gain = 0;
    for (std::size_t i = 0; i < pool.size(); ++i) {
      if (used[i]) continue;
      std::set<std::string> distinct;
      for (const auto& t : frontend::Triphones(pool[i].phones))
        if (!covered.count(t)) distinct.insert(t);
      double gain = 0;
      for (const auto& t : distinct) gain += weights.at(t);
      int phones = 0;
      for (const auto& p : pool[i].phones) phones += p != "pau";
      gain /= phones;
      if (gain > best_gain) best_gain = gain, best = static_cast<int>(i);
    }
    if (best < 0) break;
    used[best] = true;
    expected.push_back(best);
    for (const auto& t : frontend::Triphones(pool[best].phones)) covered.insert(t);
  }
  const frontend::ScriptSelection s = frontend::SelectScript(pool, {}, weights);
  EXPECT_EQ(s.selected, expected);
  EXPECT_DOUBLE_EQ(s.final_coverage, 1.0);  // the pool's own weights: every token is coverable
}

TEST(ScriptSelection, SplitsProseIntoSentences) {
  EXPECT_EQ(frontend::SplitSentences("Mr. Hall came home at six. He sat\ndown! Did he eat?\n\nNo.  \"Never,\" she said."),
            (std::vector<std::string>{"Mr. Hall came home at six.", "He sat down!", "Did he eat?", "No.",
                                      "\"Never,\" she said."}));
  EXPECT_EQ(frontend::SplitSentences("It cost 3.5 pounds. Then J. R. Smith left"),
            (std::vector<std::string>{"It cost 3.5 pounds.", "Then J. R. Smith left"}));
  EXPECT_EQ(frontend::SplitSentences("He said \"Stop.\" Then he went."),
            (std::vector<std::string>{"He said \"Stop.\"", "Then he went."}));
  EXPECT_TRUE(frontend::SplitSentences("\n \n").empty());
}

TEST(ScriptSelection, SpeakableSentences) {
  EXPECT_TRUE(frontend::IsSpeakable("The dog barked at the postman.", 4, 20));
  EXPECT_TRUE(frontend::IsSpeakable("Isn't it a lovely morning?", 4, 20));
  EXPECT_TRUE(frontend::IsSpeakable("I said OK and left.", 4, 20));
  EXPECT_FALSE(frontend::IsSpeakable("Too short.", 4, 20));
  EXPECT_FALSE(frontend::IsSpeakable("One two three four five six.", 1, 5));
  EXPECT_FALSE(frontend::IsSpeakable("the dog barked at the postman.", 4, 20));   // no capital
  EXPECT_FALSE(frontend::IsSpeakable("The dog barked at the postman", 4, 20));    // no full stop
  EXPECT_FALSE(frontend::IsSpeakable("The dog barked at 7 postmen.", 4, 20));     // digit
  EXPECT_FALSE(frontend::IsSpeakable("The NATO summit was held today.", 4, 20));  // all capitals
  EXPECT_FALSE(frontend::IsSpeakable("The dog barked (loudly) at him.", 4, 20));  // brackets
  EXPECT_FALSE(frontend::IsSpeakable("The dog barked at him.*", 4, 20));          // footnote mark
  EXPECT_FALSE(frontend::IsSpeakable("The dog--a terrier--barked.", 1, 20));      // dash pair
  EXPECT_FALSE(frontend::IsSpeakable("We met in the caf\xc3\xa9 at noon.", 4, 20));  // non-ASCII
  EXPECT_EQ(frontend::WordCount("Don't stop, it's fine."), 4);
}

TEST(ScriptSelection, NormalisedSentencesCompareLettersOnly) {
  EXPECT_EQ(frontend::NormalisedSentence("  The Dog, it barked!  "), "the dog it barked");
  EXPECT_EQ(frontend::NormalisedSentence("Don't go."), frontend::NormalisedSentence("dont go"));
}

TEST(ScriptSelection, ReadsLineFilesProseFilesAndGutenbergFiles) {
  const auto dir = testing::ScratchDir("script-selection");
  {
    std::ofstream(dir / "lines.txt") << "# provenance: written for a test\n# second line\n"
                                        "The cat sat on the mat. It slept.\nA dog ran past the gate.\n"
                                        "Birds sang in the tall trees.\n\nRain fell on the roof.\n";
    std::ofstream(dir / "prose.txt") << "The town stood by the river, where\nthe road bent. Most houses were\n"
                                        "grey.\n\nOn the day of the fair it was fine.\n";
    std::ofstream(dir / "pg.txt") << "Title: A Book\n*** START OF THE PROJECT GUTENBERG EBOOK A BOOK ***\n"
                                     "It was a dark night. The wind blew.\n*** END OF THE PROJECT GUTENBERG EBOOK ***\n"
                                     "Licence text follows here.\n";
  }
  // Three of four lines hold one sentence each: a line file, every line one candidate.
  EXPECT_EQ(frontend::ReadCandidateSentences((dir / "lines.txt").string()),
            (std::vector<std::string>{"The cat sat on the mat. It slept.", "A dog ran past the gate.",
                                      "Birds sang in the tall trees.", "Rain fell on the roof."}));
  EXPECT_EQ(frontend::LeadingComments((dir / "lines.txt").string()),
            (std::vector<std::string>{"provenance: written for a test", "second line"}));
  EXPECT_EQ(frontend::ReadCandidateSentences((dir / "prose.txt").string()),
            (std::vector<std::string>{"The town stood by the river, where the road bent.", "Most houses were grey.",
                                      "On the day of the fair it was fine."}));
  EXPECT_EQ(frontend::ReadCandidateSentences((dir / "pg.txt").string()),
            (std::vector<std::string>{"It was a dark night.", "The wind blew."}));
  EXPECT_THROW(frontend::ReadCandidateSentences((dir / "missing.txt").string()), InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace viaface::frontend
