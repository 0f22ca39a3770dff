#include "viaface/face/blendshape_rig.h"

#include <algorithm>
#include <cassert>
#include <charconv>
#include <chrono>
#include <cmath>
#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <limits>
#include <set>

#include "viaface/base/error.h"
#include "viaface/base/file_reading.h"
#include "viaface/base/json_reading.h"
#include "viaface/face/posture_set_import.h"

namespace viaface::face {

namespace {

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r'; }

/// Whether polygon p's centroid, in the x-y plane, lies inside the closed outline through the
/// given vertices (even-odd rule).
bool InsideOutline(const ObjMesh& mesh, const std::vector<int>& outline, int p) {
  double cx = 0.0, cy = 0.0;
  const int corners = mesh.polygon_offsets[p + 1] - mesh.polygon_offsets[p];
  for (int i = mesh.polygon_offsets[p]; i < mesh.polygon_offsets[p + 1]; ++i) {
    cx += mesh.positions(0, mesh.polygon_vertices[i]);
    cy += mesh.positions(1, mesh.polygon_vertices[i]);
  }
  cx /= corners;
  cy /= corners;
  bool inside = false;
  for (std::size_t i = 0, j = outline.size() - 1; i < outline.size(); j = i++) {
    const double xi = mesh.positions(0, outline[i]), yi = mesh.positions(1, outline[i]);
    const double xj = mesh.positions(0, outline[j]), yj = mesh.positions(1, outline[j]);
    if ((yi > cy) != (yj > cy) && cx < (xj - xi) * (cy - yi) / (yj - yi) + xi) inside = !inside;
  }
  return inside;
}

/// The procedural eye texture, size × size, sRGB: the disc of radius 1 (texture units) about the
/// centre is iris_mm; pupil, iris with radial fibres darkening at its rim (the limbal ring),
/// then sclera out to the edge.
render::Image EyeTextureImage(const EyeTextureSpec& spec, int size) {
  render::Image image;
  image.width = image.height = size;
  image.rgb.resize(std::size_t(3) * size * size);
  const Eigen::Vector3f sclera(0.93f, 0.91f, 0.88f);
  const float pupil = static_cast<float>(spec.pupil_mm / spec.iris_mm);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      // Texture units: the iris's rim at radius 1, the image spans ±kEyeTextureSpan.
      const float u = ((x + 0.5f) / size * 2.0f - 1.0f) * 1.5f, v = ((y + 0.5f) / size * 2.0f - 1.0f) * 1.5f;
      const float r = std::sqrt(u * u + v * v), angle = std::atan2(v, u);
      auto smooth = [](float e0, float e1, float t) {
        t = std::clamp((t - e0) / (e1 - e0), 0.0f, 1.0f);
        return t * t * (3.0f - 2.0f * t);
      };
      // Fibres: a few incommensurate angular frequencies, brighter towards the pupil.
      const float fibres = 0.82f + 0.1f * std::sin(37.0f * angle) + 0.06f * std::sin(71.0f * angle + 1.3f) +
                           0.05f * std::sin(113.0f * angle + 2.1f);
      const float radial = 1.15f - 0.45f * smooth(pupil, 1.0f, r);  // lighter collarette, darker rim
      Eigen::Vector3f iris = spec.iris_colour * (fibres * radial);
      iris = iris.cwiseMin(1.0f);
      Eigen::Vector3f colour = iris;
      colour = colour * smooth(pupil - 0.04f, pupil + 0.04f, r) + Eigen::Vector3f::Constant(0.02f) * (1.0f - smooth(pupil - 0.04f, pupil + 0.04f, r));
      const float limbus = smooth(0.9f, 1.0f, r) * (1.0f - smooth(1.0f, 1.08f, r));
      colour *= 1.0f - 0.5f * limbus;
      const float out = smooth(0.98f, 1.06f, r);
      colour = colour * (1.0f - out) + sclera * out;
      for (int c = 0; c < 3; ++c) image.rgb[3 * (std::size_t(y) * size + x) + c] = static_cast<std::uint8_t>(std::lround(255.0f * colour(c)));
    }
  }
  return image;
}

