#include "viaface/face/blendshape_rig.h"

#include <algorithm>
#include <cassert>
#include <charconv>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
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

  for (const RecipePart& part : recipe.parts)
    for (int v : part.inside_outline)
      if (v < 0 || v >= n)
        throw InputError(recipe.file.string(), "part '" + part.name + "'",
                         "outline vertex " + std::to_string(v) + " out of range (base mesh has " + std::to_string(n) + ")");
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
      double centroid_z = 0.0;
      for (int i = base.polygon_offsets[p]; i < base.polygon_offsets[p + 1]; ++i) {
        above &= base.positions(1, base.polygon_vertices[i]) >= part.min_y_mm;
        centroid_z += base.positions(2, base.polygon_vertices[i]);
      }
      centroid_z /= base.polygon_offsets[p + 1] - base.polygon_offsets[p];
      if (!above || centroid_z < part.min_z_mm) continue;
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
