// The face-model file: a built FaceModel on disk, so loading skips the PCA and the estimator.
//
// On the binary container (base/binary_container.h), kind "FACEMODL", format 2 (format 1 is
// still read: it is format 2 without the fields marked "2:", which then stay empty):
//   byte 0   magic "VIAFACE\0FACEMODL" (16 bytes)
//   byte 16  u32 format version (2)
//   byte 20  u32 flags (0)
//   byte 24  u64 length L of the JSON header
//   byte 32  the JSON header: name, units, postures, sizes, markers, estimator, topology (parts,
//            materials, textures), and the container's data_bytes and arrays index.
//            2: "has_blink_shape", "has_derived_offsets", "rigid_groups" [{name, kind
//            ("follow_anchors" | "eye"), first, count, anchor_count, pivot}], topology
//            "has_occlusion", textures[i] "has_alpha", materials[i] "alpha_mode" ("opaque" |
//            "mask" | "blend"), "alpha_cutoff", "draw_order"
//   32 + L   the arrays, back to back: f64 mean, components, component_variance,
//            posture_coefficients, estimator, face_marker_mean, marker_basis; u32 triangles;
//            f32 uvs; u8 texture pixels; derived weights as (u32 row, u32 col, f64 value) triplets.
//            2: u8 texture<i>_alpha (height, width), f32 occlusion [V], f64 derived_offsets
//            [3, D], u32 rigid_anchors (every group's anchors, in group order), f64 blink_shape
//            [3N] — each only when there is one
//   end − 4  u32 CRC-32 of every byte before it
// Matrices are column-major with Eigen's (rows, cols) as the shape; textures are row-major
// (height, width, 3) as render::Image holds them.
#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "viaface/base/binary_container.h"
#include "viaface/base/error.h"
#include "viaface/face/face_model.h"

namespace viaface::face {
namespace {

using nlohmann::json;

constexpr base::ContainerKind kFaceModelKind{
    .tag = "FACEMODL", .what = "face-model file", .version = 2, .oldest_version = 1};
constexpr const char* kFormatName = "viaface face model";

const char* AlphaModeName(render::AlphaMode mode) {
  switch (mode) {
    case render::AlphaMode::kMask: return "mask";
    case render::AlphaMode::kBlend: return "blend";
    case render::AlphaMode::kOpaque: break;
  }
  return "opaque";
}

json MaterialToJson(const render::Material& m) {
  return {{"name", m.name},
          {"base_color", {m.base_color.x(), m.base_color.y(), m.base_color.z()}},
          {"specular", m.specular},
          {"shininess", m.shininess},
          {"wrap", m.wrap},
          {"texture", m.texture},
          {"double_sided", m.double_sided},
          {"alpha_mode", AlphaModeName(m.alpha_mode)},
          {"alpha_cutoff", m.alpha_cutoff},
          {"draw_order", m.draw_order}};
}

}  // namespace

/// Reads and writes FaceModel's private state (it is FaceModel's friend).
class FaceModelFile {
 public:
  static void Save(const FaceModel& m, const std::filesystem::path& path);
  static FaceModel Load(const std::filesystem::path& path);

