// The face model of the paper (eqs. 1–15): mean face plus principal components of K key
// postures, a marker set on the mesh, and a linear estimator from markers to coefficients.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "viaface/corpus/marker_track.h"
#include "viaface/render/mesh.h"

namespace viaface::face {

/// A marker attached to the mesh: a barycentric point on a triangle (a plain vertex is
/// vertices {v, v, v}, weights {1, 0, 0}). Head markers sit where speech does not move the mesh.
struct MarkerBinding {
  std::string name;
  corpus::MarkerRole role = corpus::MarkerRole::kFace;
  std::array<int, 3> vertices{0, 0, 0};
  std::array<double, 3> weights{1.0, 0.0, 0.0};
};

/// Derived rows that move as one rigid body instead of by their weights: the lower teeth follow
/// the jaw (the rigid motion that best maps the anchors' mean-shape positions onto their current
/// ones, Horn/Kabsch), the eyes turn about their centres for gaze. Rows [first, first + count).
struct RigidDerivedGroup {
  enum class Kind { kFollowAnchors, kEye };
  std::string name;            // "lower_teeth", "eye_l", "eye_r"
  Kind kind = Kind::kFollowAnchors;
  int first = 0, count = 0;    // derived rows
  std::vector<int> anchors;    // kFollowAnchors: model vertices whose motion the group follows
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();  // kEye: centre of rotation in the mean shape, mm
};

/// Render-only vertices that ride passively on the model's vertices (the paper's lip mesh, the
/// copies of skin vertices split at UV seams, MakeHuman proxies fitted by .mhclo):
/// derived = weights · model + offsets, weights: D × N sparse. Not part of the PCA.
struct DerivedVertices {
  Eigen::SparseMatrix<double, Eigen::RowMajor> weights;  // D × N
  Eigen::Matrix3Xd offsets;                              // 3 × D, or empty (all zero), mm
  std::vector<RigidDerivedGroup> rigid;                  // disjoint row ranges
  int count() const { return static_cast<int>(weights.rows()); }
};

/// What a rendered frame adds outside the PCA face (it is not in the 8 postures and never moves
/// the markers): a blink and a gaze direction.
struct RenderExtras {
  double blink = 0.0;           // 0 open … 1 lids closed (FaceModel::blink_shape)
  double gaze_yaw_deg = 0.0;    // positive: the eyes turn towards the subject's left (+x)
  double gaze_pitch_deg = 0.0;  // positive: the eyes look up
};

/// How the marker → coefficient estimator (eqs. 11–12) is regularised. P0 P0ᵀ is 3M × 3M
/// with rank ≤ K − 1, so the plain inverse does not exist.
enum class EstimatorKind {
  kPseudoInverse,  // A = α P0ᵀ (P0 P0ᵀ)⁺, singular values below a relative tolerance dropped
  kRidge,          // A = α P0ᵀ (P0 P0ᵀ + λ I)⁻¹, λ relative to the largest eigenvalue
};

std::string_view ToString(EstimatorKind kind);  // "pseudo_inverse" | "ridge"

/// The defaults are justified by measurements in tests/synth/face_model_test.cpp: with
/// λ = 1e-10 × the largest eigenvalue, ridge recovers each posture from its own markers to
/// < 1e-6 relative error (like the pseudo-inverse) but caps the noise gain of marker
/// directions the postures barely excite, where the pseudo-inverse blows up.
struct FaceModelBuildOptions {
  int components = -1;  // principal components to keep; -1 = all non-zero (at most K − 1)
  EstimatorKind estimator = EstimatorKind::kRidge;
  double ridge_relative = 1e-10;      // λ = ridge_relative × largest eigenvalue of P0 P0ᵀ
  double pinv_tolerance = 1e-10;      // relative singular-value cut-off for kPseudoInverse
  double component_tolerance = 1e-10;  // σ_i ≤ this × σ_1 counts as zero when components = -1
};

/// Everything needed to build a model: K postures of one topology, markers, appearance.
struct FaceModelSource {
  std::string name;                       // e.g. "builtin", "ict", "makehuman"
  std::vector<std::string> posture_names;  // K names
  Eigen::MatrixXd postures;                // 3N × K, vertex-major (x0 y0 z0 x1 …), in mm
  render::MeshTopology topology;           // over N + D vertices (model then derived)
  DerivedVertices derived;                 // D × N, may be empty
  Eigen::VectorXd blink_shape;             // 3N displacement closing both eyes' lids, or empty
  std::vector<MarkerBinding> markers;      // face and head markers
  std::string units_note;                  // provenance, e.g. "ICT-FaceKit light, cm → mm"
};

/// A built face model. Invariant: components are orthonormal, the estimator matches the
/// face markers, and every array agrees in size with the topology.
class FaceModel {
 public:
  /// Throws InputError naming the model and the problem when the source is inconsistent
  /// (sizes, marker vertices out of range, weights not summing to 1, < 3 face markers,
  /// non-finite postures, postures that do not differ).
  static FaceModel Build(FaceModelSource source, const FaceModelBuildOptions& options = {});

  /// Reads a face-model file (see face_model_file.cpp for the layout); throws InputError naming
  /// the file and the problem, including a version newer than this build can read.
  static FaceModel Load(const std::filesystem::path& path);
  /// Writes atomically (temporary file, then rename).
  void Save(const std::filesystem::path& path) const;

