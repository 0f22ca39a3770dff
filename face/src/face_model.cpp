// FaceModel: PCA of the key postures (paper eqs. 1–8), the marker → coefficient estimator
// (eqs. 9–12, regularised because P0 P0ᵀ is singular) and face reconstruction (eqs. 13–15).
#include "viaface/face/face_model.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <set>
#include <string>
#include <utility>

#include "viaface/base/error.h"
#include "viaface/corpus/absolute_orientation.h"

namespace viaface::face {
namespace {

constexpr double kMarkerWeightSumTolerance = 1e-6;
constexpr int kMinFaceMarkers = 3;

std::string Format(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string Format(const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list copy;
  va_copy(copy, args);
  const int size = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  std::string text(size > 0 ? size : 0, '\0');
  if (size > 0) std::vsnprintf(text.data(), text.size() + 1, format, args);
  va_end(args);
  return text;
}

std::string ModelLabel(const std::string& name) {
  return name.empty() ? std::string("face model") : "face model '" + name + "'";
}

/// Gains g_i applied to singular values s_i of the matrix being inverted, so that the
/// regularised inverse is V diag(g) Qᵀ. Ridge: s / (s² + λ), λ = ridge_relative · s_0²
/// (Tikhonov; s_0² is the largest eigenvalue of X Xᵀ). Pseudo-inverse: 1/s above the cut-off.
Eigen::VectorXd InverseGains(const Eigen::VectorXd& s, EstimatorKind kind, double ridge_relative,
                             double pinv_tolerance) {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(s.size());
  if (s.size() == 0 || !(s(0) > 0.0)) return g;
  const double lambda = ridge_relative * s(0) * s(0);
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    if (kind == EstimatorKind::kRidge) {
      g(i) = s(i) / (s(i) * s(i) + lambda);
    } else if (s(i) > pinv_tolerance * s(0)) {
      g(i) = 1.0 / s(i);
    }
  }
  return g;
}

/// Regularised least-squares inverse of X (R × K): K × R, via the thin SVD of X so that
/// X Xᵀ (R × R, possibly 54 × 54 of rank 7) is never formed or inverted.
Eigen::MatrixXd RegularisedInverse(const Eigen::MatrixXd& x, EstimatorKind kind, double ridge_relative,
                                   double pinv_tolerance) {
  if (x.size() == 0) return Eigen::MatrixXd::Zero(x.cols(), x.rows());
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(x, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd g = InverseGains(svd.singularValues(), kind, ridge_relative, pinv_tolerance);
  return svd.matrixV() * g.asDiagonal() * svd.matrixU().transpose();
}

/// Markers of a shape (3N), for the given bindings: Σ_j w_j x_{v_j} per marker → 3 · count.
Eigen::VectorXd MarkersOf(const std::vector<MarkerBinding>& markers, const std::vector<int>& which,
                          const Eigen::VectorXd& shape) {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(which.size()));
  for (std::size_t m = 0; m < which.size(); ++m) {
    const MarkerBinding& b = markers[which[m]];
    for (int j = 0; j < 3; ++j) {
      if (b.weights[j] == 0.0) continue;
      out.segment<3>(3 * m) += b.weights[j] * shape.segment<3>(3 * b.vertices[j]);
    }
  }
  return out;
}

/// Rigid groups: disjoint row ranges inside the derived rows; anchors (≥ 3) are model vertices.
void ValidateRigidGroups(const FaceModelSource& s, const std::string& model, int n, int d) {
  std::vector<std::pair<int, int>> ranges;
  for (const RigidDerivedGroup& g : s.derived.rigid) {
    const std::string place = "rigid group '" + g.name + "'";
    if (g.count < 1 || g.first < 0 || g.first > d - g.count) {
      throw InputError(model, place, Format("rows [%d, %d) are not inside the %d derived rows", g.first,
                                            g.first + g.count, d));
    }
    if (g.kind == RigidDerivedGroup::Kind::kFollowAnchors) {
      if (g.anchors.size() < 3) throw InputError(model, place, "needs at least 3 anchors");
      for (int a : g.anchors) {
        if (a < 0 || a >= n) throw InputError(model, place, Format("anchor %d is not a model vertex (%d)", a, n));
      }
    } else if (!g.pivot.allFinite()) {
      throw InputError(model, place, "pivot is not finite");
    }
    ranges.emplace_back(g.first, g.first + g.count);
  }
  std::sort(ranges.begin(), ranges.end());
  for (std::size_t i = 1; i < ranges.size(); ++i) {
    if (ranges[i].first < ranges[i - 1].second) {
      throw InputError(model, "rigid groups", Format("rows %d … %d belong to two groups", ranges[i].first,
                                                     std::min(ranges[i].second, ranges[i - 1].second) - 1));
    }
  }
}

void Validate(const FaceModelSource& s) {
  const std::string model = ModelLabel(s.name);
  const Eigen::Index k = s.postures.cols();
  if (k < 2) throw InputError(model, "postures", Format("needs at least 2 postures, got %d", int(k)));
  if (s.postures.rows() == 0 || s.postures.rows() % 3 != 0) {
    throw InputError(model, "postures",
                     Format("has %d rows; expected 3N (x, y, z per vertex)", int(s.postures.rows())));
  }
  if (static_cast<Eigen::Index>(s.posture_names.size()) != k) {
    throw InputError(model, "posture names",
                     Format("%d names for %d postures", int(s.posture_names.size()), int(k)));
  }
  const int n = static_cast<int>(s.postures.rows() / 3);
  for (Eigen::Index c = 0; c < k; ++c) {
    for (Eigen::Index r = 0; r < s.postures.rows(); ++r) {
      if (!std::isfinite(s.postures(r, c))) {
        throw InputError(model, Format("posture '%s' vertex %d", s.posture_names[c].c_str(), int(r / 3)),
                         "coordinate is not finite");
      }
    }
  }
  const int d = s.derived.count();
  if (d > 0 && s.derived.weights.cols() != n) {
    throw InputError(model, "derived vertices",
                     Format("weights have %d columns; the model has %d vertices", int(s.derived.weights.cols()), n));
  }
  for (int r = 0; r < d; ++r) {
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(s.derived.weights, r); it; ++it) {
      if (!std::isfinite(it.value())) {
        throw InputError(model, Format("derived vertex %d", r), "weight is not finite");
      }
    }
  }
  if (s.derived.offsets.size() != 0 && (s.derived.offsets.rows() != 3 || s.derived.offsets.cols() != d)) {
    throw InputError(model, "derived offsets",
                     Format("are %d × %d; expected 3 × %d or empty", int(s.derived.offsets.rows()),
                            int(s.derived.offsets.cols()), d));
  }
  if (!s.derived.offsets.allFinite()) throw InputError(model, "derived offsets", "an offset is not finite");
  ValidateRigidGroups(s, model, n, d);
  if (s.blink_shape.size() != 0 && s.blink_shape.size() != 3 * n) {
    throw InputError(model, "blink shape", Format("has %d values; expected 3N = %d or none", int(s.blink_shape.size()), 3 * n));
  }
  if (!s.blink_shape.allFinite()) throw InputError(model, "blink shape", "a value is not finite");
  const render::MeshTopology& t = s.topology;
  if (t.vertex_count != n + d) {
    throw InputError(model, "topology",
                     Format("has %d vertices; expected %d model + %d derived", t.vertex_count, n, d));
  }
  for (const render::MeshPart& part : t.parts) {
    if (part.triangles.size() % 3 != 0) {
      throw InputError(model, "part '" + part.name + "'", "triangle index count is not a multiple of 3");
    }
    for (std::uint32_t v : part.triangles) {
      if (v >= static_cast<std::uint32_t>(t.vertex_count)) {
        throw InputError(model, "part '" + part.name + "'",
                         Format("vertex index %u is out of range (%d vertices)", v, t.vertex_count));
      }
    }
    if (part.material < 0 || part.material >= static_cast<int>(t.materials.size())) {
      throw InputError(model, "part '" + part.name + "'",
                       Format("material %d does not exist (%d materials)", part.material, int(t.materials.size())));
    }
  }
  for (const render::Material& m : t.materials) {
    if (m.texture < -1 || m.texture >= static_cast<int>(t.textures.size())) {
      throw InputError(model, "material '" + m.name + "'", Format("texture %d does not exist", m.texture));
    }
  }
  if (t.uvs.cols() != 0 && t.uvs.cols() != t.vertex_count) {
    throw InputError(model, "uvs", Format("%d uvs for %d vertices", int(t.uvs.cols()), t.vertex_count));
  }
  for (std::size_t i = 0; i < t.textures.size(); ++i) {
    const render::Image& im = t.textures[i];
    if (im.width < 0 || im.height < 0 || im.rgb.size() != std::size_t(im.width) * im.height * 3) {
      throw InputError(model, Format("texture %d", int(i)), "pixel count does not match width × height × 3");
    }
    if (im.has_alpha() && im.alpha.size() != std::size_t(im.width) * im.height) {
      throw InputError(model, Format("texture %d", int(i)), "alpha plane size does not match width × height");
    }
  }
  if (t.occlusion.size() != 0) {
    if (t.occlusion.size() != t.vertex_count) {
      throw InputError(model, "occlusion", Format("%d values for %d vertices", int(t.occlusion.size()), t.vertex_count));
    }
    for (Eigen::Index v = 0; v < t.occlusion.size(); ++v) {
      if (!(t.occlusion(v) >= 0.0f && t.occlusion(v) <= 1.0f)) {
        throw InputError(model, Format("occlusion of vertex %d", int(v)), "is not in [0, 1]");
      }
    }
  }
  std::set<std::string> names;
  int face = 0;
  for (const MarkerBinding& b : s.markers) {
    const std::string place = "marker '" + b.name + "'";
    if (b.name.empty()) throw InputError(model, "markers", "a marker has no name");
    if (!names.insert(b.name).second) throw InputError(model, place, "name is used twice");
    double sum = 0.0;
    for (int j = 0; j < 3; ++j) {
      if (b.vertices[j] < 0 || b.vertices[j] >= n) {
        throw InputError(model, place,
                         Format("vertex %d is out of range (the model has %d vertices)", b.vertices[j], n));
      }
      if (!std::isfinite(b.weights[j])) throw InputError(model, place, "weight is not finite");
      sum += b.weights[j];
    }
    if (std::abs(sum - 1.0) > kMarkerWeightSumTolerance) {
      throw InputError(model, place, Format("barycentric weights sum to %.9g, not 1", sum));
    }
    if (b.role == corpus::MarkerRole::kFace) ++face;
  }
  if (face < kMinFaceMarkers) {
    throw InputError(model, "markers", Format("has %d face markers; the estimator needs at least %d", face,
                                              kMinFaceMarkers));
  }
}

}  // namespace