 private:
  static json TopologyHeader(const render::MeshTopology& t, base::ContainerWriter& arrays);
  static void AddDerivedWeights(const DerivedVertices& derived, base::ContainerWriter& arrays);
  static void ReadMarkers(const base::HeaderFields& h, std::int64_t n, FaceModel& m);
  static void ReadEstimator(const base::HeaderFields& h, FaceModel& m);
  static void ReadMaterials(const base::HeaderFields& topo, std::uint32_t version, render::MeshTopology& t);
  static void ReadParts(base::ContainerReader& r, const base::HeaderFields& topo, render::MeshTopology& t);
  static void ReadTextures(base::ContainerReader& r, const base::HeaderFields& topo, render::MeshTopology& t);
  static void ReadDerivedWeights(base::ContainerReader& r, std::int64_t n, std::int64_t d, FaceModel& m);
  static json AddRigidGroups(const DerivedVertices& derived, base::ContainerWriter& arrays);
  static void ReadFormat2Fields(base::ContainerReader& r, const base::HeaderFields& h, std::int64_t n,
                                std::int64_t d, FaceModel& m);
};

json FaceModelFile::TopologyHeader(const render::MeshTopology& t, base::ContainerWriter& arrays) {
  std::vector<std::uint32_t> triangles;
  json parts = json::array();
  for (const render::MeshPart& part : t.parts) {
    triangles.insert(triangles.end(), part.triangles.begin(), part.triangles.end());
    parts.push_back({{"name", part.name}, {"material", part.material}, {"triangle_count", part.triangles.size() / 3}});
  }
  arrays.Add<std::uint32_t>("triangles", triangles, {3, triangles.size() / 3});
  if (t.uvs.cols() > 0) {
    arrays.Add<float>("uvs", std::span(t.uvs.data(), static_cast<std::size_t>(t.uvs.size())),
                      {2, static_cast<std::uint64_t>(t.uvs.cols())});
  }
  json textures = json::array();
  for (std::size_t i = 0; i < t.textures.size(); ++i) {
    const render::Image& im = t.textures[i];
    textures.push_back({{"width", im.width}, {"height", im.height}, {"has_alpha", im.has_alpha()}});
    arrays.Add<std::uint8_t>("texture" + std::to_string(i), im.rgb,
                             {static_cast<std::uint64_t>(im.height), static_cast<std::uint64_t>(im.width), 3},
                             base::ArrayOrder::kRowMajor);
    if (im.has_alpha()) {
      arrays.Add<std::uint8_t>("texture" + std::to_string(i) + "_alpha", im.alpha,
                               {static_cast<std::uint64_t>(im.height), static_cast<std::uint64_t>(im.width)},
                               base::ArrayOrder::kRowMajor);
    }
  }
  if (t.occlusion.size() > 0) {
    arrays.Add<float>("occlusion", std::span(t.occlusion.data(), static_cast<std::size_t>(t.occlusion.size())),
                      {static_cast<std::uint64_t>(t.occlusion.size())});
  }
  json materials = json::array();
  for (const render::Material& mat : t.materials) materials.push_back(MaterialToJson(mat));
  return {{"vertex_count", t.vertex_count},
          {"parts", parts},
          {"materials", materials},
          {"has_uvs", t.uvs.cols() > 0},
          {"has_occlusion", t.occlusion.size() > 0},
          {"textures", textures}};
}

json FaceModelFile::AddRigidGroups(const DerivedVertices& derived, base::ContainerWriter& arrays) {
  if (derived.offsets.cols() > 0) {
    arrays.Add<double>("derived_offsets", std::span(derived.offsets.data(), std::size_t(derived.offsets.size())),
                       {3, static_cast<std::uint64_t>(derived.offsets.cols())});
  }
  json groups = json::array();
  std::vector<std::uint32_t> anchors;
  for (const RigidDerivedGroup& g : derived.rigid) {
    const bool eye = g.kind == RigidDerivedGroup::Kind::kEye;
    groups.push_back({{"name", g.name},
                      {"kind", eye ? "eye" : "follow_anchors"},
                      {"first", g.first},
                      {"count", g.count},
                      {"anchor_count", g.anchors.size()},
                      {"pivot", {g.pivot.x(), g.pivot.y(), g.pivot.z()}}});
    for (int a : g.anchors) anchors.push_back(static_cast<std::uint32_t>(a));
  }
  if (!anchors.empty()) arrays.Add<std::uint32_t>("rigid_anchors", anchors, {anchors.size()});
  return groups;
}

void FaceModelFile::AddDerivedWeights(const DerivedVertices& derived, base::ContainerWriter& arrays) {
  std::vector<std::uint32_t> rows, cols;
  std::vector<double> values;
  const auto& w = derived.weights;
  for (int r = 0; r < w.outerSize(); ++r) {
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(w, r); it; ++it) {
      rows.push_back(static_cast<std::uint32_t>(it.row()));
      cols.push_back(static_cast<std::uint32_t>(it.col()));
      values.push_back(it.value());
    }
  }
  arrays.Add<std::uint32_t>("derived_rows", rows, {rows.size()});
  arrays.Add<std::uint32_t>("derived_cols", cols, {cols.size()});
  arrays.Add<double>("derived_values", values, {values.size()});
}

