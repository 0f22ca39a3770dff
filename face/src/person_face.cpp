// The face `person` (see person_face.h): the makehuman rig face, re-dressed.
//
// Vertex layout, N model vertices then D derived rows:
//   [0, N)            the makehuman face's model vertices (the PCA's), each with the UV of its
//                     first skin corner; helper vertices (eyes, teeth, tongue, lashes) are model
//                     vertices because the proxies hang on them, but no part draws them
//   seam rows         one per further (skin vertex, UV) pair at a UV seam: weight 1 on the vertex
//   proxy rows        per proxy, one per (proxy vertex, UV) pair: the .mhclo weights on the model
//                     vertices, offset S · d in mm; rows of a rigid group are contiguous
#include "viaface/face/person_face.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>
#include <numeric>
#include <optional>
#include <utility>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "viaface/base/error.h"
#include "viaface/base/file_reading.h"
#include "viaface/base/json_reading.h"
#include "viaface/face/blendshape_rig.h"
#include "viaface/face/mhclo.h"
#include "viaface/face/mhmat.h"
#include "viaface/face/obj_io.h"
#include "viaface/render/png_io.h"

namespace viaface::face {

namespace {

// Ordered, so that the recipe's order of skins and hairs (the default first) is the order shown.
using json = nlohmann::ordered_json;

// ---------------------------------------------------------------------------------------------
// The recipe's "person" section.

struct Look {
  float wrap = 0.3f, specular = 0.1f, shininess = 20.0f;
  std::optional<render::AlphaMode> alpha_mode;  // unset: from the .mhmat (see AlphaModeOf)
  float alpha_cutoff = 0.5f;
  float alpha_gain = 1.0f;                       // texture alpha × this (clamped): denser hair cards
  std::optional<Eigen::Vector3f> base_color;     // unset: the .mhmat's diffuseColor
  std::optional<int> draw_order;                 // unset: the .mhclo's z_depth
};

struct RigidSpec {
  std::string name;
  RigidDerivedGroup::Kind kind = RigidDerivedGroup::Kind::kFollowAnchors;
  int refs_first = 0, refs_last = -1;       // a row joins when every weighted ref is in here
  int anchors_first = 0, anchors_last = -1;  // kFollowAnchors: base vertices followed
};

struct ProxySpec {
  std::string name;
  std::filesystem::path mhclo;     // relative to the kit
  std::filesystem::path material;  // relative to the kit; empty: the .mhclo's `material`
  int texture_max = 1024;
  bool drop_transparent_faces = false;  // faces whose texture is transparent all over are left out
  Look look;
  std::vector<RigidSpec> rigid;
};

struct SkinSpec {
  std::filesystem::path material;  // .mhmat, relative to the kit (its diffuseTexture is the albedo)
  std::optional<Eigen::Vector3f> base_color;
};

struct OcclusionSpec {
  Eigen::Vector2f mouth_interior_uv{0.85f, 0.07f};
  std::vector<int> lip_line_vertices;  // base vertices
  double depth_mm = 10.0, floor = 0.15;
  double interior = 0.4, rim_mm = 1.5;  // the skin inside the mouth, away from the lips' inner edge
  std::vector<std::string> mouth_parts;
  std::vector<Eigen::Vector2f> eye_socket_uvs;
  double eye_socket = 0.5;
};

struct PersonSpec {
  std::filesystem::path file;
  std::filesystem::path kit;
  std::string skin_part;
  std::vector<std::pair<std::string, SkinSpec>> skins;
  std::string default_skin;
  Look skin_look;
  std::vector<ProxySpec> proxies;
  std::vector<std::pair<std::string, std::optional<ProxySpec>>> hairs;
  std::string default_hair;
  OcclusionSpec occlusion;
};

render::AlphaMode AlphaModeFromName(const std::string& name, const std::string& file, const std::string& place) {
  if (name == "opaque") return render::AlphaMode::kOpaque;
  if (name == "mask") return render::AlphaMode::kMask;
  if (name == "blend") return render::AlphaMode::kBlend;
  throw InputError(file, place, "alpha_mode is '" + name + "', not opaque, mask or blend");
}

Eigen::Vector3f Colour(const json& value) {
  const auto c = value.get<std::vector<float>>();
  if (c.size() != 3) throw std::invalid_argument("a colour needs 3 numbers");
  return {c[0], c[1], c[2]};
}

Look ReadLook(const json& item, const std::string& file, const std::string& place) {
  Look look;
  if (!item.is_object()) return look;
  look.wrap = item.value("wrap", look.wrap);
  look.specular = item.value("specular", look.specular);
  look.shininess = item.value("shininess", look.shininess);
  look.alpha_cutoff = item.value("alpha_cutoff", look.alpha_cutoff);
  look.alpha_gain = item.value("alpha_gain", look.alpha_gain);
  if (!(look.alpha_gain > 0.0f)) throw InputError(file, place, "alpha_gain must be positive");
  if (item.contains("alpha_mode")) look.alpha_mode = AlphaModeFromName(item["alpha_mode"].get<std::string>(), file, place);
  if (item.contains("base_color")) look.base_color = Colour(item["base_color"]);
  if (item.contains("draw_order")) look.draw_order = item["draw_order"].get<int>();
  return look;
}

std::pair<int, int> Range(const json& value) {
  const auto r = value.get<std::vector<int>>();
  if (r.size() != 2 || r[0] > r[1]) throw std::invalid_argument("a vertex range is [first, last]");
  return {r[0], r[1]};
}

ProxySpec ReadProxySpec(const std::string& name, const json& item, const std::string& file, const std::string& place) {
  ProxySpec p;
  p.name = name;
  p.mhclo = item.at("mhclo").get<std::string>();
  if (item.contains("material")) p.material = item["material"].get<std::string>();
  p.texture_max = item.value("texture_max", p.texture_max);
  p.drop_transparent_faces = item.value("drop_transparent_faces", p.drop_transparent_faces);
  if (p.texture_max < 1) throw InputError(file, place, "texture_max must be positive");
  p.look = ReadLook(item.value("look", json::object()), file, place + ".look");
  if (item.contains("rigid")) {
    for (const json& g : item["rigid"]) {
      RigidSpec r;
      r.name = g.at("name").get<std::string>();
      const std::string kind = g.at("kind").get<std::string>();
      if (kind == "eye") {
        r.kind = RigidDerivedGroup::Kind::kEye;
      } else if (kind != "follow_anchors") {
        throw InputError(file, place + ".rigid", "kind is '" + kind + "', not follow_anchors or eye");
      }
      std::tie(r.refs_first, r.refs_last) = Range(g.at("refs_in"));
      if (r.kind == RigidDerivedGroup::Kind::kFollowAnchors) std::tie(r.anchors_first, r.anchors_last) = Range(g.at("anchors_in"));
      p.rigid.push_back(std::move(r));
    }
  }
  return p;
}

PersonSpec ReadPersonSpec(const std::filesystem::path& path) {
  base::ReadJsonFile(path);  // its syntax errors name the line and column
  const json root = json::parse(base::ReadWholeFile(path));
  PersonSpec spec;
  spec.file = path;
  const std::string file = path.string();
  std::string place = "person";
  try {
    const json& person = root.at("person");
    spec.kit = person.at("kit").get<std::string>();
    spec.skin_part = person.at("skin_part").get<std::string>();
    place = "person.skins";
    for (const auto& [name, item] : person.at("skins").items()) {
      if (name[0] == '_') continue;
      SkinSpec skin;
      skin.material = item.at("material").get<std::string>();
      if (item.contains("base_color")) skin.base_color = Colour(item["base_color"]);
      spec.skins.emplace_back(name, std::move(skin));
    }
    spec.default_skin = person.at("default_skin").get<std::string>();
    spec.skin_look = ReadLook(person.value("skin_look", json::object()), file, "person.skin_look");
    int index = 0;
    for (const json& item : person.at("proxies")) {
      place = "person.proxies[" + std::to_string(index++) + "]";
      spec.proxies.push_back(ReadProxySpec(item.at("name").get<std::string>(), item, file, place));
    }
    place = "person.hair";
    for (const auto& [name, item] : person.at("hair").items()) {
      if (name[0] == '_') continue;
      if (item.is_null()) {
        spec.hairs.emplace_back(name, std::nullopt);
      } else {
        spec.hairs.emplace_back(name, ReadProxySpec("hair", item, file, "person.hair." + name));
      }
    }
    spec.default_hair = person.at("default_hair").get<std::string>();
    place = "person.occlusion";
    const json& occ = person.at("occlusion");
    const auto uv = occ.at("mouth_interior_uv").get<std::vector<float>>();
    if (uv.size() != 2) throw std::invalid_argument("mouth_interior_uv needs 2 numbers");
    spec.occlusion.mouth_interior_uv = {uv[0], uv[1]};
    spec.occlusion.lip_line_vertices = occ.at("lip_line_vertices").get<std::vector<int>>();
    if (spec.occlusion.lip_line_vertices.empty()) throw std::invalid_argument("lip_line_vertices is empty");
    spec.occlusion.depth_mm = occ.at("depth_mm").get<double>();
    spec.occlusion.floor = occ.at("floor").get<double>();
    spec.occlusion.interior = occ.at("interior").get<double>();
    spec.occlusion.rim_mm = occ.at("rim_mm").get<double>();
    if (!(spec.occlusion.rim_mm > 0.0) || !(spec.occlusion.interior >= 0.0 && spec.occlusion.interior <= 1.0))
      throw std::invalid_argument("rim_mm must be positive, interior in [0, 1]");
    spec.occlusion.mouth_parts = occ.at("mouth_parts").get<std::vector<std::string>>();
    for (const json& p : occ.at("eye_socket_uvs")) {
      const auto q = p.get<std::vector<float>>();
      if (q.size() != 2) throw std::invalid_argument("an eye socket UV needs 2 numbers");
      spec.occlusion.eye_socket_uvs.emplace_back(q[0], q[1]);
    }
    spec.occlusion.eye_socket = occ.at("eye_socket").get<double>();
    if (!(spec.occlusion.depth_mm > 0.0) || !(spec.occlusion.floor >= 0.0 && spec.occlusion.floor <= 1.0) ||
        !(spec.occlusion.eye_socket >= 0.0 && spec.occlusion.eye_socket <= 1.0))
      throw std::invalid_argument("depth_mm must be positive, floor and eye_socket in [0, 1]");
  } catch (const json::exception& e) {
    throw InputError(file, place, e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError(file, place, e.what());
  }
  return spec;
}

template <class T>
std::string NameList(const std::vector<std::pair<std::string, T>>& items) {
  std::string list;
  for (const auto& [name, item] : items) list += (list.empty() ? "" : ", ") + name;
  return list;
}

// ---------------------------------------------------------------------------------------------
// Textures.

/// Halves the image (2 × 2 box; an odd last row or column is dropped). With alpha, colours are
/// averaged weighted by alpha, so transparent texels do not darken the edges of a card.
render::Image HalveImage(const render::Image& in) {
  render::Image out;
  out.width = std::max(1, in.width / 2);
  out.height = std::max(1, in.height / 2);
  out.rgb.resize(std::size_t(3) * out.width * out.height);
  if (in.has_alpha()) out.alpha.resize(std::size_t(out.width) * out.height);
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      double sum[3] = {0, 0, 0}, weight = 0.0, plain[3] = {0, 0, 0}, alpha = 0.0;
      for (int dy = 0; dy < 2; ++dy) {
        for (int dx = 0; dx < 2; ++dx) {
          const int sx = std::min(2 * x + dx, in.width - 1), sy = std::min(2 * y + dy, in.height - 1);
          const std::size_t i = std::size_t(sy) * in.width + sx;
          const double a = in.has_alpha() ? in.alpha[i] : 255.0;
          for (int c = 0; c < 3; ++c) {
            sum[c] += a * in.rgb[3 * i + c];
            plain[c] += in.rgb[3 * i + c];
          }
          weight += a;
          alpha += a;
        }
      }
      const std::size_t o = std::size_t(y) * out.width + x;
      for (int c = 0; c < 3; ++c) {
        const double value = weight > 0.0 ? sum[c] / weight : plain[c] / 4.0;
        out.rgb[3 * o + c] = static_cast<std::uint8_t>(std::lround(value));
      }
      if (in.has_alpha()) out.alpha[o] = static_cast<std::uint8_t>(std::lround(alpha / 4.0));
    }
  }
  return out;
}

/// Reads a texture (InputError naming the file when missing or corrupt), scales its alpha by
/// alpha_gain, halves it until its larger side is at most max_side, and drops its alpha when
/// the material ignores it.
render::Image LoadTexture(const std::filesystem::path& path, int max_side, bool keep_alpha, float alpha_gain = 1.0f) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path.string(), "", "missing texture");
  render::Image image = render::ReadPng(path);
  if (!keep_alpha) image.alpha.clear();
  if (alpha_gain != 1.0f)
    for (std::uint8_t& a : image.alpha) a = static_cast<std::uint8_t>(std::min(255.0f, std::round(a * alpha_gain)));
  while (std::max(image.width, image.height) > max_side && std::min(image.width, image.height) > 1) {
    image = HalveImage(image);
  }
  // The renderer bleeds the visible colour into the transparent texels when it uploads a
  // texture with alpha (for every face), so nothing of the kind is done here.
  return image;
}

