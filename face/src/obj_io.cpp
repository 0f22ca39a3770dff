#include "viaface/face/obj_io.h"

#include <cassert>
#include <charconv>
#include <cstdio>
#include <string_view>
#include <system_error>

#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"
#include "viaface/base/file_reading.h"

namespace viaface::face {

void ObjMesh::AddPolygon(const std::vector<int>& vertices, int group, int material) {
  assert(vertices.size() >= 3);
  const int polygon = polygon_count();
  polygon_vertices.insert(polygon_vertices.end(), vertices.begin(), vertices.end());
  polygon_offsets.push_back(static_cast<int>(polygon_vertices.size()));
  polygon_group.push_back(group);
  polygon_material.push_back(material);
  // Fan from the first vertex: exact for convex polygons, which is what OBJ exporters write.
  for (std::size_t i = 1; i + 1 < vertices.size(); ++i) {
    triangles.push_back(static_cast<std::uint32_t>(vertices[0]));
    triangles.push_back(static_cast<std::uint32_t>(vertices[i]));
    triangles.push_back(static_cast<std::uint32_t>(vertices[i + 1]));
    triangle_polygon.push_back(polygon);
  }
}

namespace {

int IndexOf(std::vector<std::string>& names, const std::string& name) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  names.push_back(name);
  return static_cast<int>(names.size()) - 1;
}

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsSpace(s.back())) s.remove_suffix(1);
  return s;
}

// Line-oriented hand parser: one pass over the whole file held in memory.
class ObjParser {
 public:
  ObjParser(const std::filesystem::path& path, const ObjReadOptions& options)
      : path_(path), options_(options) {}

  ObjMesh Parse(std::string_view text) {
    std::vector<double> xyz;
    xyz.reserve(text.size() / 24);
    std::size_t begin = 0;
    while (begin < text.size()) {
      std::size_t end = text.find('\n', begin);
      if (end == std::string_view::npos) end = text.size();
      ++line_;
      ParseLine(text.substr(begin, end - begin), xyz);
      begin = end + 1;
    }
    const int n = static_cast<int>(xyz.size() / 3);
    mesh_.positions = Eigen::Map<const Eigen::Matrix3Xd>(xyz.data(), 3, n) * options_.scale_to_mm;
    if (max_vertex_ >= n)
      Fail(max_vertex_line_, "vertex index " + std::to_string(max_vertex_ + 1) + " out of range (" +
                                 std::to_string(n) + " vertices)");
    if (options_.read_uvs && any_uv_) {
      mesh_.texcoords = Eigen::Map<const Eigen::Matrix2Xf>(uv_.data(), 2, static_cast<Eigen::Index>(uv_.size() / 2));
      mesh_.polygon_texcoords = std::move(corner_uv_);
      mesh_.uvs.setZero(2, n);
      for (int v = 0; v < n && v < static_cast<int>(vertex_uv_.size()); ++v) {
        const int t = vertex_uv_[v];
        if (t >= 0) mesh_.uvs.col(v) << uv_[2 * t], uv_[2 * t + 1];
      }
    }
    return std::move(mesh_);
  }

 private:
  [[noreturn]] void Fail(long line, const std::string& cause) const {
    throw InputError(path_.string(), "line " + std::to_string(line), cause);
  }

  template <typename T>
  T Number(std::string_view& rest, const char* what) {
    while (!rest.empty() && IsSpace(rest.front())) rest.remove_prefix(1);
    const char* first = rest.data();
    const char* last = rest.data() + rest.size();
    if (first != last && *first == '+') ++first;  // from_chars does not take a leading '+'
    T value{};
    auto [ptr, ec] = std::from_chars(first, last, value);
    if (ec != std::errc() || (ptr != last && !IsSpace(*ptr) && *ptr != '/'))
      Fail(line_, std::string("expected ") + what + ", got '" + std::string(Trim(rest.substr(0, 24))) + "'");
    rest.remove_prefix(static_cast<std::size_t>(ptr - rest.data()));
    return value;
  }

