// Assembles the built-in head: the model mesh and its 8 postures, the paper's 600-node lip
// mesh as derived vertices, materials and the 23 canonical markers.
#include "viaface/face/builtin_head.h"

#include <cassert>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "builtin_head_internal.h"

namespace viaface::face {
namespace builtin_head {

PartBuild& HeadMesh::Part(const std::string& name, const std::string& material) {
  for (auto& part : parts)
    if (part.name == name) return part;
  parts.push_back({name, material, {}});
  return parts.back();
}

void HeadMesh::AddOriented(PartBuild& part, int a, int b, int c, const Eigen::Vector3d& outward) {
  const Eigen::Vector3d n = (rest[b] - rest[a]).cross(rest[c] - rest[a]);
  if (n.dot(outward) < 0.0) std::swap(b, c);
  part.triangles.insert(part.triangles.end(), {std::uint32_t(a), std::uint32_t(b), std::uint32_t(c)});
}

}  // namespace builtin_head

namespace {

using builtin_head::HeadMesh;
using builtin_head::Region;

render::Material MakeMaterial(const std::string& name, const Eigen::Vector3f& color, float specular,
                              float shininess, float wrap, bool double_sided = false) {
  render::Material m;
  m.name = name;
  m.base_color = color;
  m.specular = specular;
  m.shininess = shininess;
  m.wrap = wrap;
  m.double_sided = double_sided;
  return m;
}

std::vector<render::Material> Materials(const BuiltinHeadMaterialParams& c) {
  return {
      MakeMaterial("skin", c.skin, c.skin_specular, c.skin_shininess, c.skin_wrap),
      MakeMaterial("lips", c.lips, c.lips_specular, c.lips_shininess, 0.35f),
      MakeMaterial("teeth", c.teeth, 0.25f, 40.0f, 0.2f),
      MakeMaterial("gums", c.gums, 0.15f, 30.0f, 0.3f),
      MakeMaterial("tongue", c.tongue, 0.2f, 30.0f, 0.3f),
      MakeMaterial("mouth", c.mouth, 0.0f, 10.0f, 0.5f, true),
      MakeMaterial("eye_white", c.eye_white, 0.5f, 60.0f, 0.2f),
      MakeMaterial("iris", c.iris, 0.6f, 80.0f, 0.1f),
      // The pupil: an iris-material part with a near-black colour (named iris for the renderer).
      MakeMaterial("iris", c.pupil, 0.6f, 80.0f, 0.0f),
      MakeMaterial("eyelash", c.eyelash, 0.05f, 10.0f, 0.2f),
      // Eyebrows: drawn with the eyelash material name, in a hair colour.
      MakeMaterial("eyelash", c.eyebrow, 0.03f, 8.0f, 0.4f),
  };
}

int MaterialIndex(const std::string& name) {
  static const char* kOrder[] = {"skin", "lips", "teeth", "gums", "tongue", "mouth", "eye_white", "iris", "pupil", "eyelash", "eyebrow"};
  for (int i = 0; i < int(std::size(kOrder)); ++i)
    if (name == kOrder[i]) return i;
  assert(false && "unknown built-in material");
  return 0;
}

/// Nearest front skin vertex to (x, y) in the rest shape.
int NearestFrontSkin(const HeadMesh& m, double x, double y) {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int v = m.layout.skin_begin; v < m.layout.skin_end; ++v) {
    const auto& q = m.rest[v];
    if (q.z() <= 0.0 || m.info[v].region != Region::kSkin) continue;
    const double d = std::hypot(q.x() - x, q.y() - y);
    if (d < best_d) { best_d = d; best = v; }
  }
  assert(best >= 0);
  return best;
}

MarkerBinding At(std::string name, corpus::MarkerRole role, int v) {
  return {std::move(name), role, {v, v, v}, {1.0, 0.0, 0.0}};
}

}  // namespace

