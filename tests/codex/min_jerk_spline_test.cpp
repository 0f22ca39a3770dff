#include "viaface/codex/min_jerk_spline.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <stdexcept>

namespace viaface::codex {
namespace {

ViaPointArrays RandomViaPoints(int n, int channels, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> gap(0.05, 0.6), value(-20.0, 20.0);
  ViaPointArrays via;
  double t = 0.3;
  for (int i = 0; i < n; ++i) {
    via.times.push_back(t);
    t += gap(rng);
  }
  via.positions.resize(n, channels);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < channels; ++c) via.positions(i, c) = value(rng);
  return via;
}

/// Polynomial coefficients c0…c5 (in τ = t − t0) of the quintic with the given position,
/// velocity and acceleration at τ = 0 and τ = h, by solving the 6 × 6 system directly: an
/// independent check of the implementation's Hermite basis.
Eigen::Matrix<double, 6, 1> QuinticCoefficients(double h, double p0, double v0, double a0, double p1, double v1,
                                                double a1) {
  Eigen::Matrix<double, 6, 6> m = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> rhs;
  rhs << p0, v0, a0, p1, v1, a1;
  m(0, 0) = 1;
  m(1, 1) = 1;
  m(2, 2) = 2;
  for (int j = 0; j < 6; ++j) {
    m(3, j) = std::pow(h, j);
    m(4, j) = j >= 1 ? j * std::pow(h, j - 1) : 0;
    m(5, j) = j >= 2 ? j * (j - 1) * std::pow(h, j - 2) : 0;
  }
  return m.fullPivLu().solve(rhs);
}

/// ∫ jerk² over the piecewise quintic with the given knot values (one channel). Jerk is a
/// quadratic in τ, so three-point Gauss–Legendre quadrature is exact.
double JerkEnergy(const std::vector<double>& t, const Eigen::VectorXd& p, const Eigen::VectorXd& v,
                  const Eigen::VectorXd& a) {
  const double nodes[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)};
  const double weights[3] = {5.0 / 9, 8.0 / 9, 5.0 / 9};
  double energy = 0.0;
  for (size_t k = 0; k + 1 < t.size(); ++k) {
    const double h = t[k + 1] - t[k];
    const auto c = QuinticCoefficients(h, p[k], v[k], a[k], p[k + 1], v[k + 1], a[k + 1]);
    for (int q = 0; q < 3; ++q) {
      const double tau = 0.5 * h * (nodes[q] + 1);
      const double jerk = 6 * c[3] + 24 * c[4] * tau + 60 * c[5] * tau * tau;
      energy += 0.5 * h * weights[q] * jerk * jerk;
    }
  }
  return energy;
}

TEST(MinJerkSpline, TwoViaPointsGiveTheTextbookProfile) {
  ViaPointArrays via;
  via.times = {0.2, 1.7};
  via.positions.resize(2, 3);
  via.positions << 1.0, -4.0, 10.0,  //
      7.5, 2.0, -3.0;
  const MinJerkSpline spline(via);
  const double h = 1.5;
  for (int i = 0; i <= 100; ++i) {
    const double s = i / 100.0;
    const double t = 0.2 + s * h;
    const Eigen::VectorXd d = via.positions.row(1) - via.positions.row(0);
    const Eigen::VectorXd expected = via.positions.row(0).transpose() + d * (10 * std::pow(s, 3) - 15 * std::pow(s, 4) + 6 * std::pow(s, 5));
    const Eigen::VectorXd expected_velocity = d * (30 * s * s - 60 * s * s * s + 30 * std::pow(s, 4)) / h;
    EXPECT_LT((spline.Evaluate(t) - expected).cwiseAbs().maxCoeff(), 1e-12) << "s = " << s;
    EXPECT_LT((spline.Evaluate(t, 1) - expected_velocity).cwiseAbs().maxCoeff(), 1e-11) << "s = " << s;
  }
}