// ---------------------------------------------------------------------------------------------
// The topology under construction.

/// Key of a (vertex, UV) pair: a vertex copy per distinct UV value.
using UvKey = std::tuple<int, float, float>;

struct Builder {
  int n = 0;                                   // model vertices
  std::vector<Eigen::Vector2f> uvs;            // N + rows so far
  std::vector<Eigen::Triplet<double>> weights;  // derived rows × N
  std::vector<Eigen::Vector3d> offsets;        // per derived row, mm
  render::MeshTopology topology;

  int vertex_count() const { return static_cast<int>(uvs.size()); }
  int AddRow(const std::vector<std::pair<int, double>>& w, const Eigen::Vector3d& offset, const Eigen::Vector2f& uv) {
    const int row = static_cast<int>(offsets.size());
    for (const auto& [v, weight] : w)
      if (weight != 0.0) weights.emplace_back(row, v, weight);
    offsets.push_back(offset);
    uvs.push_back(uv);
    return n + row;
  }
  int AddTexture(render::Image image) {
    topology.textures.push_back(std::move(image));
    return static_cast<int>(topology.textures.size()) - 1;
  }
  int AddMaterial(render::Material material) {
    topology.materials.push_back(std::move(material));
    return static_cast<int>(topology.materials.size()) - 1;
  }
};