BuiltinHead MakeBuiltinHead(const BuiltinHeadParams& params) {
  HeadMesh m;
  builtin_head::BuildSkinAndLips(params, m);
  builtin_head::BuildInnerParts(params, m);
  const int n = int(m.rest.size());
  const auto& L = m.layout;

  BuiltinHead head;
  FaceModelSource& src = head.source;
  src.name = "builtin";
  src.units_note = "viaface built-in generated head, mm (generated, not measured)";
  const auto& postures = params.articulation.postures;
  src.postures.resize(3 * n, int(postures.size()));
  for (int k = 0; k < int(postures.size()); ++k) {
    src.posture_names.push_back(postures[k].name);
    head.layout.jaw_deg.push_back(postures[k].jaw_deg);
    src.postures.col(k) = builtin_head::PosePosture(params, m, postures[k]);
  }

  // A blink: the same head with the lids' openings closed (the upper and lower lid lines meet
  // at the fissure's base line, leaving a crease), as a displacement of the rest shape. The
  // articulations move nothing near the eyes, so one displacement serves every posture.
  BuiltinHeadParams shut_params = params;
  shut_params.features.upper_lid_mm = 0.0;
  shut_params.features.lower_lid_mm = 0.0;
  HeadMesh shut;
  builtin_head::BuildSkinAndLips(shut_params, shut);
  builtin_head::BuildInnerParts(shut_params, shut);
  if (int(shut.rest.size()) == n) {
    src.blink_shape.resize(3 * n);
    for (int v = 0; v < n; ++v) src.blink_shape.segment<3>(3 * v) = shut.rest[v] - m.rest[v];
  }

  // The paper's lip mesh: across each contour triplet (outer, mid, inner) a natural cubic
  // spline sampled at 15 rows; row 0 is exactly the outer contour, row 14 the inner one.
  const int d_count = kLipContourNodes * kLipMeshRows;
  std::vector<Eigen::Triplet<double>> w;
  for (int k = 0; k < kLipContourNodes; ++k)
    for (int j = 0; j < kLipMeshRows; ++j) {
      const auto s = builtin_head::LipSplineWeights(double(j) / (kLipMeshRows - 1));
      const int row = k * kLipMeshRows + j;
      const int nodes[3] = {L.outer_contour[k], L.mid_contour[k], L.inner_contour[k]};
      for (int i = 0; i < 3; ++i)
        if (s[i] != 0.0) w.emplace_back(row, nodes[i], s[i]);
    }
  src.derived.weights.resize(d_count, n);
  src.derived.weights.setFromTriplets(w.begin(), w.end());

  // Topology over model then derived vertices.
  render::MeshTopology& topo = src.topology;
  topo.vertex_count = n + d_count;
  topo.materials = Materials(params.materials);
  for (const auto& part : m.parts) topo.parts.push_back({part.name, MaterialIndex(part.material), part.triangles});
  {
    render::MeshPart lips{"lips", MaterialIndex("lips"), {}};
    auto id = [&](int k, int j) { return std::uint32_t(n + (k % kLipContourNodes) * kLipMeshRows + j); };
    for (int k = 0; k < kLipContourNodes; ++k)
      for (int j = 0; j + 1 < kLipMeshRows; ++j) {
        // Outward (towards +z on the lips) for k running right-to-left on the upper lip.
        lips.triangles.insert(lips.triangles.end(), {id(k, j), id(k + 1, j), id(k, j + 1)});
        lips.triangles.insert(lips.triangles.end(), {id(k + 1, j), id(k + 1, j + 1), id(k, j + 1)});
      }
    topo.parts.push_back(std::move(lips));
  }

  // Markers: 18 on the face (lips and their corners on the contours, the rest on the skin) and
  // 5 head markers on the forehead and temples, where no posture moves the skin.
  using corpus::MarkerRole;
  const auto& f = params.features;
  const double hw = params.lips.mouth_half_width_mm;
  const int half = kLipContourNodes / 2, quarter = kLipContourNodes / 4;
  auto skin = [&](double x, double y) { return NearestFrontSkin(m, x, y); };
  src.markers = {
      At("LIP_UPPER", MarkerRole::kFace, L.inner_contour[quarter]),
      At("LIP_LOWER", MarkerRole::kFace, L.inner_contour[half + quarter]),
      At("MENTOLABIAL", MarkerRole::kFace, skin(0.0, f.mentolabial_y_mm)),
      At("CHIN", MarkerRole::kFace, skin(0.0, f.chin_y_mm)),
      At("LIP_UPPER_L", MarkerRole::kFace, L.mid_contour[quarter / 2]),
      At("LIP_UPPER_R", MarkerRole::kFace, L.mid_contour[half - quarter / 2]),
      At("LIP_LOWER_L", MarkerRole::kFace, L.mid_contour[kLipContourNodes - quarter / 2]),
      At("LIP_LOWER_R", MarkerRole::kFace, L.mid_contour[half + quarter / 2]),
      At("MOUTH_CORNER_L", MarkerRole::kFace, L.outer_contour[0]),
      At("MOUTH_CORNER_R", MarkerRole::kFace, L.outer_contour[half]),
      At("CHIN_L", MarkerRole::kFace, skin(20.0, f.chin_y_mm + 2.0)),
      At("CHIN_R", MarkerRole::kFace, skin(-20.0, f.chin_y_mm + 2.0)),
      At("JAW_L", MarkerRole::kFace, skin(hw + 24.0, f.stomion_y_mm - 20.0)),
      At("JAW_R", MarkerRole::kFace, skin(-hw - 24.0, f.stomion_y_mm - 20.0)),
      At("CHEEK_L", MarkerRole::kFace, skin(44.0, f.subnasale_y_mm + 4.0)),
      At("CHEEK_R", MarkerRole::kFace, skin(-44.0, f.subnasale_y_mm + 4.0)),
      At("NASOLABIAL_L", MarkerRole::kFace, skin(f.ala_half_spacing_mm + 9.0, f.subnasale_y_mm - 6.0)),
      At("NASOLABIAL_R", MarkerRole::kFace, skin(-f.ala_half_spacing_mm - 9.0, f.subnasale_y_mm - 6.0)),
      At("HEAD_FOREHEAD", MarkerRole::kHead, skin(0.0, 75.0)),
      At("HEAD_FOREHEAD_L", MarkerRole::kHead, skin(35.0, 68.0)),
      At("HEAD_FOREHEAD_R", MarkerRole::kHead, skin(-35.0, 68.0)),
      At("HEAD_TEMPLE_L", MarkerRole::kHead, skin(64.0, 32.0)),
      At("HEAD_TEMPLE_R", MarkerRole::kHead, skin(-64.0, 32.0)),
  };
  head.layout = L;
  head.layout.jaw_deg.clear();
  for (const auto& p : postures) head.layout.jaw_deg.push_back(p.jaw_deg);
  return head;
}

FaceModelSource MakeBuiltinHeadSource(const BuiltinHeadParams& params) {
  return MakeBuiltinHead(params).source;
}

}  // namespace viaface::face