/// Bakes MouthOcclusionSpec into topology.occlusion (see blendshape_rig.h).
void AddMouthOcclusion(const PostureRecipe& recipe, const ObjMesh& base, const std::vector<int>& new_index,
                       render::MeshTopology& topology) {
  const MouthOcclusionSpec& spec = recipe.mouth_occlusion;  // the rig's positions are in mm already
  double lip_z = 0.0;
  for (int v : spec.lip_line) {
    if (v < 0 || v >= base.vertex_count())
      throw InputError(recipe.file.string(), "mouth_occlusion", "lip_line vertex " + std::to_string(v) + " out of range");
    lip_z += base.positions(2, v);
  }
  lip_z /= double(spec.lip_line.size());
  std::vector<int> base_of(topology.vertex_count, -1);
  for (int v = 0; v < base.vertex_count(); ++v)
    if (new_index[v] >= 0) base_of[new_index[v]] = v;
  if (topology.occlusion.size() != topology.vertex_count) topology.occlusion = Eigen::VectorXf::Ones(topology.vertex_count);
  bool any = false;
  for (const render::MeshPart& part : topology.parts) {
    const std::string& material = topology.materials[part.material].name;
    if (std::find(spec.materials.begin(), spec.materials.end(), material) == spec.materials.end()) continue;
    any = true;
    for (std::uint32_t vertex : part.triangles)
      topology.occlusion(vertex) = OcclusionBehindLips(lip_z, base.positions(2, base_of[vertex]), spec.floor, spec.depth_mm);
  }
  if (!any) throw InputError(recipe.file.string(), "mouth_occlusion", "no part has any of the listed materials");
}

/// Gives the eye_texture's material its procedural texture and the balls' vertices their UVs:
/// each vertex on the front half of its ball, projected along the ball's axis onto the plane
/// of the pole, at (offset / iris_mm) / 3 + 0.5 (the texture spans ±1.5 iris radii); the back
/// half at the texture's corner (sclera).
void AddEyeTexture(const PostureRecipe& recipe, const ObjMesh& base, const std::vector<int>& part_of,
                   const std::vector<int>& new_index, render::MeshTopology& topology) {
  const EyeTextureSpec& spec = recipe.eye_texture;
  int material = -1;
  for (std::size_t i = 0; i < topology.materials.size(); ++i)
    if (topology.materials[i].name == spec.material) material = static_cast<int>(i);
  if (material < 0)
    throw InputError(recipe.file.string(), "eye_texture", "no part has the material '" + spec.material + "'");
  if (topology.uvs.cols() != topology.vertex_count) topology.uvs.setZero(2, topology.vertex_count);
  for (const EyeTextureSpec::Eye& eye : spec.eyes) {
    if (eye.pole < 0 || eye.pole >= base.vertex_count() || eye.last_polygon >= base.polygon_count())
      throw InputError(recipe.file.string(), "eye_texture", "pole or polygons out of range");
    std::vector<int> vertices;
    for (int p = eye.first_polygon; p <= eye.last_polygon; ++p) {
      if (part_of[p] < 0) continue;
      for (int i = base.polygon_offsets[p]; i < base.polygon_offsets[p + 1]; ++i) vertices.push_back(base.polygon_vertices[i]);
    }
    std::sort(vertices.begin(), vertices.end());
    vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
    if (vertices.size() < 4) throw InputError(recipe.file.string(), "eye_texture", "an eye has fewer than 4 kept vertices");
    // Least-squares sphere |p|² = 2 c·p + k.
    Eigen::MatrixXd a(vertices.size(), 4);
    Eigen::VectorXd b(vertices.size());
    for (std::size_t i = 0; i < vertices.size(); ++i) {
      const Eigen::Vector3d p = base.positions.col(vertices[i]);
      a.row(Eigen::Index(i)) << 2.0 * p.transpose(), 1.0;
      b(Eigen::Index(i)) = p.squaredNorm();
    }
    const Eigen::Vector3d centre = a.colPivHouseholderQr().solve(b).head<3>();
    const Eigen::Vector3d pole = base.positions.col(eye.pole);
    const Eigen::Vector3d axis = (pole - centre).normalized();
    const Eigen::Vector3d across = Eigen::Vector3d::UnitY().cross(axis).normalized();  // ≈ +x
    const Eigen::Vector3d up = axis.cross(across);
    for (int v : vertices) {
      const Eigen::Vector3d d = base.positions.col(v) - pole;
      Eigen::Vector2f uv(0.01f, 0.01f);
      if ((base.positions.col(v) - centre).dot(axis) > 0.0) {
        uv = Eigen::Vector2f(float(d.dot(across) / spec.iris_mm / 3.0 + 0.5), float(d.dot(up) / spec.iris_mm / 3.0 + 0.5));
      }
      topology.uvs.col(new_index[v]) = uv;
    }
  }
  topology.textures.push_back(EyeTextureImage(spec, 256));
  render::Material& m = topology.materials[material];
  m.texture = static_cast<int>(topology.textures.size()) - 1;
  m.base_color = Eigen::Vector3f::Ones();
}

