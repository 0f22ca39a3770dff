#include "viaface/codex/unit_selection.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "viaface/base/error.h"
#include "viaface/codex/codex_building.h"
#include "viaface/codex/min_jerk_spline.h"

namespace viaface::codex {
namespace {

using PhoneSpan = std::pair<std::string, double>;  // name, duration (s)

/// Hand-built codexes: one channel (channels are the "markers"; no output map), utterances
/// from phone names and durations starting at t = 0, via points given explicitly or one at each
/// phone's centre plus both ends.
class CodexBuilder {
 public:
  explicit CodexBuilder(std::vector<std::string> phones) {
    contents_.phones = std::move(phones);
    contents_.channels.basis = ChannelBasis::kMarkers;
    contents_.channels.channel_names = {"c0"};
    contents_.provenance.language = "en";
  }

  /// Via points at the given times and values.
  CodexBuilder& Add(const std::string& id, const std::vector<PhoneSpan>& phones, std::vector<double> times,
                    const std::vector<double>& values) {
    CodexUtterance u;
    u.id = id;
    double t = 0;
    for (const auto& [name, duration] : phones) {
      const int index = Index(name);
      u.phones.push_back({index, t, t + duration});
      t += duration;
    }
    u.via.times = std::move(times);
    u.via.positions = Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
    contents_.utterances.push_back(std::move(u));
    return *this;
  }

  /// One via point at each phone centre (value `values[k]` for phone k) and at both ends.
  CodexBuilder& AddCentres(const std::string& id, const std::vector<PhoneSpan>& phones, const std::vector<double>& values) {
    std::vector<double> times{0.0}, v{values.front()};
    double t = 0;
    for (size_t k = 0; k < phones.size(); ++k) {
      times.push_back(t + phones[k].second / 2);
      v.push_back(values[k]);
      t += phones[k].second;
    }
    times.push_back(t);
    v.push_back(values.back());
    return Add(id, phones, times, v);
  }

  /// The same value everywhere.
  CodexBuilder& AddConstant(const std::string& id, const std::vector<PhoneSpan>& phones, double value) {
    return AddCentres(id, phones, std::vector<double>(phones.size(), value));
  }

  Codex Build() const { return Codex::FromContents(contents_); }

