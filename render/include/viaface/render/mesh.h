// The renderer's own mesh: fixed topology and materials, positions supplied per frame.
// Knows nothing of face models; synth converts its faces into this.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace viaface::render {

/// An 8-bit RGB image, rows top to bottom (already flipped from OpenGL's bottom-up order).
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;    // width × height × 3
  std::vector<std::uint8_t> alpha;  // width × height (straight, not premultiplied), or empty: opaque

  const std::uint8_t* Pixel(int x, int y) const { return rgb.data() + 3 * (std::size_t(y) * width + x); }
  bool has_alpha() const { return !alpha.empty(); }
};

/// How a material's texture alpha is used: ignored, a cut-out (alpha test: fragments with
/// alpha < alpha_cutoff are discarded; depth is written), or blended over what is behind (drawn
/// after every opaque and mask part, back-to-front by draw_order, without writing depth).
enum class AlphaMode { kOpaque, kMask, kBlend };

/// Surface appearance, linear-RGB colours in [0,1]. The shading model is per-pixel
/// Blinn–Phong with a wrapped diffuse term (wrap > 0 softens the terminator, as skin does).
struct Material {
  std::string name;                       // "skin", "lips", "teeth", "gums", "tongue", "eye_white", "iris", ...
  Eigen::Vector3f base_color{0.8f, 0.6f, 0.5f};
  float specular = 0.1f;                  // specular intensity
  float shininess = 20.0f;                // Blinn–Phong exponent
  float wrap = 0.3f;                      // diffuse wrap, 0 = Lambert
  int texture = -1;                       // index into MeshTopology::textures, or -1
  bool double_sided = false;
  AlphaMode alpha_mode = AlphaMode::kOpaque;
  float alpha_cutoff = 0.5f;              // kMask only
  int draw_order = 0;                     // within a pass, lower first (MakeHuman's z_depth)
};

/// A group of triangles drawn with one material.
struct MeshPart {
  std::string name;
  int material = 0;                       // index into MeshTopology::materials
  std::vector<std::uint32_t> triangles;   // 3 vertex indices per triangle
};

/// Everything about a mesh that does not change from frame to frame.
struct MeshTopology {
  int vertex_count = 0;
  std::vector<MeshPart> parts;
  std::vector<Material> materials;
  Eigen::Matrix2Xf uvs;                   // 2 × vertex_count, or empty (no texture coordinates)
  std::vector<Image> textures;
  /// Baked ambient occlusion per vertex in [0, 1] (1 = open to the light, 0 = fully shut in:
  /// the mouth cavity, the eye sockets); scales all light at the vertex. Empty: none.
  Eigen::VectorXf occlusion;
};

/// Smooth per-vertex normals (area-weighted face normals), 3 × V, unit length.
/// positions: 3 × V. Vertices used by no triangle get (0, 0, 1).
Eigen::Matrix3Xf ComputeVertexNormals(const MeshTopology& topology, const Eigen::Matrix3Xf& positions);

}  // namespace viaface::render