TEST(MinJerkSpline, PositionThroughSnapAreContinuousAtInteriorViaPointsAndCrackleIsNot) {
  const ViaPointArrays via = RandomViaPoints(9, 4, 7);
  const MinJerkSpline spline(via);
  double largest_crackle_jump = 0.0;
  for (int i = 1; i + 1 < via.via_point_count(); ++i) {
    const double t = via.times[i];
    const double eps = 1e-9 * (t - via.times[i - 1]);
    for (int d = 0; d <= 4; ++d) {
      const Eigen::VectorXd left = spline.Evaluate(t - eps, d), right = spline.Evaluate(t, d);
      const double scale = 1.0 + right.cwiseAbs().maxCoeff();
      EXPECT_LT((left - right).cwiseAbs().maxCoeff() / scale, 1e-6) << "via point " << i << ", derivative " << d;
    }
    const Eigen::VectorXd jump = spline.Evaluate(t - eps, 5) - spline.Evaluate(t, 5);
    largest_crackle_jump = std::max(largest_crackle_jump, jump.cwiseAbs().maxCoeff() / (1 + spline.Evaluate(t, 5).cwiseAbs().maxCoeff()));
    EXPECT_LT((spline.Evaluate(t) - via.positions.row(i).transpose()).cwiseAbs().maxCoeff(), 1e-12);
  }
  // The fifth derivative is free to jump: the test above would see a discontinuity.
  EXPECT_GT(largest_crackle_jump, 1e-3);
}

TEST(MinJerkSpline, EvaluationAgreesWithTheQuinticThroughTheKnotValues) {
  const ViaPointArrays via = RandomViaPoints(6, 2, 11);
  const MinJerkSpline spline(via);
  for (int k = 0; k + 1 < via.via_point_count(); ++k) {
    const double h = via.times[k + 1] - via.times[k];
    for (int c = 0; c < 2; ++c) {
      const auto coef = QuinticCoefficients(h, via.positions(k, c), spline.velocities()(k, c),
                                            spline.accelerations()(k, c), via.positions(k + 1, c),
                                            spline.velocities()(k + 1, c), spline.accelerations()(k + 1, c));
      for (double s : {0.1, 0.5, 0.93}) {
        const double tau = s * h;
        for (int d = 0; d <= 5; ++d) {
          double expected = 0.0;
          for (int j = d; j < 6; ++j) {
            double factor = 1.0;
            for (int q = 0; q < d; ++q) factor *= (j - q);
            expected += coef[j] * factor * std::pow(tau, j - d);
          }
          const double got = spline.Evaluate(via.times[k] + tau, d)[c];
          EXPECT_NEAR(got, expected, 1e-8 * (1 + std::abs(expected))) << "segment " << k << ", derivative " << d;
        }
      }
    }
  }
}

TEST(MinJerkSpline, GivenEndVelocitiesAndAccelerationsAreHonoured) {
  const ViaPointArrays via = RandomViaPoints(5, 3, 3);
  SplineEndConditions ends;
  ends.start_velocity = Eigen::Vector3d(1.0, -2.0, 30.0);
  ends.start_acceleration = Eigen::Vector3d(-50.0, 4.0, 0.5);
  ends.end_velocity = Eigen::Vector3d(-7.0, 0.0, 12.0);
  ends.end_acceleration = Eigen::Vector3d(3.0, 100.0, -9.0);
  const MinJerkSpline spline(via, ends);
  const double t0 = spline.start_time(), t1 = spline.end_time();
  EXPECT_LT((spline.Evaluate(t0, 1) - ends.start_velocity).norm(), 1e-9);
  EXPECT_LT((spline.Evaluate(t0, 2) - ends.start_acceleration).norm(), 1e-9);
  EXPECT_LT((spline.Evaluate(t1, 1) - ends.end_velocity).norm(), 1e-9);
  EXPECT_LT((spline.Evaluate(t1, 2) - ends.end_acceleration).norm(), 1e-9);
  // And by default they are zero.
  const MinJerkSpline rest(via);
  EXPECT_LT(rest.Evaluate(t0, 1).norm() + rest.Evaluate(t0, 2).norm() + rest.Evaluate(t1, 1).norm() +
                rest.Evaluate(t1, 2).norm(),
            1e-9);
  SplineEndConditions wrong;
  wrong.end_velocity = Eigen::Vector2d(1, 2);
  EXPECT_THROW(MinJerkSpline(via, wrong), std::invalid_argument);
}