 private:
  int Index(const std::string& name) const {
    for (size_t i = 0; i < contents_.phones.size(); ++i)
      if (contents_.phones[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "phone " << name << " not in the test's phone set";
    return 0;
  }
  CodexContents contents_;
};

std::vector<TargetPhone> Targets(const std::vector<PhoneSpan>& phones, double start_s = 0.0) {
  std::vector<TargetPhone> targets;
  double t = start_s;
  for (const auto& [name, duration] : phones) {
    targets.push_back({name, t, t + duration});
    t += duration;
  }
  return targets;
}

std::vector<PhoneSpan> Uniform(const std::vector<std::string>& names, double duration) {
  std::vector<PhoneSpan> out;
  for (const auto& name : names) out.emplace_back(name, duration);
  return out;
}

MinJerkSpline UnitSpline(const Codex& codex, int token, const std::vector<TargetPhone>& targets, int phone) {
  const WarpedUnit unit = WarpUnit(codex, token, targets, phone);
  return MinJerkSpline(unit.via, unit.ends);
}

/// Token index of phone `phone` of utterance `utterance`.
int TokenOf(const Codex& codex, int utterance, int phone) {
  for (size_t i = 0; i < codex.tokens().size(); ++i)
    if (codex.tokens()[i].utterance == utterance && codex.tokens()[i].phone == phone) return static_cast<int>(i);
  ADD_FAILURE() << "no token " << utterance << "/" << phone;
  return -1;
}

void ExpectWellFormed(const Selection& selection, const std::vector<TargetPhone>& targets) {
  ASSERT_EQ(selection.units.size(), targets.size());
  ASSERT_GE(selection.via.via_point_count(), 2);
  EXPECT_DOUBLE_EQ(selection.via.times.front(), targets.front().start_s);
  EXPECT_DOUBLE_EQ(selection.via.times.back(), targets.back().end_s);
  for (int k = 1; k < selection.via.via_point_count(); ++k)
    EXPECT_GE(selection.via.times[k] - selection.via.times[k - 1], 1e-3 - 1e-12) << "via point " << k;
  EXPECT_TRUE(selection.via.positions.allFinite());
}

const std::vector<std::string> kPhones = {"pau", "ah", "ae", "iy", "p", "m", "t"};

TEST(UnitSelection, ExactTriphoneIsChosenWhenPresentOverABetterDuration) {
  const Codex codex = CodexBuilder(kPhones)
                          .AddConstant("u0", Uniform({"pau", "ah", "p", "ah", "pau"}, 0.1), 1.0)
                          .AddConstant("u1", {{"pau", 0.1}, {"iy", 0.1}, {"p", 0.08}, {"iy", 0.1}, {"pau", 0.1}}, 2.0)
                          .AddConstant("u2", {{"pau", 0.1}, {"ah", 0.1}, {"p", 0.08}, {"iy", 0.1}, {"pau", 0.1}}, 3.0)
                          .Build();
  const auto targets = Targets({{"pau", 0.1}, {"ah", 0.1}, {"p", 0.08}, {"ah", 0.1}, {"pau", 0.1}});
  const Selection selection = SelectUnits(codex, targets);
  ExpectWellFormed(selection, targets);
  for (const auto& unit : selection.units) EXPECT_EQ(unit.level, BackoffLevel::kTriphone);
  // The only ah-p+ah is u0's, whose p lasts 0.1 s against the target's 0.08 s.
  EXPECT_EQ(selection.units[2].token, TokenOf(codex, 0, 2));
  EXPECT_NEAR(selection.units[2].target_cost, std::pow(std::log(0.1 / 0.08), 2), 1e-12);
  EXPECT_EQ(selection.units[3].token, TokenOf(codex, 0, 3));
  EXPECT_EQ(selection.units[4].token, TokenOf(codex, 0, 4));
}

class Backoff : public ::testing::Test {
 protected:
  // p only as ah-p+ah; ae only beside m; iy only beside t.
  const Codex codex_ = CodexBuilder(kPhones)
                           .AddConstant("u0", Uniform({"pau", "ah", "p", "ah", "pau"}, 0.1), 1.0)
                           .AddConstant("u1", Uniform({"pau", "ae", "m", "ae", "pau"}, 0.1), 2.0)
                           .AddConstant("u2", Uniform({"pau", "iy", "t", "iy", "pau"}, 0.1), 3.0)
                           .Build();

  SelectedUnit UnitOfP(const std::vector<std::string>& phones, int index, std::string* explanation = nullptr) const {
    const auto targets = Targets(Uniform(phones, 0.1));
    const Selection selection = SelectUnits(codex_, targets);
    ExpectWellFormed(selection, targets);
    if (explanation) *explanation = ExplainSelection(codex_, targets, selection);
    return selection.units.at(index);
  }
};

TEST_F(Backoff, ContextsOfTheSameVisemeClassAreTheFirstFallback) {
  std::string explanation;
  const SelectedUnit p = UnitOfP({"pau", "ae", "p", "ae", "pau"}, 2, &explanation);
  EXPECT_EQ(p.level, BackoffLevel::kViseme);  // ae and ah are both "open"
  EXPECT_EQ(p.token, TokenOf(codex_, 0, 2));
  EXPECT_NEAR(p.target_cost, 0.5 + 0.5, 1e-12);
  EXPECT_NE(explanation.find("(ae-p+ae)  viseme  from u0 @0.200 s"), std::string::npos) << explanation;
}

TEST_F(Backoff, TheUtteranceEdgeMatchesAPauseAsSilence) {
  const auto targets = Targets(Uniform({"ae", "p"}, 0.1));
  const Selection selection = SelectUnits(codex_, targets);
  ExpectWellFormed(selection, targets);
  // #-ae+p against u1's pau-ae+m: the edge and pau are both silence, m and p both bilabial.
  EXPECT_EQ(selection.units[0].level, BackoffLevel::kViseme);
  EXPECT_EQ(selection.units[0].token, TokenOf(codex_, 1, 1));
  EXPECT_NEAR(selection.units[0].target_cost, 0.5 + 0.5, 1e-12);
  // ae-p+# against ah-p+ah: the edge is not a vowel.
  EXPECT_EQ(selection.units[1].level, BackoffLevel::kMonophone);
}

TEST_F(Backoff, OneExactContextIsADiphone) {
  std::string explanation;
  const SelectedUnit p = UnitOfP({"pau", "ah", "p", "iy", "pau"}, 2, &explanation);
  EXPECT_EQ(p.level, BackoffLevel::kDiphone);  // left ah exact, right ah ≠ iy (open vs close)
  EXPECT_NEAR(p.target_cost, 0 + 1.0, 1e-12);
  EXPECT_NE(explanation.find("(ah-p+iy)  diphone"), std::string::npos) << explanation;
}

TEST_F(Backoff, NoMatchingContextIsAMonophone) {
  std::string explanation;
  const SelectedUnit p = UnitOfP({"pau", "iy", "p", "iy", "pau"}, 2, &explanation);
  EXPECT_EQ(p.level, BackoffLevel::kMonophone);
  EXPECT_EQ(p.token, TokenOf(codex_, 0, 2));
  EXPECT_NEAR(p.target_cost, 1.0 + 1.0, 1e-12);
  EXPECT_NE(explanation.find("(iy-p+iy)  monophone"), std::string::npos) << explanation;
}

// ah in u0 has the target's duration but sits at 0 while the only well-timed iy (u1) sits at 10:
// the cheapest targets make a 10 mm jump at the join; u1's ah (a slightly worse duration) joins
// its own iy seamlessly.
class PlantedJoin : public ::testing::Test {
 protected:
  const Codex codex_ = CodexBuilder(kPhones)
                           .AddConstant("u0", {{"ah", 0.10}, {"iy", 0.20}}, 0.0)
                           .AddConstant("u1", {{"ah", 0.12}, {"iy", 0.10}}, 10.0)
                           .Build();
  const std::vector<TargetPhone> targets_ = Targets({{"ah", 0.1}, {"iy", 0.1}});
};

TEST_F(PlantedJoin, DynamicProgrammingPicksTheSmoothPairOverTheCheapestTargets) {
  const Selection selection = SelectUnits(codex_, targets_);
  ExpectWellFormed(selection, targets_);
  EXPECT_EQ(selection.units[0].token, TokenOf(codex_, 1, 0));
  EXPECT_EQ(selection.units[1].token, TokenOf(codex_, 1, 1));
  EXPECT_LT(selection.units[1].join_cost, 1e-12);
  EXPECT_NEAR(selection.total_cost, std::pow(std::log(0.12 / 0.1), 2), 1e-9);
  for (int k = 0; k < selection.via.via_point_count(); ++k) EXPECT_NEAR(selection.via.positions(k, 0), 10.0, 1e-9);
}

TEST_F(PlantedJoin, WithOneCandidatePerPhoneTheCheapestTargetsWinAndPayTheJump) {
  SelectionOptions options;
  options.max_candidates = 1;
  const Selection selection = SelectUnits(codex_, targets_, options);
  EXPECT_EQ(selection.units[0].token, TokenOf(codex_, 0, 0));
  EXPECT_EQ(selection.units[1].token, TokenOf(codex_, 1, 1));
  // 10 mm on the one channel: 3/1 × 10² (mean over markers of the squared distance, 1 channel
  // counted as a third of a marker), the best cut still sees the whole jump.
  EXPECT_GT(selection.units[1].join_cost, 100.0);
  EXPECT_NEAR(selection.total_cost, selection.units[1].join_cost, 1e-9);
}

// The token of ah (pau 0–0.2, ah 0.2–0.5, p 0.5–0.6, pau 0.6–1.0) has via points at u = −1,
// −0.5, 0.5, 1.5 and 2 (t = 0, 0.1, 0.35, 0.55, 0.6 in its utterance).
class Warp : public ::testing::Test {
 protected:
  const Codex codex_ = CodexBuilder({"pau", "ah", "p"})
                           .Add("u0", {{"pau", 0.2}, {"ah", 0.3}, {"p", 0.1}, {"pau", 0.4}},
                                {0.0, 0.1, 0.35, 0.55, 0.8, 1.0}, {0.0, 1.0, 2.0, 3.0, 4.0, 5.0})
                           .Build();
  const int token_ = 1;
};

TEST_F(Warp, ATokenMapsOntoTheTargetPhoneBoundaries) {
  const auto targets = Targets({{"pau", 0.1}, {"ah", 0.2}, {"p", 0.2}, {"pau", 0.2}});
  const ViaPointArrays normalised = codex_.NormalisedTokenViaPoints(codex_.tokens()[token_]);
  ASSERT_EQ(normalised.via_point_count(), 5);
  const ViaPointArrays warped = WarpUnit(codex_, token_, targets, 1).via;
  const std::vector<double> expected_times = {0.0, 0.05, 0.1 + 0.5 * 0.2, 0.3 + 0.5 * 0.2, 0.5};
  ASSERT_EQ(warped.via_point_count(), 5);
  for (int k = 0; k < 5; ++k) {
    EXPECT_NEAR(warped.times[k], expected_times[k], 1e-12) << k;
    EXPECT_EQ(warped.positions(k, 0), normalised.positions(k, 0)) << k;
  }
  EXPECT_EQ(warped.positions(1, 0), 1.0);
  EXPECT_EQ(warped.positions(2, 0), 2.0);
  EXPECT_EQ(warped.positions(3, 0), 3.0);
}

TEST_F(Warp, TheEndsMoveAsTheSourceDoesRescaledByTheWarp) {
  const auto targets = Targets({{"pau", 0.1}, {"ah", 0.2}, {"p", 0.2}, {"pau", 0.2}});
  const WarpedUnit unit = WarpUnit(codex_, token_, targets, 1);
  const MinJerkSpline source(codex_.utterances()[0].via);
  // The span ends at the end of p: 0.1 s in the source, 0.2 s in the target.
  EXPECT_NEAR(unit.ends.end_velocity[0], source.Evaluate(0.6, 1)[0] * 0.5, 1e-12);
  EXPECT_NEAR(unit.ends.end_acceleration[0], source.Evaluate(0.6, 2)[0] * 0.25, 1e-12);
  EXPECT_GT(std::abs(unit.ends.end_velocity[0]), 1.0);  // the source really moves there
  // It starts at the utterance's start, where the source is at rest.
  EXPECT_NEAR(unit.ends.start_velocity[0], 0.0, 1e-12);
}

TEST_F(Warp, WithoutATargetNeighbourTheSpanEndsAtTheTargetPhoneWithTheSourceValue) {
  const MinJerkSpline source(codex_.utterances()[0].via);
  {  // ah first: the left phone's points go, u = 0 (source 0.2 s) becomes the start
    const auto targets = Targets({{"ah", 0.2}, {"p", 0.2}, {"pau", 0.2}}, 1.0);
    const WarpedUnit unit = WarpUnit(codex_, token_, targets, 0);
    const ViaPointArrays& warped = unit.via;
    ASSERT_EQ(warped.via_point_count(), 4);
    const std::vector<double> times = {1.0, 1.1, 1.3, 1.4};
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(warped.times[k], times[k], 1e-12) << k;
    EXPECT_NEAR(warped.positions(0, 0), source.Evaluate(0.2)[0], 1e-12);
    EXPECT_EQ(warped.positions(1, 0), 2.0);
    EXPECT_NEAR(unit.ends.start_velocity[0], source.Evaluate(0.2, 1)[0] * 0.3 / 0.2, 1e-12);
  }
  {  // ah last: the right phone's points go, u = 1 (source 0.5 s) becomes the end
    const auto targets = Targets({{"pau", 0.1}, {"ah", 0.2}});
    const WarpedUnit unit = WarpUnit(codex_, token_, targets, 1);
    const ViaPointArrays& warped = unit.via;
    ASSERT_EQ(warped.via_point_count(), 4);
    const std::vector<double> times = {0.0, 0.05, 0.2, 0.3};
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(warped.times[k], times[k], 1e-12) << k;
    EXPECT_NEAR(warped.positions(3, 0), source.Evaluate(0.5)[0], 1e-12);
    EXPECT_NEAR(unit.ends.end_velocity[0], source.Evaluate(0.5, 1)[0] * 0.3 / 0.2, 1e-12);
  }
}

// One utterance following a smooth curve, synthesised with its own timing: every unit is a
// piece of the same motion, so neighbouring units agree at the cuts, the join point (their mean)
// is on both, and the concatenation follows the curve.
TEST(UnitSelection, UnitsThatAgreeJoinContinuouslyAtTheCuts) {
  const std::vector<PhoneSpan> phones = {{"pau", 0.15}, {"ah", 0.12}, {"p", 0.09}, {"iy", 0.11},
                                         {"t", 0.08},   {"ah", 0.14}, {"pau", 0.2}};
  double total = 0;
  for (const auto& p : phones) total += p.second;
  const auto curve = [](double t) { return 5 * std::sin(2 * M_PI * 1.3 * t) + 2 * t; };
  std::vector<double> times, values;
  for (int k = 0;; ++k) {
    const double t = std::min(total, k / 30.0);
    times.push_back(t);
    values.push_back(curve(t));
    if (t >= total) break;
  }
  const Codex codex = CodexBuilder(kPhones).Add("u0", phones, times, values).Build();
  const auto targets = Targets(phones, 0.0);
  const Selection selection = SelectUnits(codex, targets);
  ExpectWellFormed(selection, targets);
  const MinJerkSpline output(selection.via);
  for (size_t i = 0; i + 1 < targets.size(); ++i) {
    EXPECT_EQ(selection.units[i].level, BackoffLevel::kTriphone);
    EXPECT_EQ(selection.units[i].token, static_cast<int>(i));
    const double cut = selection.units[i].cut_s;
    const double lo = 0.5 * (targets[i].start_s + targets[i].end_s);
    const double hi = 0.5 * (targets[i + 1].start_s + targets[i + 1].end_s);
    EXPECT_GT(cut, lo);
    EXPECT_LT(cut, hi);
    const MinJerkSpline a = UnitSpline(codex, selection.units[i].token, targets, static_cast<int>(i));
    const MinJerkSpline b = UnitSpline(codex, selection.units[i + 1].token, targets, static_cast<int>(i) + 1);
    const double va = a.Evaluate(cut)[0], vb = b.Evaluate(cut)[0];
    // Units splined with zero end velocity missed by up to 0.19 here (their ends flatten out).
    EXPECT_NEAR(va, vb, 0.005) << "cut " << i;
    EXPECT_NEAR(output.Evaluate(cut)[0], 0.5 * (va + vb), 1e-9) << "cut " << i;
    EXPECT_NEAR(output.Evaluate(cut)[0], curve(cut), 0.05) << "cut " << i;
    // One spline: position, velocity and acceleration continuous across the cut.
    for (int d = 0; d <= 2; ++d)
      EXPECT_NEAR(output.Evaluate(cut - 1e-7, d)[0], output.Evaluate(cut + 1e-7, d)[0], 1e-2) << "derivative " << d;
  }
  double worst = 0;
  // Away from the two ends, where the output starts and stops at rest while the curve moves.
  for (double t = 0.3; t < total - 0.3; t += 0.005) worst = std::max(worst, std::abs(output.Evaluate(t)[0] - curve(t)));
  EXPECT_LT(worst, 0.005);
}

TEST(UnitSelection, ALipClosureInsideAUnitSurvivesConcatenation) {
  // Lips at 8 in the vowels, closed (−5) at the centre of p, 0 in the pauses.
  const Codex codex = CodexBuilder({"pau", "ah", "p"})
                          .AddCentres("u0", Uniform({"pau", "ah", "p", "ah", "pau"}, 0.3), {0, 8, -5, 8, 0})
                          .Build();
  const auto targets = Targets({{"pau", 0.2}, {"ah", 0.25}, {"p", 0.3}, {"ah", 0.25}, {"pau", 0.2}});
  const Selection selection = SelectUnits(codex, targets);
  ExpectWellFormed(selection, targets);
  const double closure = 0.2 + 0.25 + 0.15;
  bool found = false;
  for (int k = 0; k < selection.via.via_point_count(); ++k)
    if (std::abs(selection.via.times[k] - closure) < 1e-9) {
      found = true;
      EXPECT_EQ(selection.via.positions(k, 0), -5.0);
    }
  EXPECT_TRUE(found) << "no via point at the closure";
  EXPECT_NEAR(MinJerkSpline(selection.via).Evaluate(closure)[0], -5.0, 1e-9);
}

TEST(UnitSelection, APhoneTheCodexLacksIsAnInputErrorNamingIt) {
  const Codex codex = CodexBuilder({"pau", "ah", "zz"}).AddConstant("u0", Uniform({"pau", "ah", "pau"}, 0.1), 0).Build();
  for (const std::string missing : {"oy", "zz"}) {  // not in the phone set; in it without tokens
    try {
      SelectUnits(codex, Targets(Uniform({"pau", "ah", missing, "pau"}, 0.1)));
      ADD_FAILURE() << "no error for " << missing;
    } catch (const InputError& e) {
      EXPECT_EQ(e.place(), "phone 2");
      EXPECT_NE(std::string(e.what()).find("'" + missing + "'"), std::string::npos) << e.what();
    }
  }
}

TEST(UnitSelection, EmptyOrDisorderedTargetsAreInputErrors) {
  const Codex codex = CodexBuilder({"pau", "ah"}).AddConstant("u0", Uniform({"pau", "ah", "pau"}, 0.1), 0).Build();
  EXPECT_THROW(SelectUnits(codex, {}), InputError);
  try {
    SelectUnits(codex, {{"pau", 0, 0.1}, {"ah", 0.2, 0.2}});
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.place(), "phone 1");
  }
  try {
    SelectUnits(codex, {{"pau", 0, 0.1}, {"ah", 0.05, 0.2}});
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.place(), "phone 1");
  }
}

TEST(UnitSelection, ExplainSelectionPrintsOneLinePerPhone) {
  const Codex codex = CodexBuilder({"pau", "ah"}).AddConstant("u0", Uniform({"pau", "ah", "pau"}, 0.1), 0).Build();
  const auto targets = Targets(Uniform({"pau", "ah", "pau"}, 0.1), 0.5);
  const Selection selection = SelectUnits(codex, targets);
  const std::string text = ExplainSelection(codex, targets, selection);
  std::istringstream lines(text);
  std::string first;
  std::getline(lines, first);
  EXPECT_EQ(first, "t=0.500\u20130.600  pau  (#-pau+ah)  triphone  from u0 @0.000 s  target 0.00 join 0.00");
  EXPECT_NE(text.find("t=0.600\u20130.700  ah  (pau-ah+pau)  triphone  from u0 @0.100 s"), std::string::npos) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 3);
}

/// A random codex and target over a few phones, several channels through an output map.
struct RandomCase {
  Codex codex;
  std::vector<TargetPhone> targets;
};
RandomCase MakeRandomCase(unsigned seed) {
  std::mt19937 rng(seed);
  const std::vector<std::string> phones = {"pau", "ah", "iy", "uw", "p", "m", "t", "s", "k", "w"};
  std::uniform_int_distribution<int> pick(1, static_cast<int>(phones.size()) - 1);
  std::uniform_real_distribution<double> duration(0.04, 0.2), value(-10, 10);
  CodexContents contents;
  contents.phones = phones;
  contents.channels.basis = ChannelBasis::kFaceCoefficients;
  contents.channels.channel_names = {"c0", "c1", "c2"};
  contents.channels.marker_names = {"A", "B"};
  contents.channels.output_map = Eigen::MatrixXd(6, 3);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 3; ++c) contents.channels.output_map(r, c) = value(rng) / 10;
  for (int u = 0; u < 25; ++u) {
    CodexUtterance utterance;
    utterance.id = "u";  // (not "u" + …: GCC 12 warns falsely, -Wrestrict)
    utterance.id += std::to_string(u);
    double t = 0;
    for (int k = 0; k < 12; ++k) {
      const int phone = (k == 0 || k == 11) ? 0 : pick(rng);
      const double d = duration(rng);
      utterance.phones.push_back({phone, t, t + d});
      t += d;
    }
    std::vector<double> times;
    for (double s = 0; s < t; s += 1.0 / 30 + duration(rng) / 4) times.push_back(s);
    times.push_back(t);
    utterance.via.times = times;
    utterance.via.positions.resize(static_cast<Eigen::Index>(times.size()), 3);
    for (Eigen::Index r = 0; r < utterance.via.positions.rows(); ++r)
      for (int c = 0; c < 3; ++c) utterance.via.positions(r, c) = value(rng);
    contents.utterances.push_back(std::move(utterance));
  }
  RandomCase out{Codex::FromContents(std::move(contents)), {}};
  double t = 0.25;
  for (int k = 0; k < 30; ++k) {
    const double d = duration(rng);
    out.targets.push_back({phones[(k == 0 || k == 29) ? 0 : pick(rng)], t, t + d});
    t += d;
  }
  return out;
}

