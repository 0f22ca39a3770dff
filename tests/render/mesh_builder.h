// Test meshes and pixel helpers shared by the renderer's tests.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "viaface/render/mesh.h"
#include "viaface/render/renderer.h"

namespace viaface::render::test {

// Builds small test meshes: vertices plus parts, each part with its own material.
struct MeshBuilder {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector2f> uvs;  // one per vertex; Topology() copies them in
  MeshTopology topology;

  int AddMaterial(const std::string& name, Eigen::Vector3f color, float specular = 0.0f) {
    Material material;
    material.name = name;
    material.base_color = color;
    material.specular = specular;
    topology.materials.push_back(material);
    return int(topology.materials.size()) - 1;
  }
  MeshPart& AddPart(const std::string& name, int material) {
    topology.parts.push_back({name, material, {}});
    return topology.parts.back();
  }
  std::uint32_t AddVertex(Eigen::Vector3f v, Eigen::Vector2f uv = {0, 0}) {
    vertices.push_back(v);
    uvs.push_back(uv);
    return std::uint32_t(vertices.size() - 1);
  }
  void AddTriangle(MeshPart& part, Eigen::Vector3f a, Eigen::Vector3f b, Eigen::Vector3f c) {
    part.triangles.insert(part.triangles.end(), {AddVertex(a), AddVertex(b), AddVertex(c)});
  }
  // An axis-aligned rectangle in the plane z, facing +z (counter-clockwise seen from +z),
  // uv (0, 0) at (x0, y0) to (1, 1) at (x1, y1).
  void AddRectangle(MeshPart& part, float x0, float y0, float x1, float y1, float z = 0) {
    const auto a = AddVertex({x0, y0, z}, {0, 0}), b = AddVertex({x1, y0, z}, {1, 0}),
               c = AddVertex({x1, y1, z}, {1, 1}), d = AddVertex({x0, y1, z}, {0, 1});
    part.triangles.insert(part.triangles.end(), {a, b, c, a, c, d});
  }
  // A UV sphere, outward-facing; u runs round the equator, v = 1 at the top pole.
  void AddSphere(MeshPart& part, Eigen::Vector3f centre, float radius, int rings = 48, int segments = 96) {
    const auto first = std::uint32_t(vertices.size());
    for (int r = 0; r <= rings; ++r) {
      const float theta = float(M_PI) * r / rings;
      for (int s = 0; s <= segments; ++s) {
        const float phi = 2 * float(M_PI) * s / segments;
        AddVertex(centre + radius * Eigen::Vector3f(std::sin(theta) * std::sin(phi), std::cos(theta),
                                                    std::sin(theta) * std::cos(phi)),
                  {float(s) / segments, 1 - float(r) / rings});
      }
    }
    const int row = segments + 1;
    for (int r = 0; r < rings; ++r) {
      for (int s = 0; s < segments; ++s) {
        const std::uint32_t a = first + r * row + s, b = a + row, c = b + 1, d = a + 1;
        part.triangles.insert(part.triangles.end(), {a, b, c, a, c, d});
      }
    }
  }
  // A closed axis-aligned box, outward-facing.
  void AddBox(MeshPart& part, Eigen::Vector3f lo, Eigen::Vector3f hi) {
    const Eigen::AlignedBox3f box(lo, hi);
    std::uint32_t c[8];
    for (int i = 0; i < 8; ++i) c[i] = AddVertex(box.corner(Eigen::AlignedBox3f::CornerType(i)));
    // Corner bits: 1 = x max, 2 = y max, 4 = z max.
    const int faces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    for (const auto& f : faces)
      part.triangles.insert(part.triangles.end(), {c[f[0]], c[f[1]], c[f[2]], c[f[0]], c[f[2]], c[f[3]]});
  }
  Eigen::Matrix3Xf Positions() const {
    Eigen::Matrix3Xf p(3, vertices.size());
    for (std::size_t i = 0; i < vertices.size(); ++i) p.col(Eigen::Index(i)) = vertices[i];
    return p;
  }
  const MeshTopology& Topology() {
    topology.vertex_count = int(vertices.size());
    topology.uvs.resize(2, Eigen::Index(uvs.size()));
    for (std::size_t i = 0; i < uvs.size(); ++i) topology.uvs.col(Eigen::Index(i)) = uvs[i];
    return topology;
  }
};

inline std::uint8_t SrgbByte(float linear) {
  const float c = linear <= 0.0031308f ? 12.92f * linear : 1.055f * std::pow(linear, 1 / 2.4f) - 0.055f;
  return std::uint8_t(std::lround(c * 255));
}

inline RenderOptions SmallOptions(int samples = 4) {
  RenderOptions options;
  options.width = 96;
  options.height = 72;
  options.samples = samples;
  return options;
}

inline bool IsBackground(const Image& image, int x, int y, const RenderOptions& options, int tolerance = 1) {
  const std::uint8_t* p = image.Pixel(x, y);
  for (int c = 0; c < 3; ++c)
    if (std::abs(int(p[c]) - int(SrgbByte(options.background[c]))) > tolerance) return false;
  return true;
}

inline float Luma(const std::uint8_t* p) { return 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2]; }

inline float SrgbToLinear(std::uint8_t byte) {
  const float c = byte / 255.0f;
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

}  // namespace viaface::render::test
