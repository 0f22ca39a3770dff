// The built-in generated head: deterministic, well-formed, the paper's lip mesh, postures
// that open, close, round and spread as named, and a face model whose first component is the jaw.
#include "viaface/face/builtin_head.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "viaface/face/face_model.h"

namespace viaface::face {
namespace {

const face::BuiltinHead& Head() {
  static const face::BuiltinHead head = face::MakeBuiltinHead();
  return head;
}

int Posture(const face::FaceModelSource& s, const std::string& name) {
  for (int k = 0; k < int(s.posture_names.size()); ++k)
    if (s.posture_names[k] == name) return k;
  ADD_FAILURE() << "no posture " << name;
  return 0;
}

Eigen::Vector3d Vertex(const face::FaceModelSource& s, int posture, int v) {
  return s.postures.block<3, 1>(3 * v, posture);
}

Eigen::Vector3d Marker(const face::FaceModelSource& s, int posture, const std::string& name) {
  for (const auto& m : s.markers)
    if (m.name == name) {
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (int i = 0; i < 3; ++i) p += m.weights[i] * Vertex(s, posture, m.vertices[i]);
      return p;
    }
  ADD_FAILURE() << "no marker " << name;
  return Eigen::Vector3d::Zero();
}

/// Model then derived (lip-mesh) positions, 3 × (N + D).
Eigen::Matrix3Xd RenderPositions(const face::FaceModelSource& s, int posture) {
  const int n = int(s.postures.rows() / 3);
  Eigen::Matrix3Xd out(3, n + s.derived.count());
  const Eigen::VectorXd col = s.postures.col(posture);
  const Eigen::Map<const Eigen::Matrix3Xd> model(col.data(), 3, n);
  out.leftCols(n) = model;
  out.rightCols(s.derived.count()) = (s.derived.weights * model.transpose()).transpose();
  return out;
}

TEST(BuiltinHead, BlinkClosesTheLidsOverTheEyesAndMovesNothingElse) {
  const face::FaceModelSource& s = Head().source;
  const int n = int(s.postures.rows() / 3);
  ASSERT_EQ(s.blink_shape.size(), 3 * n);
  const BuiltinHeadParams params;
  const auto& f = params.features;
  double most = 0.0, far_from_eyes = 0.0;
  for (int v = 0; v < n; ++v) {
    const Eigen::Vector3d rest = Vertex(s, Posture(s, "relaxed"), v);
    const double moved = s.blink_shape.segment<3>(3 * v).norm();
    const bool near_eye = std::abs(std::abs(rest.x()) - f.eye_spacing_mm) < 25.0 && std::abs(rest.y() - f.eye_y_mm) < 20.0;
    if (near_eye) most = std::max(most, moved);
    else far_from_eyes = std::max(far_from_eyes, moved);
  }
  EXPECT_GT(most, 2.0);              // the lid skin comes forward over the eyeball by millimetres
  EXPECT_LT(far_from_eyes, 1e-9);    // and nothing else moves: not the mouth, not a marker
  for (const auto& m : s.markers)
    for (int i = 0; i < 3; ++i) EXPECT_LT(s.blink_shape.segment<3>(3 * m.vertices[i]).norm(), 1e-9) << m.name;
}

TEST(BuiltinHead, GenerationIsDeterministic) {
  const face::BuiltinHead again = face::MakeBuiltinHead();
  const face::FaceModelSource& a = Head().source;
  const face::FaceModelSource& b = again.source;
  ASSERT_EQ(a.postures.rows(), b.postures.rows());
  EXPECT_TRUE((a.postures.array() == b.postures.array()).all());
  EXPECT_EQ((a.derived.weights - b.derived.weights).norm(), 0.0);
  ASSERT_EQ(a.topology.parts.size(), b.topology.parts.size());
  for (size_t i = 0; i < a.topology.parts.size(); ++i) EXPECT_EQ(a.topology.parts[i].triangles, b.topology.parts[i].triangles);
  ASSERT_EQ(a.markers.size(), b.markers.size());
  for (size_t i = 0; i < a.markers.size(); ++i) EXPECT_EQ(a.markers[i].vertices, b.markers[i].vertices);
}

TEST(BuiltinHead, HasTheEightCanonicalPosturesInOrder) {
  const face::FaceModelSource& s = Head().source;
  EXPECT_EQ(s.name, "builtin");
  const std::vector<std::string> expected{"a", "i", "u", "e", "o", "open", "relaxed", "clenched"};
  EXPECT_EQ(s.posture_names, expected);
  EXPECT_EQ(s.postures.cols(), 8);
  EXPECT_EQ(s.postures.rows() % 3, 0);
  EXPECT_TRUE(s.postures.allFinite());
}

TEST(BuiltinHead, TrianglesAreInRangeAndNoneIsDegenerateInAnyPosture) {
  const face::FaceModelSource& s = Head().source;
  const int n = int(s.postures.rows() / 3);
  ASSERT_EQ(s.topology.vertex_count, n + s.derived.count());
  size_t total = 0;
  for (int k = 0; k < int(s.postures.cols()); ++k) {
    const Eigen::Matrix3Xd p = RenderPositions(s, k);
    ASSERT_TRUE(p.allFinite()) << s.posture_names[k];
    for (const auto& part : s.topology.parts) {
      ASSERT_EQ(part.triangles.size() % 3, 0u);
      ASSERT_GE(part.material, 0);
      ASSERT_LT(part.material, int(s.topology.materials.size()));
      int degenerate = 0;
      for (size_t t = 0; t < part.triangles.size(); t += 3) {
        const auto a = part.triangles[t], b = part.triangles[t + 1], c = part.triangles[t + 2];
        ASSERT_LT(std::max({a, b, c}), std::uint32_t(s.topology.vertex_count));
        const double area = 0.5 * (p.col(b) - p.col(a)).cross(p.col(c) - p.col(a)).norm();
        if (!(area > 1e-6)) ++degenerate;
      }
      EXPECT_EQ(degenerate, 0) << part.name << " in posture " << s.posture_names[k];
      if (k == 0) total += part.triangles.size() / 3;
    }
  }
  // Render speed: a face, not a scan.
  EXPECT_GT(total, 5000u);
  EXPECT_LT(total, 16000u);
}

TEST(BuiltinHead, SkinIsClosedExceptForTheMouthWhoseRimIsTheOuterLipContour) {
  const face::BuiltinHead& h = Head();
  std::map<std::pair<int, int>, int> edges;
  for (const auto& part : h.source.topology.parts) {
    if (part.name != "skin") continue;
    for (size_t t = 0; t < part.triangles.size(); t += 3)
      for (int e = 0; e < 3; ++e) {
        const int a = int(part.triangles[t + e]), b = int(part.triangles[t + (e + 1) % 3]);
        ++edges[{std::min(a, b), std::max(a, b)}];
      }
  }
  ASSERT_FALSE(edges.empty());
  std::set<std::pair<int, int>> boundary;
  for (const auto& [edge, count] : edges) {
    EXPECT_LE(count, 2) << "non-manifold edge " << edge.first << "-" << edge.second;
    if (count == 1) boundary.insert(edge);
  }
  std::set<std::pair<int, int>> rim;
  const auto& outer = h.layout.outer_contour;
  for (int k = 0; k < face::kLipContourNodes; ++k) {
    const int a = outer[k], b = outer[(k + 1) % face::kLipContourNodes];
    rim.insert({std::min(a, b), std::max(a, b)});
  }
  EXPECT_EQ(boundary, rim);
}

TEST(BuiltinHead, LipMeshIs600DerivedVerticesRunningFromTheOuterToTheInnerContour) {
  const face::BuiltinHead& h = Head();
  const face::FaceModelSource& s = h.source;
  const int n = int(s.postures.rows() / 3);
  ASSERT_EQ(s.derived.count(), 600);
  ASSERT_EQ(s.derived.weights.cols(), n);
  // Each row of weights sums to one (an affine combination: the lip mesh moves with the face).
  for (int d = 0; d < s.derived.count(); ++d) EXPECT_NEAR(s.derived.weights.row(d).sum(), 1.0, 1e-12);
  for (int k = 0; k < int(s.postures.cols()); ++k) {
    const Eigen::Matrix3Xd p = RenderPositions(s, k);
    for (int c = 0; c < face::kLipContourNodes; ++c) {
      const int outer_row = n + c * face::kLipMeshRows, inner_row = outer_row + face::kLipMeshRows - 1;
      EXPECT_EQ((p.col(outer_row) - Vertex(s, k, h.layout.outer_contour[c])).norm(), 0.0);
      EXPECT_LT((p.col(inner_row) - Vertex(s, k, h.layout.inner_contour[c])).norm(), 1e-9);
    }
  }
  bool drawn = false;
  for (const auto& part : s.topology.parts)
    if (part.name == "lips") {
      drawn = true;
      EXPECT_EQ(s.topology.materials[part.material].name, "lips");
      EXPECT_EQ(part.triangles.size(), size_t(3 * 2 * face::kLipContourNodes * (face::kLipMeshRows - 1)));
      for (auto v : part.triangles) EXPECT_GE(int(v), n);
    }
  EXPECT_TRUE(drawn);
}

TEST(BuiltinHead, OpenMouthGapsWideAndClosedPosturesMeet) {
  const face::FaceModelSource& s = Head().source;
  auto gap = [&](const std::string& p) {
    return (Marker(s, Posture(s, p), "LIP_UPPER") - Marker(s, Posture(s, p), "LIP_LOWER")).norm();
  };
  EXPECT_GT(gap("open"), 20.0);
  EXPECT_GT(gap("a"), gap("i"));
  EXPECT_LT(gap("relaxed"), 2.0);
  EXPECT_LT(gap("clenched"), 2.0);
  EXPECT_GT(gap("open"), gap("a"));
}

TEST(BuiltinHead, RoundedUIsNarrowerThanSpreadI) {
  const face::FaceModelSource& s = Head().source;
  auto width = [&](const std::string& p) {
    return (Marker(s, Posture(s, p), "MOUTH_CORNER_L") - Marker(s, Posture(s, p), "MOUTH_CORNER_R")).norm();
  };
  EXPECT_LT(width("u"), width("i") - 15.0);
  EXPECT_LT(width("o"), width("relaxed"));
  EXPECT_GT(width("i"), width("relaxed"));
  // The left corner is on the subject's left (x > 0).
  EXPECT_GT(Marker(s, 0, "MOUTH_CORNER_L").x(), 0.0);
}

TEST(BuiltinHead, JawOpeningMovesTheChinDownAndClenchingRaisesIt) {
  const face::FaceModelSource& s = Head().source;
  const double relaxed = Marker(s, Posture(s, "relaxed"), "CHIN").y();
  EXPECT_LT(Marker(s, Posture(s, "open"), "CHIN").y(), relaxed - 15.0);
  EXPECT_LT(Marker(s, Posture(s, "a"), "CHIN").y(), Marker(s, Posture(s, "i"), "CHIN").y());
  EXPECT_GT(Marker(s, Posture(s, "clenched"), "CHIN").y(), relaxed);
}

TEST(BuiltinHead, HasTheCanonicalMarkersAndHeadMarkersNeverMove) {
  const face::FaceModelSource& s = Head().source;
  const int n = int(s.postures.rows() / 3);
  const std::set<std::string> face{"LIP_UPPER", "LIP_LOWER", "MENTOLABIAL", "CHIN", "LIP_UPPER_L", "LIP_UPPER_R",
                                   "LIP_LOWER_L", "LIP_LOWER_R", "MOUTH_CORNER_L", "MOUTH_CORNER_R", "CHIN_L",
                                   "CHIN_R", "JAW_L", "JAW_R", "CHEEK_L", "CHEEK_R", "NASOLABIAL_L", "NASOLABIAL_R"};
  const std::set<std::string> head{"HEAD_FOREHEAD", "HEAD_FOREHEAD_L", "HEAD_FOREHEAD_R", "HEAD_TEMPLE_L",
                                   "HEAD_TEMPLE_R"};
  std::set<std::string> seen_face, seen_head;
  for (const auto& m : s.markers) {
    for (int v : m.vertices) {
      EXPECT_GE(v, 0);
      EXPECT_LT(v, n);
    }
    double travel = 0.0;
    for (int k = 1; k < int(s.postures.cols()); ++k)
      travel = std::max(travel, (Marker(s, k, m.name) - Marker(s, 0, m.name)).norm());
    if (m.role == corpus::MarkerRole::kHead) {
      seen_head.insert(m.name);
      EXPECT_EQ(travel, 0.0) << m.name;
    } else {
      seen_face.insert(m.name);
      EXPECT_GT(travel, 1.0) << m.name << " sees no posture";
      // _L markers on the subject's left.
      if (m.name.ends_with("_L")) { EXPECT_GT(Marker(s, 0, m.name).x(), 5.0) << m.name; }
      if (m.name.ends_with("_R")) { EXPECT_LT(Marker(s, 0, m.name).x(), -5.0) << m.name; }
    }
  }
  EXPECT_EQ(seen_face, face);
  EXPECT_EQ(seen_head, head);
  // The head markers are not collinear (Horn needs three non-collinear points).
  const Eigen::Vector3d a = Marker(s, 0, "HEAD_FOREHEAD"), b = Marker(s, 0, "HEAD_TEMPLE_L"),
                        c = Marker(s, 0, "HEAD_TEMPLE_R");
  EXPECT_GT((b - a).cross(c - a).norm(), 1000.0);
}

TEST(BuiltinHead, FaceMarkersSeeEveryPostureDifference) {
  // The 54 face-marker values of the 8 postures must span the same 7 dimensions as the mesh,
  // or the marker → coefficient estimator cannot tell some postures apart.
  const face::FaceModelSource& s = Head().source;
  std::vector<std::string> names;
  for (const auto& m : s.markers)
    if (m.role == corpus::MarkerRole::kFace) names.push_back(m.name);
  Eigen::MatrixXd p(3 * names.size(), s.postures.cols());
  for (int k = 0; k < int(s.postures.cols()); ++k)
    for (size_t i = 0; i < names.size(); ++i) p.block<3, 1>(3 * i, k) = Marker(s, k, names[i]);
  const Eigen::MatrixXd p0 = p.colwise() - p.rowwise().mean();
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(p0).singularValues();
  EXPECT_GT(sv(6), 1e-3 * sv(0));
}

TEST(BuiltinHead, BuildsSevenComponentsAndTheFirstTracksTheJaw) {
  const face::BuiltinHead& h = Head();
  const face::FaceModel model = face::FaceModel::Build(h.source);
  ASSERT_EQ(model.component_count(), 7);
  const Eigen::VectorXd share = model.VarianceExplained();
  EXPECT_GT(share.head(5).sum(), 0.99);  // the paper: 5 components explain > 99 %
  const Eigen::VectorXd alpha = model.posture_coefficients().row(0).transpose();
  Eigen::VectorXd jaw(alpha.size());
  for (int k = 0; k < jaw.size(); ++k) jaw(k) = h.layout.jaw_deg[k];
  const Eigen::VectorXd a = alpha.array() - alpha.mean(), j = jaw.array() - jaw.mean();
  EXPECT_GT(std::abs(a.dot(j)) / (a.norm() * j.norm()), 0.9);
}

TEST(BuiltinHead, ParametersChangeTheHead) {
  face::BuiltinHeadParams params;
  params.articulation.postures[5].jaw_deg = 15.0;  // a smaller "open"
  const face::FaceModelSource s = face::MakeBuiltinHeadSource(params);
  const face::FaceModelSource& base = Head().source;
  EXPECT_EQ(s.postures.rows(), base.postures.rows());
  EXPECT_GT(Marker(s, 5, "CHIN").y(), Marker(base, 5, "CHIN").y() + 5.0);
  EXPECT_TRUE((s.postures.col(0).array() == base.postures.col(0).array()).all());
}

}  // namespace
}  // namespace viaface::face