  void ParseLine(std::string_view line, std::vector<double>& xyz) {
    if (line.size() < 2) return;
    if (line[0] == 'v' && IsSpace(line[1])) {
      std::string_view rest = line.substr(2);
      for (int k = 0; k < 3; ++k) xyz.push_back(Number<double>(rest, "a coordinate"));
    } else if (line[0] == 'v' && line[1] == 't' && line.size() > 2 && IsSpace(line[2])) {
      if (!options_.read_uvs) return;
      std::string_view rest = line.substr(3);
      uv_.push_back(static_cast<float>(Number<double>(rest, "a texture coordinate")));
      uv_.push_back(static_cast<float>(Number<double>(rest, "a texture coordinate")));
    } else if (line[0] == 'f' && IsSpace(line[1])) {
      ParseFace(line.substr(2), xyz.size() / 3);
    } else if (line[0] == 'g' && IsSpace(line[1])) {
      group_ = IndexOf(mesh_.groups, std::string(Trim(line.substr(2))));
    } else if (line.rfind("usemtl", 0) == 0 && line.size() > 6 && IsSpace(line[6])) {
      material_ = IndexOf(mesh_.materials, std::string(Trim(line.substr(7))));
    }
  }

  // Resolves a 1-based or negative (relative) OBJ index against `count` elements so far.
  int Resolve(long index, std::size_t count, const char* what) {
    if (index > 0) return static_cast<int>(index - 1);
    if (index < 0 && static_cast<std::size_t>(-index) <= count) return static_cast<int>(count + index);
    Fail(line_, std::string(what) + " index " + std::to_string(index) + " out of range");
  }

  void ParseFace(std::string_view rest, std::size_t vertices_so_far) {
    face_.clear();
    while (true) {
      while (!rest.empty() && IsSpace(rest.front())) rest.remove_prefix(1);
      if (rest.empty()) break;
      const int v = Resolve(Number<long>(rest, "a vertex index"), vertices_so_far, "vertex");
      if (v > max_vertex_) {  // forward references are legal in OBJ: checked once all `v` are read
        max_vertex_ = v;
        max_vertex_line_ = line_;
      }
      int t = -1;
      if (!rest.empty() && rest.front() == '/') {
        rest.remove_prefix(1);
        if (!rest.empty() && rest.front() != '/') {
          const long raw = Number<long>(rest, "a texture index");
          if (options_.read_uvs) {
            t = Resolve(raw, uv_.size() / 2, "texture");
            if (t >= static_cast<int>(uv_.size() / 2)) Fail(line_, "texture index " + std::to_string(raw) + " out of range");
          }
        }
        if (!rest.empty() && rest.front() == '/') {
          rest.remove_prefix(1);
          Number<long>(rest, "a normal index");  // normals are recomputed by the renderer
        }
      }
      if (!rest.empty() && !IsSpace(rest.front())) Fail(line_, "malformed face token");
      face_.push_back(v);
      if (options_.read_uvs) corner_uv_.push_back(t);
      if (t >= 0) AssignUv(v, t);
    }
    if (face_.size() < 3) Fail(line_, "a face needs at least 3 vertices, got " + std::to_string(face_.size()));
    mesh_.AddPolygon(face_, group_, material_);
  }

  // One UV per vertex (the model's topology is one vertex per position): keep the first,
  // count vertices whose later UVs differ (seams), which the caller may report.
  void AssignUv(int v, int t) {
    any_uv_ = true;
    if (v >= static_cast<int>(vertex_uv_.size())) vertex_uv_.resize(v + 1, -1);
    int& current = vertex_uv_[v];
    if (current < 0) {
      current = t;
    } else if (current != t && (uv_[2 * current] != uv_[2 * t] || uv_[2 * current + 1] != uv_[2 * t + 1])) {
      if (v >= static_cast<int>(conflicted_.size())) conflicted_.resize(v + 1, false);
      if (!conflicted_[v]) {
        conflicted_[v] = true;
        ++mesh_.uv_conflicts;
      }
    }
  }