/// Fan triangles of a polygon whose corners are render vertices.
void AddFan(const std::vector<int>& corners, std::vector<std::uint32_t>& triangles) {
  for (std::size_t i = 1; i + 1 < corners.size(); ++i) {
    triangles.push_back(static_cast<std::uint32_t>(corners[0]));
    triangles.push_back(static_cast<std::uint32_t>(corners[i]));
    triangles.push_back(static_cast<std::uint32_t>(corners[i + 1]));
  }
}

/// MakeHuman's transparency as a render mode: alpha-to-coverage (hair, eyes) is a cut-out,
/// plain transparency (brows, lashes) is blended, otherwise opaque.
render::AlphaMode AlphaModeOf(const MhMaterial& m) {
  if (!m.transparent) return render::AlphaMode::kOpaque;
  return m.alpha_to_coverage ? render::AlphaMode::kMask : render::AlphaMode::kBlend;
}

render::Material MaterialOf(const std::string& name, const MhMaterial& mh, const Look& look, int texture,
                            int draw_order) {
  render::Material m;
  m.name = name;
  m.base_color = look.base_color ? *look.base_color : mh.diffuse_color;
  m.wrap = look.wrap;
  m.specular = look.specular;
  m.shininess = look.shininess;
  m.texture = texture;
  m.double_sided = !mh.backface_cull;
  m.alpha_mode = look.alpha_mode ? *look.alpha_mode : AlphaModeOf(mh);
  m.alpha_cutoff = look.alpha_cutoff;
  m.draw_order = look.draw_order ? *look.draw_order : draw_order;
  return m;
}