void FaceModelFile::Save(const FaceModel& m, const std::filesystem::path& path) {
  base::ContainerWriter arrays;
  arrays.AddVector("mean", m.mean_);
  arrays.AddMatrix("components", m.components_);
  arrays.AddVector("component_variance", m.variance_);
  arrays.AddMatrix("posture_coefficients", m.posture_coeffs_);
  arrays.AddMatrix("estimator", m.estimator_);
  arrays.AddVector("face_marker_mean", m.marker_mean_);
  arrays.AddMatrix("marker_basis", m.marker_basis_);
  json topology = TopologyHeader(m.topology_, arrays);
  AddDerivedWeights(m.derived_, arrays);
  json rigid_groups = AddRigidGroups(m.derived_, arrays);
  if (m.blink_shape_.size() > 0) arrays.AddVector("blink_shape", m.blink_shape_);

  json markers = json::array();
  for (const MarkerBinding& b : m.markers_) {
    markers.push_back({{"name", b.name},
                       {"role", std::string(corpus::ToString(b.role))},
                       {"vertices", b.vertices},
                       {"weights", b.weights}});
  }
  // nlohmann/json prints doubles in the shortest form that reads back to the same bits, so
  // the scalars here round-trip exactly like the binary arrays.
  json header = {
      {"format", kFormatName},
      {"name", m.name_},
      {"units_note", m.units_note_},
      {"posture_names", m.posture_names_},
      {"vertex_count", m.vertex_count()},
      {"component_count", m.component_count()},
      {"derived_count", m.derived_.count()},
      {"face_marker_count", m.marker_mean_.size() / 3},
      {"total_variance", m.total_variance_},
      {"markers", markers},
      {"estimator",
       {{"kind", std::string(ToString(m.estimator_kind_))},
        {"ridge_relative", m.ridge_relative_},
        {"pinv_tolerance", m.pinv_tolerance_}}},
      {"topology", std::move(topology)},
      {"has_derived_offsets", m.derived_.offsets.cols() > 0},
      {"rigid_groups", std::move(rigid_groups)},
      {"has_blink_shape", m.blink_shape_.size() > 0},
  };
  arrays.Write(path, kFaceModelKind, std::move(header));
}

void FaceModelFile::ReadMarkers(const base::HeaderFields& h, std::int64_t n, FaceModel& m) {
  for (const base::HeaderFields& marker : h.Objects("markers")) {
    MarkerBinding b;
    b.name = marker.Get<std::string>("name");
    const auto role = marker.Get<std::string>("role");
    if (role != "face" && role != "head") marker.Fail("role", "is '" + role + "'");
    b.role = role == "face" ? corpus::MarkerRole::kFace : corpus::MarkerRole::kHead;
    b.vertices = marker.Get<std::array<int, 3>>("vertices");
    b.weights = marker.Get<std::array<double, 3>>("weights");
    for (int v : b.vertices) {
      if (v < 0 || v >= n) marker.Fail("vertices", "vertex " + std::to_string(v) + " is out of range");
    }
    m.markers_.push_back(std::move(b));
  }
}

void FaceModelFile::ReadEstimator(const base::HeaderFields& h, FaceModel& m) {
  const base::HeaderFields est = h.Object("estimator");
  const auto kind = est.Get<std::string>("kind");
  if (kind == "ridge") {
    m.estimator_kind_ = EstimatorKind::kRidge;
  } else if (kind == "pseudo_inverse") {
    m.estimator_kind_ = EstimatorKind::kPseudoInverse;
  } else {
    est.Fail("kind", "is '" + kind + "'");
  }
  m.ridge_relative_ = est.Get<double>("ridge_relative");
  m.pinv_tolerance_ = est.Get<double>("pinv_tolerance");
}