float LinearToSrgb(float c) {
  c = std::clamp(c, 0.0f, 1.0f);
  return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

/// Signed distance (mm) from a point to a closed outline in the plane: positive inside.
double SignedDistanceToOutline(const std::vector<Eigen::Vector2d>& outline, const Eigen::Vector2d& p) {
  double nearest = std::numeric_limits<double>::infinity();
  bool inside = false;
  for (std::size_t i = 0, j = outline.size() - 1; i < outline.size(); j = i++) {
    const Eigen::Vector2d& a = outline[j];
    const Eigen::Vector2d& b = outline[i];
    const Eigen::Vector2d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    nearest = std::min(nearest, (a + t * ab - p).norm());
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside ? nearest : -nearest;
}

/// The lip texture (see LipTextureSpec): the outline's box with a margin, 4 texels per mm; the
/// material's vertices get (x, y) projected into it, and everything outside it samples its white
/// border (the renderer clamps texture coordinates to the edge).
void AddLipTexture(const PostureRecipe& recipe, const ObjMesh& base, const std::vector<int>& new_index,
                   render::MeshTopology& topology) {
  const LipTextureSpec& spec = recipe.lip_texture;
  int material = -1;
  for (std::size_t i = 0; i < topology.materials.size(); ++i)
    if (topology.materials[i].name == spec.material) material = static_cast<int>(i);
  if (material < 0) throw InputError(recipe.file.string(), "lip_texture", "no part has the material '" + spec.material + "'");
  std::vector<Eigen::Vector2d> points;
  for (int v : spec.outline) {
    if (v < 0 || v >= base.vertex_count())
      throw InputError(recipe.file.string(), "lip_texture", "outline vertex " + std::to_string(v) + " out of range");
    points.emplace_back(base.positions(0, v), base.positions(1, v));
  }
  // The landmarks joined by a closed Catmull–Rom spline (through every point), 8 steps a span,
  // so that a 12-point contour reads as a curve, not a polygon.
  std::vector<Eigen::Vector2d> outline;
  Eigen::AlignedBox2d box;
  const std::size_t k = points.size();
  for (std::size_t i = 0; i < k; ++i) {
    const Eigen::Vector2d &p0 = points[(i + k - 1) % k], &p1 = points[i], &p2 = points[(i + 1) % k], &p3 = points[(i + 2) % k];
    for (int step = 0; step < 8; ++step) {
      const double t = step / 8.0, t2 = t * t, t3 = t2 * t;
      outline.push_back(0.5 * (2.0 * p1 + (p2 - p0) * t + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2 +
                               (3.0 * p1 - p0 - 3.0 * p2 + p3) * t3));
      box.extend(outline.back());
    }
  }
  const double margin = 4.0 * spec.softness_mm + 2.0;
  box.min().array() -= margin;
  box.max().array() += margin;
  constexpr double kTexelsPerMm = 4.0;
  render::Image image;
  image.width = static_cast<int>(std::ceil(box.sizes().x() * kTexelsPerMm));
  image.height = static_cast<int>(std::ceil(box.sizes().y() * kTexelsPerMm));
  image.rgb.resize(std::size_t(3) * image.width * image.height);
  const Eigen::Vector3f skin = topology.materials[material].base_color;
  const Eigen::Vector3f ratio = spec.colour.cwiseQuotient(skin).cwiseMin(1.0f);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      // Row 0 is the top of the image, which the renderer samples at v = 1.
      const Eigen::Vector2d p(box.min().x() + (x + 0.5) / kTexelsPerMm, box.max().y() - (y + 0.5) / kTexelsPerMm);
      const double d = SignedDistanceToOutline(outline, p);
      const double t = std::clamp(0.5 + 0.5 * d / spec.softness_mm, 0.0, 1.0);
      const float w = static_cast<float>(t * t * (3.0 - 2.0 * t));
      const bool border = x == 0 || y == 0 || x == image.width - 1 || y == image.height - 1;
      for (int c = 0; c < 3; ++c) {
        const float linear = border ? 1.0f : 1.0f + w * (ratio(c) - 1.0f);
        image.rgb[3 * (std::size_t(y) * image.width + x) + c] = static_cast<std::uint8_t>(std::lround(255.0f * LinearToSrgb(linear)));
      }
    }
  }
  if (topology.uvs.cols() != topology.vertex_count) topology.uvs.setZero(2, topology.vertex_count);
  std::vector<char> textured(topology.vertex_count, 0);
  for (const render::MeshPart& part : topology.parts)
    if (part.material == material)
      for (std::uint32_t vertex : part.triangles) textured[vertex] = 1;
  for (int v = 0; v < base.vertex_count(); ++v) {
    if (new_index[v] < 0 || !textured[new_index[v]]) continue;
    topology.uvs.col(new_index[v]) << float((base.positions(0, v) - box.min().x()) / box.sizes().x()),
        float((base.positions(1, v) - box.min().y()) / box.sizes().y());
  }
  topology.textures.push_back(std::move(image));
  topology.materials[material].texture = static_cast<int>(topology.textures.size()) - 1;
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

BlendShape ReadTargetFile(const std::filesystem::path& path, int vertex_count, double units_to_mm) {
  const std::string text = base::ReadWholeFile(path);
  BlendShape shape;
  shape.name = path.stem().string();
  std::vector<double> deltas;
  std::vector<std::pair<int, int>> order;  // (vertex, row) to sort by vertex
  long line_number = 0;
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    ++line_number;
    const char* p = text.data() + begin;
    const char* last = text.data() + end;
    begin = end + 1;
    while (p < last && IsSpace(*p)) ++p;
    if (p == last || *p == '#') continue;
    auto fail = [&](const std::string& cause) -> void {
      throw InputError(path.string(), "line " + std::to_string(line_number), cause);
    };
    int vertex = -1;
    auto [q, ec] = std::from_chars(p, last, vertex);
    if (ec != std::errc() || (q < last && !IsSpace(*q))) fail("expected a vertex index");
    if (vertex < 0 || vertex >= vertex_count)
      fail("vertex " + std::to_string(vertex) + " out of range (base mesh has " + std::to_string(vertex_count) + ")");
    p = q;
    for (int k = 0; k < 3; ++k) {
      while (p < last && IsSpace(*p)) ++p;
      if (p < last && *p == '+') ++p;
      double value = 0.0;
      auto [r, ec2] = std::from_chars(p, last, value);
      if (ec2 != std::errc() || (r < last && !IsSpace(*r))) fail("expected 3 numbers after the vertex index");
      deltas.push_back(value * units_to_mm);
      p = r;
    }
    while (p < last && IsSpace(*p)) ++p;
    if (p != last) fail("extra text after dx dy dz");
    order.emplace_back(vertex, static_cast<int>(order.size()));
  }
  std::sort(order.begin(), order.end());
  for (std::size_t i = 1; i < order.size(); ++i)
    if (order[i].first == order[i - 1].first)
      throw InputError(path.string(), "vertex " + std::to_string(order[i].first), "listed twice");
  shape.deltas_mm.resize(3, static_cast<Eigen::Index>(order.size()));
  for (std::size_t i = 0; i < order.size(); ++i) {
    shape.vertices.push_back(order[i].first);
    for (int k = 0; k < 3; ++k) shape.deltas_mm(k, static_cast<Eigen::Index>(i)) = deltas[3 * order[i].second + k];
  }
  return shape;
}