std::string_view ToString(EstimatorKind kind) {
  return kind == EstimatorKind::kRidge ? "ridge" : "pseudo_inverse";
}

FaceModel FaceModel::Build(FaceModelSource source, const FaceModelBuildOptions& options) {
  Validate(source);
  const std::string model_label = ModelLabel(source.name);
  const Eigen::Index k = source.postures.cols();

  FaceModel m;
  // Eqs. 1–3: F (3N × K), mean face μ = row means, deformations F0 = F − μ.
  m.mean_ = source.postures.rowwise().mean();
  const Eigen::MatrixXd f0 = source.postures.colwise() - m.mean_;

  // Eqs. 4–5 via the thin SVD of F0 = U Σ Vᵀ: the eigenvectors of F0 F0ᵀ are U and its
  // eigenvalues Σ², without forming the 3N × 3N covariance (N can be 27,000).
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(f0, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  if (!(sigma(0) > 0.0)) throw InputError(model_label, "postures", "all postures are identical");
  int nonzero = 0;
  while (nonzero < sigma.size() && nonzero < k - 1 && sigma(nonzero) > options.component_tolerance * sigma(0)) {
    ++nonzero;
  }
  const int c = options.components < 0 ? nonzero : options.components;
  if (c < 1 || c > nonzero) {
    throw InputError(model_label, "components",
                     Format("asked for %d; the %d postures give %d non-zero components", options.components,
                            int(k), nonzero));
  }
  m.components_ = svd.matrixU().leftCols(c);
  // SVD signs are arbitrary; make the largest-magnitude entry of each component positive so that
  // the same postures always give the same model (and the same coefficient signs).
  for (int j = 0; j < c; ++j) {
    Eigen::Index at = 0;
    m.components_.col(j).cwiseAbs().maxCoeff(&at);
    if (m.components_(at, j) < 0.0) m.components_.col(j) *= -1.0;
  }
  // Variance of each component over the K postures: eigenvalue of F0 F0ᵀ / K (paper: the
  // eigenvalues sum to the total variance).
  m.variance_ = sigma.head(c).array().square() / double(k);
  m.total_variance_ = f0.squaredNorm() / double(k);
  // Eqs. 7–8: α = U_Cᵀ F0 (C × K).
  m.posture_coeffs_ = m.components_.transpose() * f0;

  m.name_ = std::move(source.name);
  m.units_note_ = std::move(source.units_note);
  m.posture_names_ = std::move(source.posture_names);
  m.markers_ = std::move(source.markers);
  m.topology_ = std::move(source.topology);
  m.derived_ = std::move(source.derived);
  // No derived vertices is still a 0 × N matrix, so a saved and loaded model compares equal.
  if (m.derived_.count() == 0) m.derived_.weights.resize(0, m.vertex_count());
  m.derived_.weights.makeCompressed();
  m.blink_shape_ = std::move(source.blink_shape);
  m.estimator_kind_ = options.estimator;
  m.ridge_relative_ = options.ridge_relative;
  m.pinv_tolerance_ = options.pinv_tolerance;

  // Eqs. 9–10: P = face markers of each posture (3Mf × K), P0 = P − μp. Markers are linear in
  // the shape (barycentric weights sum to 1), so μp is also the face markers of μ.
  const std::vector<int> face = m.FaceMarkerIndices();
  const Eigen::Index rows = 3 * static_cast<Eigen::Index>(face.size());
  Eigen::MatrixXd p(rows, k);
  for (Eigen::Index i = 0; i < k; ++i) p.col(i) = MarkersOf(m.markers_, face, source.postures.col(i));
  m.marker_mean_ = p.rowwise().mean();
  const Eigen::MatrixXd p0 = p.colwise() - m.marker_mean_;
  if (!(p0.norm() > 0.0)) {
    throw InputError(model_label, "markers", "no face marker moves across the postures; nothing to estimate from");
  }
  m.marker_basis_.resize(rows, c);
  for (int j = 0; j < c; ++j) m.marker_basis_.col(j) = MarkersOf(m.markers_, face, m.components_.col(j));

  // Eqs. 11–12: A = α P0ᵀ (P0 P0ᵀ)⁻¹ does not exist (rank ≤ K − 1 < 3Mf). The regularised form
  // α P0ᵀ (P0 P0ᵀ + λI)⁻¹ = α (P0ᵀ P0 + λI)⁻¹ P0ᵀ = α W diag(s / (s² + λ)) Qᵀ from the thin
  // SVD P0 = Q S Wᵀ; λ → 0 (or the pseudo-inverse) gives α P0⁺.
  m.estimator_ = m.posture_coeffs_ *
                 RegularisedInverse(p0, m.estimator_kind_, m.ridge_relative_, m.pinv_tolerance_);
  m.PrepareRigidGroups();
  return m;
}

Eigen::VectorXd FaceModel::VarianceExplained() const { return variance_ / total_variance_; }

std::vector<int> FaceModel::FaceMarkerIndices() const {
  std::vector<int> out;
  for (std::size_t i = 0; i < markers_.size(); ++i) {
    if (markers_[i].role == corpus::MarkerRole::kFace) out.push_back(static_cast<int>(i));
  }
  return out;
}

std::vector<int> FaceModel::HeadMarkerIndices() const {
  std::vector<int> out;
  for (std::size_t i = 0; i < markers_.size(); ++i) {
    if (markers_[i].role == corpus::MarkerRole::kHead) out.push_back(static_cast<int>(i));
  }
  return out;
}

Eigen::VectorXd FaceModel::MarkersOfShape(const Eigen::VectorXd& shape) const {
  assert(shape.size() == mean_.size());
  std::vector<int> all(markers_.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  return MarkersOf(markers_, all, shape);
}

Eigen::VectorXd FaceModel::FaceMarkersOfShape(const Eigen::VectorXd& shape) const {
  assert(shape.size() == mean_.size());
  return MarkersOf(markers_, FaceMarkerIndices(), shape);
}

Eigen::VectorXd FaceModel::CoefficientsFromFaceMarkers(const Eigen::VectorXd& face_markers) const {
  assert(face_markers.size() == marker_mean_.size());
  if (face_markers.allFinite()) return estimator_ * (face_markers - marker_mean_);
  std::vector<bool> present(face_markers.size() / 3);
  for (std::size_t i = 0; i < present.size(); ++i) present[i] = face_markers.segment<3>(3 * i).allFinite();
  return CoefficientsFromFaceMarkers(face_markers, present);
}

Eigen::VectorXd FaceModel::CoefficientsFromFaceMarkers(const Eigen::VectorXd& face_markers,
                                                       const std::vector<bool>& present) const {
  assert(face_markers.size() == marker_mean_.size());
  assert(present.size() * 3 == static_cast<std::size_t>(face_markers.size()));
  std::vector<bool> usable(present.size());
  Eigen::VectorXd centred = Eigen::VectorXd::Zero(face_markers.size());
  for (std::size_t i = 0; i < present.size(); ++i) {
    usable[i] = present[i] && face_markers.segment<3>(3 * i).allFinite();
    // Missing coordinates stay 0 here: their estimator columns are 0, and NaN · 0 would be NaN.
    if (usable[i]) centred.segment<3>(3 * i) = face_markers.segment<3>(3 * i) - marker_mean_.segment<3>(3 * i);
  }
  return EstimatorForPresentMarkers(usable) * centred;
}

Eigen::MatrixXd FaceModel::EstimatorForPresentMarkers(const std::vector<bool>& present) const {
  assert(present.size() * 3 == static_cast<std::size_t>(marker_mean_.size()));
  if (std::all_of(present.begin(), present.end(), [](bool b) { return b; })) return estimator_;
  // With markers missing, α comes from the markers that remain: p_S − μp_S = B_S α, least
  // squares on the present rows of the marker basis. Setting the missing ones to μp instead
  // would tell the estimator "this marker is at rest" and pull the face towards the mean.
  std::vector<Eigen::Index> rows;
  for (std::size_t i = 0; i < present.size(); ++i) {
    if (!present[i]) continue;
    for (int a = 0; a < 3; ++a) rows.push_back(3 * static_cast<Eigen::Index>(i) + a);
  }
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(component_count(), marker_mean_.size());
  if (rows.empty()) return out;  // nothing seen: the mean face
  Eigen::MatrixXd b(static_cast<Eigen::Index>(rows.size()), component_count());
  for (std::size_t r = 0; r < rows.size(); ++r) b.row(r) = marker_basis_.row(rows[r]);
  const Eigen::MatrixXd inverse = RegularisedInverse(b, estimator_kind_, ridge_relative_, pinv_tolerance_);
  for (std::size_t r = 0; r < rows.size(); ++r) out.col(rows[r]) = inverse.col(r);
  return out;
}

Eigen::VectorXd FaceModel::ShapeFromCoefficients(const Eigen::VectorXd& coeffs) const {
  assert(coeffs.size() == components_.cols());
  return mean_ + components_ * coeffs;  // eq. 14
}

Eigen::VectorXd FaceModel::ShapeFromFaceMarkers(const Eigen::VectorXd& face_markers) const {
  return ShapeFromCoefficients(CoefficientsFromFaceMarkers(face_markers));  // eq. 15
}

void FaceModel::PrepareRigidGroups() {
  rigid_cache_.clear();
  const Eigen::Index n = vertex_count();
  const Eigen::Map<const Eigen::Matrix3Xd> mean(mean_.data(), 3, n);
  for (const RigidDerivedGroup& g : derived_.rigid) {
    RigidCache c;
    Eigen::Matrix3Xd rows = mean * derived_.weights.middleRows(g.first, g.count).transpose();
    if (derived_.offsets.cols() == derived_.count()) rows += derived_.offsets.middleCols(g.first, g.count);
    if (g.kind == RigidDerivedGroup::Kind::kFollowAnchors) {
      c.anchors_mean.resize(3, static_cast<Eigen::Index>(g.anchors.size()));
      for (std::size_t i = 0; i < g.anchors.size(); ++i) c.anchors_mean.col(Eigen::Index(i)) = mean.col(g.anchors[i]);
      c.rows_mean = std::move(rows);
    } else {
      c.centroid_mean = rows.rowwise().mean();
    }
    rigid_cache_.push_back(std::move(c));
  }
}

Eigen::Matrix3Xf FaceModel::RenderPositions(const Eigen::VectorXd& shape, const RenderExtras& extras) const {
  assert(shape.size() == mean_.size());
  const Eigen::Index n = vertex_count();
  const Eigen::Index d = derived_.count();
  Eigen::VectorXd blinked;
  const Eigen::VectorXd* moved = &shape;
  if (extras.blink != 0.0 && blink_shape_.size() == shape.size()) {
    blinked = shape + extras.blink * blink_shape_;
    moved = &blinked;
  }
  const Eigen::Map<const Eigen::Matrix3Xd> model(moved->data(), 3, n);
  Eigen::Matrix3Xf out(3, n + d);
  out.leftCols(n) = model.cast<float>();
  if (d > 0) {
    // derived = weights · model (D × N times N × 3), written as 3 × N times N × D.
    Eigen::Matrix3Xd derived = model * derived_.weights.transpose();
    if (derived_.offsets.cols() == d) derived += derived_.offsets;
    ApplyRigidGroups(model, extras, derived);
    out.rightCols(d) = derived.cast<float>();
  }
  return out;
}

/// kFollowAnchors: the group's mean-shape rows moved by the rigid motion (Horn's absolute
/// orientation) that best maps the anchors' mean positions onto their current ones, so a jaw
/// that rotates carries the lower teeth round with it instead of shearing them (each row's
/// weights alone would translate it with its 3 reference vertices, offsets unrotated).
/// kEye: the rows as the weights put them, turned about the pivot carried along by the group's
/// centroid: yaw about +y (positive turns the gaze, +z, towards +x), then pitch about x
/// (positive turns it up): gaze = (sin yaw cos pitch, sin pitch, cos yaw cos pitch).
void FaceModel::ApplyRigidGroups(const Eigen::Map<const Eigen::Matrix3Xd>& model, const RenderExtras& extras,
                                 Eigen::Matrix3Xd& derived) const {
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  const double yaw = extras.gaze_yaw_deg * kDegToRad, pitch = extras.gaze_pitch_deg * kDegToRad;
  const Eigen::Matrix3d gaze = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitX())).toRotationMatrix();
  for (std::size_t i = 0; i < derived_.rigid.size(); ++i) {
    const RigidDerivedGroup& g = derived_.rigid[i];
    const RigidCache& c = rigid_cache_[i];
    auto rows = derived.middleCols(g.first, g.count);
    if (g.kind == RigidDerivedGroup::Kind::kFollowAnchors) {
      Eigen::Matrix3Xd now(3, c.anchors_mean.cols());
      for (std::size_t a = 0; a < g.anchors.size(); ++a) now.col(Eigen::Index(a)) = model.col(g.anchors[a]);
      corpus::RigidTransform motion;
      try {
        motion = corpus::AbsoluteOrientation(c.anchors_mean, now);
      } catch (const InputError&) {
        // Anchors collapsed onto a line or a point: no rotation is defined; follow their centroid.
        motion.translation = now.rowwise().mean() - c.anchors_mean.rowwise().mean();
      }
      rows = (motion.rotation * c.rows_mean).colwise() + motion.translation;
    } else if (yaw != 0.0 || pitch != 0.0) {
      const Eigen::Vector3d pivot = g.pivot + (rows.rowwise().mean() - c.centroid_mean);
      rows = (gaze * (rows.colwise() - pivot)).colwise() + pivot;
    }
  }
}