/// The least-squares sphere through points (3 × P): |p|² = 2 c·p + k, linear in (c, k). The
/// eyeball's centre even with the cornea's bulge in front (it is a small share of the vertices).
Eigen::Vector3d SphereCentre(const Eigen::Matrix3Xd& points) {
  Eigen::MatrixXd a(points.cols(), 4);
  Eigen::VectorXd b(points.cols());
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    a.row(i) << 2.0 * points.col(i).transpose(), 1.0;
    b(i) = points.col(i).squaredNorm();
  }
  const Eigen::Vector4d x = a.colPivHouseholderQr().solve(b);
  return x.head<3>();
}

struct ProxyBuild {
  int part = -1;
  std::vector<int> vertices;  // render vertices of the part
  int dropped_faces = 0;      // drop_transparent_faces
};

/// Whether a polygon's texture is (nearly) transparent all over: alpha < 8 at its corners, its
/// centre and its edges' midpoints. The eyes' cornea shell is: its faces are left out, so the iris
/// shows through it even where a renderer draws the texture opaque.
bool Transparent(const render::Image& image, const std::vector<int>& corners, const std::vector<Eigen::Vector2f>& uvs) {
  auto alpha_at = [&](const Eigen::Vector2f& uv) {
    // v = 0 is the bottom row (OBJ convention), as the renderer samples it.
    const int x = std::clamp(static_cast<int>(uv.x() * image.width), 0, image.width - 1);
    const int y = std::clamp(static_cast<int>((1.0f - uv.y()) * image.height), 0, image.height - 1);
    return image.alpha[std::size_t(y) * image.width + x];
  };
  Eigen::Vector2f centre = Eigen::Vector2f::Zero();
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const Eigen::Vector2f& a = uvs[corners[i]];
    const Eigen::Vector2f& b = uvs[corners[(i + 1) % corners.size()]];
    if (alpha_at(a) >= 8 || alpha_at(0.5f * (a + b)) >= 8) return false;
    centre += a;
  }
  return alpha_at(centre / float(corners.size())) < 8;
}