BlendShape BlendShapeFromMeshes(const std::string& name, const ObjMesh& neutral, const ObjMesh& shape,
                                const std::filesystem::path& shape_file, double tolerance_mm) {
  std::string why;
  if (!SameTopology(neutral, shape, &why))
    throw InputError(shape_file.string(), why, "topology differs from the neutral mesh");
  const Eigen::Matrix3Xd delta = shape.positions - neutral.positions;
  BlendShape result;
  result.name = name;
  for (int v = 0; v < delta.cols(); ++v)
    if (delta.col(v).norm() > tolerance_mm) result.vertices.push_back(v);
  result.deltas_mm.resize(3, static_cast<Eigen::Index>(result.vertices.size()));
  for (std::size_t i = 0; i < result.vertices.size(); ++i)
    result.deltas_mm.col(static_cast<Eigen::Index>(i)) = delta.col(result.vertices[i]);
  return result;
}

const BlendShape* BlendshapeRig::Find(const std::string& name) const {
  for (const auto& shape : shapes)
    if (shape.name == name) return &shape;
  return nullptr;
}

Eigen::Matrix3Xd BlendshapeRig::Apply(const std::map<std::string, double>& weights) const {
  Eigen::Matrix3Xd positions = base.positions;
  for (const auto& [name, weight] : weights) {
    const BlendShape* shape = Find(name);
    assert(shape != nullptr);
    for (std::size_t i = 0; i < shape->vertices.size(); ++i)
      positions.col(shape->vertices[i]) += weight * shape->deltas_mm.col(static_cast<Eigen::Index>(i));
  }
  return positions;
}