TEST(UnitSelection, SelectionIsDeterministicAndWellFormed) {
  const RandomCase a = MakeRandomCase(7);
  const RandomCase b = MakeRandomCase(7);
  const Selection first = SelectUnits(a.codex, a.targets);
  const Selection second = SelectUnits(b.codex, b.targets);
  ExpectWellFormed(first, a.targets);
  ASSERT_EQ(first.via.times, second.via.times);
  EXPECT_TRUE(first.via.positions == second.via.positions);
  EXPECT_EQ(first.total_cost, second.total_cost);
  for (size_t i = 0; i < first.units.size(); ++i) {
    EXPECT_EQ(first.units[i].token, second.units[i].token);
    EXPECT_EQ(first.units[i].cut_s, second.units[i].cut_s);
  }
  EXPECT_EQ(ExplainSelection(a.codex, a.targets, first), ExplainSelection(b.codex, b.targets, second));
  // The total is the sum of its parts, and every unit's centre is the target phone.
  double total = 0;
  for (size_t i = 0; i < first.units.size(); ++i) {
    total += first.units[i].target_cost + first.units[i].join_cost;
    const CodexToken& token = a.codex.tokens()[first.units[i].token];
    EXPECT_EQ(a.codex.phones()[a.codex.KeyOf(token).centre], a.targets[i].phone);
    if (i + 1 < first.units.size()) {
      EXPECT_LT(first.units[i].cut_s, first.units[i + 1].cut_s);
    }
  }
  EXPECT_NEAR(total, first.total_cost, 1e-9 * std::max(1.0, total));
}

