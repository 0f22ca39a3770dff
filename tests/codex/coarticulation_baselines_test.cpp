#include "viaface/codex/coarticulation_baselines.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "viaface/base/error.h"

namespace viaface::codex {
namespace {

/// Targets for aa, iy, p, pau (sorted, as LearnPhoneTargets keeps them), two channels.
PhoneTargets HandTargets() {
  PhoneTargets t;
  t.phones = {"aa", "iy", "p", "pau"};
  t.targets.resize(4, 2);
  t.targets << 10, -2,  //
      4, 6,             //
      -5, 1,            //
      0, 0;
  t.fallback = t.targets.colwise().mean().transpose();
  return t;
}

Eigen::RowVectorXd Row(const PhoneTargets& t, const std::string& phone) { return t.Target(phone).transpose(); }

TEST(CohenMassaro, ASinglePhoneGivesItsTargetEverywhere) {
  const PhoneTargets targets = HandTargets();
  const Eigen::MatrixXd x = CohenMassaroTrajectory(targets, {{"iy", 0.1, 0.3}}, 100.0, 0.0, 50);
  ASSERT_EQ(x.rows(), 50);
  ASSERT_EQ(x.cols(), 2);
  for (int f = 0; f < 50; ++f) EXPECT_TRUE(x.row(f).isApprox(Row(targets, "iy"), 1e-14)) << f;
}

TEST(CohenMassaro, TwoPhonesOfEqualDominanceMeetHalfwayBetweenTheirCentres) {
  const PhoneTargets targets = HandTargets();
  // Centres 0.1 and 0.3 s; frame 20 at 100 Hz is t = 0.2.
  const Eigen::MatrixXd x = CohenMassaroTrajectory(targets, {{"aa", 0.0, 0.2}, {"iy", 0.2, 0.4}}, 100.0, 0.0, 41);
  EXPECT_TRUE(x.row(20).isApprox(0.5 * (Row(targets, "aa") + Row(targets, "iy")), 1e-9)) << x.row(20);
  // Nearer a centre, nearer its target.
  EXPECT_LT((x.row(10) - Row(targets, "aa")).norm(), (x.row(10) - Row(targets, "iy")).norm());
}

TEST(CohenMassaro, ABilabialDominatesByItsAlpha) {
  const PhoneTargets targets = HandTargets();
  DominanceOptions options;  // α = 1 for aa, 4 for p
  const Eigen::MatrixXd x =
      CohenMassaroTrajectory(targets, {{"aa", 0.0, 0.2}, {"p", 0.2, 0.4}}, 100.0, 0.0, 41, options);
  const Eigen::RowVectorXd expected = (1.0 * Row(targets, "aa") + 4.0 * Row(targets, "p")) / 5.0;
  EXPECT_TRUE(x.row(20).isApprox(expected, 1e-9)) << x.row(20) << " vs " << expected;
}

TEST(CohenMassaro, MatchesTheDominanceFormulaWithAsymmetricRatesAndAnExponent) {
  const PhoneTargets targets = HandTargets();
  DominanceOptions options;
  options.theta_before = 12.0;
  options.theta_after = 30.0;
  options.exponent = 1.5;
  const std::vector<TargetPhone> phones = {{"pau", 0.0, 0.1}, {"aa", 0.1, 0.25}, {"p", 0.25, 0.33}, {"iy", 0.33, 0.5}};
  const Eigen::MatrixXd x = CohenMassaroTrajectory(targets, phones, 60.0, 0.02, 30, options);
  for (int f = 0; f < 30; ++f) {
    const double t = 0.02 + f / 60.0;
    Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(2);
    double weight = 0;
    for (const auto& phone : phones) {
      const double centre = 0.5 * (phone.start_s + phone.end_s);
      const double tau = t - centre;
      const double theta = tau < 0 ? options.theta_before : options.theta_after;
      const double alpha = phone.phone == "p" ? options.alpha_bilabial : phone.phone == "pau" ? options.alpha_silence : options.alpha;
      const double d = alpha * std::exp(-theta * std::pow(std::abs(tau), options.exponent));
      sum += d * Row(targets, phone.phone);
      weight += d;
    }
    EXPECT_TRUE(x.row(f).isApprox(sum / weight, 1e-12)) << "frame " << f;
  }
}

TEST(CohenMassaro, FarFromEveryPhoneTheNearestTargetHolds) {
  // θ so steep that every dominance underflows to 0 at t = 5 s: the formula's 0/0 becomes the
  // nearest phone's target, never NaN.
  const PhoneTargets targets = HandTargets();
  DominanceOptions options;
  options.theta_before = options.theta_after = 1e4;
  const Eigen::MatrixXd x = CohenMassaroTrajectory(targets, {{"aa", 0.0, 0.1}, {"iy", 0.1, 0.2}}, 1.0, 5.0, 1, options);
  EXPECT_EQ(x.row(0), Row(targets, "iy"));
  const Eigen::MatrixXd y = CohenMassaroTrajectory(targets, {{"aa", 0.0, 0.1}, {"iy", 0.1, 0.2}}, 1.0, -5.0, 1, options);
  EXPECT_EQ(y.row(0), Row(targets, "aa"));
}

TEST(Keyframes, TargetsAtTheCentresLinearBetweenHeldAtTheEnds) {
  const PhoneTargets targets = HandTargets();
  // Centres 0.1, 0.3, 0.45 s at 100 Hz.
  const std::vector<TargetPhone> phones = {{"aa", 0.0, 0.2}, {"iy", 0.2, 0.4}, {"p", 0.4, 0.5}};
  const Eigen::MatrixXd x = KeyframeTrajectory(targets, phones, 100.0, 0.0, 60);
  EXPECT_TRUE(x.row(10).isApprox(Row(targets, "aa"), 1e-12));
  EXPECT_TRUE(x.row(30).isApprox(Row(targets, "iy"), 1e-12));
  EXPECT_TRUE(x.row(45).isApprox(Row(targets, "p"), 1e-12));
  EXPECT_TRUE(x.row(20).isApprox(0.5 * (Row(targets, "aa") + Row(targets, "iy")), 1e-12));
  EXPECT_TRUE(x.row(35).isApprox(2.0 / 3 * Row(targets, "iy") + 1.0 / 3 * Row(targets, "p"), 1e-12));
  EXPECT_EQ(x.row(0), Row(targets, "aa"));
  EXPECT_EQ(x.row(59), Row(targets, "p"));
}

TEST(Keyframes, AnUnknownPhoneTakesTheFallback) {
  const PhoneTargets targets = HandTargets();
  const Eigen::MatrixXd x = KeyframeTrajectory(targets, {{"zz", 0.0, 0.2}}, 100.0, 0.0, 5);
  for (int f = 0; f < 5; ++f) EXPECT_TRUE(x.row(f).transpose().isApprox(targets.fallback, 1e-14));
}

// A planted corpus: during the middle third of each phone the channels hold that phone's
// target exactly; elsewhere (the transitions) they are noise, and a few frames are gaps.
TEST(PhoneTargets, LearntTargetsOfAPlantedCorpusAreExact) {
  const std::map<std::string, Eigen::Vector2d> planted = {
      {"pau", {1, -1}}, {"aa", {5, 2}}, {"p", {-3, 0.5}}, {"m", {-2.5, 7}}};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> noise(-100, 100);
  const auto make = [&](const std::string& id, double start_s, const std::vector<TrainingPhone>& phones) {
    TrainingUtterance u;
    u.id = id;
    u.rate_hz = 60;
    u.start_time_s = start_s;
    const int frames = static_cast<int>(std::round((phones.back().end_s - start_s) * 60)) + 1;
    u.channels.resize(frames, 2);
    for (int f = 0; f < frames; ++f) {
      const double t = start_s + f / 60.0;
      u.channels.row(f) = Eigen::RowVector2d(noise(rng), noise(rng));
      for (const auto& p : phones) {
        const double third = (p.end_s - p.start_s) / 3;
        if (t >= p.start_s + third - 1e-9 && t <= p.end_s - third + 1e-9)
          u.channels.row(f) = planted.at(p.phone == "AA1" ? "aa" : p.phone).transpose();
      }
    }
    u.phones = phones;
    return u;
  };
  std::vector<TrainingUtterance> corpus;
  corpus.push_back(make("u0", 0.0, {{"pau", 0.0, 0.3}, {"AA1", 0.3, 0.6}, {"p", 0.6, 0.75}, {"aa", 0.75, 1.05}, {"pau", 1.05, 1.35}}));
  corpus.push_back(make("u1", 10.0, {{"pau", 10.0, 10.2}, {"m", 10.2, 10.35}, {"aa", 10.35, 10.65}, {"pau", 10.65, 11.0}}));
  // Gaps: one channel of a middle-third frame of aa, and a whole transition frame.
  corpus[0].channels(27, 1) = std::numeric_limits<double>::quiet_NaN();
  corpus[0].channels(3, 0) = corpus[0].channels(3, 1) = std::numeric_limits<double>::quiet_NaN();

  const PhoneTargets learnt = LearnPhoneTargets(corpus);
  ASSERT_EQ(learnt.phones, (std::vector<std::string>{"aa", "m", "p", "pau"}));  // AA1 is aa
  ASSERT_EQ(learnt.targets.rows(), 4);
  for (int r = 0; r < 4; ++r)
    EXPECT_TRUE(learnt.targets.row(r).transpose().isApprox(planted.at(learnt.phones[r]), 1e-12)) << learnt.phones[r];
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& [phone, target] : planted) mean += target / 4;
  EXPECT_TRUE(learnt.fallback.isApprox(mean, 1e-12));
  EXPECT_TRUE(learnt.Target("AA1").isApprox(planted.at("aa"), 1e-12));
  EXPECT_TRUE(learnt.Target("oy").isApprox(mean, 1e-12));
}

TEST(PhoneTargets, NoLabelledFramesIsAnInputError) {
  EXPECT_THROW(LearnPhoneTargets({}), InputError);
  TrainingUtterance u;
  u.id = "u0";
  u.channels = Eigen::MatrixXd::Zero(10, 2);
  EXPECT_THROW(LearnPhoneTargets({u}), InputError);
}

}  // namespace
}  // namespace viaface::codex
