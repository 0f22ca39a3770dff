// ARKit weights from face markers: per frame the weights 0 ≤ w ≤ 1 whose marker deltas on an
// ARKit rig best reproduce the driving face's marker displacements, with a little temporal
// smoothing. The driving face is retargeted by displacement: rig_rest + (m − source_rest).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "viaface/face/arkit_rig.h"

namespace viaface::face {

/// Each frame minimises, over 0 ≤ w ≤ 1 and σ > 0,
///   F(w)/σ + nσ + κ Σw,   F(w) = ‖D_S w − d‖² + λ‖w − w_prev‖² + μ‖w‖² + ρ Σ_pairs min(w_a, w_b),
/// d = m − source_rest on the n shared present marker coordinates (mm), D_S the rig's marker
/// deltas of the solved shapes S (mm per unit weight). λ, μ and ρ are in mm² (per unit weight or
/// weight²), so they compare with squared marker error: λ = 1 lets a weight move by 0.1 between
/// frames when that buys 0.1 mm of fit in one coordinate.
///
/// Why the two priors. The markers fit many weight vectors almost equally (see the note at
/// ArkitIdentifiability), and least squares alone takes whichever fits best by a hair: on `say`'s
/// pauses (its face's rest sits a little closer-jawed than the source rest, which no w ≥ 0
/// reproduces) it gave jawLeft 0.12 + jawRight 0.12 and mouthLeft + mouthRight 0.075 each,
/// opposite shapes cancelling (on makehuman both jaw shapes also push the chin 4 mm forward:
/// together they are jawForward plus a mix of mouth shapes to 1.0 mm), which an ARKit character
/// in Unreal, Unity or Blender shows as both sides pulled.
/// - Opposition ρ Σ min(w_a, w_b) over ArkitOpposedShapePairs(): co-activation of a pair costs
///   ρ per unit of its smaller weight, the part that cancels. A penalty on w_a·w_b would make the
///   QP indefinite and any convex penalty on the pair also charges one side alone; min(w_a, w_b)
///   is concave but is the least of two linear costs, so the exact minimum is a branch and bound
///   over which side pays (each a convex box QP). At ρ = 100 no pair is both above 0.02 in any
///   frame of the `say` motions measured (ρ = 10 left mouthLeft + mouthRight so in a quarter of
///   the short sentence's frames); exact fits with one side of each pair on pay nothing, so they
///   stay exact.
/// - Sparsity κσ Σw (an L1 prior, linear on w ≥ 0) at a level proportional to the frame's own
///   misfit σ = √(F/n): the scaled (square-root) lasso (Belloni, Chernozhukov & Wang 2011,
///   Biometrika 98(4); Sun & Zhang 2012, Biometrika 99(4)), jointly convex in (w, σ). A shape
///   must buy κσ mm² of squared error per unit weight, so a weakly seen shape (eyeSquint,
///   noseSneer, browInnerUp) no longer takes 0.4 for a few hundredths of a millimetre; and a
///   frame the rig fits exactly has σ ≈ 0 and no bias (planted weights come back within 0.003),
///   which a fixed L1 level γ Σw cannot do: γ = 0.3 mm² biased them by up to 0.09, and γ = 0.1
///   still left eyeSquint at 0.1–0.2 on the rest frames.
/// Measured (tools/command_say.cpp's kBenchParagraph, person face, rest frames = the TextGrid's
/// pau): κ = 2, ρ = 100 against both 0 take the mean Σw of rest frames from 0.95 to 0.68
/// (makehuman) and 0.79 to 0.55 (ict) for a fit RMS of 1.12 → 1.17 mm and 1.13 → 1.14 mm.
struct ArkitSolveOptions {
  double smoothness = 1.0;    // λ (mm²); off for the first frame after construction or Reset()
  double ridge = 1e-4;        // μ (mm²): keeps shapes the markers barely see at 0, makes H definite
  double sparsity = 2.0;      // κ (mm): the L1 level per unit of σ (0: no sparsity prior)
  double opposition = 100.0;  // ρ (mm²): cost of an opposed pair's common part (0: none)
  /// A shape whose largest marker move (over the shared markers) is below this is not solved.
  double min_marker_delta_mm = 0.05;
};

/// The opposed shape pairs (ARKit names): the two pull the same tissue opposite ways — the jaw or
/// the mouth sideways, a mouth corner up (smile) or down (frown), the corners in (pucker) or out
/// (stretch), a brow down or up, the lids narrowed or widened — so a face does not do both at once.
/// Not opposed: mouthClose with jawOpen (ARKit's mouthClose closes the lips whatever the jaw does,
/// so it comes with jawOpen), mouthRollLower with mouthShrugLower (the lower lip in and up, not
/// opposite ways; ict uses both in 90 % of `say`'s frames).
const std::vector<std::pair<std::string, std::string>>& ArkitOpposedShapePairs();

/// How well the markers pin down one solved shape: marker_norm_mm = ‖D_j‖ (its marker deltas at
/// weight 1), unexplained_mm = the part of D_j no combination of the other solved shapes'
/// columns reproduces (least-squares residual of D_j on them). unexplained_mm ≪ marker_norm_mm:
/// the markers cannot tell this shape from a mix of the others.
struct ArkitShapeIdentifiability {
  std::string name;
  double marker_norm_mm = 0.0;
  double unexplained_mm = 0.0;
};

/// Measured on the 18 face markers (54 coordinates; tests/face/arkit_solver_test.cpp checks it):
/// - makehuman: 34 shapes solved (of its 52, no marker moves the eye blinks, looks and widens,
///   the five brow shapes and tongueOut). D_S has full column rank but singular values from 116
///   down to 0.039 mm. Unexplained ≥ 1 mm (so 0.1 mm of marker noise moves the weight by ≲ 0.1):
///   jawOpen, jawLeft/Right, mouthClose, mouthFunnel, mouthPucker, mouthLeft/Right,
///   mouthSmile*, mouthDimple*, mouthStretch*, mouthRollLower/Upper, mouthShrugLower/Upper,
///   mouthPress*, mouthLowerDown*, mouthUpperUp*, cheekPuff, cheekSquint* (27 shapes). Weakly
///   seen: jawForward (0.95 mm), mouthFrown* (0.6), noseSneer* (0.12), eyeSquint* (0.06).
/// - ict: 29 solved of its 31 (eye blinks not); singular values 133 … 0.11 mm; ≥ 1 mm for all
///   but browInnerUp (0.11 mm) and mouthLowerDown* (0.93 mm): 26 shapes.
/// A weakly seen shape's weight is mostly the priors' choice among nearly equal fits, not a
/// measurement: the sparsity prior keeps it at 0 unless it buys κσ per unit weight. An opposed
/// pair is told apart well but not its common part: on makehuman jawLeft + jawRight is, to
/// 1.0 mm, jawForward plus a mix of other shapes (hence jawLeft's 1.0 mm); the opposition prior
/// gives that motion to jawForward.
std::vector<ArkitShapeIdentifiability> ArkitIdentifiability(const ArkitRig& rig, const ArkitSolveOptions& options = {});

/// Solves ARKit weights frame by frame. Why not Ceres: the problem is a ≤ 45-variable box-
/// constrained quadratic with a Hessian fixed per gap pattern, which an active-set method solves
/// exactly in microseconds; building a Ceres problem per frame costs more than the solve.
/// Method: primal active set (Nocedal & Wright, Numerical Optimization, 2nd ed., §16.5) on the
/// normal equations H = D_Sᵀ D_S + (λ + μ) I, precomputed once (recomputed for a frame with gaps),
/// warm-started from the previous frame's weights and active bounds; that inside a branch and
/// bound over the opposed pairs' paying sides, inside turns of σ = √(F/n) and w. On the `say`
/// motions: 3 turns, 3–61 box QPs a frame (median 15), 0.5 ms a frame (makehuman, 34 shapes).
class ArkitSolver {
 public:
  /// source_marker_names: Mf names of the driving face's markers; source_rest_markers: 3Mf, mm,
  /// its rest (the face whose displacements are zero weights). Markers the rig and the source
  /// share by name are fitted; others are left out. Throws InputError (fewer than 3 shared
  /// markers, a non-finite rest, sizes that disagree).
  ArkitSolver(const ArkitRig& rig, const std::vector<std::string>& source_marker_names,
              const Eigen::VectorXd& source_rest_markers, const ArkitSolveOptions& options = {});