TEST(UnitSelection, JoinCostsAreTheMeanSquaredMarkerMismatchAtTheBestCut) {
  // An independent computation of each chosen join: units warped and splined here, compared
  // through the output map W (6 × 3, two markers) at the five cut times between the centres.
  const RandomCase c = MakeRandomCase(3);
  const SelectionOptions options;
  const Selection selection = SelectUnits(c.codex, c.targets, options);
  const Eigen::MatrixXd& w = c.codex.channels().output_map;
  for (size_t i = 1; i < c.targets.size(); ++i) {
    const MinJerkSpline a = UnitSpline(c.codex, selection.units[i - 1].token, c.targets, static_cast<int>(i) - 1);
    const MinJerkSpline b = UnitSpline(c.codex, selection.units[i].token, c.targets, static_cast<int>(i));
    const double lo = 0.5 * (c.targets[i - 1].start_s + c.targets[i - 1].end_s);
    const double hi = 0.5 * (c.targets[i].start_s + c.targets[i].end_s);
    double best = 1e300, best_cut = 0;
    for (int k = 0; k < options.cut_candidates; ++k) {
      const double t = lo + (k + 1.0) / (options.cut_candidates + 1.0) * (hi - lo);
      const Eigen::VectorXd dp = w * (a.Evaluate(t) - b.Evaluate(t));
      const Eigen::VectorXd dv = w * (a.Evaluate(t, 1) - b.Evaluate(t, 1));
      const double cost = options.join_weight * dp.squaredNorm() / 2 + options.join_velocity_weight * dv.squaredNorm() / 2;
      if (cost < best) {
        best = cost;
        best_cut = t;
      }
    }
    EXPECT_NEAR(selection.units[i].join_cost, best, 1e-9 * std::max(1.0, best)) << "join " << i;
    EXPECT_NEAR(selection.units[i - 1].cut_s, best_cut, 1e-12) << "join " << i;
  }
}

