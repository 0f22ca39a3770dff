// Linear prediction and line spectral pairs: hand-worked answers, round trips on many random
// stable filters, an independent check of the LSFs as zeros of P and Q, and stabilisation of bad
// input.
#include "viaface/acoustics/lpc.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

namespace viaface::acoustics {
namespace {

constexpr double kPi = std::numbers::pi;

/// A(z) from reflection coefficients by the step-up recursion (Markel & Gray 1976 §5.3): stable
/// exactly when every |k| < 1, so random k give random stable filters of any order.
Eigen::VectorXd StepUp(const std::vector<double>& k) {
  Eigen::VectorXd a = Eigen::VectorXd::Zero(static_cast<int>(k.size()) + 1);
  a[0] = 1;
  for (size_t i = 1; i <= k.size(); ++i) {
    Eigen::VectorXd prev = a;
    for (size_t j = 1; j < i; ++j) a[j] = prev[j] + k[i - 1] * prev[i - j];
    a[i] = k[i - 1];
  }
  return a;
}

Eigen::VectorXd RandomStableFilter(int order, std::mt19937_64& rng, double max_k = 0.95) {
  std::uniform_real_distribution<double> u(-max_k, max_k);
  std::vector<double> k(order);
  for (double& v : k) v = u(rng);
  return StepUp(k);
}

/// P(e^jω) or Q(e^jω) straight from the definition, with complex arithmetic (independent of the
/// Chebyshev evaluation inside LpcToLsp): A(z) ± z^−(p+1) A(1/z).
double SumDifferenceMagnitude(const Eigen::VectorXd& a, double w, double sign) {
  const int p = static_cast<int>(a.size()) - 1;
  std::complex<double> z = std::polar(1.0, w), az = 0, ainv = 0;
  for (int k = 0; k <= p; ++k) {
    az += a[k] * std::pow(z, -k);
    ainv += a[k] * std::pow(z, k);
  }
  return std::abs(az + sign * std::pow(z, -(p + 1)) * ainv);
}

TEST(LpcTest, LspsOfAHandWorkedSecondOrderFilter) {
  // A(z) = 1 − 0.9 z^−1 + 0.81 z^−2: poles 0.9 e^{±jπ/3}. P/(1 + z^−1) = 1 + (a1 + a2 − 1) z^−1 + z^−2
  // and Q/(1 − z^−1) = 1 + (a1 − a2 + 1) z^−1 + z^−2, so cos ω1 = (1 − a1 − a2)/2 = 0.545 and
  // cos ω2 = −(1 + a1 − a2)/2 = 0.355: the pair straddles the pole angle π/3.
  Eigen::VectorXd a(3);
  a << 1.0, -0.9, 0.81;
  Eigen::VectorXd lsp = LpcToLsp(a);
  ASSERT_EQ(lsp.size(), 2);
  EXPECT_NEAR(lsp[0], std::acos(0.545), 1e-11);
  EXPECT_NEAR(lsp[1], std::acos(0.355), 1e-11);
  EXPECT_LT(lsp[0], kPi / 3);
  EXPECT_GT(lsp[1], kPi / 3);
}

TEST(LpcTest, FirstOrderFilterHasOneLspFromP) {
  // p = 1: P = 1 + 2 a1 z^−1 + z^−2 → cos ω = −a1; Q = 1 − z^−2 is all trivial.
  Eigen::VectorXd a(2);
  a << 1.0, -0.6;
  Eigen::VectorXd lsp = LpcToLsp(a);
  ASSERT_EQ(lsp.size(), 1);
  EXPECT_NEAR(lsp[0], std::acos(0.6), 1e-11);
  EXPECT_NEAR((LspToLpc(lsp) - a).cwiseAbs().maxCoeff(), 0.0, 1e-12);
}

TEST(LpcTest, FilterBuiltFromKnownLspsGivesThemBack) {
  for (int p : {3, 10, 12, 16}) {
    Eigen::VectorXd lsp(p);
    for (int i = 0; i < p; ++i) lsp[i] = kPi * (i + 1) / (p + 1) + 0.15 * std::sin(1.7 * i) / (p + 1);
    Eigen::VectorXd a = LspToLpc(lsp);
    EXPECT_DOUBLE_EQ(a[0], 1.0);
    ASSERT_TRUE(IsStableLpc(a)) << "p = " << p;
    EXPECT_LT((LpcToLsp(a) - lsp).cwiseAbs().maxCoeff(), 1e-10) << "p = " << p;
  }
  // The even spread is the LSF set of A(z) = 1.
  Eigen::VectorXd spread(10);
  for (int i = 0; i < 10; ++i) spread[i] = kPi * (i + 1) / 11;
  Eigen::VectorXd one = LspToLpc(spread);
  EXPECT_NEAR(one[0], 1.0, 1e-14);
  EXPECT_LT(one.tail(10).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(LpcTest, LpcToLspToLpcRoundTripIsExactOnRandomStableFiltersOfOrders2To24) {
  std::mt19937_64 rng(20240601);
  double worst = 0;
  for (int order = 2; order <= 24; ++order) {
    for (int trial = 0; trial < 40; ++trial) {
      Eigen::VectorXd a = RandomStableFilter(order, rng);
      Eigen::VectorXd lsp = LpcToLsp(a);
      Eigen::VectorXd back = LspToLpc(lsp);
      const double err = (back - a).cwiseAbs().maxCoeff();
      worst = std::max(worst, err);
      if (order <= 20) {
        ASSERT_LT(err, 1e-9) << "order " << order << " trial " << trial;
      }
      ASSERT_LT(err, 1e-8) << "order " << order << " trial " << trial;
    }
  }
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", worst);
  RecordProperty("worst_round_trip_error", text);
}

TEST(LpcTest, LspsInterlaceLieInsideZeroToPiAndAreZerosOfPAndQ) {
  std::mt19937_64 rng(7);
  for (int order = 2; order <= 20; order += 3) {
    for (int trial = 0; trial < 20; ++trial) {
      Eigen::VectorXd a = RandomStableFilter(order, rng);
      Eigen::VectorXd lsp = LpcToLsp(a);
      ASSERT_EQ(lsp.size(), order);
      EXPECT_GT(lsp[0], 0.0);
      EXPECT_LT(lsp[order - 1], kPi);
      for (int i = 1; i < order; ++i) EXPECT_GT(lsp[i], lsp[i - 1]);
      // Odd-numbered LSFs (1st, 3rd, …) are zeros of the sum polynomial P, the others of Q;
      // checked at each zero against the polynomial's size a little way off it.
      for (int i = 0; i < order; ++i) {
        const double sign = i % 2 == 0 ? +1.0 : -1.0;
        const double at = SumDifferenceMagnitude(a, lsp[i], sign);
        const double near = SumDifferenceMagnitude(a, lsp[i] + 1e-4, sign);
        EXPECT_LT(at, 1e-9) << "order " << order << " LSF " << i;
        EXPECT_LT(at, 1e-4 * near) << "order " << order << " LSF " << i;
      }
    }
  }
}

TEST(LpcTest, SharpResonancesStillGiveAllTheirLsps) {
  // Reflection coefficients near ±1 put poles close to the circle and LSF pairs close together.
  std::mt19937_64 rng(99);
  for (int trial = 0; trial < 30; ++trial) {
    Eigen::VectorXd a = RandomStableFilter(16, rng, 0.995);
    Eigen::VectorXd lsp = LpcToLsp(a);
    EXPECT_LT((LspToLpc(lsp) - a).cwiseAbs().maxCoeff(), 1e-7) << "trial " << trial;
  }
}

TEST(LpcTest, LpcToLspRefusesAnUnstableFilter) {
  Eigen::VectorXd a(3);
  a << 1.0, -2.5, 1.0;  // zeros at 2 and 0.5
  EXPECT_THROW(LpcToLsp(a), std::invalid_argument);
  Eigen::VectorXd nan(2);
  nan << 1.0, std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(LpcToLsp(nan), std::invalid_argument);
}

TEST(LpcTest, IsStableLpcKnownAnswers) {
  auto v = [](std::initializer_list<double> x) {
    Eigen::VectorXd r(static_cast<int>(x.size()));
    int i = 0;
    for (double e : x) r[i++] = e;
    return r;
  };
  EXPECT_TRUE(IsStableLpc(v({1.0})));
  EXPECT_TRUE(IsStableLpc(v({1.0, -0.5})));            // zero at 0.5
  EXPECT_FALSE(IsStableLpc(v({1.0, -1.5})));           // zero at 1.5
  EXPECT_FALSE(IsStableLpc(v({1.0, -1.0})));           // zero on the circle
  EXPECT_TRUE(IsStableLpc(v({1.0, -1.8, 0.81})));      // double zero at 0.9
  EXPECT_FALSE(IsStableLpc(v({1.0, 0.0, 1.0})));       // ±j, on the circle
  EXPECT_FALSE(IsStableLpc(v({1.0, -2.5, 1.0})));      // 2 and 0.5
  EXPECT_TRUE(IsStableLpc(v({2.0, -1.0})));            // not monic: zero at 0.5
  EXPECT_FALSE(IsStableLpc(v({1.0, std::numeric_limits<double>::infinity()})));
  // (1 − 0.9 z^−1)(1 − 1.1 z^−1)(1 + 0.5 z^−1): one zero outside.
  EXPECT_FALSE(IsStableLpc(v({1.0, -1.5, -0.01, 0.495})));
  EXPECT_TRUE(IsStableLpc(StepUp({0.9, -0.94, 0.5, 0.99, -0.2})));
}

TEST(LpcTest, StabiliseLspMakesAnyInputAStableFilter) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  std::vector<Eigen::VectorXd> inputs;
  Eigen::VectorXd x(12);
  x << 0.3, 0.2, 0.5, 0.5, 0.5, 1.0, 0.9, 2.0, 3.0, 3.3, -1.0, 2.5;  // out of order, equal, out of range
  inputs.push_back(x);
  x << nan, 0.2, nan, 0.6, 0.8, nan, 1.4, 1.6, 2.0, nan, 2.8, nan;
  inputs.push_back(x);
  x.setConstant(nan);
  inputs.push_back(x);
  x.setConstant(1.0);
  inputs.push_back(x);
  x << -inf, inf, 0, 0, 0, 0, 7, 7, 7, 1e300, -1e300, 3.14159;
  inputs.push_back(x);
  x.setConstant(0.0);
  inputs.push_back(x);
  for (size_t t = 0; t < inputs.size(); ++t) {
    Eigen::VectorXd s = StabiliseLsp(inputs[t], 0.01);
    ASSERT_TRUE(s.allFinite()) << "input " << t;
    EXPECT_GE(s[0], 0.01 - 1e-15) << "input " << t;
    EXPECT_LE(s[11], kPi - 0.01 + 1e-15) << "input " << t;
    for (int i = 1; i < 12; ++i) EXPECT_GE(s[i] - s[i - 1], 0.01 - 1e-12) << "input " << t << " at " << i;
    Eigen::VectorXd a = LspToLpc(s);
    ASSERT_TRUE(IsStableLpc(a)) << "input " << t;
    // Twelve LSFs packed 0.01 apart are a cluster of nearly coincident poles, whose positions are
    // ill-conditioned in the coefficients: the round trip holds, less tightly than for speech.
    EXPECT_LT((LpcToLsp(a) - s).cwiseAbs().maxCoeff(), 1e-4) << "input " << t;
  }
}

TEST(LpcTest, StabiliseLspLeavesValidLspsAlone) {
  std::mt19937_64 rng(3);
  Eigen::VectorXd lsp = LpcToLsp(RandomStableFilter(12, rng, 0.8));
  for (int i = 1; i < 12; ++i) ASSERT_GT(lsp[i] - lsp[i - 1], 0.02);  // so 0.01 is not binding
  EXPECT_EQ(StabiliseLsp(lsp, 0.01), lsp);
}

TEST(LpcTest, AutocorrelationLpcRecoversASyntheticAr2Process) {
  // x[n] = 1.2728 x[n−1] − 0.81 x[n−2] + e[n]: A(z) = 1 − 1.2728 z^−1 + 0.81 z^−2 (poles
  // 0.9 e^{±jπ/4}); with 200 000 samples the estimate's standard error is ~0.002.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.1);
  const double a1 = -2 * 0.9 * std::cos(kPi / 4), a2 = 0.81;
  std::vector<float> x(200000);
  double y1 = 0, y2 = 0;
  for (int n = -1000; n < static_cast<int>(x.size()); ++n) {
    const double y = noise(rng) - a1 * y1 - a2 * y2;
    y2 = y1;
    y1 = y;
    if (n >= 0) x[n] = static_cast<float>(y);
  }
  double error = 0;
  Eigen::VectorXd a = LpcAutocorrelation(x, 2, &error, 10000.0, 0.0);
  EXPECT_DOUBLE_EQ(a[0], 1.0);
  EXPECT_NEAR(a[1], a1, 0.01);
  EXPECT_NEAR(a[2], a2, 0.01);
  // The prediction error per sample of the Hann-windowed frame: the innovation variance times
  // the window's mean square (3/8).
  EXPECT_NEAR(error, 0.01 * 0.375, 0.01 * 0.375 * 0.03);
  // A higher order fit finds nothing beyond the second coefficient.
  Eigen::VectorXd a6 = LpcAutocorrelation(x, 6, nullptr, 10000.0, 0.0);
  EXPECT_NEAR(a6[1], a1, 0.015);
  EXPECT_NEAR(a6[2], a2, 0.015);
  for (int k = 3; k <= 6; ++k) EXPECT_NEAR(a6[k], 0.0, 0.015) << "k = " << k;
}

TEST(LpcTest, LagWindowWidensBandwidthButKeepsTheResonance) {
  // A sharp resonance (pole radius 0.995 at 10 kHz ≈ 16 Hz bandwidth) analysed with and without
  // the 60 Hz Gaussian lag window: with it the pole moves inward at the same angle.
  const double r = 0.995, theta = 2 * kPi * 1000 / 10000;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<float> x(100000);
  double y1 = 0, y2 = 0;
  for (int n = -5000; n < static_cast<int>(x.size()); ++n) {
    const double y = noise(rng) + 2 * r * std::cos(theta) * y1 - r * r * y2;
    y2 = y1;
    y1 = y;
    if (n >= 0) x[n] = static_cast<float>(y * 1e-3);
  }
  Eigen::VectorXd plain = LpcAutocorrelation(x, 2, nullptr, 10000.0, 0.0);
  Eigen::VectorXd windowed = LpcAutocorrelation(x, 2, nullptr, 10000.0, 60.0);
  const double r_plain = std::sqrt(plain[2]), r_windowed = std::sqrt(windowed[2]);
  EXPECT_NEAR(r_plain, r, 0.003);
  EXPECT_LT(r_windowed, r_plain - 0.001);
  EXPECT_GT(r_windowed, 0.98);
  EXPECT_NEAR(std::acos(-windowed[1] / (2 * r_windowed)), theta, 0.01);
}

TEST(LpcTest, SilentFrameGivesTheIdentityFilter) {
  std::vector<float> zeros(250, 0.0f);
  double error = -1;
  Eigen::VectorXd a = LpcAutocorrelation(zeros, 12, &error);
  ASSERT_EQ(a.size(), 13);
  EXPECT_EQ(a[0], 1.0);
  EXPECT_EQ(a.tail(12).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(error, 0.0);
  EXPECT_EQ(LpcAutocorrelation(std::span<const float>(), 12).size(), 13);
}

TEST(LpcTest, AutocorrelationLpcIsStableOnHardFrames) {
  // A pure sinusoid (singular autocorrelation), a step, a single impulse, tiny noise, order 24.
  std::vector<std::vector<float>> frames;
  std::vector<float> f(250);
  for (int i = 0; i < 250; ++i) f[i] = static_cast<float>(std::sin(0.3 * i));
  frames.push_back(f);
  for (int i = 0; i < 250; ++i) f[i] = i < 125 ? 0.0f : 1.0f;
  frames.push_back(f);
  std::fill(f.begin(), f.end(), 0.0f);
  f[100] = 1.0f;
  frames.push_back(f);
  std::mt19937_64 rng(1);
  std::normal_distribution<float> n(0.0f, 1e-7f);
  for (float& v : f) v = n(rng);
  frames.push_back(f);
  for (size_t t = 0; t < frames.size(); ++t) {
    for (int order : {2, 12, 24}) {
      Eigen::VectorXd a = LpcAutocorrelation(frames[t], order);
      ASSERT_TRUE(a.allFinite());
      EXPECT_TRUE(IsStableLpc(a)) << "frame " << t << " order " << order;
      EXPECT_NO_THROW(LpcToLsp(a)) << "frame " << t << " order " << order;
    }
  }
}

TEST(LpcTest, PreEmphasisAndDeEmphasisAreInversesAcrossBlocks) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  std::vector<float> x(1000);
  for (float& v : x) v = u(rng);
  std::vector<float> y = PreEmphasise(x, 0.97);
  EXPECT_FLOAT_EQ(y[0], x[0]);
  EXPECT_FLOAT_EQ(y[5], x[5] - 0.97f * x[4]);
  // The previous-sample argument continues a signal across blocks.
  std::vector<float> tail = PreEmphasise(std::span<const float>(x).subspan(600), 0.97, x[599]);
  for (size_t i = 0; i < tail.size(); ++i) EXPECT_FLOAT_EQ(tail[i], y[600 + i]);
  // De-emphasis in two blocks with carried state restores the input.
  double state = 0;
  std::span<float> all(y);
  DeEmphasiseInPlace(all.first(337), 0.97, &state);
  DeEmphasiseInPlace(all.subspan(337), 0.97, &state);
  for (size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(y[i], x[i], 1e-5) << i;
}

}  // namespace
}  // namespace viaface::acoustics
