#include "viaface/render/mesh.h"

#include <cassert>
#include <cmath>

namespace viaface::render {

Eigen::Matrix3Xf ComputeVertexNormals(const MeshTopology& topology, const Eigen::Matrix3Xf& positions) {
  assert(positions.cols() == topology.vertex_count);
  const int vertex_count = topology.vertex_count;
  Eigen::Matrix3Xf normals = Eigen::Matrix3Xf::Zero(3, vertex_count);
  const float* p = positions.data();
  float* n = normals.data();
  // The unnormalised cross product is twice the triangle's area times its unit normal, so
  // summing it weights each face by area (the usual smooth-shading normal).
  for (const MeshPart& part : topology.parts) {
    const std::uint32_t* tri = part.triangles.data();
    const std::size_t count = part.triangles.size();
    assert(count % 3 == 0);
    for (std::size_t t = 0; t < count; t += 3) {
      const std::uint32_t a = tri[t], b = tri[t + 1], c = tri[t + 2];
      assert(a < std::uint32_t(vertex_count) && b < std::uint32_t(vertex_count) && c < std::uint32_t(vertex_count));
      const float* pa = p + 3 * a;
      const float* pb = p + 3 * b;
      const float* pc = p + 3 * c;
      const float e1x = pb[0] - pa[0], e1y = pb[1] - pa[1], e1z = pb[2] - pa[2];
      const float e2x = pc[0] - pa[0], e2y = pc[1] - pa[1], e2z = pc[2] - pa[2];
      const float nx = e1y * e2z - e1z * e2y;
      const float ny = e1z * e2x - e1x * e2z;
      const float nz = e1x * e2y - e1y * e2x;
      for (const std::uint32_t v : {a, b, c}) {
        float* nv = n + 3 * v;
        nv[0] += nx;
        nv[1] += ny;
        nv[2] += nz;
      }
    }
  }
  for (int v = 0; v < vertex_count; ++v) {
    float* nv = n + 3 * v;
    const float length2 = nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2];
    if (length2 > 0 && std::isfinite(length2)) {
      const float inv = 1.0f / std::sqrt(length2);
      nv[0] *= inv;
      nv[1] *= inv;
      nv[2] *= inv;
    } else {
      nv[0] = 0;
      nv[1] = 0;
      nv[2] = 1;
    }
  }
  return normals;
}

}  // namespace viaface::render
