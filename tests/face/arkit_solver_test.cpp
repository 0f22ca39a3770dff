#include "viaface/face/arkit_solver.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>

#include "test_assets.h"
#include "viaface/base/error.h"
#include "viaface/base/project_data.h"
#include "viaface/face/blendshape_rig.h"

namespace viaface::face {
namespace {

/// A rig of 4 markers whose shapes each move one coordinate by 10 mm: the box solution is the
/// clamped displacement / 10, marker by marker.
ArkitRig AxisRig() {
  ArkitRig rig;
  rig.name = "axes";
  rig.marker_names = {"A", "B", "C", "D"};
  rig.rest_markers = Eigen::VectorXd::LinSpaced(12, 0.0, 11.0);
  rig.marker_deltas = Eigen::MatrixXd::Zero(12, 52);
  rig.has_shape.assign(52, false);
  for (int c = 0; c < 12; ++c) {
    const int s = ArkitShapeIndex("mouthClose") + c;  // 12 mouth shapes, none an eye shape
    rig.marker_deltas(c, s) = 10.0;
    rig.has_shape[s] = true;
  }
  return rig;
}

/// ½ wᵀHw − gᵀw's value for the box QP of one frame without smoothness, for comparisons.
double Objective(const Eigen::MatrixXd& d, const Eigen::VectorXd& target, const Eigen::VectorXd& w, double ridge) {
  return (d * w - target).squaredNorm() + ridge * w.squaredNorm();
}

/// Projected gradient descent with step 1/L, many iterations: an independent reference.
Eigen::VectorXd ProjectedGradient(const Eigen::MatrixXd& d, const Eigen::VectorXd& target, double ridge) {
  const Eigen::MatrixXd h = d.transpose() * d + ridge * Eigen::MatrixXd::Identity(d.cols(), d.cols());
  const Eigen::VectorXd g = d.transpose() * target;
  const double step = 1.0 / h.operatorNorm();
  Eigen::VectorXd w = Eigen::VectorXd::Zero(d.cols());
  for (int i = 0; i < 200000; ++i) w = (w - step * (h * w - g)).cwiseMax(0.0).cwiseMin(1.0);
  return w;
}

Eigen::MatrixXd SolvedColumns(const ArkitRig& rig, const ArkitSolver& solver) {
  Eigen::MatrixXd d(rig.marker_deltas.rows(), static_cast<Eigen::Index>(solver.solved_indices().size()));
  for (std::size_t j = 0; j < solver.solved_indices().size(); ++j) d.col(Eigen::Index(j)) = rig.marker_deltas.col(solver.solved_indices()[j]);
  return d;
}

/// The shapes of the rig the markers determine (unexplained ≥ 1 mm, see arkit_solver.h).
std::vector<int> DeterminedShapes(const ArkitRig& rig) {
  std::vector<int> shapes;
  for (const auto& s : ArkitIdentifiability(rig))
    if (s.unexplained_mm >= 1.0) shapes.push_back(ArkitShapeIndex(s.name));
  return shapes;
}

/// Plants random weights in [0, 1] on `shapes` (others 0), solves each from its own markers
/// with a fresh start, and checks all 52 weights and the fit.
void ExpectPlantedWeightsRecovered(const ArkitRig& rig, const std::vector<int>& shapes, int trials, unsigned seed,
                                   const ArkitSolveOptions& options = {}, bool opposed_too = false) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  ArkitSolver solver(rig, rig.marker_names, rig.rest_markers, options);
  double worst_weight = 0.0, worst_rms = 0.0;
  for (int t = 0; t < trials; ++t) {
    Eigen::VectorXd planted = Eigen::VectorXd::Zero(52);
    for (int s : shapes)
      if (uniform(random) < 0.5) planted(s) = uniform(random);
    if (!opposed_too) {  // a face does not pull both ways at once: keep one side of each pair
      for (const auto& [a, b] : ArkitOpposedShapePairs())
        if (planted(ArkitShapeIndex(a)) > 0.0 && planted(ArkitShapeIndex(b)) > 0.0)
          planted(ArkitShapeIndex(uniform(random) < 0.5 ? a : b)) = 0.0;
    }
    double rms = 0.0, max = 0.0;
    solver.Reset();
    const Eigen::VectorXd w = solver.Solve(rig.rest_markers + rig.marker_deltas * planted, &rms, &max);
    worst_weight = std::max(worst_weight, (w - planted).cwiseAbs().maxCoeff());
    worst_rms = std::max(worst_rms, max);
    for (int s = 0; s < 52; ++s) EXPECT_NEAR(w(s), planted(s), 0.02) << rig.name << " trial " << t << " " << ArkitShapeNames()[s];
    EXPECT_LT(rms, 0.1) << rig.name << " trial " << t;
    EXPECT_LT(max, 0.1) << rig.name << " trial " << t;
  }
  std::printf("[ %s ] planted on %zu shapes, %d trials: worst weight error %.4f, worst marker error %.4f mm\n",
              rig.name.c_str(), shapes.size(), trials, worst_weight, worst_rms);
}

TEST(ArkitSolver, OrthogonalShapesGiveTheClampedDisplacements) {
  const ArkitRig rig = AxisRig();
  ArkitSolver solver(rig, rig.marker_names, rig.rest_markers,
                     {.smoothness = 0.0, .ridge = 1e-9, .sparsity = 0.0, .opposition = 0.0});
  EXPECT_EQ(solver.SolvedShapes().size(), 12u);
  Eigen::VectorXd move(12);
  move << 5, -3, 12, 0, 2.5, 30, 7, 7, -1, 10, 0.1, 9.9;  // mm
  double rms = 0.0, max = 0.0;
  const Eigen::VectorXd w = solver.Solve(rig.rest_markers + move, &rms, &max);
  Eigen::VectorXd expected_residual(12);
  for (int c = 0; c < 12; ++c) {
    const double expected = std::clamp(move(c) / 10.0, 0.0, 1.0);
    EXPECT_NEAR(w(ArkitShapeIndex("mouthClose") + c), expected, 1e-9) << c;
    expected_residual(c) = 10.0 * expected - move(c);
  }
  double sum = 0.0, largest = 0.0;
  for (int m = 0; m < 4; ++m) {
    sum += expected_residual.segment<3>(3 * m).squaredNorm();
    largest = std::max(largest, expected_residual.segment<3>(3 * m).norm());
  }
  EXPECT_NEAR(rms, std::sqrt(sum / 4), 1e-9);
  EXPECT_NEAR(max, largest, 1e-9);
}

TEST(ArkitSolver, FewerThanThreeSharedMarkersIsAnInputError) {
  const ArkitRig rig = AxisRig();
  EXPECT_THROW(ArkitSolver(rig, {"A", "B", "Z"}, Eigen::VectorXd::Zero(9)), InputError);
  EXPECT_THROW(ArkitSolver(rig, {"A", "B", "C"}, Eigen::VectorXd::Zero(6)), InputError);  // sizes disagree
  EXPECT_NO_THROW(ArkitSolver(rig, {"A", "B", "C"}, Eigen::VectorXd::Zero(9)));
}

TEST(ArkitSolver, AFrameWithTooFewMarkersRepeatsThePreviousWeights) {
  const ArkitRig rig = AxisRig();
  ArkitSolver solver(rig, rig.marker_names, rig.rest_markers);
  Eigen::VectorXd frame = rig.rest_markers + Eigen::VectorXd::Constant(12, 4.0);
  const Eigen::VectorXd first = solver.Solve(frame);
  frame.head(9).setConstant(std::nan(""));  // only D left
  double rms = 0.0, max = 0.0;
  const Eigen::VectorXd held = solver.Solve(frame, &rms, &max);
  EXPECT_EQ(held, first);
  EXPECT_TRUE(std::isnan(rms));
  EXPECT_TRUE(std::isnan(max));
}

/// A rig of 6 markers and 8 shapes with dense random deltas, three of the shapes' opposed
/// partners among them: small enough to enumerate every side choice.
ArkitRig DenseRig(unsigned seed) {
  ArkitRig rig;
  rig.name = "dense";
  rig.marker_names = {"A", "B", "C", "D", "E", "F"};
  rig.rest_markers = Eigen::VectorXd::Zero(18);
  rig.marker_deltas = Eigen::MatrixXd::Zero(18, 52);
  rig.has_shape.assign(52, false);
  std::mt19937 random(seed);
  std::normal_distribution<double> normal(0.0, 3.0);
  for (const char* name : {"jawOpen", "mouthClose", "jawLeft", "jawRight", "mouthLeft", "mouthRight", "mouthSmileLeft",
                           "mouthFrownLeft"}) {
    const int s = ArkitShapeIndex(name);
    rig.has_shape[s] = true;
    for (int c = 0; c < 18; ++c) rig.marker_deltas(c, s) = normal(random);
  }
  return rig;
}

/// ½wᵀHw − gᵀw + linᵀw over the box by projected gradient (an independent reference).
Eigen::VectorXd ProjectedGradientQp(const Eigen::MatrixXd& h, const Eigen::VectorXd& g, const Eigen::VectorXd& lin) {
  const double step = 1.0 / h.operatorNorm();
  Eigen::VectorXd w = Eigen::VectorXd::Zero(h.rows());
  for (int i = 0; i < 100000; ++i) w = (w - step * (h * w - g + lin)).cwiseMax(0.0).cwiseMin(1.0);
  return w;
}

TEST(ArkitSolver, TheOppositionPriorIsMinimisedOverEverySideChoice) {
  // F(w) = ‖Dw − d‖² + μ‖w‖² + ρ Σ min(w_a, w_b) (κ = 0: a fixed objective). Its minimum is the
  // least over the 2³ choices of the side each pair pays for, each a convex QP: enumerate them.
  const double ridge = 1e-3;
  for (const double rho : {20.0, 2000.0}) {
    for (unsigned seed = 1; seed <= 6; ++seed) {
      const ArkitRig rig = DenseRig(seed);
      ArkitSolver solver(rig, rig.marker_names, rig.rest_markers,
                         {.smoothness = 0.0, .ridge = ridge, .sparsity = 0.0, .opposition = rho});
      ASSERT_EQ(solver.SolvedShapes().size(), 8u);
      const Eigen::MatrixXd d = SolvedColumns(rig, solver);
      std::vector<std::pair<int, int>> pairs;  // columns of d
      auto column = [&](const std::string& name) {
        const auto& s = solver.solved_indices();
        return static_cast<int>(std::find(s.begin(), s.end(), ArkitShapeIndex(name)) - s.begin());
      };
      for (const auto& [a, b] : ArkitOpposedShapePairs())
        if (column(a) < 8 && column(b) < 8) pairs.push_back({column(a), column(b)});
      ASSERT_EQ(pairs.size(), 3u);
      // The target: both sides of every pair at once, plus the rest — what the prior argues against.
      Eigen::VectorXd planted = Eigen::VectorXd::Zero(52);
      for (const char* name :
           {"jawOpen", "jawLeft", "jawRight", "mouthLeft", "mouthRight", "mouthSmileLeft", "mouthFrownLeft"})
        planted(ArkitShapeIndex(name)) = 0.3 + 0.05 * seed;
      const Eigen::VectorXd target = rig.marker_deltas * planted;
      auto objective = [&](const Eigen::VectorXd& w) {
        double value = (d * w - target).squaredNorm() + ridge * w.squaredNorm();
        for (auto [a, b] : pairs) value += rho * std::min(w(a), w(b));
        return value;
      };
      const Eigen::MatrixXd h = d.transpose() * d + ridge * Eigen::MatrixXd::Identity(8, 8);
      const Eigen::VectorXd g = d.transpose() * target;
      double reference = std::numeric_limits<double>::infinity();
      for (int choice = 0; choice < 8; ++choice) {
        Eigen::VectorXd lin = Eigen::VectorXd::Zero(8);
        for (int p = 0; p < 3; ++p) lin((choice >> p & 1) ? pairs[p].second : pairs[p].first) = 0.5 * rho;
        reference = std::min(reference, objective(ProjectedGradientQp(h, g, lin)));
      }
      const Eigen::VectorXd w52 = solver.Solve(target);
      Eigen::VectorXd w(8);
      for (int j = 0; j < 8; ++j) w(j) = w52(solver.solved_indices()[j]);
      EXPECT_LE(objective(w), reference + 1e-9 * (1.0 + reference)) << seed;
      EXPECT_GE(objective(w), reference - 1e-6 * (1.0 + reference)) << seed;  // the reference is near-optimal too
      int coactive = 0;
      for (auto [a, b] : pairs) coactive += std::min(w(a), w(b)) > 1e-9;
      if (rho > 1000.0) {
        EXPECT_EQ(coactive, 0) << seed;  // no fit here is worth 2000 mm² a unit of co-activation
      }
      std::printf("[ opposition ] ρ %g, seed %u: F %.6f (enumerated %.6f), %d box QPs, %d pairs both on\n", rho, seed,
                  objective(w), reference, solver.last_nodes(), coactive);
    }
  }
}

TEST(ArkitSolver, TheScaledLassoSolvesItsOwnFixedPoint) {
  // At the solution, σ = √(F/n) and w minimises F + κσ Σw for that σ (Sun & Zhang 2012).
  const double ridge = 1e-3, kappa = 3.0;
  const ArkitRig rig = DenseRig(11);
  ArkitSolver solver(rig, rig.marker_names, rig.rest_markers,
                     {.smoothness = 0.0, .ridge = ridge, .sparsity = kappa, .opposition = 0.0});
  const Eigen::MatrixXd d = SolvedColumns(rig, solver);
  std::mt19937 random(2);
  std::normal_distribution<double> noise(0.0, 0.5);
  Eigen::VectorXd planted = Eigen::VectorXd::Zero(52);
  planted(ArkitShapeIndex("jawOpen")) = 0.4;
  planted(ArkitShapeIndex("mouthLeft")) = 0.2;
  Eigen::VectorXd target = rig.marker_deltas * planted;
  for (Eigen::Index i = 0; i < target.size(); ++i) target(i) += noise(random);
  const Eigen::VectorXd w52 = solver.Solve(target);
  Eigen::VectorXd w(8);
  for (int j = 0; j < 8; ++j) w(j) = w52(solver.solved_indices()[j]);
  const double sigma = std::sqrt(((d * w - target).squaredNorm() + ridge * w.squaredNorm()) / 18.0);
  const Eigen::MatrixXd h = d.transpose() * d + ridge * Eigen::MatrixXd::Identity(8, 8);
  const Eigen::VectorXd reference =
      ProjectedGradientQp(h, d.transpose() * target, Eigen::VectorXd::Constant(8, 0.5 * kappa * sigma));
  EXPECT_LT((w - reference).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_GT(sigma, 0.3);  // the noise is 0.5 mm a coordinate: the penalty is on
}

class ArkitSolverDataTest : public ::testing::Test {
 protected:
  static const ArkitRig& Rig(const std::string& name) {
    static std::map<std::string, ArkitRig> rigs;
    auto it = rigs.find(name);
    if (it == rigs.end()) it = rigs.emplace(name, LoadArkitRig(name, *testing::AssetsDir())).first;
    return it->second;
  }
};

TEST_F(ArkitSolverDataTest, IdentifiabilityIsAsTheHeaderDocuments) {
  VIAFACE_REQUIRE_ASSETS(assets);
  for (const char* name : {"makehuman", "ict"}) {
    const ArkitRig& rig = Rig(name);
    std::set<std::string> weak;
    std::printf("[ %s ] shape: marker norm / unexplained (mm)\n", name);
    for (const auto& s : ArkitIdentifiability(rig)) {
      std::printf("    %-20s %7.2f %7.3f\n", s.name.c_str(), s.marker_norm_mm, s.unexplained_mm);
      if (s.unexplained_mm < 1.0) weak.insert(s.name);
    }
    ArkitSolver solver(rig, rig.marker_names, rig.rest_markers);
    if (std::string(name) == "makehuman") {
      EXPECT_EQ(solver.SolvedShapes().size(), 34u);
      EXPECT_EQ(weak, (std::set<std::string>{"jawForward", "mouthFrownLeft", "mouthFrownRight", "noseSneerLeft",
                                             "noseSneerRight", "eyeSquintLeft", "eyeSquintRight"}));
    } else {
      EXPECT_EQ(solver.SolvedShapes().size(), 29u);
      EXPECT_EQ(weak, (std::set<std::string>{"browInnerUp", "mouthLowerDownLeft", "mouthLowerDownRight"}));
    }
    for (const auto& shape : solver.SolvedShapes()) EXPECT_FALSE(IsArkitEyeOrTongueShape(shape)) << shape;
  }
}

TEST_F(ArkitSolverDataTest, PlantedWeightsOnTheDeterminedShapesAreRecoveredFromTheirOwnMarkers) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const ArkitRig& rig = Rig("makehuman");
  ExpectPlantedWeightsRecovered(rig, DeterminedShapes(rig), 40, 14);
}

TEST_F(ArkitSolverDataTest, PlantedWeightsOnTheIctRigAreRecoveredToo) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const ArkitRig& rig = Rig("ict");
  ExpectPlantedWeightsRecovered(rig, DeterminedShapes(rig), 40, 15);
}

