// Wavefront OBJ meshes in and out: positions, per-vertex UVs, polygons (fan-triangulated),
// and the group and material each polygon was declared under. Imported faces come in as OBJ.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace viaface::face {

/// An OBJ mesh with one vertex per position (the face model's topology). Polygons keep their
/// original vertex lists so a mesh written back reads identically; triangles are their fans.
struct ObjMesh {
  Eigen::Matrix3Xd positions;              // 3 × N, in mm once read with ObjReadOptions::scale_to_mm
  Eigen::Matrix2Xf uvs;                    // 2 × N, or 0 × 0 when the file has no usable `vt`
                                           // (a vertex with several UVs keeps its first)
  /// Per-corner UVs, as the file has them (a `vt` need not follow its `v`: MakeHuman's base.obj
  /// splits 2,262 vertices at UV seams): every `vt` in file order, and per polygon corner
  /// (parallel to polygon_vertices) the index of its `vt` or -1. Both empty when no face names
  /// a `vt` (or read_uvs is off).
  Eigen::Matrix2Xf texcoords;              // 2 × T
  std::vector<int> polygon_texcoords;      // one per corner
  std::vector<int> polygon_offsets{0};     // P + 1: polygon p is polygon_vertices[offsets[p] .. offsets[p+1])
  std::vector<int> polygon_vertices;       // 0-based vertex indices
  std::vector<int> polygon_group;          // P: index into groups, or -1 (before any `g`)
  std::vector<int> polygon_material;       // P: index into materials, or -1 (before any `usemtl`)
  std::vector<std::string> groups;         // distinct `g` names in order of first use
  std::vector<std::string> materials;      // distinct `usemtl` names in order of first use
  std::vector<std::uint32_t> triangles;    // 3T: fan triangulation of every polygon
  std::vector<int> triangle_polygon;       // T: the polygon each triangle came from
  int uv_conflicts = 0;  // vertices that carried several different UVs (the first was kept)

  int vertex_count() const { return static_cast<int>(positions.cols()); }
  int polygon_count() const { return static_cast<int>(polygon_offsets.size()) - 1; }
  int triangle_count() const { return static_cast<int>(triangle_polygon.size()); }

  /// Appends a polygon (vertex indices, 0-based) under the given group/material indices and
  /// its fan triangles. For building meshes in code and in the reader alike.
  void AddPolygon(const std::vector<int>& vertices, int group, int material);
  /// Index of `name` in groups (materials), adding it when new.
  int GroupIndex(const std::string& name);
  int MaterialIndex(const std::string& name);
};

struct ObjReadOptions {
  double scale_to_mm = 1.0;  // file units → mm (cm: 10, dm: 100)
  bool read_uvs = true;      // false skips `vt` and the UV half of face tokens
};

/// Reads an OBJ file. Faces may use `v`, `v/vt`, `v/vt/vn`, `v//vn` and negative (relative)
/// indices; `vn`, `s`, `o`, `mtllib` and comments are ignored. Throws InputError naming the
/// file and line for a malformed number, an index out of range, or a face with < 3 vertices.
ObjMesh ReadObj(const std::filesystem::path& path, const ObjReadOptions& options = {});

/// Writes an OBJ file atomically (temporary file in the same folder, then rename).
/// positions are divided by mm_per_unit (100 writes decimetres). Numbers are written with
/// 17 significant digits so that ReadObj gives back the same doubles.
void WriteObj(const std::filesystem::path& path, const ObjMesh& mesh, double mm_per_unit = 1.0);

/// True when both meshes have the same vertex count and polygon lists; otherwise
/// `why` says where they first differ (e.g. "polygon 812 vertex 2: 1043 vs 1044").
bool SameTopology(const ObjMesh& a, const ObjMesh& b, std::string* why = nullptr);

}  // namespace viaface::face