void FaceModelFile::ReadMaterials(const base::HeaderFields& topo, std::uint32_t version, render::MeshTopology& t) {
  for (const base::HeaderFields& material : topo.Objects("materials")) {
    render::Material mat;
    mat.name = material.Get<std::string>("name");
    const auto color = material.Get<std::array<float, 3>>("base_color");
    mat.base_color = Eigen::Vector3f(color[0], color[1], color[2]);
    mat.specular = material.Get<float>("specular");
    mat.shininess = material.Get<float>("shininess");
    mat.wrap = material.Get<float>("wrap");
    mat.texture = material.Get<int>("texture");
    mat.double_sided = material.Get<bool>("double_sided");
    if (version >= 2) {
      const auto mode = material.Get<std::string>("alpha_mode");
      if (mode == "opaque") {
        mat.alpha_mode = render::AlphaMode::kOpaque;
      } else if (mode == "mask") {
        mat.alpha_mode = render::AlphaMode::kMask;
      } else if (mode == "blend") {
        mat.alpha_mode = render::AlphaMode::kBlend;
      } else {
        material.Fail("alpha_mode", "is '" + mode + "'");
      }
      mat.alpha_cutoff = material.Get<float>("alpha_cutoff");
      mat.draw_order = material.Get<int>("draw_order");
    }
    t.materials.push_back(std::move(mat));
  }
}

/// The parts share one triangles array [3, T], split by their triangle counts.
void FaceModelFile::ReadParts(base::ContainerReader& r, const base::HeaderFields& topo, render::MeshTopology& t) {
  const std::vector<std::uint64_t> shape = r.ArrayShape("triangles");
  if (shape.size() != 2 || shape[0] != 3) r.Fail("array 'triangles'", "is not a 3 × T list of vertex triples");
  const std::uint64_t total = shape[1];
  std::uint64_t counted = 0;
  for (const base::HeaderFields& item : topo.Objects("parts")) {
    render::MeshPart part;
    part.name = item.Get<std::string>("name");
    part.material = item.Get<int>("material");
    if (part.material < 0 || part.material >= static_cast<int>(t.materials.size())) {
      item.Fail("material", "material " + std::to_string(part.material) + " does not exist");
    }
    const auto count = item.Get<std::uint64_t>("triangle_count");
    if (count > total - counted) item.Fail("triangle_count", "runs past the " + std::to_string(total) + " triangles");
    part.triangles.resize(3 * count);
    counted += count;
    t.parts.push_back(std::move(part));
  }
  if (counted != total) r.Fail("array 'triangles'", "holds " + std::to_string(total) + " triangles, the parts " +
                                                        std::to_string(counted));
  const std::vector<std::uint32_t> triangles = r.ReadArray<std::uint32_t>("triangles", {3, std::int64_t(total)});
  std::size_t at = 0;
  for (render::MeshPart& part : t.parts) {
    for (std::uint32_t& v : part.triangles) {
      v = triangles[at++];
      if (v >= static_cast<std::uint32_t>(t.vertex_count)) {
        r.Fail("array 'triangles'", "vertex index " + std::to_string(v) + " is out of range");
      }
    }
  }
}

void FaceModelFile::ReadTextures(base::ContainerReader& r, const base::HeaderFields& topo, render::MeshTopology& t) {
  const std::vector<base::HeaderFields> textures = topo.Objects("textures");
  for (std::size_t i = 0; i < textures.size(); ++i) {
    render::Image im;
    im.width = textures[i].Get<int>("width");
    im.height = textures[i].Get<int>("height");
    if (im.width < 0 || im.height < 0) textures[i].Fail("width", "texture size is negative");
    im.rgb = r.ReadArray<std::uint8_t>("texture" + std::to_string(i), {im.height, im.width, 3},
                                       base::ArrayOrder::kRowMajor);
    if (r.version() >= 2 && textures[i].Get<bool>("has_alpha")) {
      im.alpha = r.ReadArray<std::uint8_t>("texture" + std::to_string(i) + "_alpha", {im.height, im.width},
                                           base::ArrayOrder::kRowMajor);
      if (im.alpha.empty()) textures[i].Fail("has_alpha", "is true for an empty texture");
    }
    t.textures.push_back(std::move(im));
  }
  for (const render::Material& mat : t.materials) {
    if (mat.texture < -1 || mat.texture >= static_cast<int>(t.textures.size())) {
      r.Fail("material '" + mat.name + "'", "texture " + std::to_string(mat.texture) + " does not exist");
    }
  }
}