TEST_F(ArkitSolverDataTest, WithoutTheOppositionPriorPlantedOpposedPairsAreRecoveredToo) {
  VIAFACE_REQUIRE_ASSETS(assets);
  // The scaled lasso alone keeps exact fits exact (σ → 0 takes its penalty with it), whatever
  // the planted weights; only the opposition prior refuses both sides of a pair.
  for (const char* name : {"makehuman", "ict"}) {
    const ArkitRig& rig = Rig(name);
    ExpectPlantedWeightsRecovered(rig, DeterminedShapes(rig), 40, 16, {.opposition = 0.0}, true);
  }
}

TEST_F(ArkitSolverDataTest, WeightsStayInTheBoxAndAreTheBoxOptimum) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const ArkitRig& rig = Rig("makehuman");
  const double ridge = 1e-4;
  ArkitSolver solver(rig, rig.marker_names, rig.rest_markers,
                     {.smoothness = 0.0, .ridge = ridge, .sparsity = 0.0, .opposition = 0.0});
  const Eigen::MatrixXd d = SolvedColumns(rig, solver);
  std::mt19937 random(3);
  std::uniform_real_distribution<double> beyond(-1.0, 2.0);
  std::normal_distribution<double> noise(0.0, 0.5);
  for (int t = 0; t < 10; ++t) {
    Eigen::VectorXd planted(52);
    for (int s = 0; s < 52; ++s) planted(s) = beyond(random);
    Eigen::VectorXd markers = rig.rest_markers + rig.marker_deltas * planted;
    for (Eigen::Index i = 0; i < markers.size(); ++i) markers(i) += noise(random);
    const Eigen::VectorXd w = solver.Solve(markers);
    EXPECT_GE(w.minCoeff(), 0.0);
    EXPECT_LE(w.maxCoeff(), 1.0);
    Eigen::VectorXd ws(d.cols());
    for (Eigen::Index j = 0; j < d.cols(); ++j) ws(j) = w(solver.solved_indices()[j]);
    const Eigen::VectorXd target = markers - rig.rest_markers;
    const Eigen::VectorXd reference = ProjectedGradient(d, target, ridge);
    // The active set's optimum is at least as good as the reference's (which converges slowly).
    EXPECT_LE(Objective(d, target, ws, ridge), Objective(d, target, reference, ridge) * (1 + 1e-9) + 1e-9) << t;
    EXPECT_LT(solver.last_iterations(), 10 * d.cols() + 20) << t;
  }
}