/// Fits one proxy and appends its rows (split at its UV seams, rigid groups contiguous), its
/// part, material and texture.
ProxyBuild AddProxy(const ProxySpec& spec, const std::filesystem::path& kit, const ObjMesh& base,
                    const std::vector<int>& model_of_base, double units_to_mm, Builder& b,
                    std::vector<RigidDerivedGroup>& groups, const Eigen::Matrix3Xd& mean_model) {
  const MhcloProxy proxy = ReadMhclo(kit / spec.mhclo, base.vertex_count());
  const ObjMesh mesh = ReadMhcloMesh(proxy, 1.0);
  const std::filesystem::path material_file = spec.material.empty() ? proxy.material : kit / spec.material;
  if (material_file.empty()) throw InputError(proxy.file.string(), "", "has no material line and the recipe names none");
  const MhMaterial mh = ReadMhmat(material_file);
  const Eigen::Vector3d scale = MhcloScaleOn(proxy, base.positions, units_to_mm);

  // Each proxy vertex's weights on model vertices, and its rigid group (or -1).
  const int p_count = proxy.vertex_count();
  std::vector<std::vector<std::pair<int, double>>> w(p_count);
  std::vector<int> group_of(p_count, -1);
  for (int p = 0; p < p_count; ++p) {
    bool in_group[8] = {true, true, true, true, true, true, true, true};
    for (int k = 0; k < 3; ++k) {
      const int v = proxy.refs[p][k];
      const double weight = proxy.weights[p][k];
      if (weight == 0.0 && k > 0) continue;
      const int m = model_of_base[v];
      if (m < 0) {
        throw InputError(proxy.file.string(), "vertex " + std::to_string(p),
                         "base vertex " + std::to_string(v) + " is not in the face (the recipe's parts drop it)");
      }
      if (weight != 0.0) w[p].emplace_back(m, weight);
      for (std::size_t g = 0; g < spec.rigid.size() && g < 8; ++g)
        in_group[g] &= v >= spec.rigid[g].refs_first && v <= spec.rigid[g].refs_last;
    }
    for (std::size_t g = 0; g < spec.rigid.size() && g < 8; ++g)
      if (in_group[g]) {
        group_of[p] = static_cast<int>(g);
        break;
      }
  }

  // Distinct (vertex, UV) pairs in order of first use, then stably by group (rest last).
  std::vector<UvKey> pairs;
  std::map<UvKey, int> pair_index;
  std::vector<int> corner_pair(mesh.polygon_vertices.size());
  for (std::size_t c = 0; c < mesh.polygon_vertices.size(); ++c) {
    const int p = mesh.polygon_vertices[c];
    const int t = mesh.polygon_texcoords.empty() ? -1 : mesh.polygon_texcoords[c];
    const UvKey key{p, t >= 0 ? mesh.texcoords(0, t) : 0.0f, t >= 0 ? mesh.texcoords(1, t) : 0.0f};
    auto [it, inserted] = pair_index.try_emplace(key, static_cast<int>(pairs.size()));
    if (inserted) pairs.push_back(key);
    corner_pair[c] = it->second;
  }
  std::vector<int> order(pairs.size());
  std::iota(order.begin(), order.end(), 0);
  auto rank = [&](int pair) {
    const int g = group_of[std::get<0>(pairs[pair])];
    return g < 0 ? static_cast<int>(spec.rigid.size()) : g;
  };
  std::stable_sort(order.begin(), order.end(), [&](int a, int c) { return rank(a) < rank(c); });
  std::vector<int> vertex_of_pair(pairs.size());
  std::vector<int> group_first(spec.rigid.size(), -1), group_count(spec.rigid.size(), 0);
  for (int pair : order) {
    const auto& [p, u, v] = pairs[pair];
    const Eigen::Vector3d offset = scale.cwiseProduct(proxy.offsets.col(p)) * units_to_mm;
    vertex_of_pair[pair] = b.AddRow(w[p], offset, {u, v});
    if (const int g = group_of[p]; g >= 0) {
      if (group_first[g] < 0) group_first[g] = vertex_of_pair[pair] - b.n;
      ++group_count[g];
    }
  }

  // Rigid groups: anchors, or the eyeball's centre in the mean shape.
  for (std::size_t g = 0; g < spec.rigid.size(); ++g) {
    const RigidSpec& r = spec.rigid[g];
    if (group_count[g] == 0) throw InputError(proxy.file.string(), "rigid group '" + r.name + "'", "no vertex's refs lie in its range");
    RigidDerivedGroup group;
    group.name = r.name;
    group.kind = r.kind;
    group.first = group_first[g];
    group.count = group_count[g];
    if (r.kind == RigidDerivedGroup::Kind::kFollowAnchors) {
      for (int v = r.anchors_first; v <= r.anchors_last && v < base.vertex_count(); ++v)
        if (model_of_base[v] >= 0) group.anchors.push_back(model_of_base[v]);
    } else {
      // The rows in the mean shape: their weights on the mean model vertices plus offsets.
      Eigen::Matrix3Xd points(3, group.count);
      for (int i = 0; i < group.count; ++i) points.col(i) = b.offsets[group.first + i];
      for (const auto& t : b.weights) {
        const int row = t.row() - group.first;
        if (row >= 0 && row < group.count) points.col(row) += t.value() * mean_model.col(t.col());
      }
      group.pivot = SphereCentre(points);
    }
    groups.push_back(std::move(group));
  }

  // The part, its material and texture.
  const render::AlphaMode mode = spec.look.alpha_mode ? *spec.look.alpha_mode : AlphaModeOf(mh);
  int texture = -1;
  if (!mh.diffuse_texture.empty()) {
    texture = b.AddTexture(
        LoadTexture(mh.diffuse_texture, spec.texture_max, mode != render::AlphaMode::kOpaque, spec.look.alpha_gain));
  }
  const render::Image* image = texture >= 0 ? &b.topology.textures[texture] : nullptr;
  ProxyBuild out;
  render::MeshPart part;
  part.name = spec.name;
  for (int poly = 0; poly < mesh.polygon_count(); ++poly) {
    std::vector<int> corners;
    for (int c = mesh.polygon_offsets[poly]; c < mesh.polygon_offsets[poly + 1]; ++c)
      corners.push_back(vertex_of_pair[corner_pair[c]]);
    if (spec.drop_transparent_faces && image != nullptr && image->has_alpha() && Transparent(*image, corners, b.uvs)) {
      ++out.dropped_faces;
      continue;
    }
    AddFan(corners, part.triangles);
  }
  part.material = b.AddMaterial(MaterialOf(spec.name, mh, spec.look, texture, proxy.z_depth));
  out.part = static_cast<int>(b.topology.parts.size());
  b.topology.parts.push_back(std::move(part));
  for (int pair : order) out.vertices.push_back(vertex_of_pair[pair]);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Occlusion.

/// Connected UV islands of the skin polygons (polygons sharing a `vt`): island index per polygon
/// of `polygons`.
std::vector<int> UvIslands(const ObjMesh& base, const std::vector<int>& polygons) {
  std::vector<int> parent(base.texcoords.cols());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (int poly : polygons) {
    const int first = base.polygon_texcoords[base.polygon_offsets[poly]];
    for (int c = base.polygon_offsets[poly] + 1; c < base.polygon_offsets[poly + 1]; ++c) {
      const int t = base.polygon_texcoords[c];
      if (first >= 0 && t >= 0) parent[find(t)] = find(first);
    }
  }
  std::vector<int> island(polygons.size(), -1);
  for (std::size_t i = 0; i < polygons.size(); ++i) {
    const int t = base.polygon_texcoords[base.polygon_offsets[polygons[i]]];
    if (t >= 0) island[i] = find(t);
  }
  return island;
}

/// The island whose polygon's UV centroid lies nearest `uv`.
int IslandAt(const ObjMesh& base, const std::vector<int>& polygons, const std::vector<int>& island,
             const Eigen::Vector2f& uv) {
  int best = -1;
  float best_d = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < polygons.size(); ++i) {
    Eigen::Vector2f centre = Eigen::Vector2f::Zero();
    int count = 0;
    for (int c = base.polygon_offsets[polygons[i]]; c < base.polygon_offsets[polygons[i] + 1]; ++c) {
      const int t = base.polygon_texcoords[c];
      if (t < 0) continue;
      centre += base.texcoords.col(t);
      ++count;
    }
    if (count == 0) continue;
    const float d = (centre / float(count) - uv).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = island[i];
    }
  }
  return best;
}

