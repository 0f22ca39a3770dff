#include "viaface/corpus/absolute_orientation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <random>

#include "viaface/base/error.h"
#include "viaface/corpus/rigid_transform.h"

namespace viaface::corpus {
namespace {

Eigen::Matrix3d RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  return q.normalized().toRotationMatrix();
}

Eigen::Matrix3Xd RandomPoints(std::mt19937& rng, int count, double spread_mm) {
  std::uniform_real_distribution<double> uniform(-spread_mm, spread_mm);
  Eigen::Matrix3Xd points(3, count);
  for (int i = 0; i < count; ++i) points.col(i) = Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng));
  return points;
}

// Independent reference: the SVD solution of Arun, Huang & Blostein (1987) with Umeyama's (1991)
// reflection correction.
RigidTransform KabschReference(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to) {
  const Eigen::Vector3d from_mean = from.rowwise().mean(), to_mean = to.rowwise().mean();
  const Eigen::Matrix3d h = (from.colwise() - from_mean) * (to.colwise() - to_mean).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  RigidTransform out;
  out.rotation = svd.matrixV() * d * svd.matrixU().transpose();
  out.translation = to_mean - out.rotation * from_mean;
  return out;
}

double SumSquaredError(const RigidTransform& transform, const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to) {
  return (transform.ApplyToPoints(from) - to).squaredNorm();
}

TEST(AbsoluteOrientationTest, HornRecoversKnownRotationAndTranslation) {
  std::mt19937 rng(1987);
  for (int count : {3, 4, 5, 18, 200}) {
    for (int trial = 0; trial < 20; ++trial) {
      RigidTransform truth;
      truth.rotation = RandomRotation(rng);
      truth.translation = RandomPoints(rng, 1, 500.0).col(0);
      const Eigen::Matrix3Xd from = RandomPoints(rng, count, 100.0);
      const Eigen::Matrix3Xd to = truth.ApplyToPoints(from);
      const RigidTransform found = AbsoluteOrientation(from, to);
      EXPECT_LT((found.rotation - truth.rotation).cwiseAbs().maxCoeff(), 1e-9) << count << " points";
      EXPECT_LT((found.translation - truth.translation).cwiseAbs().maxCoeff(), 1e-9) << count << " points";
      EXPECT_NEAR(found.rotation.determinant(), 1.0, 1e-12);
    }
  }
}

TEST(AbsoluteOrientationTest, HornRecoversHalfTurnsAndTheIdentity) {
  std::mt19937 rng(7);
  const Eigen::Matrix3Xd from = RandomPoints(rng, 6, 50.0);
  const Eigen::Vector3d axes[] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d(1, 1, 1).normalized()};
  for (const Eigen::Vector3d& axis : axes) {
    for (double angle : {0.0, M_PI}) {
      const Eigen::Matrix3d rotation = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      const RigidTransform found = AbsoluteOrientation(from, rotation * from);
      EXPECT_LT((found.rotation - rotation).cwiseAbs().maxCoeff(), 1e-9);
      EXPECT_LT(found.translation.norm(), 1e-9);
    }
  }
}

TEST(AbsoluteOrientationTest, NoisyPointsGiveTheLeastSquaresSolution) {
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, 0.5);
  for (int count : {3, 5, 30}) {
    for (int trial = 0; trial < 10; ++trial) {
      RigidTransform truth;
      truth.rotation = RandomRotation(rng);
      truth.translation = RandomPoints(rng, 1, 300.0).col(0);
      const Eigen::Matrix3Xd from = RandomPoints(rng, count, 80.0);
      Eigen::Matrix3Xd to = truth.ApplyToPoints(from);
      for (Eigen::Index i = 0; i < to.size(); ++i) to.data()[i] += noise(rng);
      const RigidTransform found = AbsoluteOrientation(from, to);
      const RigidTransform reference = KabschReference(from, to);
      EXPECT_LT((found.rotation - reference.rotation).cwiseAbs().maxCoeff(), 1e-9);
      EXPECT_LT((found.translation - reference.translation).cwiseAbs().maxCoeff(), 1e-7);
      // And no nearby pose does better: perturb by small rotations and shifts.
      const double best = SumSquaredError(found, from, to);
      for (int k = 0; k < 6; ++k) {
        RigidTransform nudged = found;
        Eigen::Vector3d delta = Eigen::Vector3d::Zero();
        delta(k % 3) = k < 3 ? 1e-4 : -1e-4;
        nudged.rotation = RotationFromVector(delta) * found.rotation;
        EXPECT_GT(SumSquaredError(nudged, from, to), best);
        nudged = found;
        nudged.translation(k % 3) += k < 3 ? 1e-3 : -1e-3;
        EXPECT_GT(SumSquaredError(nudged, from, to), best);
      }
    }
  }
}