TEST(UnitSelection, MoreCandidatesNeverCostMore) {
  // Candidates are ranked the same way whatever the limit, so a smaller lattice is part of a
  // larger one and the Viterbi optimum can only fall as the limit grows.
  const RandomCase c = MakeRandomCase(11);
  SelectionOptions options;
  double previous = 1e300;
  for (int m : {1, 2, 4, 8, 24}) {
    options.max_candidates = m;
    const double total = SelectUnits(c.codex, c.targets, options).total_cost;
    EXPECT_LE(total, previous + 1e-12) << m;
    previous = total;
  }
}

TEST(UnitSelection, AnUtteranceOfABuiltCodexIsResynthesisedFromItsOwnTokens) {
  // BuildCodex over smooth planted motion (one marker, three channels); synthesising one of its
  // utterances with its own timing picks that utterance's own tokens (exact triphones, its own
  // durations, seamless joins) and follows the recording within the extraction bound.
  std::mt19937 rng(17);
  const std::vector<std::string> names = {"pau", "ah", "iy", "p", "t", "s", "m"};
  std::uniform_int_distribution<int> pick(1, static_cast<int>(names.size()) - 1);
  std::uniform_real_distribution<double> duration(0.06, 0.16), phase(0, 2 * M_PI);
  std::vector<TrainingUtterance> utterances;
  for (int u = 0; u < 4; ++u) {
    TrainingUtterance training;
    training.id = "u" + std::to_string(u);
    double t = 0;
    for (int k = 0; k < 14; ++k) {
      const double d = k == 0 || k == 13 ? 0.25 : duration(rng);
      training.phones.push_back({k == 0 || k == 13 ? "pau" : names[pick(rng)], t, t + d});
      t += d;
    }
    const int frames = static_cast<int>(std::floor(t * 60)) + 1;
    training.channels.resize(frames, 3);
    const double p0 = phase(rng), p1 = phase(rng);
    for (int f = 0; f < frames; ++f) {
      const double x = f / 60.0;
      training.channels.row(f) << 4 * std::sin(2 * M_PI * 2.1 * x + p0), 3 * std::cos(2 * M_PI * 3.3 * x + p1),
          2 * std::sin(2 * M_PI * 1.2 * x) * std::cos(2 * M_PI * 4.0 * x + p0);
    }
    utterances.push_back(std::move(training));
  }
  CodexChannels channels;
  channels.basis = ChannelBasis::kMarkers;
  channels.channel_names = {"M.x", "M.y", "M.z"};
  channels.marker_names = {"M"};
  CodexBuildOptions build;
  build.error_bound_mm = 0.3;
  build.threads = 1;
  const Codex codex = BuildCodex(static_cast<int>(utterances.size()), [&](int i) { return utterances[i]; }, channels,
                                 {}, {}, build);
  const int chosen = 2;
  std::vector<TargetPhone> targets;
  for (const auto& p : utterances[chosen].phones) targets.push_back({p.phone, p.start_s, p.end_s});
  const Selection selection = SelectUnits(codex, targets);
  ExpectWellFormed(selection, targets);
  for (size_t i = 0; i < targets.size(); ++i) {
    EXPECT_EQ(selection.units[i].level, BackoffLevel::kTriphone) << i;
    EXPECT_EQ(codex.tokens()[selection.units[i].token].utterance, chosen) << i;
    EXPECT_EQ(codex.tokens()[selection.units[i].token].phone, static_cast<int>(i));
  }
  const MinJerkSpline output(selection.via);
  const Eigen::MatrixXd& recorded = utterances[chosen].channels;
  double squares = 0;
  int count = 0;
  for (int f = 0; f < recorded.rows(); ++f) {
    const double t = f / 60.0;
    if (t < 0.25 || t > targets.back().end_s - 0.25) continue;  // the ends start and stop at rest
    squares += (output.Evaluate(t).transpose() - recorded.row(f)).squaredNorm();
    ++count;
  }
  EXPECT_LT(std::sqrt(squares / count), 2 * build.error_bound_mm);
}

}  // namespace
}  // namespace viaface::codex