struct SkinBuild {
  std::vector<int> polygons;              // the base polygons of the skin part
  std::vector<std::vector<int>> corners;  // their corners as render vertices
  int seam_vertices = 0;
};

/// The skin part: each corner (v, vt) is the model vertex when it has that UV (the first one
/// met), else a seam row with weight 1 on it; the skin's .mhmat and albedo (kept at 2048²).
SkinBuild AddSkin(const PersonSpec& spec, const std::filesystem::path& kit, const SkinSpec& skin, const ObjMesh& base,
                  const std::vector<int>& part_of_polygon, int skin_part, const std::vector<int>& model_of_base,
                  Builder& b) {
  SkinBuild out;
  for (int poly = 0; poly < base.polygon_count(); ++poly)
    if (part_of_polygon[poly] == skin_part) out.polygons.push_back(poly);
  std::vector<bool> has_uv(b.n, false);
  std::map<UvKey, int> seam_vertex;
  render::MeshPart mesh;
  mesh.name = spec.skin_part;
  out.corners.resize(out.polygons.size());
  for (std::size_t i = 0; i < out.polygons.size(); ++i) {
    const int poly = out.polygons[i];
    for (int c = base.polygon_offsets[poly]; c < base.polygon_offsets[poly + 1]; ++c) {
      const int m = model_of_base[base.polygon_vertices[c]];
      const int t = base.polygon_texcoords[c];
      const Eigen::Vector2f uv = t >= 0 ? Eigen::Vector2f(base.texcoords.col(t)) : Eigen::Vector2f::Zero();
      int vertex = m;
      if (!has_uv[m]) {
        has_uv[m] = true;
        b.uvs[m] = uv;
      } else if (b.uvs[m] != uv) {
        auto [it, inserted] = seam_vertex.try_emplace(UvKey{m, uv.x(), uv.y()}, -1);
        if (inserted) {
          it->second = b.AddRow({{m, 1.0}}, Eigen::Vector3d::Zero(), uv);
          ++out.seam_vertices;
        }
        vertex = it->second;
      }
      out.corners[i].push_back(vertex);
    }
    AddFan(out.corners[i], mesh.triangles);
  }
  const MhMaterial mh = ReadMhmat(kit / skin.material);
  if (mh.diffuse_texture.empty()) throw InputError(mh.file.string(), "", "has no diffuseTexture");
  Look look = spec.skin_look;
  if (skin.base_color) look.base_color = skin.base_color;
  const int texture = b.AddTexture(LoadTexture(mh.diffuse_texture, 2048, false));
  render::Material material = MaterialOf("skin", mh, look, texture, 0);
  material.alpha_mode = render::AlphaMode::kOpaque;  // the skin .mhmat's transparency is for MakeHuman's shader
  material.double_sided = false;
  mesh.material = b.AddMaterial(std::move(material));
  b.topology.parts.push_back(std::move(mesh));
  return out;
}

