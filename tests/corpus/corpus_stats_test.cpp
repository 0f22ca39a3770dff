#include "viaface/corpus/corpus_stats.h"

#include <gtest/gtest.h>

#include "corpus_test_fixture.h"
#include "test_assets.h"

namespace viaface::corpus {
namespace {

using viaface::testing::DefaultUtterance;
using viaface::testing::PhoneLabels;
using viaface::testing::ScratchDir;
using viaface::testing::WriteFixtureCorpus;

TEST(CorpusStats, CountsPhonesDiphonesAndTriphonesWithinRunsBetweenSilences) {
  CorpusStats stats;
  // "sil a b c sp a b sil": runs [a b c] and [a b]; stress digits and case folded.
  AddPhoneSequence(stats, {"sil", "A1", "b", "C0", "sp", "a", "B", "SIL"});
  EXPECT_EQ(stats.phone_tokens, 5);
  EXPECT_EQ(stats.silence_tokens, 3);
  EXPECT_EQ(stats.distinct_phones(), 3);
  EXPECT_EQ(stats.phone_counts.at("a"), 2);
  EXPECT_EQ(stats.phone_counts.at("b"), 2);
  EXPECT_EQ(stats.phone_counts.at("c"), 1);
  EXPECT_EQ(stats.distinct_diphones(), 2);  // "a b" ×2, "b c"
  EXPECT_EQ(stats.diphone_counts.at("a b"), 2);
  EXPECT_EQ(stats.distinct_triphones(), 1);  // no triphone spans the pause
  EXPECT_EQ(stats.triphone_counts.at("a b c"), 1);
}

TEST(CorpusStats, TriphoneTokenCoverageIsTheShareOfTextTokensTheCorpusHas) {
  CorpusStats stats;
  AddPhoneSequence(stats, {"a", "b", "c", "d"});  // triphones "a b c", "b c d"
  // Text tokens: "a b c" (yes), "b c d" (yes), "c d a" (no), "a b c" again (yes) → 3 of 4.
  EXPECT_DOUBLE_EQ(TriphoneTokenCoverage(stats, {{"a", "b", "c", "d", "a"}, {"pau", "A", "B", "C"}}), 0.75);
  EXPECT_DOUBLE_EQ(TriphoneTokenCoverage(stats, {{"x", "y", "z"}}), 0.0);
  EXPECT_DOUBLE_EQ(TriphoneTokenCoverage(stats, {{"a", "b"}}), 1.0);  // no triphone tokens at all
}

TEST(CorpusStats, ComputeCorpusStatsSumsDurationsAndReadsThePhoneTier) {
  const auto dir = ScratchDir("stats");
  auto u1 = DefaultUtterance("u01");
  auto u2 = DefaultUtterance("u02");
  u2.labels = PhoneLabels({{"sil", 0.1}, {"dh", 0.2}, {"ih", 0.3}, {"s", 0.5}, {"ih", 0.6}, {"z", 0.8}, {"sil", 1.0}});
  WriteFixtureCorpus(dir, {u1, u2});
  const CorpusStats stats = ComputeCorpusStats(LoadCorpus(dir));
  EXPECT_EQ(stats.utterances, 2);
  EXPECT_EQ(stats.utterances_with_labels, 2);
  EXPECT_NEAR(stats.audio_duration_s, 2.0, 1e-9);
  EXPECT_NEAR(stats.marker_duration_s, 2.0, 1e-9);
  EXPECT_NEAR(stats.total_duration_s, 2.0, 1e-9);
  EXPECT_EQ(stats.phone_tokens, 3 + 5);
  EXPECT_EQ(stats.silence_tokens, 4);
  EXPECT_EQ(stats.distinct_phones(), 4);  // dh ih s z
  EXPECT_EQ(stats.triphone_counts.at("dh ih s"), 2);
  EXPECT_EQ(stats.distinct_triphones(), 3);  // dh ih s, ih s ih, s ih z
}

TEST(CorpusStats, PhoneTierIsFoundByNameOrAsTheOnlyTier) {
  Labels labels;
  labels.tiers = {{"words", {}}, {"Phones", {}}};
  EXPECT_EQ(FindPhoneTier(labels), &labels.tiers[1]);
  EXPECT_EQ(FindWordTier(labels), &labels.tiers[0]);
  labels.tiers = {{"words", {}}, {"segs", {}}};
  EXPECT_EQ(FindPhoneTier(labels), &labels.tiers[1]);
  labels.tiers = {{"anything", {}}};
  EXPECT_EQ(FindPhoneTier(labels), &labels.tiers[0]);
  EXPECT_EQ(FindWordTier(labels), nullptr);
}

}  // namespace
}  // namespace viaface::corpus