TEST(AbsoluteOrientationTest, MirroredPointsStillGiveAProperRotation) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3Xd from = RandomPoints(rng, 5, 100.0);
    Eigen::Matrix3Xd to = RandomRotation(rng) * from;
    to.row(0) *= -1.0;  // a reflection: no rotation maps from onto to
    const RigidTransform found = AbsoluteOrientation(from, to);
    EXPECT_NEAR(found.rotation.determinant(), 1.0, 1e-12);
    EXPECT_LT((found.rotation.transpose() * found.rotation - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    const RigidTransform reference = KabschReference(from, to);  // best proper rotation
    EXPECT_NEAR(SumSquaredError(found, from, to), SumSquaredError(reference, from, to), 1e-6 * SumSquaredError(reference, from, to));
  }
}

TEST(AbsoluteOrientationTest, RefusesFewerThanThreePoints) {
  const Eigen::Matrix3Xd two = Eigen::Matrix3Xd::Random(3, 2);
  try {
    AbsoluteOrientation(two, two);
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("at least 3"), std::string::npos) << error.what();
  }
}

TEST(AbsoluteOrientationTest, RefusesCollinearAndCoincidentPoints) {
  Eigen::Matrix3Xd line(3, 4);
  line << 0, 1, 2, 5,
          0, 2, 4, 10,
          0, -1, -2, -5;
  Eigen::Matrix3Xd good(3, 4);
  good << 0, 1, 0, 0,
          0, 0, 1, 0,
          0, 0, 0, 1;
  try {
    AbsoluteOrientation(line, good);
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("collinear"), std::string::npos) << error.what();
  }
  EXPECT_THROW(AbsoluteOrientation(good, line), InputError);
  const Eigen::Matrix3Xd same = Eigen::Vector3d(1, 2, 3).replicate(1, 4);
  try {
    AbsoluteOrientation(same, good);
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("coincide"), std::string::npos) << error.what();
  }
  // Nearly collinear: 0.01 mm off a 100 mm line is below the documented 1e-3 spread.
  Eigen::Matrix3Xd nearly(3, 3);
  nearly << 0, 50, 100,
            0, 0.01, 0,
            0, 0, 0;
  EXPECT_LT(RelativeSpread(nearly), kMinRelativeSpread);
  EXPECT_THROW(AbsoluteOrientation(nearly, good.leftCols(3)), InputError);
  nearly(1, 1) = 1.0;  // 1 mm off: accepted
  EXPECT_NO_THROW(AbsoluteOrientation(nearly, nearly));
}

TEST(RigidTransformTest, InverseAndComposeAreConsistent) {
  std::mt19937 rng(11);
  RigidTransform a, b;
  a.rotation = RandomRotation(rng);
  a.translation = Eigen::Vector3d(1, -2, 3);
  b.rotation = RandomRotation(rng);
  b.translation = Eigen::Vector3d(-40, 5, 0.5);
  const Eigen::Vector3d p(7, 8, 9);
  EXPECT_LT((a.Compose(b).Apply(p) - a.Apply(b.Apply(p))).norm(), 1e-12);
  EXPECT_LT((a.Inverse().Apply(a.Apply(p)) - p).norm(), 1e-12);
  EXPECT_LT((a.Compose(a.Inverse()).rotation - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(RigidTransformTest, RotationVectorRoundTripsIncludingSmallAndNearHalfTurnAngles) {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  for (double angle : {0.0, 1e-12, 1e-6, 0.3, 2.0, M_PI - 1e-6, M_PI}) {
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::Vector3d axis = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
      const Eigen::Vector3d vector = angle * axis;
      const Eigen::Matrix3d rotation = RotationFromVector(vector);
      EXPECT_LT((rotation - Eigen::AngleAxisd(angle, axis).toRotationMatrix()).norm(), 1e-12);
      const Eigen::Vector3d back = RotationVectorFromMatrix(rotation);
      EXPECT_NEAR(back.norm(), angle, 1e-9);
      // At exactly π, v and −v are the same rotation.
      EXPECT_LT((RotationFromVector(back) - rotation).norm(), 1e-9);
      if (angle < 3) {
        EXPECT_LT((back - vector).norm(), 1e-9);
      }
    }
  }
}

TEST(RigidTransformTest, InterpolatePoseSlerpsRotationAndBlendsTranslation) {
  RigidTransform a = RigidTransform::FromRotationVector(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 0));
  RigidTransform b = RigidTransform::FromRotationVector(Eigen::Vector3d(0, 0, 1.2), Eigen::Vector3d(10, 20, -30));
  const RigidTransform mid = InterpolatePose(a, b, 0.25);
  EXPECT_LT((mid.RotationVector() - Eigen::Vector3d(0, 0, 0.3)).norm(), 1e-12);
  EXPECT_LT((mid.translation - Eigen::Vector3d(2.5, 5, -7.5)).norm(), 1e-12);
  EXPECT_LT((InterpolatePose(a, b, 1.0).rotation - b.rotation).norm(), 1e-12);
}

}  // namespace
}  // namespace viaface::corpus