PostureRecipe ReadPostureRecipe(const std::filesystem::path& path) {
  const nlohmann::json root = base::ReadJsonFile(path);
  PostureRecipe recipe;
  recipe.file = path;
  std::string place = "";
  try {
    recipe.name = root.value("name", path.parent_path().filename().string());
    place = "rig";
    const auto& rig = root.at("rig");
    recipe.rig_base = rig.at("base").get<std::string>();
    if (rig.at("shapes").is_string()) {
      recipe.shape_dirs.push_back(rig["shapes"].get<std::string>());
    } else {
      for (const auto& dir : rig["shapes"]) recipe.shape_dirs.push_back(dir.get<std::string>());
    }
    recipe.shape_format = rig.value("format", std::string("obj"));
    if (recipe.shape_format != "obj" && recipe.shape_format != "target")
      throw InputError(path.string(), "rig.format", "must be \"obj\" or \"target\"");
    place = "units_to_mm";
    recipe.units_to_mm = root.at("units_to_mm").get<double>();
    if (!(recipe.units_to_mm > 0)) throw InputError(path.string(), place, "must be positive");
    recipe.shape_tolerance_mm = root.value("shape_tolerance_mm", 0.0);
    recipe.markers = path.parent_path() / root.at("markers").get<std::string>();
    recipe.units_note = root.value("units_note", std::string());
    place = "postures";
    const auto& postures = root.at("postures");
    for (const auto& [name, value] : postures.items())
      if (name[0] != '_' && std::find(kCanonicalPostureNames.begin(), kCanonicalPostureNames.end(), name) ==
                                kCanonicalPostureNames.end())
        throw InputError(path.string(), "postures." + name, "not a canonical posture name");
    for (const auto& name : kCanonicalPostureNames) {
      place = "postures." + name;
      if (!postures.contains(name)) throw InputError(path.string(), place, "missing");
      std::map<std::string, double> weights;
      for (const auto& [shape, weight] : postures[name].items()) {
        if (shape[0] == '_') continue;
        const double w = weight.get<double>();
        if (!std::isfinite(w)) throw InputError(path.string(), place + "." + shape, "weight is not finite");
        weights[shape] = w;
      }
      recipe.posture_names.push_back(name);
      recipe.posture_weights.push_back(std::move(weights));
    }
    place = "blink";
    if (root.contains("blink")) {
      for (const auto& [shape, weight] : root["blink"].items()) {
        if (shape[0] == '_') continue;
        const double w = weight.get<double>();
        if (!std::isfinite(w)) throw InputError(path.string(), place + "." + shape, "weight is not finite");
        recipe.blink_weights[shape] = w;
      }
    }
    place = "eye_texture";
    if (root.contains("eye_texture")) {
      const auto& eye = root["eye_texture"];
      EyeTextureSpec& spec = recipe.eye_texture;
      spec.material = eye.value("material", spec.material);
      spec.iris_mm = eye.value("iris_mm", spec.iris_mm);
      spec.pupil_mm = eye.value("pupil_mm", spec.pupil_mm);
      if (eye.contains("iris_colour")) {
        const auto c = eye["iris_colour"].get<std::vector<float>>();
        if (c.size() != 3) throw InputError(path.string(), place, "\"iris_colour\" needs 3 numbers");
        spec.iris_colour = {c[0], c[1], c[2]};
      }
      if (!(spec.pupil_mm > 0.0 && spec.iris_mm > spec.pupil_mm))
        throw InputError(path.string(), place, "needs 0 < pupil_mm < iris_mm");
      for (const auto& item : eye.at("eyes")) {
        EyeTextureSpec::Eye e;
        e.pole = item.at("pole").get<int>();
        const auto range = item.at("polygons").get<std::vector<int>>();
        if (range.size() != 2 || range[0] > range[1])
          throw InputError(path.string(), place, "\"polygons\" must be [first, last]");
        e.first_polygon = range[0];
        e.last_polygon = range[1];
        spec.eyes.push_back(e);
      }
    }
    place = "lip_texture";
    if (root.contains("lip_texture")) {
      const auto& lip = root["lip_texture"];
      LipTextureSpec& spec = recipe.lip_texture;
      spec.material = lip.at("material").get<std::string>();
      spec.outline = lip.at("outline").get<std::vector<int>>();
      if (spec.outline.size() < 3) throw InputError(path.string(), place, "\"outline\" needs at least 3 vertices");
      if (lip.contains("colour")) {
        const auto c = lip["colour"].get<std::vector<float>>();
        if (c.size() != 3) throw InputError(path.string(), place, "\"colour\" needs 3 numbers");
        spec.colour = {c[0], c[1], c[2]};
      }
      spec.softness_mm = lip.value("softness_mm", spec.softness_mm);
      if (!(spec.softness_mm > 0.0)) throw InputError(path.string(), place, "softness_mm must be positive");
    }
    place = "mouth_occlusion";
    if (root.contains("mouth_occlusion")) {
      const auto& mouth = root["mouth_occlusion"];
      MouthOcclusionSpec& spec = recipe.mouth_occlusion;
      spec.materials = mouth.at("materials").get<std::vector<std::string>>();
      spec.lip_line = mouth.at("lip_line").get<std::vector<int>>();
      spec.floor = mouth.value("floor", spec.floor);
      spec.depth_mm = mouth.value("depth_mm", spec.depth_mm);
      if (spec.materials.empty() || spec.lip_line.empty())
        throw InputError(path.string(), place, "\"materials\" and \"lip_line\" must not be empty");
      if (!(spec.floor >= 0.0 && spec.floor <= 1.0) || !(spec.depth_mm > 0.0))
        throw InputError(path.string(), place, "floor must lie in [0, 1] and depth_mm be positive");
    }
    if (root.contains("parts")) {
      int index = 0;
      for (const auto& item : root["parts"]) {
        place = "parts[" + std::to_string(index++) + "]";
        RecipePart part;
        part.name = item.at("name").get<std::string>();
        part.material = item.value("material", std::string("skin"));
        if (item.contains("groups")) part.groups = item["groups"].get<std::vector<std::string>>();
        if (item.contains("obj_materials")) part.obj_materials = item["obj_materials"].get<std::vector<std::string>>();
        if (item.contains("polygons")) {
          const auto range = item["polygons"].get<std::vector<int>>();
          if (range.size() != 2 || range[0] > range[1])
            throw InputError(path.string(), place, "\"polygons\" must be [first, last]");
          part.first_polygon = range[0];
          part.last_polygon = range[1];
        }
        if (item.contains("min_y_mm")) part.min_y_mm = item["min_y_mm"].get<double>();
        if (item.contains("min_z_mm")) part.min_z_mm = item["min_z_mm"].get<double>();
        if (item.contains("near_vertex")) {
          const auto near = item["near_vertex"].get<std::vector<double>>();
          if (near.size() != 2 || near[0] < 0 || near[0] != std::floor(near[0]) || !(near[1] > 0))
            throw InputError(path.string(), place, "\"near_vertex\" must be [vertex, distance in mm > 0]");
          part.near_vertex = static_cast<int>(near[0]);
          part.near_mm = near[1];
        }
        if (item.contains("inside_outline")) {
          part.inside_outline = item["inside_outline"].get<std::vector<int>>();
          if (part.inside_outline.size() < 3) throw InputError(path.string(), place, "\"inside_outline\" needs at least 3 vertices");
        }
        recipe.parts.push_back(std::move(part));
      }
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string(), place, e.what());
  }
  return recipe;
}