/// Baked occlusion per render vertex, on the mean shape. The rule: the mouth interior — the
/// skin's UV island around mouth_interior_uv (the inside of the lips and cheeks, the palate, the
/// floor of the mouth, the throat) and every vertex of the mouth parts (teeth, tongue) — gets
///   occlusion = floor + (1 − floor) · exp(−max(0, z_lip − z) / depth_mm),
/// z_lip the mean depth of the lip-line vertices (the mouth corners): 1 at the lips and the
/// incisors, about half way one depth_mm (10 mm) in, towards floor at the molars and the throat.
/// The skin of the mouth is further multiplied by interior + (1 − interior) · exp(−r / rim_mm),
/// r the distance to the island's rim (the lips' inner edge, where it meets the outer skin): the
/// inside of the cheeks beside the teeth is not deep, but it is shut in (seen from the side it
/// showed as a bright red patch). The skin's eye-socket islands (behind the eyeballs) get at
/// most eye_socket; the rest 1.
Eigen::VectorXf BakeOcclusion(const PersonSpec& spec, const std::filesystem::path& recipe_path, const ObjMesh& base,
                              const std::vector<int>& model_of_base, const std::vector<int>& skin_polygons,
                              const std::vector<std::vector<int>>& skin_corners,
                              const std::map<std::string, ProxyBuild>& built, const Eigen::Matrix3Xd& mean_model,
                              const DerivedVertices& derived) {
  const Eigen::Index n = mean_model.cols(), d = derived.count();
  Eigen::VectorXf occlusion = Eigen::VectorXf::Ones(n + d);
  Eigen::Matrix3Xd mean_all(3, n + d);
  mean_all.leftCols(n) = mean_model;
  mean_all.rightCols(d) = mean_model * derived.weights.transpose() + derived.offsets;
  const OcclusionSpec& o = spec.occlusion;
  double z_lip = 0.0;
  for (int v : o.lip_line_vertices) {
    if (v < 0 || v >= base.vertex_count() || model_of_base[v] < 0)
      throw InputError(recipe_path.string(), "person.occlusion.lip_line_vertices", "vertex " + std::to_string(v) + " is not in the face");
    z_lip += mean_model(2, model_of_base[v]);
  }
  z_lip /= double(o.lip_line_vertices.size());
  auto mouth = [&](int vertex) { occlusion(vertex) = OcclusionBehindLips(z_lip, mean_all(2, vertex), o.floor, o.depth_mm); };
  const std::vector<int> island = UvIslands(base, skin_polygons);
  const int mouth_island = IslandAt(base, skin_polygons, island, o.mouth_interior_uv);
  std::vector<int> socket_islands;
  for (const Eigen::Vector2f& uv : o.eye_socket_uvs) socket_islands.push_back(IslandAt(base, skin_polygons, island, uv));
  // The island's rim: model vertices it shares with the rest of the skin (the inner edge of the
  // lips, where the island's seam copies meet the outer lip).
  std::vector<char> in_island(n, 0), outside(n, 0);
  for (std::size_t i = 0; i < skin_polygons.size(); ++i)
    for (int c = base.polygon_offsets[skin_polygons[i]]; c < base.polygon_offsets[skin_polygons[i] + 1]; ++c)
      (island[i] == mouth_island ? in_island : outside)[model_of_base[base.polygon_vertices[c]]] = 1;
  std::vector<int> rim;
  for (int m = 0; m < n; ++m)
    if (in_island[m] && outside[m]) rim.push_back(m);
  for (std::size_t i = 0; i < skin_polygons.size(); ++i) {
    const bool is_mouth = island[i] >= 0 && island[i] == mouth_island;
    const bool is_socket =
        island[i] >= 0 && std::find(socket_islands.begin(), socket_islands.end(), island[i]) != socket_islands.end();
    for (int vertex : skin_corners[i]) {
      if (is_mouth) {
        mouth(vertex);
        double to_rim = std::numeric_limits<double>::infinity();
        for (int m : rim) to_rim = std::min(to_rim, (mean_all.col(vertex) - mean_model.col(m)).norm());
        if (rim.empty()) to_rim = 0.0;
        occlusion(vertex) *= static_cast<float>(o.interior + (1.0 - o.interior) * std::exp(-to_rim / o.rim_mm));
      }
      if (is_socket) occlusion(vertex) = std::min(occlusion(vertex), static_cast<float>(o.eye_socket));
    }
  }
  for (const std::string& name : o.mouth_parts) {
    const auto it = built.find(name);
    if (it == built.end()) throw InputError(recipe_path.string(), "person.occlusion.mouth_parts", "no proxy '" + name + "'");
    for (int vertex : it->second.vertices) mouth(vertex);
  }
  return occlusion;
}

}  // namespace