/// Triplets in row-major order, each after the one before, as Save writes them (so a file that
/// loads saves back to the same bytes).
void FaceModelFile::ReadDerivedWeights(base::ContainerReader& r, std::int64_t n, std::int64_t d, FaceModel& m) {
  const std::vector<std::uint64_t> shape = r.ArrayShape("derived_values");
  if (shape.size() != 1) r.Fail("array 'derived_values'", "is not a list of values");
  const auto nnz = static_cast<std::int64_t>(shape[0]);
  const auto rows = r.ReadArray<std::uint32_t>("derived_rows", {nnz});
  const auto cols = r.ReadArray<std::uint32_t>("derived_cols", {nnz});
  const auto values = r.ReadArray<double>("derived_values", {nnz});
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (rows[i] >= d || cols[i] >= n) {
      r.Fail("array 'derived_rows'", "entry " + std::to_string(i) + " is outside the " + std::to_string(d) + " × " +
                                         std::to_string(n) + " weights");
    }
    if (i > 0 && (rows[i] < rows[i - 1] || (rows[i] == rows[i - 1] && cols[i] <= cols[i - 1]))) {
      r.Fail("array 'derived_rows'", "entry " + std::to_string(i) + " does not follow entry " + std::to_string(i - 1) +
                                         " in row-major order");
    }
    triplets.emplace_back(rows[i], cols[i], values[i]);
  }
  m.derived_.weights.resize(d, d > 0 ? n : 0);
  m.derived_.weights.setFromTriplets(triplets.begin(), triplets.end());
}

FaceModel FaceModelFile::Load(const std::filesystem::path& path) {
  base::ContainerReader r(path, kFaceModelKind);
  const base::HeaderFields h = r.Header();
  if (h.Get<std::string>("format") != kFormatName) h.Fail("format", std::string("is not '") + kFormatName + "'");
  FaceModel m;
  m.name_ = h.Get<std::string>("name");
  m.units_note_ = h.Get<std::string>("units_note");
  m.posture_names_ = h.Get<std::vector<std::string>>("posture_names");
  const auto n = h.Get<std::int64_t>("vertex_count");
  const auto c = h.Get<std::int64_t>("component_count");
  const auto d = h.Get<std::int64_t>("derived_count");
  const auto mf = h.Get<std::int64_t>("face_marker_count");
  const auto k = static_cast<std::int64_t>(m.posture_names_.size());
  if (n < 1) h.Fail("vertex_count", "must be positive");
  if (c < 1 || c >= std::max<std::int64_t>(k, 1)) h.Fail("component_count", "must be 1 … K − 1");
  if (d < 0) h.Fail("derived_count", "must not be negative");
  m.total_variance_ = h.Get<double>("total_variance");
  if (!(m.total_variance_ > 0.0)) h.Fail("total_variance", "must be positive");
  ReadMarkers(h, n, m);
  if (static_cast<std::int64_t>(m.FaceMarkerIndices().size()) != mf) {
    h.Fail("face_marker_count", "does not match the marker list");
  }
  ReadEstimator(h, m);

  m.mean_ = r.ReadVector("mean", 3 * n);
  m.components_ = r.ReadMatrix("components", 3 * n, c);
  m.variance_ = r.ReadVector("component_variance", c);
  m.posture_coeffs_ = r.ReadMatrix("posture_coefficients", c, k);
  m.estimator_ = r.ReadMatrix("estimator", c, 3 * mf);
  m.marker_mean_ = r.ReadVector("face_marker_mean", 3 * mf);
  m.marker_basis_ = r.ReadMatrix("marker_basis", 3 * mf, c);

  render::MeshTopology& t = m.topology_;
  const base::HeaderFields topo = h.Object("topology");
  t.vertex_count = topo.Get<int>("vertex_count");
  if (t.vertex_count != n + d) topo.Fail("vertex_count", "is not vertex_count + derived_count");
  ReadMaterials(topo, r.version(), t);
  ReadParts(r, topo, t);
  if (topo.Get<bool>("has_uvs")) {
    const std::vector<float> uvs = r.ReadArray<float>("uvs", {2, t.vertex_count});
    t.uvs = Eigen::Map<const Eigen::Matrix2Xf>(uvs.data(), 2, t.vertex_count);
  }
  ReadTextures(r, topo, t);
  if (r.version() >= 2 && topo.Get<bool>("has_occlusion")) {
    const std::vector<float> occlusion = r.ReadArray<float>("occlusion", {t.vertex_count});
    t.occlusion = Eigen::Map<const Eigen::VectorXf>(occlusion.data(), t.vertex_count);
    for (Eigen::Index v = 0; v < t.occlusion.size(); ++v) {
      if (!(t.occlusion(v) >= 0.0f && t.occlusion(v) <= 1.0f)) {
        r.Fail("array 'occlusion'", "value " + std::to_string(v) + " is not in [0, 1]");
      }
    }
  }
  ReadDerivedWeights(r, n, d, m);
  if (r.version() >= 2) ReadFormat2Fields(r, h, n, d, m);
  r.Finish();
  m.PrepareRigidGroups();
  return m;
}