TEST_F(ArkitSolverDataTest, GapsAreDroppedFromTheFrameAndTheRestStillFits) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const ArkitRig& rig = Rig("makehuman");
  ArkitSolver solver(rig, rig.marker_names, rig.rest_markers);
  Eigen::VectorXd planted = Eigen::VectorXd::Zero(52);
  planted(ArkitShapeIndex("jawOpen")) = 0.4;
  planted(ArkitShapeIndex("mouthSmileLeft")) = 0.3;
  planted(ArkitShapeIndex("mouthPucker")) = 0.2;
  Eigen::VectorXd markers = rig.rest_markers + rig.marker_deltas * planted;
  for (const char* gone : {"CHEEK_L", "JAW_R", "NASOLABIAL_R"})
    for (std::size_t m = 0; m < rig.marker_names.size(); ++m)
      if (rig.marker_names[m] == gone) markers(3 * Eigen::Index(m)) = std::nan("");
  double rms = 0.0, max = 0.0;
  const Eigen::VectorXd w = solver.Solve(markers, &rms, &max);
  ASSERT_TRUE(w.allFinite());
  EXPECT_LT(max, 0.1);
  for (const char* name : {"jawOpen", "mouthSmileLeft", "mouthPucker"})
    EXPECT_NEAR(w(ArkitShapeIndex(name)), planted(ArkitShapeIndex(name)), 0.02) << name;
  // The next full frame fits as before: the gap's Hessian did not replace the stored one.
  markers = rig.rest_markers + rig.marker_deltas * planted;
  solver.Solve(markers, &rms, &max);
  EXPECT_LT(max, 0.1);
}

