// The codex: token and triphone indexes, duration statistics, tokens in normalised time (a
// planted utterance with known answers), edge values equal to the utterance's spline, coverage,
// and contents that break the invariant refused with the utterance named.
#include "viaface/codex/codex.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "viaface/base/error.h"
#include "viaface/codex/min_jerk_spline.h"

namespace viaface::codex {
namespace {

// Phone set: 0 pau, 1 b, 2 aa, 3 iy.
constexpr int kPau = 0, kB = 1, kAa = 2, kIy = 3;

CodexUtterance Utterance(const std::string& id, const std::vector<int>& phones, const std::vector<double>& bounds,
                         const std::vector<double>& via_times) {
  CodexUtterance u;
  u.id = id;
  u.text = "text of " + id;
  for (std::size_t i = 0; i < phones.size(); ++i) u.phones.push_back({phones[i], bounds[i], bounds[i + 1]});
  u.via.times = via_times;
  u.via.positions.resize(static_cast<Eigen::Index>(via_times.size()), 2);
  for (std::size_t i = 0; i < via_times.size(); ++i) {
    // Distinct, known positions: row i = (i, 10 · sin(i)).
    u.via.positions(static_cast<Eigen::Index>(i), 0) = static_cast<double>(i);
    u.via.positions(static_cast<Eigen::Index>(i), 1) = 10.0 * std::sin(static_cast<double>(i));
  }
  return u;
}

CodexContents SmallContents() {
  CodexContents c;
  c.phones = {"pau", "b", "aa", "iy"};
  c.channels.basis = ChannelBasis::kFaceCoefficients;
  c.channels.model_name = "test face";
  c.channels.channel_names = {"c1", "c2"};
  c.channels.marker_names = {"LIP_UPPER"};
  c.channels.output_map = Eigen::MatrixXd::Identity(3, 2);
  c.channels.output_offset = Eigen::Vector3d(1, 2, 3);
  c.channels.rate_hz = 60;
  // u1: pau b aa pau, no via point on the 0.2 s boundary.
  c.utterances.push_back(
      Utterance("u1", {kPau, kB, kAa, kPau}, {0.0, 0.1, 0.2, 0.4, 0.5}, {0.0, 0.05, 0.1, 0.15, 0.3, 0.4, 0.5}));
  // u2: pau b aa iy pau, b longer.
  c.utterances.push_back(
      Utterance("u2", {kPau, kB, kAa, kIy, kPau}, {1.0, 1.2, 1.35, 1.5, 1.6, 1.9}, {1.0, 1.3, 1.55, 1.9}));
  c.provenance.corpus_kind = "simulated";
  c.provenance.corpus_generator = "viaface corpus simulate";
  c.provenance.language = "en";
  return c;
}

TEST(CodexTest, IndexesOneTokenPerPhoneUtteranceMajor) {
  const Codex codex = Codex::FromContents(SmallContents());
  ASSERT_EQ(codex.tokens().size(), 9u);
  EXPECT_EQ(codex.tokens()[0].utterance, 0);
  EXPECT_EQ(codex.tokens()[3].phone, 3);
  EXPECT_EQ(codex.tokens()[4].utterance, 1);
  EXPECT_EQ(codex.tokens()[4].phone, 0);
  EXPECT_EQ(codex.channel_count(), 2);
  EXPECT_EQ(codex.PhoneIndex("aa"), kAa);
  EXPECT_EQ(codex.PhoneIndex("zh"), -1);
  EXPECT_EQ(codex.TokensOfPhone(kPau), (std::vector<int>{0, 3, 4, 8}));
  EXPECT_EQ(codex.TokensOfPhone(kIy), (std::vector<int>{7}));
  EXPECT_TRUE(codex.TokensOfPhone(17).empty());
}

TEST(CodexTest, TriphoneIndexHasEdgesAsMinusOne) {
  const Codex codex = Codex::FromContents(SmallContents());
  // u1: #-pau-b, pau-b-aa, b-aa-pau, aa-pau-#; u2: #-pau-b, pau-b-aa, b-aa-iy, aa-iy-pau, iy-pau-#.
  EXPECT_EQ(codex.triphone_count(), 7);
  EXPECT_EQ(codex.TokensOfTriphone({-1, kPau, kB}), (std::vector<int>{0, 4}));
  EXPECT_EQ(codex.TokensOfTriphone({kPau, kB, kAa}), (std::vector<int>{1, 5}));
  EXPECT_EQ(codex.TokensOfTriphone({kAa, kIy, kPau}), (std::vector<int>{7}));
  EXPECT_TRUE(codex.TokensOfTriphone({kIy, kIy, kIy}).empty());
  EXPECT_EQ(&codex.TokensOfTriphone({kIy, kIy, kIy}), &codex.TokensOfTriphone({kB, kB, kB}));
  const TriphoneKey first = codex.KeyOf(codex.tokens()[0]);
  EXPECT_EQ(first, (TriphoneKey{-1, kPau, kB}));
  const TriphoneKey last = codex.KeyOf(codex.tokens()[8]);
  EXPECT_EQ(last, (TriphoneKey{kIy, kPau, -1}));
}

TEST(CodexTest, DurationStatisticsPerPhone) {
  const Codex codex = Codex::FromContents(SmallContents());
  const PhoneDurationStats& b = codex.durations()[kB];
  EXPECT_EQ(b.count, 2);
  EXPECT_NEAR(b.mean_s, 0.125, 1e-12);                       // 0.1 and 0.15
  EXPECT_NEAR(b.sd_s, std::sqrt(2 * 0.025 * 0.025), 1e-12);  // sample sd, n − 1 = 1
  EXPECT_NEAR(b.min_s, 0.1, 1e-12);
  EXPECT_NEAR(b.max_s, 0.15, 1e-12);
  const PhoneDurationStats& iy = codex.durations()[kIy];
  EXPECT_EQ(iy.count, 1);
  EXPECT_EQ(iy.sd_s, 0.0);
  EXPECT_EQ(codex.durations()[kPau].count, 4);
  EXPECT_EQ(codex.TokenPhoneDurations(codex.tokens()[1]), Eigen::Vector3d(0.1, 0.1, 0.2));
  EXPECT_NEAR(codex.TokenPhoneDurations(codex.tokens()[0])[0], 0.0, 0);
  EXPECT_NEAR(codex.TokenPhoneDurations(codex.tokens()[8])[2], 0.0, 0);
}

TEST(CodexTest, NormalisedTimesOfAPlantedTokenAreKnown) {
  const Codex codex = Codex::FromContents(SmallContents());
  // Token 1: b of u1, span pau [0, 0.1) b [0.1, 0.2) aa [0.2, 0.4]. Via points at 0 (the left
  // edge: replaced by the edge point), 0.05 → −0.5, 0.1 → 0 (on the boundary: b's start),
  // 0.15 → 0.5, 0.3 → 1.5, 0.4 (the right edge: outside, belongs to the next phone).
  const ViaPointArrays token = codex.NormalisedTokenViaPoints(codex.tokens()[1]);
  const std::vector<double> expected = {-1.0, -0.5, 0.0, 0.5, 1.5, 2.0};
  ASSERT_EQ(token.times.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_NEAR(token.times[i], expected[i], 1e-12) << i;
  const Eigen::MatrixXd& source = codex.utterances()[0].via.positions;
  EXPECT_TRUE(token.positions.row(1).isApprox(source.row(1)));
  EXPECT_TRUE(token.positions.row(2).isApprox(source.row(2)));
  EXPECT_TRUE(token.positions.row(3).isApprox(source.row(3)));
  EXPECT_TRUE(token.positions.row(4).isApprox(source.row(4)));
  // Edge points on via points: the spline passes through them.
  EXPECT_LT((token.positions.row(0) - source.row(0)).norm(), 1e-9);
  EXPECT_LT((token.positions.row(5) - source.row(5)).norm(), 1e-9);
}

TEST(CodexTest, EdgeValuesAreTheUtteranceSplineAtTheBoundaries) {
  const Codex codex = Codex::FromContents(SmallContents());
  const MinJerkSpline spline(codex.utterances()[0].via);
  // Token 0: pau of u1 at the utterance start, no left neighbour: u from 0 (t = 0) to 2 (t = 0.2,
  // where there is no via point). Interior: 0.05 → 0.5, 0.1 → 1, 0.15 → 1.5.
  const ViaPointArrays first = codex.NormalisedTokenViaPoints(codex.tokens()[0]);
  const std::vector<double> first_u = {0.0, 0.5, 1.0, 1.5, 2.0};
  ASSERT_EQ(first.times.size(), first_u.size());
  for (std::size_t i = 0; i < first_u.size(); ++i) EXPECT_NEAR(first.times[i], first_u[i], 1e-12) << i;
  EXPECT_LT((first.positions.row(4).transpose() - spline.Evaluate(0.2)).norm(), 1e-12);
  EXPECT_GT((first.positions.row(4) - first.positions.row(3)).norm(), 1e-3);  // a real value, not a copy
  // Token 3: final pau [0.4, 0.5], left aa [0.2, 0.4): u from −1 (t = 0.2) to 1 (t = 0.5).
  const ViaPointArrays last = codex.NormalisedTokenViaPoints(codex.tokens()[3]);
  ASSERT_EQ(last.times.size(), 4u);  // −1, 0.3 → −0.5, 0.4 → 0, 1
  EXPECT_NEAR(last.times[1], -0.5, 1e-12);
  EXPECT_NEAR(last.times[2], 0.0, 1e-12);
  EXPECT_EQ(last.times.back(), 1.0);
  EXPECT_LT((last.positions.row(0).transpose() - spline.Evaluate(0.2)).norm(), 1e-12);
  // u2's token of iy: span aa [1.35, 1.5) iy [1.5, 1.6) pau [1.6, 1.9]; one via point at 1.55.
  const MinJerkSpline spline2(codex.utterances()[1].via);
  const ViaPointArrays iy = codex.NormalisedTokenViaPoints(codex.tokens()[7]);
  ASSERT_EQ(iy.times.size(), 3u);
  EXPECT_NEAR(iy.times[1], 0.5, 1e-12);
  EXPECT_LT((iy.positions.row(0).transpose() - spline2.Evaluate(1.35)).norm(), 1e-12);
  EXPECT_LT((iy.positions.row(2).transpose() - spline2.Evaluate(1.9)).norm(), 1e-12);
}

TEST(CodexTest, AnInteriorPointNextToAnEdgeIsDroppedSoTimesStrictlyIncrease) {
  CodexContents c = SmallContents();
  c.utterances.resize(1);
  c.utterances[0].via.times = {0.0, 1e-8, 0.15, 0.4 - 1e-8, 0.5};
  c.utterances[0].via.positions = Eigen::MatrixXd::Random(5, 2);
  const Codex codex = Codex::FromContents(c);
  const ViaPointArrays token = codex.NormalisedTokenViaPoints(codex.tokens()[1]);
  ASSERT_EQ(token.times.size(), 3u);
  EXPECT_EQ(token.times[0], -1.0);
  EXPECT_NEAR(token.times[1], 0.5, 1e-12);
  EXPECT_EQ(token.times[2], 2.0);
}

TEST(CodexTest, CoverageCountsExactTriphonesAndMissingPhones) {
  const Codex codex = Codex::FromContents(SmallContents());
  // # pau b aa pau #: all four triphones present in u1.
  CodexCoverage full = MeasureCodexCoverage(codex, {"pau", "b", "aa", "pau"});
  EXPECT_EQ(full.triphone_tokens, 4);
  EXPECT_EQ(full.covered_triphones, 4);
  EXPECT_EQ(full.covered_phones, 4);
  EXPECT_TRUE(full.missing_phones.empty());
  // # pau b iy zh pau zh #: #-pau-b yes; pau-b-iy no; b-iy-zh, zh-pau-zh no (zh missing); zh alone no.
  CodexCoverage part = MeasureCodexCoverage(codex, {"pau", "b", "iy", "zh", "pau", "zh"});
  EXPECT_EQ(part.triphone_tokens, 6);
  EXPECT_EQ(part.covered_triphones, 1);
  EXPECT_EQ(part.phone_tokens, 6);
  EXPECT_EQ(part.covered_phones, 4);
  EXPECT_EQ(part.missing_phones, (std::vector<std::string>{"zh"}));
}

TEST(CodexTest, DescriptionNamesProvenancePhonesAndCounts) {
  const std::string text = DescribeCodex(Codex::FromContents(SmallContents()));
  EXPECT_NE(text.find("simulated"), std::string::npos) << text;
  EXPECT_NE(text.find("phones: 4, triphones: 7, tokens: 9"), std::string::npos) << text;
  EXPECT_NE(text.find("utterances: 2"), std::string::npos) << text;
  std::istringstream lines(text);
  std::string line;
  bool found = false;
  while (std::getline(lines, line)) {
    std::istringstream fields(line);
    std::string phone, viseme;
    int count = 0;
    double mean_ms = 0;
    if (fields >> phone >> viseme >> count >> mean_ms && phone == "b") {
      found = true;
      EXPECT_EQ(viseme, "bilabial");
      EXPECT_EQ(count, 2);
      EXPECT_DOUBLE_EQ(mean_ms, 125.0);
    }
  }
  EXPECT_TRUE(found) << text;
  EXPECT_EQ(text.back(), '\n');
}

/// FromContents must refuse the changed contents with an InputError naming `place`.
void ExpectRefused(const std::function<void(CodexContents&)>& change, const std::string& place,
                   const std::string& cause_part) {
  CodexContents c = SmallContents();
  change(c);
  try {
    Codex::FromContents(std::move(c), "my.codex");
    ADD_FAILURE() << "accepted; expected a refusal at " << place;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "my.codex");
    EXPECT_EQ(e.place(), place) << e.what();
    EXPECT_NE(e.cause().find(cause_part), std::string::npos) << e.what();
  }
}

TEST(CodexTest, ContentsThatBreakTheInvariantAreRefusedNamingTheUtterance) {
  ExpectRefused([](CodexContents& c) { c.utterances[1].phones[2].phone = 4; }, "utterance u2", "outside the phone set");
  ExpectRefused([](CodexContents& c) { c.utterances[1].phones[2].phone = -1; }, "utterance u2",
                "outside the phone set");
  ExpectRefused([](CodexContents& c) { c.utterances[0].phones[1].start_s = 0.11; }, "utterance u1", "contiguous");
  ExpectRefused(
      [](CodexContents& c) {
        c.utterances[0].phones[1].end_s = 0.1;
        c.utterances[0].phones[2].start_s = 0.1;
      },
      "utterance u1", "positive duration");
  ExpectRefused([](CodexContents& c) { c.utterances[0].phones.clear(); }, "utterance u1", "no phones");
  ExpectRefused([](CodexContents& c) { c.utterances[1].via.times[2] = 1.3; }, "utterance u2", "strictly increasing");
  ExpectRefused([](CodexContents& c) { c.utterances[1].via.positions(1, 1) = NAN; }, "utterance u2", "not finite");
  ExpectRefused([](CodexContents& c) { c.utterances[1].via.positions.conservativeResize(4, 3); }, "utterance u2",
                "4 x 3, expected 4 x 2");
  ExpectRefused([](CodexContents& c) { c.utterances[1].via.times.front() = 1.02; }, "utterance u2", "first via point");
  ExpectRefused([](CodexContents& c) { c.utterances[1].via.times.back() = 1.88; }, "utterance u2", "last via point");
  ExpectRefused([](CodexContents& c) { c.utterances[1].id = "u1"; }, "utterance u1", "twice");
  ExpectRefused([](CodexContents& c) { c.phones[3] = std::string("b"); }, "phones", "twice");
  ExpectRefused([](CodexContents& c) { c.phones[3] = std::string("#"); }, "phones", "edge");
  ExpectRefused([](CodexContents& c) { c.channels.output_map.resize(3, 3); }, "channels", "output map");
  ExpectRefused([](CodexContents& c) { c.channels.neutral_markers = Eigen::VectorXd::Zero(2); }, "channels", "neutral");
  ExpectRefused([](CodexContents& c) { c.channels.rate_hz = 0; }, "channels", "rate");
  ExpectRefused([](CodexContents& c) { c.head_motion.pose = Eigen::MatrixXd::Zero(4, 5); }, "head motion", "columns");
}

TEST(CodexTest, ViaPointsWithinOneFrameOfThePhonesAreAccepted) {
  CodexContents c = SmallContents();
  c.utterances[1].via.times.front() = 1.0 + 0.99 / 60;  // first phone starts at 1.0
  c.utterances[1].via.times.back() = 1.9 - 0.99 / 60;   // last ends at 1.9
  const Codex codex = Codex::FromContents(c);
  // The edge value at 1.0 is where the spline holds still: its first via point.
  const ViaPointArrays token = codex.NormalisedTokenViaPoints(codex.tokens()[4]);
  EXPECT_LT((token.positions.row(0) - codex.utterances()[1].via.positions.row(0)).norm(), 1e-12);
}

}  // namespace
}  // namespace viaface::codex
