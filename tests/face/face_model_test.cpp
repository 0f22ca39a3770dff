#include "viaface/face/face_model.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "viaface/base/error.h"

namespace viaface::face {
namespace {

const std::vector<std::string> kPostureNames = {"a", "i", "u", "e", "o", "open", "relaxed", "clenched"};
const std::vector<std::string> kFaceMarkerNames = {
    "LIP_UPPER",   "LIP_LOWER",   "MENTOLABIAL",  "CHIN",           "LIP_UPPER_L",    "LIP_UPPER_R",
    "LIP_LOWER_L", "LIP_LOWER_R", "MOUTH_CORNER_L", "MOUTH_CORNER_R", "CHIN_L",       "CHIN_R",
    "JAW_L",       "JAW_R",       "CHEEK_L",      "CHEEK_R",        "NASOLABIAL_L",   "NASOLABIAL_R"};
const std::vector<std::string> kHeadMarkerNames = {"HEAD_FOREHEAD", "HEAD_FOREHEAD_L", "HEAD_FOREHEAD_R",
                                                   "HEAD_TEMPLE_L", "HEAD_TEMPLE_R"};

constexpr int kVertices = 200;
constexpr int kRigidVertices = 30;  // vertices 0 … 29 never move: the head appliance sits there

struct Synthetic {
  int deformation_rank = 7;       // independent deformation fields behind the postures
  unsigned seed = 1;
  // Scale (mm) of the last deformation field at the face markers' vertices; < 1 makes that
  // field nearly invisible to the markers while it still moves the rest of the mesh by mm.
  double last_field_marker_scale = 1.0;
};

/// A random 200-vertex "face": 8 postures = rest shape + random combinations of `rank`
/// random deformation fields (scales 8, 4, 2.7, … mm), 18 face markers on barycentric points of
/// moving vertices, 5 head markers on vertices no posture moves.
face::FaceModelSource MakeSource(const Synthetic& s = {}) {
  std::mt19937 rng(s.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  face::FaceModelSource src;
  src.name = "synthetic";
  src.units_note = "random test face, mm";
  src.posture_names = kPostureNames;
  const int k = static_cast<int>(kPostureNames.size());

  Eigen::VectorXd rest(3 * kVertices);
  for (int v = 0; v < kVertices; ++v) {
    rest.segment<3>(3 * v) << -70 + 140 * uniform(rng), -110 + 200 * uniform(rng), 100 * uniform(rng);
  }
  // Face markers sit on vertices 40 + 3m … 42 + 3m (m = 0 … 17).
  std::vector<bool> marker_vertex(kVertices, false);
  for (int m = 0; m < 18; ++m) {
    for (int j = 0; j < 3; ++j) marker_vertex[40 + 3 * m + j] = true;
  }
  Eigen::MatrixXd fields = Eigen::MatrixXd::Zero(3 * kVertices, s.deformation_rank);
  for (int j = 0; j < s.deformation_rank; ++j) {
    const double scale = 8.0 / (j + 1);
    for (int v = kRigidVertices; v < kVertices; ++v) {
      double vertex_scale = scale;
      if (j == s.deformation_rank - 1 && marker_vertex[v]) vertex_scale *= s.last_field_marker_scale;
      for (int a = 0; a < 3; ++a) fields(3 * v + a, j) = vertex_scale * normal(rng);
    }
  }
  Eigen::MatrixXd coeffs(s.deformation_rank, k);
  for (int i = 0; i < coeffs.size(); ++i) coeffs(i) = normal(rng);
  src.postures = (fields * coeffs).colwise() + rest;

  for (int m = 0; m < 18; ++m) {
    face::MarkerBinding b;
    b.name = kFaceMarkerNames[m];
    b.vertices = {40 + 3 * m, 41 + 3 * m, 42 + 3 * m};
    const double w0 = 0.2 + 0.3 * uniform(rng), w1 = 0.2 + 0.3 * uniform(rng);
    b.weights = {w0, w1, 1.0 - w0 - w1};
    src.markers.push_back(b);
  }
  for (int h = 0; h < 5; ++h) {
    face::MarkerBinding b;
    b.name = kHeadMarkerNames[h];
    b.role = corpus::MarkerRole::kHead;
    b.vertices = {2 * h, 2 * h, 2 * h};
    src.markers.push_back(b);
  }

  src.topology.vertex_count = kVertices;
  src.topology.materials.resize(2);
  src.topology.materials[0].name = "skin";
  src.topology.materials[1].name = "lips";
  src.topology.parts.resize(2);
  src.topology.parts[0] = {"face", 0, {}};
  src.topology.parts[1] = {"lips", 1, {}};
  std::uniform_int_distribution<int> vertex(0, kVertices - 1);
  for (int t = 0; t < 150; ++t) {
    auto& part = src.topology.parts[t < 130 ? 0 : 1].triangles;
    for (int j = 0; j < 3; ++j) part.push_back(static_cast<std::uint32_t>(vertex(rng)));
  }
  return src;
}

double RelativeError(const Eigen::VectorXd& estimate, const Eigen::VectorXd& truth) {
  return (estimate - truth).norm() / truth.norm();
}

/// Face markers of every posture of a source: 3Mf × K (the paper's P, eq. 9).
Eigen::MatrixXd PostureMarkers(const face::FaceModel& model, const Eigen::MatrixXd& postures) {
  Eigen::MatrixXd p(3 * model.FaceMarkerIndices().size(), postures.cols());
  for (Eigen::Index k = 0; k < postures.cols(); ++k) p.col(k) = model.FaceMarkersOfShape(postures.col(k));
  return p;
}

/// Worst relative error, over the postures, of the coefficients estimated from each posture's
/// own face markers.
double WorstSelfRecoveryError(const face::FaceModel& model, const Eigen::MatrixXd& postures) {
  double worst = 0.0;
  for (Eigen::Index k = 0; k < postures.cols(); ++k) {
    const Eigen::VectorXd estimate = model.CoefficientsFromFaceMarkers(model.FaceMarkersOfShape(postures.col(k)));
    worst = std::max(worst, RelativeError(estimate, model.posture_coefficients().col(k)));
  }
  return worst;
}

/// RMS coefficient error per mm of isotropic marker noise: the estimator's noise gain, from
/// `trials` fixed noise draws on each posture's markers (the estimator is linear, so the
/// error at noise σ is σ times this).
double RmsCoefficientErrorAtNoise(const face::FaceModel& model, const Eigen::MatrixXd& postures, double noise_mm,
                                  int trials = 40, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, noise_mm);
  double sum = 0.0;
  int count = 0;
  for (Eigen::Index k = 0; k < postures.cols(); ++k) {
    const Eigen::VectorXd clean = model.FaceMarkersOfShape(postures.col(k));
    for (int t = 0; t < trials; ++t) {
      Eigen::VectorXd noisy = clean;
      for (Eigen::Index i = 0; i < noisy.size(); ++i) noisy(i) += normal(rng);
      sum += (model.CoefficientsFromFaceMarkers(noisy) - model.posture_coefficients().col(k)).squaredNorm();
      ++count;
    }
  }
  return std::sqrt(sum / count);
}

// ---- PCA (eqs. 1–8) ----

TEST(FaceModel, PcaWithAllComponentsReproducesEveryPosture) {
  const face::FaceModelSource src = MakeSource();
  const face::FaceModel model = face::FaceModel::Build(src);
  for (int k = 0; k < model.posture_count(); ++k) {
    const Eigen::VectorXd shape = model.ShapeFromCoefficients(model.posture_coefficients().col(k));
    EXPECT_LT((shape - src.postures.col(k)).cwiseAbs().maxCoeff(), 1e-9) << "posture " << src.posture_names[k];
  }
  EXPECT_LT((model.mean() - src.postures.rowwise().mean()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(FaceModel, EightPosturesGiveExactlySevenNonZeroComponents) {
  EXPECT_EQ(face::FaceModel::Build(MakeSource()).component_count(), 7);
  // Postures spanned by fewer deformation fields have fewer components: the count follows the
  // data, it is not the constant 7.
  Synthetic three;
  three.deformation_rank = 3;
  EXPECT_EQ(face::FaceModel::Build(MakeSource(three)).component_count(), 3);
  face::FaceModelBuildOptions too_many;
  too_many.components = 8;
  EXPECT_THROW(face::FaceModel::Build(MakeSource(), too_many), InputError);
}

TEST(FaceModel, ComponentsAreOrthonormal) {
  const face::FaceModel model = face::FaceModel::Build(MakeSource());
  const Eigen::MatrixXd gram = model.components().transpose() * model.components();
  EXPECT_LT((gram - Eigen::MatrixXd::Identity(7, 7)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(FaceModel, VarianceMatchesTheEigenvaluesOfTheSmallGramMatrix) {
  const face::FaceModelSource src = MakeSource();
  const face::FaceModel model = face::FaceModel::Build(src);
  // Independent reference: F0ᵀ F0 (K × K) has the same non-zero eigenvalues as F0 F0ᵀ.
  const Eigen::MatrixXd f0 = src.postures.colwise() - src.postures.rowwise().mean();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(f0.transpose() * f0 / 8.0);
  const Eigen::VectorXd descending = eigen.eigenvalues().reverse();
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(model.component_variance()(j), descending(j), 1e-9 * descending(0));
  // Each component's variance is also the variance of its coefficients over the postures.
  const Eigen::VectorXd coefficient_variance = model.posture_coefficients().rowwise().squaredNorm() / 8.0;
  EXPECT_LT((coefficient_variance - model.component_variance()).cwiseAbs().maxCoeff(), 1e-9 * descending(0));
}

TEST(FaceModel, VarianceExplainedSumsToOneWithAllComponents) {
  const face::FaceModel model = face::FaceModel::Build(MakeSource());
  const Eigen::VectorXd share = model.VarianceExplained();
  EXPECT_NEAR(share.sum(), 1.0, 1e-12);
  for (int j = 1; j < share.size(); ++j) EXPECT_GE(share(j - 1), share(j));
  face::FaceModelBuildOptions five;
  five.components = 5;
  EXPECT_LT(face::FaceModel::Build(MakeSource(), five).VarianceExplained().sum(), 1.0 - 1e-6);
}

TEST(FaceModel, FewerComponentsLeaveExactlyTheDroppedVariance) {
  const face::FaceModelSource src = MakeSource();
  const face::FaceModel all = face::FaceModel::Build(src);
  face::FaceModelBuildOptions five;
  five.components = 5;
  const face::FaceModel model = face::FaceModel::Build(src, five);
  // Eckart–Young: the residual of the rank-5 projection is the variance of components 6 and 7.
  double residual = 0.0;
  for (int k = 0; k < 8; ++k) {
    const Eigen::VectorXd f0 = src.postures.col(k) - model.mean();
    residual += (f0 - model.components() * (model.components().transpose() * f0)).squaredNorm();
  }
  const double dropped = all.component_variance().tail(2).sum() * 8.0;
  EXPECT_NEAR(residual, dropped, 1e-9 * dropped);
}

TEST(FaceModel, ComponentsDoNotDependOnPostureOrder) {
  // SVD signs are arbitrary; the build fixes them (largest entry positive), so shuffled
  // postures give the same components and the same coefficients, shuffled.
  const face::FaceModelSource src = MakeSource();
  face::FaceModelSource shuffled = src;
  const std::vector<int> order = {5, 2, 7, 0, 3, 6, 1, 4};
  for (int k = 0; k < 8; ++k) {
    shuffled.postures.col(k) = src.postures.col(order[k]);
    shuffled.posture_names[k] = src.posture_names[order[k]];
  }
  const face::FaceModel a = face::FaceModel::Build(src);
  const face::FaceModel b = face::FaceModel::Build(shuffled);
  EXPECT_LT((a.components() - b.components()).cwiseAbs().maxCoeff(), 1e-9);
  for (int k = 0; k < 8; ++k) {
    EXPECT_LT((a.posture_coefficients().col(order[k]) - b.posture_coefficients().col(k)).cwiseAbs().maxCoeff(), 1e-9);
  }
  for (int j = 0; j < a.component_count(); ++j) {
    Eigen::Index at = 0;
    a.components().col(j).cwiseAbs().maxCoeff(&at);
    EXPECT_GT(a.components()(at, j), 0.0);
  }
}

// ---- Markers and the estimator (eqs. 9–15) ----

TEST(FaceModel, MarkersAreBarycentricPointsOfTheShape) {
  const face::FaceModelSource src = MakeSource();
  const face::FaceModel model = face::FaceModel::Build(src);
  const Eigen::VectorXd shape = src.postures.col(3);
  const Eigen::VectorXd all = model.MarkersOfShape(shape);
  ASSERT_EQ(all.size(), 3 * 23);
  const face::MarkerBinding& b = src.markers[4];
  const Eigen::Vector3d expected = b.weights[0] * shape.segment<3>(3 * b.vertices[0]) +
                                   b.weights[1] * shape.segment<3>(3 * b.vertices[1]) +
                                   b.weights[2] * shape.segment<3>(3 * b.vertices[2]);
  EXPECT_LT((all.segment<3>(12) - expected).norm(), 1e-12);
  EXPECT_EQ(model.FaceMarkerIndices().size(), 18u);
  EXPECT_EQ(model.HeadMarkerIndices().size(), 5u);
  EXPECT_LT((model.FaceMarkersOfShape(shape) - all.head(54)).norm(), 1e-12);
  // The head markers do not move across the postures.
  for (int k = 1; k < 8; ++k) {
    EXPECT_LT((model.MarkersOfShape(src.postures.col(k)).tail(15) - model.MarkersOfShape(src.postures.col(0)).tail(15))
                  .norm(),
              1e-12);
  }
}

// Why the estimator is regularised, part (a): with 8 postures P0 P0ᵀ (54 × 54) has rank 7,
// so eq. 12's plain inverse does not exist; computing it anyway gives a useless estimator.
TEST(FaceModelEstimator, PlainInverseOfMarkerCovarianceIsUnusable) {
  const face::FaceModelSource src = MakeSource();
  const face::FaceModel model = face::FaceModel::Build(src);
  const Eigen::MatrixXd p = PostureMarkers(model, src.postures);
  const Eigen::MatrixXd p0 = p.colwise() - p.rowwise().mean();
  const Eigen::MatrixXd covariance = p0 * p0.transpose();
  ASSERT_EQ(covariance.rows(), 54);
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(covariance).singularValues();
  int rank = 0;
  while (rank < s.size() && s(rank) > 1e-12 * s(0)) ++rank;
  EXPECT_EQ(rank, 7);
  EXPECT_GT(s(0) / s(s.size() - 1), 1e15);  // measured: ~1e18 or more (the smallest is rounding noise)
  Eigen::FullPivLU<Eigen::MatrixXd> lu(covariance);
  lu.setThreshold(1e-12);
  EXPECT_FALSE(lu.isInvertible());
  const Eigen::MatrixXd plain = model.posture_coefficients() * p0.transpose() * covariance.inverse();
  double worst = 0.0;
  for (int k = 0; k < 8; ++k) {
    const double e = RelativeError(plain * p0.col(k), model.posture_coefficients().col(k));
    worst = std::isfinite(e) ? std::max(worst, e) : INFINITY;
  }
  EXPECT_GT(worst, 1e-3);  // measured: > 1 (rounding noise amplified by ~1e16)
}

// Part (b): both regularised forms recover each posture's own coefficients from its own
// markers, and the ridge estimator is exactly eq. 12 with λI added.
TEST(FaceModelEstimator, PseudoInverseAndRidgeRecoverEachPostureFromItsOwnMarkers) {
  const face::FaceModelSource src = MakeSource();
  face::FaceModelBuildOptions pinv;
  pinv.estimator = face::EstimatorKind::kPseudoInverse;
  const face::FaceModel ridge_model = face::FaceModel::Build(src);
  const face::FaceModel pinv_model = face::FaceModel::Build(src, pinv);
  EXPECT_EQ(ridge_model.estimator_kind(), face::EstimatorKind::kRidge);  // the default
  EXPECT_LT(WorstSelfRecoveryError(ridge_model, src.postures), 1e-6);
  EXPECT_LT(WorstSelfRecoveryError(pinv_model, src.postures), 1e-6);
  // The whole face follows (eq. 15).
  const Eigen::VectorXd face = ridge_model.ShapeFromFaceMarkers(ridge_model.FaceMarkersOfShape(src.postures.col(5)));
  EXPECT_LT((face - src.postures.col(5)).cwiseAbs().maxCoeff(), 1e-5);

  // Independent reference for the ridge form, with a λ large enough that P0 P0ᵀ + λI is well
  // conditioned: A = α P0ᵀ (P0 P0ᵀ + λ I)⁻¹ computed literally.
  face::FaceModelBuildOptions strong;
  strong.ridge_relative = 1e-3;
  const face::FaceModel strong_model = face::FaceModel::Build(src, strong);
  const Eigen::MatrixXd p = PostureMarkers(strong_model, src.postures);
  const Eigen::MatrixXd p0 = p.colwise() - p.rowwise().mean();
  const Eigen::MatrixXd covariance = p0 * p0.transpose();
  const double lambda = 1e-3 * Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(covariance).eigenvalues().maxCoeff();
  const Eigen::MatrixXd literal =
      strong_model.posture_coefficients() * p0.transpose() *
      (covariance + lambda * Eigen::MatrixXd::Identity(54, 54)).inverse();
  EXPECT_LT((literal - strong_model.estimator()).cwiseAbs().maxCoeff(), 1e-9 * literal.cwiseAbs().maxCoeff());
  EXPECT_LT((strong_model.face_marker_mean() - p.rowwise().mean()).cwiseAbs().maxCoeff(), 1e-12);
}

// Part (c): marker noise. Both estimators are linear, so the coefficient error is exactly
// proportional to the noise: no blow-up at any level, only a gain. The gain is what differs.
TEST(FaceModelEstimator, MarkerNoiseDegradesCoefficientsSmoothly) {
  const face::FaceModelSource src = MakeSource();
  const face::FaceModel model = face::FaceModel::Build(src);
  const std::vector<double> noise_mm = {0.1, 0.2, 0.5, 1.0, 2.0};
  std::vector<double> error;
  for (double n : noise_mm) error.push_back(RmsCoefficientErrorAtNoise(model, src.postures, n));
  for (std::size_t i = 0; i < noise_mm.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(error[i], error[i - 1]);
    }
    // Proportional: the gain (error per mm) is the same at every level.
    EXPECT_NEAR(error[i] / noise_mm[i], error[0] / noise_mm[0], 1e-6 * error[0] / noise_mm[0]);
  }
  // Bounded gain: no worse than the plain least-squares estimate from the 54 marker values,
  // whose expected error per mm is sqrt(trace((Bᵀ B)⁻¹)), B the marker basis (54 × 7).
  const Eigen::MatrixXd& b = model.marker_basis();
  const double least_squares_gain = std::sqrt((b.transpose() * b).inverse().trace());
  EXPECT_LT(error[0] / noise_mm[0], 1.2 * least_squares_gain);
  EXPECT_GT(error[0] / noise_mm[0], 0.8 * least_squares_gain);
}

// What decides ridge over the pseudo-inverse. A deformation the markers barely see (here a
// field that moves the mesh by millimetres but the marker vertices by 1e-5 of that, as clenched
// vs relaxed moves the teeth but hardly the skin) gives P0 a singular value of ~1e-8 × the
// largest. The pseudo-inverse (cut-off 1e-10) inverts it and turns marker noise into huge
// coefficient errors; ridge with λ = 1e-10 × s0² damps every direction below s ≈ 1e-5 × s0.
// Measured on this model (seed 1), RMS coefficient error per mm of marker noise:
//   well-posed model      pinv 15.2   ridge 1e-10: 15.2 (identical; 1e-9: self-recovery 2.5e-6, fails < 1e-6)
//   marker scale 1e-3     pinv 5473   ridge 1e-10: 139   (s7/s0 = 1.6e-6)
//   marker scale 1e-5     pinv 5.5e5  ridge 1e-10: 14.4  (s7/s0 = 1.6e-8)
// Ridge gives up the part of a posture the markers cannot see (here 0.5 % of its α; seed 2 of
// this construction: 31 %) but still reproduces the markers themselves. The pseudo-inverse
// "recovers" it exactly only in the absence of noise, which real markers never have.
TEST(FaceModelEstimator, RidgeCapsTheNoiseGainOfDirectionsTheMarkersBarelySee) {
  Synthetic nearly_hidden;
  nearly_hidden.last_field_marker_scale = 1e-5;
  const face::FaceModelSource src = MakeSource(nearly_hidden);
  face::FaceModelBuildOptions pinv;
  pinv.estimator = face::EstimatorKind::kPseudoInverse;
  const face::FaceModel ridge_model = face::FaceModel::Build(src);
  const face::FaceModel pinv_model = face::FaceModel::Build(src, pinv);
  const double ridge_gain = RmsCoefficientErrorAtNoise(ridge_model, src.postures, 1.0);
  const double pinv_gain = RmsCoefficientErrorAtNoise(pinv_model, src.postures, 1.0);
  EXPECT_GT(pinv_gain, 1e4);
  EXPECT_LT(ridge_gain, 100.0);
  EXPECT_LT(WorstSelfRecoveryError(pinv_model, src.postures), 1e-6);
  for (int k = 0; k < 8; ++k) {
    const Eigen::VectorXd p = ridge_model.FaceMarkersOfShape(src.postures.col(k));
    const Eigen::VectorXd fitted = ridge_model.FaceMarkersOfShape(ridge_model.ShapeFromFaceMarkers(p));
    EXPECT_LT(RelativeError(fitted - ridge_model.face_marker_mean(), p - ridge_model.face_marker_mean()), 1e-4);
  }
  // On the well-posed model ridge costs nothing: same gain as the pseudo-inverse.
  const face::FaceModelSource plain = MakeSource();
  const double plain_ridge = RmsCoefficientErrorAtNoise(face::FaceModel::Build(plain), plain.postures, 1.0);
  const double plain_pinv = RmsCoefficientErrorAtNoise(face::FaceModel::Build(plain, pinv), plain.postures, 1.0);
  EXPECT_NEAR(plain_ridge, plain_pinv, 1e-3 * plain_pinv);
}

TEST(FaceModelEstimator, GapAwareEstimatorRecoversAPostureWithThreeMarkersMissing) {
  const face::FaceModelSource src = MakeSource();
  const face::FaceModel model = face::FaceModel::Build(src);
  for (int k = 0; k < 8; ++k) {
    Eigen::VectorXd markers = model.FaceMarkersOfShape(src.postures.col(k));
    std::vector<bool> present(18, true);
    for (int missing : {1, 8, 14}) {
      present[missing] = false;
      markers.segment<3>(3 * missing).setConstant(NAN);  // gaps are NaN, never zero
    }
    const Eigen::VectorXd truth = model.posture_coefficients().col(k);
    EXPECT_LT(RelativeError(model.CoefficientsFromFaceMarkers(markers, present), truth), 1e-6) << "posture " << k;
    // NaN alone marks the gap too.
    EXPECT_LT(RelativeError(model.CoefficientsFromFaceMarkers(markers), truth), 1e-6) << "posture " << k;
    // Filling the gap with the rest position instead pulls the face towards the mean.
    Eigen::VectorXd filled = markers;
    for (int missing : {1, 8, 14}) filled.segment<3>(3 * missing) = model.face_marker_mean().segment<3>(3 * missing);
    EXPECT_GT(RelativeError(model.CoefficientsFromFaceMarkers(filled), truth), 1e-3) << "posture " << k;
  }
  const Eigen::MatrixXd gapped = model.EstimatorForPresentMarkers(std::vector<bool>(18, true));
  EXPECT_EQ(gapped, model.estimator());
  std::vector<bool> none(18, false);
  EXPECT_EQ(model.CoefficientsFromFaceMarkers(Eigen::VectorXd::Constant(54, NAN), none), Eigen::VectorXd::Zero(7));
}

TEST(FaceModel, RenderPositionsAppendDerivedVertices) {
  face::FaceModelSource src = MakeSource();
  std::vector<Eigen::Triplet<double>> w = {{0, 10, 0.5}, {0, 11, 0.5}, {1, 12, 1.0}};
  src.derived.weights.resize(2, kVertices);
  src.derived.weights.setFromTriplets(w.begin(), w.end());
  src.topology.vertex_count = kVertices + 2;
  const face::FaceModel model = face::FaceModel::Build(src);
  const Eigen::VectorXd shape = src.postures.col(2);
  const Eigen::Matrix3Xf positions = model.RenderPositions(shape);
  ASSERT_EQ(positions.cols(), kVertices + 2);
  EXPECT_LT((positions.col(7).cast<double>() - shape.segment<3>(21)).norm(), 1e-4);
  const Eigen::Vector3d midpoint = 0.5 * (shape.segment<3>(30) + shape.segment<3>(33));
  EXPECT_LT((positions.col(kVertices).cast<double>() - midpoint).norm(), 1e-4);
  EXPECT_LT((positions.col(kVertices + 1).cast<double>() - shape.segment<3>(36)).norm(), 1e-4);
}

// ---- Rigid derived groups, blink ----

/// MakeSource plus derived rows: 0 … 5 an eye (weight 1 on vertex 160, offsets on a 12 mm
/// sphere about a pivot 5 mm off the vertex: ±x, ±y, ±z), 6 … 13 a "jaw" following anchors
/// 150 … 157 (barycentric on three of them plus offsets), 14 an ordinary row.
face::FaceModelSource MakeRigidSource() {
  face::FaceModelSource src = MakeSource();
  const Eigen::Vector3d centre(0.0, 0.0, 5.0);
  const double radius = 12.0;
  std::vector<Eigen::Triplet<double>> w;
  src.derived.offsets.resize(3, 15);
  const Eigen::Vector3d dirs[6] = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                   -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
  for (int r = 0; r < 6; ++r) {
    w.emplace_back(r, 160, 1.0);
    src.derived.offsets.col(r) = centre + radius * dirs[r];
  }
  for (int r = 6; r < 14; ++r) {
    w.emplace_back(r, 150 + (r % 3), 0.5);
    w.emplace_back(r, 153 + (r % 4), 0.3);
    w.emplace_back(r, 157, 0.2);
    src.derived.offsets.col(r) = Eigen::Vector3d(r, -2.0 * r, 0.5 * r);
  }
  w.emplace_back(14, 170, 1.0);
  src.derived.offsets.col(14).setZero();
  src.derived.weights.resize(15, kVertices);
  src.derived.weights.setFromTriplets(w.begin(), w.end());
  const Eigen::Vector3d mean160 = src.postures.block(3 * 160, 0, 3, src.postures.cols()).rowwise().mean();
  RigidDerivedGroup eye{"eye_l", RigidDerivedGroup::Kind::kEye, 0, 6, {}, mean160 + centre};
  RigidDerivedGroup jaw{"lower_teeth", RigidDerivedGroup::Kind::kFollowAnchors, 6, 8, {150, 151, 152, 153, 154, 155, 156, 157}, {}};
  src.derived.rigid = {eye, jaw};
  src.topology.vertex_count = kVertices + 15;
  return src;
}

TEST(FaceModel, LowerTeethFollowTheirAnchorsRigidlyFromTheMeanShape) {
  const face::FaceModelSource src = MakeRigidSource();
  const face::FaceModel model = face::FaceModel::Build(src);
  // Turn the anchors 15° about an oblique axis through a point, and shift them.
  const Eigen::Matrix3d r = Eigen::AngleAxisd(15.0 * M_PI / 180.0, Eigen::Vector3d(1, 0.3, 0.2).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(3.0, -12.0, 4.0);
  Eigen::VectorXd shape = model.mean();
  for (int v = 150; v <= 157; ++v) shape.segment<3>(3 * v) = r * model.mean().segment<3>(3 * v) + t;
  const Eigen::Matrix3Xf at_mean = model.RenderPositions(model.mean());
  const Eigen::Matrix3Xf moved = model.RenderPositions(shape);
  for (int row = 6; row < 14; ++row) {
    const Eigen::Vector3d expected = r * at_mean.col(kVertices + row).cast<double>() + t;
    EXPECT_LT((moved.col(kVertices + row).cast<double>() - expected).norm(), 1e-3) << "row " << row;
    for (int other = 6; other < row; ++other) {
      EXPECT_NEAR((moved.col(kVertices + row) - moved.col(kVertices + other)).norm(),
                  (at_mean.col(kVertices + row) - at_mean.col(kVertices + other)).norm(), 1e-3);
    }
  }
  // Their weights alone would shear them: the plain row 14 and the eye still follow weights.
  EXPECT_LT((moved.col(kVertices + 14).cast<double>() - shape.segment<3>(3 * 170)).norm(), 1e-4);
  // A posture of the model is reproduced in the rest of the mesh.
  EXPECT_EQ(moved.leftCols(kVertices), Eigen::Map<const Eigen::Matrix3Xd>(shape.data(), 3, kVertices).cast<float>());
}

TEST(FaceModel, EyesTurnAboutTheirPivotByGazeYawTowardsPlusXAndPitchUp) {
  const face::FaceModelSource src = MakeRigidSource();
  const face::FaceModel model = face::FaceModel::Build(src);
  const Eigen::Vector3d pivot = src.derived.rigid[0].pivot;
  const Eigen::Matrix3Xf rest = model.RenderPositions(model.mean());
  const Eigen::Vector3d front = rest.col(kVertices + 4).cast<double>();  // the +z row: the gaze
  EXPECT_LT((front - pivot - Eigen::Vector3d(0, 0, 12)).norm(), 1e-4);
  auto gaze_of = [&](const Eigen::Matrix3Xf& p, const Eigen::Vector3d& centre) {
    return Eigen::Vector3d((p.col(kVertices + 4).cast<double>() - centre).normalized());
  };
  const double deg = M_PI / 180.0;
  const Eigen::Matrix3Xf yawed = model.RenderPositions(model.mean(), {.gaze_yaw_deg = 20.0});
  EXPECT_LT((gaze_of(yawed, pivot) - Eigen::Vector3d(std::sin(20 * deg), 0, std::cos(20 * deg))).norm(), 1e-5);
  const Eigen::Matrix3Xf pitched = model.RenderPositions(model.mean(), {.gaze_pitch_deg = 10.0});
  EXPECT_LT((gaze_of(pitched, pivot) - Eigen::Vector3d(0, std::sin(10 * deg), std::cos(10 * deg))).norm(), 1e-5);
  const Eigen::Matrix3Xf both = model.RenderPositions(model.mean(), {.gaze_yaw_deg = -30.0, .gaze_pitch_deg = 15.0});
  EXPECT_LT((gaze_of(both, pivot) -
             Eigen::Vector3d(std::sin(-30 * deg) * std::cos(15 * deg), std::sin(15 * deg), std::cos(-30 * deg) * std::cos(15 * deg)))
                .norm(),
            1e-5);
  // The eye is rigid: every row stays 12 mm from the pivot; the jaw group does not turn.
  for (int row = 0; row < 6; ++row) EXPECT_NEAR((both.col(kVertices + row).cast<double>() - pivot).norm(), 12.0, 1e-4);
  EXPECT_EQ(both.col(kVertices + 7), rest.col(kVertices + 7));
  // The pivot rides with the vertex the eye hangs on.
  Eigen::VectorXd shifted = model.mean();
  shifted.segment<3>(3 * 160) += Eigen::Vector3d(1.0, 2.0, -3.0);
  const Eigen::Matrix3Xf carried = model.RenderPositions(shifted, {.gaze_yaw_deg = 20.0});
  EXPECT_LT((gaze_of(carried, pivot + Eigen::Vector3d(1, 2, -3)) - gaze_of(yawed, pivot)).norm(), 1e-5);
}

TEST(FaceModel, BlinkAddsTheScaledBlinkShapeBeforeTheDerivedRows) {
  face::FaceModelSource src = MakeRigidSource();
  src.blink_shape = Eigen::VectorXd::Zero(3 * kVertices);
  src.blink_shape(3 * 170 + 1) = -8.0;  // vertex 170 down 8 mm; row 14 rides on it
  const face::FaceModel model = face::FaceModel::Build(src);
  EXPECT_EQ(model.blink_shape(), src.blink_shape);
  const Eigen::Matrix3Xf open = model.RenderPositions(model.mean());
  const Eigen::Matrix3Xf half = model.RenderPositions(model.mean(), {.blink = 0.5});
  EXPECT_NEAR(half(1, 170) - open(1, 170), -4.0, 1e-4);
  EXPECT_NEAR(half(1, kVertices + 14) - open(1, kVertices + 14), -4.0, 1e-4);
  EXPECT_EQ(half.col(171), open.col(171));
}

// ---- Validation ----

void ExpectBuildFails(face::FaceModelSource src, const std::string& fragment) {
  try {
    face::FaceModel::Build(std::move(src));
    ADD_FAILURE() << "expected InputError containing '" << fragment << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("synthetic"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(FaceModel, BuildRejectsInconsistentSources) {
  {
    face::FaceModelSource s = MakeSource();
    s.markers[2].vertices[1] = kVertices;
    ExpectBuildFails(s, "marker 'MENTOLABIAL'");
  }
  {
    face::FaceModelSource s = MakeSource();
    s.markers[0].weights = {0.5, 0.4, 0.2};
    ExpectBuildFails(s, "sum to");
  }
  {
    face::FaceModelSource s = MakeSource();
    for (int m = 2; m < 18; ++m) s.markers[m].role = corpus::MarkerRole::kHead;
    ExpectBuildFails(s, "2 face markers");
  }
  {
    face::FaceModelSource s = MakeSource();
    s.postures(301, 6) = NAN;
    ExpectBuildFails(s, "posture 'relaxed' vertex 100");
  }
  {
    face::FaceModelSource s = MakeSource();
    s.posture_names.pop_back();
    ExpectBuildFails(s, "posture names");
  }
  {
    face::FaceModelSource s = MakeSource();
    s.topology.vertex_count = kVertices + 1;
    ExpectBuildFails(s, "topology");
  }
  {
    face::FaceModelSource s = MakeSource();
    s.topology.parts[1].triangles[0] = kVertices;
    ExpectBuildFails(s, "part 'lips'");
  }
  {
    face::FaceModelSource s = MakeSource();
    s.markers[3].name = s.markers[0].name;
    ExpectBuildFails(s, "used twice");
  }
  {
    face::FaceModelSource s = MakeRigidSource();
    s.derived.rigid[1].first = 4;  // overlaps the eye's rows 0 … 5
    ExpectBuildFails(s, "belong to two groups");
  }
  {
    face::FaceModelSource s = MakeRigidSource();
    s.derived.rigid[1].count = 20;
    ExpectBuildFails(s, "rigid group 'lower_teeth'");
  }
  {
    face::FaceModelSource s = MakeRigidSource();
    s.derived.rigid[1].anchors = {150, 151};
    ExpectBuildFails(s, "at least 3 anchors");
  }
  {
    face::FaceModelSource s = MakeRigidSource();
    s.derived.offsets.resize(3, 14);
    ExpectBuildFails(s, "derived offsets");
  }
  {
    face::FaceModelSource s = MakeSource();
    s.blink_shape = Eigen::VectorXd::Zero(3 * kVertices - 3);
    ExpectBuildFails(s, "blink shape");
  }
  {
    face::FaceModelSource s = MakeSource();
    s.topology.occlusion = Eigen::VectorXf::Constant(kVertices, 1.5f);
    ExpectBuildFails(s, "occlusion of vertex 0");
  }
}

TEST(FaceModel, DescriptionListsComponentsEstimatorAndMarkers) {
  const face::FaceModel model = face::FaceModel::Build(MakeSource());
  const std::string text = face::DescribeFaceModel(model);
  for (const char* fragment : {"synthetic", "vertices: 200", "triangles: 150", "postures (8): a i u e o open relaxed clenched",
                               "components: 7", "100.000 %", "ridge", "18 face markers", "MOUTH_CORNER_L",
                               "HEAD_TEMPLE_R", "head", "v 8", "blink: none"}) {
    EXPECT_NE(text.find(fragment), std::string::npos) << "missing '" << fragment << "' in:\n" << text;
  }
  const std::string rigid = face::DescribeFaceModel(face::FaceModel::Build(MakeRigidSource()));
  EXPECT_NE(rigid.find("rigid groups: eye_l (6 rows, eye, turns for gaze), lower_teeth (8 rows, follows 8 anchors)"),
            std::string::npos)
      << rigid;
}

}  // namespace
}  // namespace viaface::face