PersonFaceChoices ReadPersonFaceChoices(const std::filesystem::path& recipe_path) {
  const PersonSpec spec = ReadPersonSpec(recipe_path);
  PersonFaceChoices choices;
  for (const auto& [name, skin] : spec.skins) choices.skins.push_back(name);
  for (const auto& [name, hair] : spec.hairs) choices.hairs.push_back(name);
  choices.default_skin = spec.default_skin;
  choices.default_hair = spec.default_hair;
  return choices;
}

FaceModelSource BuildPersonFace(const std::filesystem::path& recipe_path, const std::filesystem::path& assets_dir,
                                const PersonFaceOptions& options, PersonFaceSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  const PersonSpec spec = ReadPersonSpec(recipe_path);
  PersonFaceSummary local;
  local.skin = options.skin.empty() ? spec.default_skin : options.skin;
  local.hair = options.hair.empty() ? spec.default_hair : options.hair;
  const auto skin = std::find_if(spec.skins.begin(), spec.skins.end(), [&](const auto& s) { return s.first == local.skin; });
  if (skin == spec.skins.end())
    throw InputError(recipe_path.string(), "skin '" + local.skin + "'", "unknown (valid: " + NameList(spec.skins) + ")");
  const auto hair = std::find_if(spec.hairs.begin(), spec.hairs.end(), [&](const auto& h) { return h.first == local.hair; });
  if (hair == spec.hairs.end())
    throw InputError(recipe_path.string(), "hair '" + local.hair + "'", "unknown (valid: " + NameList(spec.hairs) + ")");
  const std::filesystem::path kit = assets_dir / spec.kit;

  // The makehuman face: postures, markers, blink over the model vertices.
  const PostureRecipe recipe = ReadPostureRecipe(recipe_path);
  const BlendshapeRig rig = LoadRecipeRig(recipe, assets_dir);
  RigFaceSummary rig_summary;
  FaceModelSource source = BuildRigFace(recipe, rig, &rig_summary);
  const ObjMesh& base = rig.base;
  const int n = rig_summary.kept_vertices;
  std::vector<int> model_of_base(base.vertex_count(), -1);
  for (int i = 0; i < n; ++i) model_of_base[rig_summary.base_vertex_of[i]] = i;
  if (base.polygon_texcoords.empty())
    throw InputError((assets_dir / recipe.rig_base).string(), "", "has no texture coordinates for the skin");
  int skin_part = -1;
  for (std::size_t r = 0; r < recipe.parts.size(); ++r)
    if (recipe.parts[r].name == spec.skin_part) skin_part = static_cast<int>(r);
  if (skin_part < 0) throw InputError(recipe_path.string(), "person.skin_part", "no part '" + spec.skin_part + "'");
  const Eigen::Matrix3Xd mean_model =
      Eigen::Map<const Eigen::Matrix3Xd>(Eigen::VectorXd(source.postures.rowwise().mean()).data(), 3, n);

  Builder b;
  b.n = n;
  b.uvs.assign(n, Eigen::Vector2f::Zero());

  const SkinBuild skin_build = AddSkin(spec, kit, skin->second, base, rig_summary.part_of_polygon, skin_part,
                                      model_of_base, b);
  local.seam_vertices = skin_build.seam_vertices;

  // Proxies, then the hair.
  std::vector<RigidDerivedGroup> groups;
  std::map<std::string, ProxyBuild> built;
  const int seam_rows = static_cast<int>(b.offsets.size());
  for (const ProxySpec& proxy : spec.proxies)
    built[proxy.name] = AddProxy(proxy, kit, base, model_of_base, recipe.units_to_mm, b, groups, mean_model);
  if (hair->second) built["hair"] = AddProxy(*hair->second, kit, base, model_of_base, recipe.units_to_mm, b, groups, mean_model);
  for (const auto& [name, proxy] : built) local.dropped_faces += proxy.dropped_faces;
  local.proxy_vertices = static_cast<int>(b.offsets.size()) - seam_rows;

  // Assemble.
  const int d = static_cast<int>(b.offsets.size());
  source.derived.weights.resize(d, n);
  source.derived.weights.setFromTriplets(b.weights.begin(), b.weights.end());
  source.derived.weights.makeCompressed();
  source.derived.offsets.resize(3, d);
  for (int r = 0; r < d; ++r) source.derived.offsets.col(r) = b.offsets[r];
  source.derived.rigid = std::move(groups);
  b.topology.vertex_count = n + d;
  b.topology.uvs.resize(2, n + d);
  for (int v = 0; v < n + d; ++v) b.topology.uvs.col(v) = b.uvs[v];

  b.topology.occlusion = BakeOcclusion(spec, recipe_path, base, model_of_base, skin_build.polygons, skin_build.corners,
                                       built, mean_model, source.derived);

  for (const render::MeshPart& part : b.topology.parts) local.triangles += static_cast<int>(part.triangles.size() / 3);
  local.model_vertices = n;
  source.topology = std::move(b.topology);
  source.name = recipe.name;
  source.units_note = recipe.units_note + "; skin " + local.skin + ", hair " + local.hair;
  local.build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (summary) *summary = std::move(local);
  return source;
}

}  // namespace viaface::face