BlendshapeRig LoadRecipeRig(const PostureRecipe& recipe, const std::filesystem::path& assets_dir) {
  BlendshapeRig rig;
  rig.base = ReadObj(assets_dir / recipe.rig_base, {.scale_to_mm = recipe.units_to_mm});
  std::set<std::string> needed;
  for (const auto& weights : recipe.posture_weights)
    for (const auto& [name, weight] : weights) needed.insert(name);
  for (const auto& [name, weight] : recipe.blink_weights) needed.insert(name);
  for (const auto& name : needed) {
    if (recipe.shape_format == "obj") {
      const auto file = assets_dir / recipe.shape_dirs.at(0) / (name + ".obj");
      if (!std::filesystem::exists(file))
        throw InputError(recipe.file.string(), "shape '" + name + "'", "no such shape: " + file.string());
      const ObjMesh mesh = ReadObj(file, {.scale_to_mm = recipe.units_to_mm, .read_uvs = false});
      rig.shapes.push_back(BlendShapeFromMeshes(name, rig.base, mesh, file, recipe.shape_tolerance_mm));
    } else {
      bool found = false;
      for (const auto& dir : recipe.shape_dirs) {
        const auto file = assets_dir / dir / (name + ".target");
        if (!std::filesystem::exists(file)) continue;
        rig.shapes.push_back(ReadTargetFile(file, rig.base.vertex_count(), recipe.units_to_mm));
        rig.shapes.back().name = name;
        found = true;
        break;
      }
      if (!found) throw InputError(recipe.file.string(), "shape '" + name + "'", "no " + name + ".target in the rig's shape folders");
    }
  }
  return rig;
}

