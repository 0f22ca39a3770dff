// MakeHuman proxy files (.mhclo: eyes, brows, lashes, teeth, tongue, hair, clothes) and their
// fitting to the hm08 base mesh, as MakeHuman's own loader does it (makehuman/shared/proxy.py
// @ a8bc2d54, loadTextProxy, getCoords, TMatrix; written down in makehuman-kit/REPORT.md §3).
//
// Format: UTF-8 text, one item per line, split on whitespace; `#` lines are comments, empty
// lines ignored. Header keys: uuid, basemesh, name (rest of the line), tag (repeatable),
// obj_file, material, z_depth, x_scale / y_scale / z_scale `vA vB d`, delete_verts, verts.
// After `verts N` (N ignored) come one line per vertex of obj_file, in `v` order: `i` (the base
// vertex i itself) or `i j k wi wj wk [dx dy dz]` (barycentric on base vertices i, j, k plus an
// offset in base units). `delete_verts` is followed by lines of base vertex indices where a lone
// `-` between two numbers is an inclusive range. Other keys MakeHuman knows (description,
// version, max_pole, special_pose, vertexboneweights_file, uvLayer, weights sections) are read
// past; shear_* and the l_/r_ scale variants change the fitting and are refused.
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "viaface/face/obj_io.h"

namespace viaface::face {

/// One `x_scale vA vB d` line: s = |B[vA][axis] − B[vB][axis]| / d.
struct MhcloScale {
  int vertex_a = -1, vertex_b = -1;  // base vertices, 0-based; -1: no such line (s = 1)
  double distance = 1.0;             // base units
};

struct MhcloProxy {
  std::filesystem::path file;                  // the .mhclo itself
  std::string uuid, basemesh, name;
  std::vector<std::string> tags;
  /// obj_file and material resolved by file name in the .mhclo's folder (upstream paths such as
  /// `../materials/brown.mhmat` point outside the kit's layout); material empty when absent.
  std::filesystem::path obj_file, material;
  int z_depth = 50;                            // MakeHuman's render priority (brows, lashes 5)
  std::array<MhcloScale, 3> scale;             // x, y, z
  std::vector<std::array<int, 3>> refs;        // P proxy vertices: base vertices i, j, k
  std::vector<std::array<double, 3>> weights;  // P: wi, wj, wk (sum 1; may be slightly negative)
  Eigen::Matrix3Xd offsets;                    // 3 × P, base units, before scaling
  std::vector<int> delete_verts;               // base vertices hidden under the proxy, increasing
  int verts_line = 0;                          // line of `verts` (for messages)

  int vertex_count() const { return static_cast<int>(refs.size()); }
};

/// Reads a .mhclo. base_vertex_count bounds every base vertex index. Throws InputError naming
/// the file and the line: "line 30: vertex 20000 out of range (19158 vertices)", "line 31:
/// expected 1, 6 or 9 fields, got 4", a missing obj_file, a malformed number.
MhcloProxy ReadMhclo(const std::filesystem::path& path, int base_vertex_count);

/// S = diag(sx, sy, sz) of the proxy on these base positions (3 × V, base units or mm alike:
/// the distances d are scaled by units_to_mm so that S is unit-free).
Eigen::Vector3d MhcloScaleOn(const MhcloProxy& proxy, const Eigen::Matrix3Xd& base, double units_to_mm = 1.0);

/// Proxy positions P[p] = wi B[i] + wj B[j] + wk B[k] + S · offset[p] · units_to_mm (getCoords):
/// 3 × P in the units of `base` (× units_to_mm of the file's). Fit S once on the neutral base
/// and keep it (REPORT.md: recomputing it on a morphed mesh stretches the teeth by 60 %).
Eigen::Matrix3Xd FitMhclo(const MhcloProxy& proxy, const Eigen::Matrix3Xd& base, const Eigen::Vector3d& scale,
                          double units_to_mm = 1.0);

/// The proxy's obj_file (faces and per-corner UVs; its own positions are not where the proxy
/// sits: fit it with FitMhclo), checked against the .mhclo: one verts line per `v` line.
/// Throws InputError naming the .mhclo and its verts line on a count mismatch, or the obj's.
ObjMesh ReadMhcloMesh(const MhcloProxy& proxy, double units_to_mm = 1.0);

}  // namespace viaface::face
