#include "viaface/face/posture_set_import.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "viaface/base/error.h"
#include "viaface/base/json_reading.h"

namespace viaface::face {

std::vector<MarkerBinding> ReadMarkerFile(const std::filesystem::path& path, int vertex_count) {
  const nlohmann::json root = base::ReadJsonFile(path);
  if (!root.is_object() || !root.contains("markers") || !root["markers"].is_array())
    throw InputError(path.string(), "", "expected an object with a \"markers\" array");
  std::vector<MarkerBinding> markers;
  int index = 0;
  for (const auto& item : root["markers"]) {
    const std::string place = "marker " + std::to_string(index++);
    try {
      MarkerBinding marker;
      marker.name = item.at("name").get<std::string>();
      const std::string where = place + " '" + marker.name + "'";
      marker.role = corpus::MarkerRoleFromString(item.value("role", std::string("face")));
      if (item.contains("vertex")) {
        const int v = item["vertex"].get<int>();
        marker.vertices = {v, v, v};
        marker.weights = {1.0, 0.0, 0.0};
      } else if (item.contains("triangle")) {
        const auto triangle = item["triangle"].get<std::vector<int>>();
        const auto weights = item.at("weights").get<std::vector<double>>();
        if (triangle.size() != 3 || weights.size() != 3)
          throw InputError(path.string(), where, "\"triangle\" and \"weights\" need 3 entries each");
        for (int k = 0; k < 3; ++k) {
          marker.vertices[k] = triangle[k];
          marker.weights[k] = weights[k];
        }
        if (std::abs(weights[0] + weights[1] + weights[2] - 1.0) > 1e-6)
          throw InputError(path.string(), where, "barycentric weights must sum to 1");
      } else {
        throw InputError(path.string(), where, "needs \"vertex\" or \"triangle\" + \"weights\"");
      }
      for (int v : marker.vertices)
        if (v < 0 || v >= vertex_count)
          throw InputError(path.string(), where,
                           "vertex " + std::to_string(v) + " out of range (mesh has " + std::to_string(vertex_count) + ")");
      for (const auto& other : markers)
        if (other.name == marker.name) throw InputError(path.string(), where, "duplicate marker name");
      markers.push_back(std::move(marker));
    } catch (const nlohmann::json::exception& e) {
      throw InputError(path.string(), place, e.what());
    }
  }
  if (markers.empty()) throw InputError(path.string(), "", "no markers");
  return markers;
}

render::Material StandardMaterial(const std::string& name) {
  // Linear-RGB appearance per role; chosen to read well under the renderer's single key light.
  render::Material m;
  m.name = name;
  if (name == "lips") {
    m.base_color = {0.62f, 0.30f, 0.28f}, m.specular = 0.15f, m.shininess = 30.0f, m.wrap = 0.35f;
  } else if (name == "teeth") {
    m.base_color = {0.85f, 0.83f, 0.76f}, m.specular = 0.35f, m.shininess = 60.0f, m.wrap = 0.1f;
  } else if (name == "gums") {
    m.base_color = {0.62f, 0.22f, 0.24f}, m.specular = 0.2f, m.shininess = 40.0f, m.wrap = 0.3f;
  } else if (name == "tongue") {
    m.base_color = {0.66f, 0.26f, 0.26f}, m.specular = 0.25f, m.shininess = 40.0f, m.wrap = 0.3f;
  } else if (name == "mouth") {
    m.base_color = {0.18f, 0.05f, 0.05f}, m.specular = 0.05f, m.shininess = 10.0f, m.wrap = 0.2f;
    m.double_sided = true;
  } else if (name == "eye_white") {
    m.base_color = {0.85f, 0.84f, 0.80f}, m.specular = 0.5f, m.shininess = 80.0f, m.wrap = 0.1f;
  } else if (name == "iris") {
    m.base_color = {0.20f, 0.13f, 0.08f}, m.specular = 0.6f, m.shininess = 90.0f, m.wrap = 0.0f;
  } else if (name == "eye") {  // an eyeball whose texture paints sclera, iris and pupil
    m.base_color = {1.0f, 1.0f, 1.0f}, m.specular = 0.6f, m.shininess = 90.0f, m.wrap = 0.1f;
  } else if (name == "pupil") {
    m.base_color = {0.01f, 0.01f, 0.01f}, m.specular = 0.8f, m.shininess = 120.0f, m.wrap = 0.0f;
  } else if (name == "eyelash") {
    m.base_color = {0.04f, 0.03f, 0.03f}, m.specular = 0.0f, m.shininess = 10.0f, m.wrap = 0.0f;
    m.double_sided = true;
  } else if (name == "hidden") {
    m.base_color = {0.0f, 0.0f, 0.0f}, m.specular = 0.0f;
  } else {  // skin and anything unknown
    m.base_color = {0.80f, 0.58f, 0.47f}, m.specular = 0.1f, m.shininess = 20.0f, m.wrap = 0.3f;
  }
  return m;
}

render::MeshTopology TopologyFromObj(const ObjMesh& mesh, const std::map<std::string, std::string>& material_of,
                                     const std::string& fallback_material) {
  render::MeshTopology topology;
  topology.vertex_count = mesh.vertex_count();
  if (mesh.uvs.cols() == mesh.vertex_count()) topology.uvs = mesh.uvs;
  std::map<std::pair<int, int>, int> part_of;  // (group, material) → part
  auto material_index = [&](const std::string& name) {
    for (std::size_t i = 0; i < topology.materials.size(); ++i)
      if (topology.materials[i].name == name) return static_cast<int>(i);
    topology.materials.push_back(StandardMaterial(name));
    return static_cast<int>(topology.materials.size()) - 1;
  };
  for (int t = 0; t < mesh.triangle_count(); ++t) {
    const int p = mesh.triangle_polygon[t];
    const int g = mesh.polygon_group[p], m = mesh.polygon_material[p];
    auto [it, inserted] = part_of.try_emplace({g, m}, static_cast<int>(topology.parts.size()));
    if (inserted) {
      const std::string group_name = g >= 0 ? mesh.groups[g] : "";
      const std::string mtl_name = m >= 0 ? mesh.materials[m] : "";
      std::string material = fallback_material;
      if (auto found = material_of.find(mtl_name); !mtl_name.empty() && found != material_of.end())
        material = found->second;
      else if (auto found_group = material_of.find(group_name); !group_name.empty() && found_group != material_of.end())
        material = found_group->second;
      render::MeshPart part;
      part.name = !group_name.empty() ? group_name : (!mtl_name.empty() ? mtl_name : "mesh");
      if (!group_name.empty() && !mtl_name.empty()) part.name = group_name + "/" + mtl_name;
      part.material = material_index(material);
      topology.parts.push_back(std::move(part));
    }
    auto& triangles = topology.parts[it->second].triangles;
    triangles.insert(triangles.end(), mesh.triangles.begin() + 3 * t, mesh.triangles.begin() + 3 * t + 3);
  }
  return topology;
}

PostureSetSpec ReadPostureSetSpec(const std::filesystem::path& folder) {
  const auto file = folder / "postures.json";
  const nlohmann::json root = base::ReadJsonFile(file);
  PostureSetSpec spec;
  try {
    spec.name = root.value("name", folder.filename().string());
    spec.units_to_mm = root.value("units_to_mm", 1.0);
    if (!(spec.units_to_mm > 0)) throw InputError(file.string(), "units_to_mm", "must be positive");
    spec.markers = folder / root.at("markers").get<std::string>();
    for (const auto& [name, obj] : root.at("postures").items()) spec.files[name] = folder / obj.get<std::string>();
    if (root.contains("materials"))
      for (const auto& [from, to] : root["materials"].items()) spec.materials[from] = to.get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file.string(), "", e.what());
  }
  for (const auto& [name, obj] : spec.files) {
    bool known = false;
    for (const auto& canonical : spec.posture_names) known |= canonical == name;
    if (!known) throw InputError(file.string(), "posture '" + name + "'", "not a canonical posture name");
  }
  return spec;
}