  const std::string& name() const { return name_; }
  int vertex_count() const { return static_cast<int>(mean_.size() / 3); }   // N
  int component_count() const { return static_cast<int>(components_.cols()); }  // C
  int posture_count() const { return static_cast<int>(posture_names_.size()); }  // K
  const std::vector<std::string>& posture_names() const { return posture_names_; }
  const Eigen::VectorXd& mean() const { return mean_; }               // 3N
  const Eigen::MatrixXd& components() const { return components_; }   // 3N × C, orthonormal columns
  const Eigen::VectorXd& component_variance() const { return variance_; }  // C, eigenvalues of F0 F0ᵀ / K
  /// Share of the total posture variance explained by each kept component (sums to ≤ 1).
  Eigen::VectorXd VarianceExplained() const;
  double total_variance() const { return total_variance_; }  // ‖F0‖² / K, mm²
  const Eigen::MatrixXd& posture_coefficients() const { return posture_coeffs_; }  // C × K (α, eq. 8)

  const std::vector<MarkerBinding>& markers() const { return markers_; }
  std::vector<int> FaceMarkerIndices() const;   // into markers()
  std::vector<int> HeadMarkerIndices() const;
  const Eigen::MatrixXd& estimator() const { return estimator_; }        // C × 3Mf (A, eq. 12)
  const Eigen::VectorXd& face_marker_mean() const { return marker_mean_; }  // 3Mf (μp)
  EstimatorKind estimator_kind() const { return estimator_kind_; }
  double ridge_relative() const { return ridge_relative_; }   // λ / largest eigenvalue (kRidge)
  double pinv_tolerance() const { return pinv_tolerance_; }   // singular-value cut-off (kPseudoInverse)
  /// Face markers of each component shape: 3Mf × C, so face markers of μ + U α are μp + B α.
  const Eigen::MatrixXd& marker_basis() const { return marker_basis_; }

  const render::MeshTopology& topology() const { return topology_; }
  const DerivedVertices& derived() const { return derived_; }
  const std::string& units_note() const { return units_note_; }

  /// All markers (face and head, in markers() order) of a shape: 3N → 3M.
  Eigen::VectorXd MarkersOfShape(const Eigen::VectorXd& shape) const;
  /// Face markers only, in FaceMarkerIndices() order: 3N → 3Mf.
  Eigen::VectorXd FaceMarkersOfShape(const Eigen::VectorXd& shape) const;
  /// α = A (p − μp) (eqs. 11–12). face_markers: 3Mf. A marker with a non-finite coordinate
  /// counts as missing (see the overload below).
  Eigen::VectorXd CoefficientsFromFaceMarkers(const Eigen::VectorXd& face_markers) const;
  /// The same with some markers missing (present[i] false for face marker i, Mf entries):
  /// the estimator is re-derived from the present markers only, so a gap never pulls the
  /// face towards zero. Missing coordinates are not read (they may be NaN).
  Eigen::VectorXd CoefficientsFromFaceMarkers(const Eigen::VectorXd& face_markers,
                                              const std::vector<bool>& present) const;
  /// The estimator for this gap pattern, C × 3Mf with zero columns for missing markers:
  /// least squares on the present rows of marker_basis() (regularised like the model's
  /// estimator). All present → estimator(). Callers running a long track can cache it per mask.
  Eigen::MatrixXd EstimatorForPresentMarkers(const std::vector<bool>& present) const;
  /// f = μ + U α (eq. 14). coeffs: C → 3N.
  Eigen::VectorXd ShapeFromCoefficients(const Eigen::VectorXd& coeffs) const;
  /// f = μ + U A (p − μp) (eq. 15).
  Eigen::VectorXd ShapeFromFaceMarkers(const Eigen::VectorXd& face_markers) const;
  /// Render positions, 3 × (N + D): the model's vertices then the derived ones, with the blink
  /// and gaze of `extras` applied (blink_shape scaled by extras.blink, eyes turned), and the
  /// rigid groups moved rigidly (see RigidDerivedGroup; ApplyRigidGroups in face_model.cpp).
  Eigen::Matrix3Xf RenderPositions(const Eigen::VectorXd& shape, const RenderExtras& extras = {}) const;
  /// 3N displacement that closes the lids (empty when the face has none: blinks are then off).
  const Eigen::VectorXd& blink_shape() const { return blink_shape_; }

 private:
  FaceModel() = default;
  /// What RenderPositions needs of each rigid group that does not change per frame (mean-shape
  /// positions), so a frame costs a few µs per group. Called by Build and Load.
  void PrepareRigidGroups();
  void ApplyRigidGroups(const Eigen::Map<const Eigen::Matrix3Xd>& model, const RenderExtras& extras,
                        Eigen::Matrix3Xd& derived) const;
  struct RigidCache {
    Eigen::Matrix3Xd anchors_mean;  // kFollowAnchors: 3 × A, the anchors in the mean shape
    Eigen::Matrix3Xd rows_mean;     // kFollowAnchors: 3 × count, the group's rows in the mean shape
    Eigen::Vector3d centroid_mean = Eigen::Vector3d::Zero();  // kEye: the rows' centroid in the mean shape
  };
  std::vector<RigidCache> rigid_cache_;  // parallel to derived_.rigid

  std::string name_, units_note_;
  std::vector<std::string> posture_names_;
  Eigen::VectorXd mean_, variance_, marker_mean_, blink_shape_;
  double total_variance_ = 0.0;
  Eigen::MatrixXd components_, posture_coeffs_, estimator_;
  Eigen::MatrixXd marker_basis_;  // 3Mf × C: face markers of each component (for gap handling)
  EstimatorKind estimator_kind_ = EstimatorKind::kRidge;
  double ridge_relative_ = 0.0;
  double pinv_tolerance_ = 0.0;
  std::vector<MarkerBinding> markers_;
  render::MeshTopology topology_;
  DerivedVertices derived_;

  friend class FaceModelFile;
};

/// What `viaface face info MODEL` prints: name, sizes, components with variance, % explained
/// and cumulative %, the estimator, and the marker table. Lines end in '\n'.
std::string DescribeFaceModel(const FaceModel& model);

}  // namespace viaface::face
