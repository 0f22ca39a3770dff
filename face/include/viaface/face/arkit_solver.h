// ARKit weights from face markers: per frame the weights 0 ≤ w ≤ 1 whose marker deltas on an
// ARKit rig best reproduce the driving face's marker displacements, with a little temporal
// smoothing. The driving face is retargeted by displacement: rig_rest + (m − source_rest).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "viaface/face/arkit_rig.h"

namespace viaface::face {

/// Each frame minimises ‖D_S w − d‖² + λ‖w − w_prev‖² + μ‖w‖² over 0 ≤ w ≤ 1, d = m − source_rest
/// on the shared present markers (mm), D_S the rig's marker deltas of the solved shapes S (mm per
/// unit weight). λ and μ are in mm² per unit weight², so they compare with squared marker error:
/// λ = 1 lets a weight move by 0.1 between frames when that buys 0.1 mm of fit in one coordinate.
struct ArkitSolveOptions {
  double smoothness = 1.0;  // λ (mm²); off for the first frame after construction or Reset()
  double ridge = 1e-4;      // μ (mm²): keeps shapes the markers barely see at 0, makes H definite
  /// A shape whose largest marker move (over the shared markers) is below this is not solved.
  double min_marker_delta_mm = 0.05;
};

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
/// A weakly seen shape's weight is mostly the ridge's and smoothness's choice among nearly
/// equal fits, not a measurement.
std::vector<ArkitShapeIdentifiability> ArkitIdentifiability(const ArkitRig& rig, const ArkitSolveOptions& options = {});

/// Solves ARKit weights frame by frame. Why not Ceres: the problem is a ≤ 45-variable box-
/// constrained quadratic with a Hessian fixed per gap pattern, which an active-set method solves
/// exactly in microseconds; building a Ceres problem per frame costs more than the solve.
/// Method: primal active set (Nocedal & Wright, Numerical Optimization, 2nd ed., §16.5) on the
/// normal equations H = D_Sᵀ D_S + (λ + μ) I, precomputed once (recomputed for a frame with gaps),
/// warm-started from the previous frame's weights and active bounds.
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
  int last_iterations() const { return last_iterations_; }  // active-set steps of the last Solve

 private:
  Eigen::VectorXd SolveBox(const Eigen::MatrixXd& h, const Eigen::VectorXd& g);

  ArkitSolveOptions options_;
  std::vector<int> solved_;            // n shape indices
  std::vector<int> source_index_;      // K shared markers: index in the source
  std::vector<std::string> fitted_names_;
  Eigen::VectorXd source_rest_;        // 3K, the source's rest of the shared markers
  Eigen::MatrixXd d_;                  // 3K × n marker deltas of the solved shapes
  Eigen::MatrixXd h_first_, h_smooth_;  // n × n: DᵀD + μI, DᵀD + (λ + μ)I
  Eigen::VectorXd previous_;           // n, last frame's weights
  std::vector<signed char> bound_;     // n: −1 at 0, +1 at 1, 0 free (warm start)
  bool has_previous_ = false;
  int last_iterations_ = 0;
};

}  // namespace viaface::face