TEST_F(ArkitSolverDataTest, SmoothnessReducesFrameToFrameJitterOnNoisyMarkers) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const ArkitRig& rig = Rig("makehuman");
  constexpr int kFrames = 240;
  std::mt19937 random(9);
  std::normal_distribution<double> noise(0.0, 0.3);  // mm
  Eigen::MatrixXd truth = Eigen::MatrixXd::Zero(kFrames, 52);
  Eigen::MatrixXd markers(kFrames, rig.rest_markers.size());
  for (int f = 0; f < kFrames; ++f) {
    const double t = f / 60.0;
    truth(f, ArkitShapeIndex("jawOpen")) = 0.3 + 0.25 * std::sin(2 * M_PI * 3.0 * t);
    truth(f, ArkitShapeIndex("mouthPucker")) = 0.3 + 0.2 * std::sin(2 * M_PI * 1.3 * t);
    truth(f, ArkitShapeIndex("mouthSmileRight")) = 0.2 + 0.15 * std::cos(2 * M_PI * 0.7 * t);
    markers.row(f) = (rig.rest_markers + rig.marker_deltas * truth.row(f).transpose()).transpose();
    for (Eigen::Index i = 0; i < markers.cols(); ++i) markers(f, i) += noise(random);
  }
  auto run = [&](const ArkitSolveOptions& options, double* error) {
    ArkitSolver solver(rig, rig.marker_names, rig.rest_markers, options);
    Eigen::MatrixXd w(kFrames, 52);
    for (int f = 0; f < kFrames; ++f) w.row(f) = solver.Solve(markers.row(f).transpose()).transpose();
    *error = (w - truth).cwiseAbs().mean();
    // Jitter: mean |second difference| (the truth's own is ~1e-3).
    return (w.bottomRows(kFrames - 2) - 2 * w.middleRows(1, kFrames - 2) + w.topRows(kFrames - 2)).cwiseAbs().mean();
  };
  // Smoothness alone (the priors off), then all defaults: the sparse truth gains from the priors too.
  const double lambda = ArkitSolveOptions{}.smoothness;
  double error_off = 0.0, error_on = 0.0, error_default = 0.0;
  const double jitter_off = run({.smoothness = 0.0, .sparsity = 0.0, .opposition = 0.0}, &error_off);
  const double jitter_on = run({.smoothness = lambda, .sparsity = 0.0, .opposition = 0.0}, &error_on);
  const double jitter_default = run({}, &error_default);
  std::printf("[ smoothness ] jitter %.5f (λ = 0) → %.5f (λ = %.1f) → %.5f (defaults); "
              "mean weight error %.4f → %.4f → %.4f\n",
              jitter_off, jitter_on, lambda, jitter_default, error_off, error_on, error_default);
  EXPECT_LT(jitter_on, 0.7 * jitter_off);
  EXPECT_LT(error_on, error_off * 1.1);
  EXPECT_LT(jitter_default, jitter_on);
  EXPECT_LT(error_default, error_on);
}