FaceModelSource BuildRigFace(const PostureRecipe& recipe, const std::filesystem::path& assets_dir,
                             RigFaceSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  const BlendshapeRig rig = LoadRecipeRig(recipe, assets_dir);
  const double load_s = SecondsSince(start);
  FaceModelSource source = BuildRigFace(recipe, rig, summary);
  if (summary) summary->load_s = load_s;
  return source;
}

FaceModelSource BuildRigFace(const PostureRecipe& recipe, const BlendshapeRig& rig, RigFaceSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  RigFaceSummary local;
  local.shapes_loaded = static_cast<int>(rig.shapes.size());
  local.rig_vertices = rig.base.vertex_count();
  local.uv_conflicts = rig.base.uv_conflicts;
  const ObjMesh& base = rig.base;
  const int n = base.vertex_count();

  for (const RecipePart& part : recipe.parts) {
    if (part.near_vertex >= n)
      throw InputError(recipe.file.string(), "part '" + part.name + "'",
                       "near_vertex " + std::to_string(part.near_vertex) + " out of range (base mesh has " +
                           std::to_string(n) + ")");
    for (int v : part.inside_outline)
      if (v < 0 || v >= n)
        throw InputError(recipe.file.string(), "part '" + part.name + "'",
                         "outline vertex " + std::to_string(v) + " out of range (base mesh has " + std::to_string(n) + ")");
  }
  // Which part each polygon joins (-1: dropped).
  auto index_of = [](const std::vector<std::string>& names, int index) { return index >= 0 ? names[index] : std::string(); };
  std::vector<int> part_of(base.polygon_count(), recipe.parts.empty() ? 0 : -1);
  for (int p = 0; p < base.polygon_count() && !recipe.parts.empty(); ++p) {
    const std::string group = index_of(base.groups, base.polygon_group[p]);
    const std::string material = index_of(base.materials, base.polygon_material[p]);
    for (std::size_t r = 0; r < recipe.parts.size(); ++r) {
      const RecipePart& part = recipe.parts[r];
      if (p < part.first_polygon || p > part.last_polygon) continue;
      if (!part.groups.empty() && std::find(part.groups.begin(), part.groups.end(), group) == part.groups.end()) continue;
      if (!part.obj_materials.empty() &&
          std::find(part.obj_materials.begin(), part.obj_materials.end(), material) == part.obj_materials.end())
        continue;
      bool above = true;
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      for (int i = base.polygon_offsets[p]; i < base.polygon_offsets[p + 1]; ++i) {
        above &= base.positions(1, base.polygon_vertices[i]) >= part.min_y_mm;
        centroid += base.positions.col(base.polygon_vertices[i]);
      }
      centroid /= base.polygon_offsets[p + 1] - base.polygon_offsets[p];
      if (!above || centroid.z() < part.min_z_mm) continue;
      if (part.near_vertex >= 0 && (centroid - base.positions.col(part.near_vertex)).norm() > part.near_mm) continue;
      if (!part.inside_outline.empty() && !InsideOutline(base, part.inside_outline, p)) continue;
      part_of[p] = static_cast<int>(r);
      break;
    }
  }

  // Compact renumbering: kept vertices keep their relative order.
  std::vector<int> new_index(n, -1);
  for (int p = 0; p < base.polygon_count(); ++p)
    if (part_of[p] >= 0)
      for (int i = base.polygon_offsets[p]; i < base.polygon_offsets[p + 1]; ++i) new_index[base.polygon_vertices[i]] = 0;
  std::vector<int> kept;
  for (int v = 0; v < n; ++v)
    if (new_index[v] == 0) {
      new_index[v] = static_cast<int>(kept.size());
      kept.push_back(v);
    }
  const int m = static_cast<int>(kept.size());
  if (m == 0) throw InputError(recipe.file.string(), "parts", "no polygon of the rig matches any part");
  local.kept_vertices = m;

  FaceModelSource source;
  source.name = recipe.name;
  source.posture_names = recipe.posture_names;
  source.units_note = recipe.units_note;
  source.postures.resize(3 * m, static_cast<Eigen::Index>(recipe.posture_names.size()));
  for (std::size_t k = 0; k < recipe.posture_names.size(); ++k) {
    for (const auto& [shape, weight] : recipe.posture_weights[k])
      if (rig.Find(shape) == nullptr) throw InputError(recipe.file.string(), "postures." + recipe.posture_names[k], "unknown shape '" + shape + "'");
    const Eigen::Matrix3Xd full = rig.Apply(recipe.posture_weights[k]);
    for (int i = 0; i < m; ++i) source.postures.block<3, 1>(3 * i, static_cast<Eigen::Index>(k)) = full.col(kept[i]);
  }

  render::MeshTopology& topology = source.topology;
  topology.vertex_count = m;
  if (base.uvs.cols() == n) {
    topology.uvs.resize(2, m);
    for (int i = 0; i < m; ++i) topology.uvs.col(i) = base.uvs.col(kept[i]);
  }
  const std::size_t part_count = recipe.parts.empty() ? 1 : recipe.parts.size();
  std::vector<int> part_slot(part_count, -1);
  for (int t = 0; t < base.triangle_count(); ++t) {
    const int r = part_of[base.triangle_polygon[t]];
    if (r < 0) continue;
    if (part_slot[r] < 0) {
      const std::string material = recipe.parts.empty() ? "skin" : recipe.parts[r].material;
      int material_index = -1;
      for (std::size_t i = 0; i < topology.materials.size(); ++i)
        if (topology.materials[i].name == material) material_index = static_cast<int>(i);
      if (material_index < 0) {
        topology.materials.push_back(StandardMaterial(material));
        material_index = static_cast<int>(topology.materials.size()) - 1;
      }
      part_slot[r] = static_cast<int>(topology.parts.size());
      render::MeshPart part;
      part.name = recipe.parts.empty() ? "mesh" : recipe.parts[r].name;
      part.material = material_index;
      topology.parts.push_back(std::move(part));
    }
    auto& triangles = topology.parts[part_slot[r]].triangles;
    for (int k = 0; k < 3; ++k) triangles.push_back(static_cast<std::uint32_t>(new_index[base.triangles[3 * t + k]]));
  }

  if (!recipe.eye_texture.eyes.empty()) AddEyeTexture(recipe, base, part_of, new_index, topology);
  if (!recipe.lip_texture.material.empty()) AddLipTexture(recipe, base, new_index, topology);
  if (!recipe.mouth_occlusion.materials.empty()) AddMouthOcclusion(recipe, base, new_index, topology);

  if (!recipe.blink_weights.empty()) {
    for (const auto& [shape, weight] : recipe.blink_weights)
      if (rig.Find(shape) == nullptr) throw InputError(recipe.file.string(), "blink", "unknown shape '" + shape + "'");
    const Eigen::Matrix3Xd closed = rig.Apply(recipe.blink_weights) - base.positions;
    source.blink_shape.resize(3 * m);
    for (int i = 0; i < m; ++i) source.blink_shape.segment<3>(3 * i) = closed.col(kept[i]);
  }

  source.markers = ReadMarkerFile(recipe.markers, n);
  for (auto& marker : source.markers)
    for (int& v : marker.vertices) {
      if (new_index[v] < 0)
        throw InputError(recipe.markers.string(), "marker '" + marker.name + "'",
                         "vertex " + std::to_string(v) + " is not in any part the recipe keeps");
      v = new_index[v];
    }
  local.build_s = SecondsSince(start);
  local.base_vertex_of = std::move(kept);
  local.part_of_polygon = std::move(part_of);
  if (summary) *summary = std::move(local);
  return source;
}

}  // namespace viaface::face