  /// One frame: source_markers 3Mf in mm (a marker with a non-finite coordinate is dropped from
  /// this frame's fit). Returns 52 weights (ArkitShapeNames order; unsolved shapes 0, the eyes
  /// are the caller's: SetArkitEyeWeights). rms_mm / max_mm: the fit error over the fitted
  /// markers, RMS and max of the per-marker 3-D residual. A frame with fewer than 3 fitted
  /// markers repeats the previous frame's weights (zeros at the start) with NaN errors.
  Eigen::VectorXd Solve(const Eigen::VectorXd& source_markers, double* rms_mm = nullptr, double* max_mm = nullptr);
  /// Forgets the previous frame: the next frame is solved without the smoothness term.
  void Reset();

  std::vector<std::string> SolvedShapes() const;      // S, ArkitShapeNames order
  const std::vector<int>& solved_indices() const { return solved_; }  // into ArkitShapeNames
  std::vector<std::string> FittedMarkers() const;     // the shared markers, rig order
  int last_iterations() const { return last_iterations_; }  // active-set steps of the last Solve (all QPs)
  int last_nodes() const { return last_nodes_; }  // box QPs of the last Solve (all σ turns)
  int last_rounds() const { return last_rounds_; }  // σ turns of the last Solve

 private:
  struct Best {
    Eigen::VectorXd x;
    std::vector<signed char> bound;
    double value = std::numeric_limits<double>::infinity();
  };
  double Coactivation(const Eigen::VectorXd& x) const;  // Σ over the opposed pairs of min(x_a, x_b)
  void Branch(const Eigen::MatrixXd& h, const Eigen::VectorXd& g, std::vector<signed char> side,
              const Eigen::VectorXd& start, std::vector<signed char> bound, Best& best);
  Eigen::VectorXd SolveBox(const Eigen::MatrixXd& h, const Eigen::VectorXd& g, const Eigen::VectorXd& start,
                           std::vector<signed char>& bound);

  ArkitSolveOptions options_;
  std::vector<int> solved_;            // n shape indices
  std::vector<int> source_index_;      // K shared markers: index in the source
  std::vector<std::string> fitted_names_;
  Eigen::VectorXd source_rest_;        // 3K, the source's rest of the shared markers
  Eigen::MatrixXd d_;                  // 3K × n marker deltas of the solved shapes
  Eigen::MatrixXd h_first_, h_smooth_;  // n × n: DᵀD + μI, DᵀD + (λ + μ)I
  Eigen::VectorXd previous_;           // n, last frame's weights
  std::vector<signed char> bound_;     // n: −1 at 0, +1 at 1, 0 free (warm start)
  std::vector<std::pair<Eigen::Index, Eigen::Index>> opposed_;  // the opposed pairs both solved, into S
  bool has_previous_ = false;
  int last_iterations_ = 0;
  int last_nodes_ = 0;
  int last_rounds_ = 0;
};

}  // namespace viaface::face