FaceModelSource ImportPostureSet(const PostureSetSpec& spec) {
  FaceModelSource source;
  source.name = spec.name;
  source.posture_names = spec.posture_names;
  ObjMesh first;
  std::filesystem::path first_file;
  for (std::size_t k = 0; k < spec.posture_names.size(); ++k) {
    const auto& name = spec.posture_names[k];
    auto found = spec.files.find(name);
    if (found == spec.files.end()) throw InputError(spec.name, "posture '" + name + "'", "no OBJ file given");
    ObjMesh mesh = ReadObj(found->second, {.scale_to_mm = spec.units_to_mm, .read_uvs = k == 0});
    if (k == 0) {
      source.postures.resize(3 * mesh.vertex_count(), static_cast<Eigen::Index>(spec.posture_names.size()));
      first = std::move(mesh);
      first_file = found->second;
      source.postures.col(0) = first.positions.reshaped();
      continue;
    }
    std::string why;
    if (!SameTopology(first, mesh, &why))
      throw InputError(found->second.string(), why, "topology differs from " + first_file.filename().string());
    source.postures.col(static_cast<Eigen::Index>(k)) = mesh.positions.reshaped();
  }
  source.topology = TopologyFromObj(first, spec.materials);
  source.markers = ReadMarkerFile(spec.markers, first.vertex_count());
  source.units_note = "posture set '" + spec.name + "', OBJ units × " + std::to_string(spec.units_to_mm) + " → mm";
  return source;
}

FaceModelSource ImportPostureSet(const std::filesystem::path& folder) {
  return ImportPostureSet(ReadPostureSetSpec(folder));
}

}  // namespace viaface::face