TEST_F(ArkitSolverDataTest, ASourceWithAnotherRestAndMarkerSetGivesTheSameWeights) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const ArkitRig& rig = Rig("makehuman");
  // The source: another face (each marker moved by up to 8 mm), its markers in reverse order,
  // one extra marker the rig lacks, and without the rig's CHEEK_R.
  std::vector<std::string> names;
  std::vector<int> rig_of;
  for (int m = static_cast<int>(rig.marker_names.size()) - 1; m >= 0; --m)
    if (rig.marker_names[m] != "CHEEK_R") names.push_back(rig.marker_names[m]), rig_of.push_back(m);
  names.push_back("EAR_LOBE");
  std::mt19937 random(5);
  std::uniform_real_distribution<double> offset(-8.0, 8.0);
  Eigen::VectorXd source_rest(3 * names.size());
  for (Eigen::Index i = 0; i < source_rest.size(); ++i) source_rest(i) = offset(random) + (i < 3 * Eigen::Index(rig_of.size()) ? rig.rest_markers(3 * rig_of[i / 3] + i % 3) : 50.0);
  ArkitSolver retargeted(rig, names, source_rest);
  EXPECT_EQ(retargeted.FittedMarkers().size(), 17u);
  // The same displacements applied directly to the rig, without CHEEK_R.
  std::vector<std::string> rig_names;
  for (const auto& name : rig.marker_names)
    if (name != "CHEEK_R") rig_names.push_back(name);
  Eigen::VectorXd rig_rest(3 * rig_names.size());
  for (std::size_t j = 0, m = 0; m < rig.marker_names.size(); ++m)
    if (rig.marker_names[m] != "CHEEK_R") rig_rest.segment<3>(3 * Eigen::Index(j++)) = rig.rest_markers.segment<3>(3 * Eigen::Index(m));
  ArkitSolver direct(rig, rig_names, rig_rest);
  Eigen::VectorXd planted = Eigen::VectorXd::Zero(52);
  planted(ArkitShapeIndex("jawOpen")) = 0.5;
  planted(ArkitShapeIndex("mouthFunnel")) = 0.3;
  planted(ArkitShapeIndex("mouthUpperUpLeft")) = 0.6;
  const Eigen::VectorXd motion = rig.marker_deltas * planted;
  Eigen::VectorXd source_frame = source_rest, rig_frame = rig_rest;
  for (std::size_t i = 0; i < rig_of.size(); ++i) source_frame.segment<3>(3 * Eigen::Index(i)) += motion.segment<3>(3 * rig_of[i]);
  for (std::size_t j = 0, m = 0; m < rig.marker_names.size(); ++m)
    if (rig.marker_names[m] != "CHEEK_R") rig_frame.segment<3>(3 * Eigen::Index(j++)) += motion.segment<3>(3 * Eigen::Index(m));
  const Eigen::VectorXd a = retargeted.Solve(source_frame), b = direct.Solve(rig_frame);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(a(ArkitShapeIndex("jawOpen")), 0.5, 0.02);
}