std::string DescribeFaceModel(const FaceModel& model) {
  std::string text;
  text += "face model: " + (model.name().empty() ? std::string("(unnamed)") : model.name()) + "\n";
  if (!model.units_note().empty()) text += "  units: " + model.units_note() + "\n";
  const int d = model.derived().count();
  text += Format("  vertices: %d", model.vertex_count());
  if (d > 0) text += Format(" + %d derived (render only, not in the PCA)", d);
  text += "\n";
  std::size_t triangles = 0;
  std::string parts;
  for (const render::MeshPart& part : model.topology().parts) {
    triangles += part.triangles.size() / 3;
    const auto& materials = model.topology().materials;
    const std::string material = part.material >= 0 && part.material < int(materials.size())
                                     ? materials[part.material].name
                                     : std::string("?");
    parts += Format("%s%s (%s) %zu", parts.empty() ? "" : ", ", part.name.c_str(), material.c_str(),
                    part.triangles.size() / 3);
  }
  text += Format("  triangles: %zu in %zu parts", triangles, model.topology().parts.size());
  text += parts.empty() ? "\n" : ": " + parts + "\n";
  if (!model.derived().rigid.empty()) {
    std::string groups;
    for (const RigidDerivedGroup& g : model.derived().rigid) {
      const std::string how = g.kind == RigidDerivedGroup::Kind::kEye ? std::string("eye, turns for gaze")
                                                                      : Format("follows %zu anchors", g.anchors.size());
      groups += Format("%s%s (%d rows, %s)", groups.empty() ? "" : ", ", g.name.c_str(), g.count, how.c_str());
    }
    text += "  rigid groups: " + groups + "\n";
  }
  text += model.blink_shape().size() > 0 ? "  blink: yes\n" : "  blink: none\n";
  text += Format("  postures (%d):", model.posture_count());
  for (const std::string& name : model.posture_names()) text += " " + name;
  text += "\n";
  text += Format("  components: %d, total variance %.6g mm²\n", model.component_count(), model.total_variance());
  text += "     #  variance mm²  explained  cumulative\n";
  const Eigen::VectorXd share = model.VarianceExplained();
  double cumulative = 0.0;
  for (int j = 0; j < model.component_count(); ++j) {
    cumulative += share(j);
    text += Format("  %4d  %12.6g  %8.3f %%  %8.3f %%\n", j + 1, model.component_variance()(j), 100.0 * share(j),
                   100.0 * cumulative);
  }
  const std::vector<int> face = model.FaceMarkerIndices();
  const std::vector<int> head = model.HeadMarkerIndices();
  text += Format("  estimator: %s", std::string(ToString(model.estimator_kind())).c_str());
  if (model.estimator_kind() == EstimatorKind::kRidge) {
    text += Format(", λ = %.3g × largest eigenvalue of P0 P0ᵀ", model.ridge_relative());
  } else {
    text += Format(", singular values below %.3g × the largest dropped", model.pinv_tolerance());
  }
  text += Format("; %zu face markers (%zu values) → %d coefficients\n", face.size(), 3 * face.size(),
                 model.component_count());
  // Head markers must sit where no posture moves the mesh, or head-motion removal would
  // mistake speech for head motion: report how far they move across the postures.
  if (!head.empty()) {
    double worst_mm = 0.0;
    const Eigen::VectorXd rest = model.MarkersOfShape(model.mean());
    for (int k = 0; k < model.posture_count(); ++k) {
      const Eigen::VectorXd pose = model.MarkersOfShape(model.ShapeFromCoefficients(model.posture_coefficients().col(k)));
      for (int h : head) worst_mm = std::max(worst_mm, (pose.segment<3>(3 * h) - rest.segment<3>(3 * h)).norm());
    }
    text += Format("  head markers move at most %.3g mm across the postures\n", worst_mm);
  }
  text += Format("  markers (%zu: %zu face, %zu head):\n", model.markers().size(), face.size(), head.size());
  text += "    name                  role  vertex / barycentric\n";
  for (const MarkerBinding& b : model.markers()) {
    std::string where;
    if (b.weights[0] == 1.0 && b.weights[1] == 0.0 && b.weights[2] == 0.0) {
      where = Format("v %d", b.vertices[0]);
    } else {
      where = Format("(%d, %d, %d) × (%.4f, %.4f, %.4f)", b.vertices[0], b.vertices[1], b.vertices[2], b.weights[0],
                     b.weights[1], b.weights[2]);
    }
    text += Format("    %-20s  %-4s  %s\n", b.name.c_str(), std::string(corpus::ToString(b.role)).c_str(),
                   where.c_str());
  }
  return text;
}

}  // namespace viaface::face