/// Derived offsets, rigid groups and the blink shape (format 2; a format-1 file has none).
void FaceModelFile::ReadFormat2Fields(base::ContainerReader& r, const base::HeaderFields& h, std::int64_t n,
                                      std::int64_t d, FaceModel& m) {
  if (h.Get<bool>("has_derived_offsets")) {
    if (d == 0) h.Fail("has_derived_offsets", "is true without derived vertices");
    const std::vector<double> offsets = r.ReadArray<double>("derived_offsets", {3, d});
    m.derived_.offsets = Eigen::Map<const Eigen::Matrix3Xd>(offsets.data(), 3, d);
  }
  std::uint64_t anchor_total = 0;
  std::vector<std::pair<std::int64_t, std::int64_t>> ranges;
  for (const base::HeaderFields& group : h.Objects("rigid_groups")) {
    RigidDerivedGroup g;
    g.name = group.Get<std::string>("name");
    const auto kind = group.Get<std::string>("kind");
    if (kind == "eye") {
      g.kind = RigidDerivedGroup::Kind::kEye;
    } else if (kind != "follow_anchors") {
      group.Fail("kind", "is '" + kind + "'");
    }
    const auto first = group.Get<std::int64_t>("first");
    const auto count = group.Get<std::int64_t>("count");
    if (count < 1 || first < 0 || first > d - count) group.Fail("first", "rows are not inside the derived rows");
    for (const auto& [a, b] : ranges) {
      if (first < b && a < first + count) group.Fail("first", "rows overlap another group's");
    }
    ranges.emplace_back(first, first + count);
    g.first = static_cast<int>(first);
    g.count = static_cast<int>(count);
    const auto anchors = group.Get<std::uint64_t>("anchor_count");
    if (g.kind == RigidDerivedGroup::Kind::kFollowAnchors ? anchors < 3 : anchors != 0) {
      group.Fail("anchor_count", "is " + std::to_string(anchors) + " for a group of kind '" + kind + "'");
    }
    g.anchors.resize(anchors);
    anchor_total += anchors;
    const auto pivot = group.Get<std::array<double, 3>>("pivot");
    g.pivot = Eigen::Vector3d(pivot[0], pivot[1], pivot[2]);
    m.derived_.rigid.push_back(std::move(g));
  }
  if (anchor_total > 0) {
    const auto anchors = r.ReadArray<std::uint32_t>("rigid_anchors", {static_cast<std::int64_t>(anchor_total)});
    std::size_t at = 0;
    for (RigidDerivedGroup& g : m.derived_.rigid) {
      for (int& a : g.anchors) {
        if (anchors[at] >= n) r.Fail("array 'rigid_anchors'", "entry " + std::to_string(at) + " is not a model vertex");
        a = static_cast<int>(anchors[at++]);
      }
    }
  }
  if (h.Get<bool>("has_blink_shape")) m.blink_shape_ = r.ReadVector("blink_shape", 3 * n);
}

FaceModel FaceModel::Load(const std::filesystem::path& path) { return FaceModelFile::Load(path); }

void FaceModel::Save(const std::filesystem::path& path) const { FaceModelFile::Save(*this, path); }

}  // namespace viaface::face