TEST_F(ArkitSolverDataTest, ARestFaceGivesFewWeightsAndNoOpposedPairBothOn) {
  VIAFACE_REQUIRE_ASSETS(assets);
  // The rig's rest with 0.1 mm of noise, and the rest with the jaw a little closer than the rest
  // (what `say` gives at pauses: its face's rest is not the source's): no w ≥ 0 reproduces a jaw
  // closing, and without the priors the fit turns to jawLeft + jawRight (on makehuman both also
  // push the chin forward, together 0.87 of jawForward) and other opposed pairs.
  for (const char* name : {"makehuman", "ict"}) {
    const ArkitRig& rig = Rig(name);
    ArkitSolver solver(rig, rig.marker_names, rig.rest_markers);
    ArkitSolver plain(rig, rig.marker_names, rig.rest_markers, {.sparsity = 0.0, .opposition = 0.0});
    std::mt19937 random(21);
    std::normal_distribution<double> noise(0.0, 0.1);  // mm
    for (double closer : {0.0, 0.04}) {
      double sum = 0.0, sum_plain = 0.0, coactive_plain = 0.0;
      constexpr int kTrials = 20;
      for (int t = 0; t < kTrials; ++t) {
        Eigen::VectorXd markers = rig.rest_markers - closer * rig.marker_deltas.col(ArkitShapeIndex("jawOpen"));
        for (Eigen::Index i = 0; i < markers.size(); ++i) markers(i) += noise(random);
        solver.Reset();
        plain.Reset();
        const Eigen::VectorXd w = solver.Solve(markers), w_plain = plain.Solve(markers);
        double worst = 0.0;
        for (const auto& [a, b] : ArkitOpposedShapePairs()) {
          worst = std::max(worst, std::min(w(ArkitShapeIndex(a)), w(ArkitShapeIndex(b))));
          coactive_plain = std::max(coactive_plain, std::min(w_plain(ArkitShapeIndex(a)), w_plain(ArkitShapeIndex(b))));
        }
        EXPECT_LT(worst, 0.02) << name << " closer " << closer << " trial " << t;
        sum += w.sum() / kTrials;
        sum_plain += w_plain.sum() / kTrials;
      }
      std::printf("[ %s ] rest, jaw closer by %.2f, noise 0.1 mm: mean Σw %.3f (without the priors %.3f, "
                  "an opposed pair up to %.3f both)\n", name, closer, sum, sum_plain, coactive_plain);
      EXPECT_LT(sum, closer > 0.0 ? 0.85 * sum_plain : 0.5 * sum_plain) << name << " closer " << closer;
      EXPECT_LT(sum, closer > 0.0 ? 0.6 : 0.2) << name << " closer " << closer;
      if (closer > 0.0) {
        EXPECT_GT(coactive_plain, 0.02) << name << ": without the priors an opposed pair pulls both ways";
      }
    }
  }
}

}  // namespace
}  // namespace viaface::face