  const std::filesystem::path& path_;
  const ObjReadOptions& options_;
  ObjMesh mesh_;
  long line_ = 0;
  int max_vertex_ = -1;
  long max_vertex_line_ = 0;
  int group_ = -1, material_ = -1;
  bool any_uv_ = false;
  std::vector<float> uv_;
  std::vector<int> vertex_uv_;
  std::vector<bool> conflicted_;
  std::vector<int> face_;
  std::vector<int> corner_uv_;  // per corner: vt index or -1
};

void AppendDouble(std::string& out, double value) {
  char buffer[32];
  auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);  // shortest round-trip form
  assert(ec == std::errc());
  out.append(buffer, ptr);
}

}  // namespace

int ObjMesh::GroupIndex(const std::string& name) { return IndexOf(groups, name); }
int ObjMesh::MaterialIndex(const std::string& name) { return IndexOf(materials, name); }

ObjMesh ReadObj(const std::filesystem::path& path, const ObjReadOptions& options) {
  const std::string text = base::ReadWholeFile(path);
  return ObjParser(path, options).Parse(text);
}

void WriteObj(const std::filesystem::path& path, const ObjMesh& mesh, double mm_per_unit) {
  std::string out;
  out.reserve(static_cast<std::size_t>(mesh.vertex_count()) * 60 + mesh.polygon_vertices.size() * 14);
  out += "# written by viaface\n";
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    out += "v";
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      AppendDouble(out, mesh.positions(k, v) / mm_per_unit);
    }
    out += '\n';
  }
  const bool uvs = mesh.uvs.cols() == mesh.vertex_count() && mesh.vertex_count() > 0;
  if (uvs) {
    for (int v = 0; v < mesh.vertex_count(); ++v) {
      out += "vt ";
      AppendDouble(out, mesh.uvs(0, v));
      out += ' ';
      AppendDouble(out, mesh.uvs(1, v));
      out += '\n';
    }
  }
  int group = -1, material = -1;
  for (int p = 0; p < mesh.polygon_count(); ++p) {
    if (mesh.polygon_group[p] != group && mesh.polygon_group[p] >= 0) {
      out += "g " + mesh.groups[mesh.polygon_group[p]] + "\n";
    }
    group = mesh.polygon_group[p];
    if (mesh.polygon_material[p] != material && mesh.polygon_material[p] >= 0) {
      out += "usemtl " + mesh.materials[mesh.polygon_material[p]] + "\n";
    }
    material = mesh.polygon_material[p];
    out += 'f';
    for (int i = mesh.polygon_offsets[p]; i < mesh.polygon_offsets[p + 1]; ++i) {
      const std::string index = std::to_string(mesh.polygon_vertices[i] + 1);
      out += ' ';
      out += index;
      if (uvs) out += "/" + index;  // vt k belongs to vertex k
    }
    out += '\n';
  }
  base::WriteFileAtomically(path, out);
}

bool SameTopology(const ObjMesh& a, const ObjMesh& b, std::string* why) {
  auto say = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (a.vertex_count() != b.vertex_count())
    return say(std::to_string(a.vertex_count()) + " vs " + std::to_string(b.vertex_count()) + " vertices");
  if (a.polygon_count() != b.polygon_count())
    return say(std::to_string(a.polygon_count()) + " vs " + std::to_string(b.polygon_count()) + " polygons");
  for (int p = 0; p < a.polygon_count(); ++p) {
    const int na = a.polygon_offsets[p + 1] - a.polygon_offsets[p];
    const int nb = b.polygon_offsets[p + 1] - b.polygon_offsets[p];
    if (na != nb)
      return say("polygon " + std::to_string(p) + ": " + std::to_string(na) + " vs " + std::to_string(nb) + " vertices");
    for (int i = 0; i < na; ++i) {
      const int va = a.polygon_vertices[a.polygon_offsets[p] + i];
      const int vb = b.polygon_vertices[b.polygon_offsets[p] + i];
      if (va != vb)
        return say("polygon " + std::to_string(p) + " corner " + std::to_string(i) + ": vertex " +
                   std::to_string(va) + " vs " + std::to_string(vb));
    }
  }
  return true;
}

}  // namespace viaface::face