TEST(MinJerkSpline, MinimisesIntegratedSquaredJerkAmongC2QuinticsThroughTheSameViaPoints) {
  const ViaPointArrays via = RandomViaPoints(8, 1, 5);
  const MinJerkSpline spline(via);
  const Eigen::VectorXd p = via.positions.col(0);
  const Eigen::VectorXd v = spline.velocities().col(0), a = spline.accelerations().col(0);
  const double optimum = JerkEnergy(via.times, p, v, a);
  std::mt19937 rng(17);
  std::normal_distribution<double> normal;
  const int n = via.via_point_count();
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd dv = Eigen::VectorXd::Zero(n), da = Eigen::VectorXd::Zero(n);
    // Perturbations of the interior values at a tenth of their size (the ends stay given).
    const double v_size = v.norm() / std::sqrt(n), a_size = a.norm() / std::sqrt(n);
    for (int i = 1; i + 1 < n; ++i) dv[i] = 0.1 * v_size * normal(rng), da[i] = 0.1 * a_size * normal(rng);
    for (double scale : {1.0, 1e-2}) {
      const double plus = JerkEnergy(via.times, p, v + scale * dv, a + scale * da);
      const double minus = JerkEnergy(via.times, p, v - scale * dv, a - scale * da);
      EXPECT_GT(plus, optimum) << "trial " << trial << ", scale " << scale;
      // Stationary: no first-order term, so both directions rise by the same amount.
      EXPECT_NEAR(plus - optimum, minus - optimum, 1e-3 * (plus - optimum) + 1e-12 * optimum) << "trial " << trial;
    }
  }
}

TEST(MinJerkSpline, BasisTimesPositionsEqualsTheSplineSamples) {
  const ViaPointArrays via = RandomViaPoints(7, 5, 23);
  Eigen::VectorXd times = Eigen::VectorXd::LinSpaced(200, via.times.front() - 0.1, via.times.back() + 0.1);
  const Eigen::MatrixXd basis = MinJerkBasis(via.times, times);
  ASSERT_EQ(basis.rows(), 200);
  ASSERT_EQ(basis.cols(), 7);
  const Eigen::MatrixXd expected = MinJerkSpline(via).Evaluate(times);
  EXPECT_LT((basis * via.positions - expected).cwiseAbs().maxCoeff(), 1e-10);
  // A partition of unity: a constant trajectory stays constant.
  EXPECT_LT((basis.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12);
}

TEST(MinJerkSpline, ManyChannelsEqualChannelsFittedOneByOne) {
  const ViaPointArrays via = RandomViaPoints(10, 6, 31);
  const MinJerkSpline all(via);
  const Eigen::MatrixXd samples = all.Sample(60.0, 0.25, 300);
  for (int c = 0; c < 6; ++c) {
    const ViaPointArrays one{via.times, via.positions.col(c)};
    const MinJerkSpline single(one);
    EXPECT_LT((single.Sample(60.0, 0.25, 300).col(0) - samples.col(c)).cwiseAbs().maxCoeff(), 1e-12) << c;
    EXPECT_LT((single.velocities().col(0) - all.velocities().col(c)).cwiseAbs().maxCoeff(), 1e-9) << c;
  }
}

TEST(MinJerkSpline, HoldsStillOutsideTheViaPointsAndOneViaPointIsAConstant) {
  const ViaPointArrays via = RandomViaPoints(4, 2, 41);
  const MinJerkSpline spline(via);
  EXPECT_EQ(spline.Evaluate(via.times.front() - 1.0), via.positions.row(0).transpose());
  EXPECT_EQ(spline.Evaluate(via.times.back() + 1.0), via.positions.row(3).transpose());
  EXPECT_EQ(spline.Evaluate(via.times.back() + 1.0, 1), Eigen::Vector2d::Zero());
  const ViaPointArrays single{{1.0}, Eigen::RowVector2d(3.0, -1.0)};
  const MinJerkSpline constant(single);
  EXPECT_EQ(constant.Evaluate(0.0), Eigen::Vector2d(3.0, -1.0));
  EXPECT_EQ(constant.Evaluate(5.0, 2), Eigen::Vector2d::Zero());
}

TEST(MinJerkSpline, RefusesTimesThatDoNotIncreaseAndMismatchedSizes) {
  ViaPointArrays via = RandomViaPoints(4, 2, 43);
  via.times[2] = via.times[1];
  EXPECT_THROW(MinJerkSpline{via}, std::invalid_argument);
  via = RandomViaPoints(4, 2, 43);
  via.times.pop_back();
  EXPECT_THROW(MinJerkSpline{via}, std::invalid_argument);
  EXPECT_THROW(MinJerkSpline(ViaPointArrays{}), std::invalid_argument);
  EXPECT_THROW(MinJerkSpline(RandomViaPoints(3, 1, 1)).Evaluate(0.5, 6), std::invalid_argument);
}

}  // namespace
}  // namespace viaface::codex
