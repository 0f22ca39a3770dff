// Offscreen OpenGL renderer of a MeshTopology (OSMesa core-profile context on llvmpipe):
// per-pixel lit materials, multisampled, read back into a top-down RGB Image.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "viaface/render/camera.h"
#include "viaface/render/mesh.h"

namespace viaface::render {

/// Lighting is fixed in view space (studio lights that move with the camera, so a head
/// pose turns the face under them): a warm key light from the upper left in front
/// (direction towards it (−0.45, 0.55, 0.70) before normalising), a cooler fill from the
/// right at half the key's intensity, a rim light from behind and above, plus a dim sky/ground
/// hemisphere ambient: soft, as in audiovisual speech recordings; light skin (albedo sRGB
/// (220, 170, 150)) stays below 250 even with a little sheen.
struct RenderOptions {
  int width = 640, height = 480;
  Eigen::Vector3f background{0.20f, 0.22f, 0.25f};  // linear RGB; written sRGB-encoded
  float yaw_deg = 0, pitch_deg = 0;                  // view angle around the face (see CameraFraming)
  float fov_deg = 18;                                // vertical field of view
  // MSAA samples (1 = off), clamped to GL_MAX_SAMPLES (4 on llvmpipe). Off by default: on
  // llvmpipe 4 samples cost about 4× the CPU time per frame (measured on the project's 2-core
  // machine at 640 × 480: 10k triangles 6 → 25 ms, 52k triangles 12 → 40–60 ms).
  int samples = 1;
  float frame_margin = 1.15f;                        // FrameCamera: bounds fill 1 / margin of the view
  // Cull back faces of materials that are not double_sided. On llvmpipe the time per frame
  // follows the triangles rasterised more than the shader: for a closed 41k-triangle textured
  // head at 640 × 480 culling saved about a quarter of the CPU time (23 → 17.6 ms per frame).
  // Off by default: an open mesh (a face mask, a mouth without a cavity) shows its inside.
  bool cull_back_faces = false;
};

/// Owns an OSMesa OpenGL core context (4.5, else 3.3) and its framebuffers; use it from one
/// thread. Parts whose name or whose material's name is "hidden" are not drawn. Materials
/// with a texture are textured where the topology has uvs (OBJ convention: v = 0 is the
/// bottom row of the image); textures are sRGB (alpha linear), mipmapped, filtered trilinearly.
/// Colours are shaded, blended and multisample-resolved in linear RGB and written sRGB-encoded.
/// Two passes, each in draw_order (stable):
/// 1. kOpaque and kMask parts, writing depth. kMask discards fragments whose texture alpha is
///    below alpha_cutoff; with samples > 1 it uses alpha-to-coverage instead, alpha ramped over
///    one pixel around the cutoff (same cut, antialiased edge). Within one draw_order, opaque
///    parts go before mask parts and larger before smaller (early depth rejection).
/// 2. kBlend parts, depth-tested but not writing depth, blended "over" with straight alpha; the
///    triangles of each part are drawn farthest first (sorted once, on the first frame).
/// kMask and kBlend materials without a texture with alpha (or without uvs) draw as kOpaque.
/// Baked occlusion scales ambient and diffuse light by its value and specular by its square.
/// Throws InputError when the topology is inconsistent (texture sizes, texture, material and
/// vertex indices, occlusion size: the message names the texture, material or part) or when
/// the context or its framebuffers cannot be made.
class Renderer {
 public:
  Renderer(const MeshTopology& topology, const RenderOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Fits the camera to these positions' bounds (3 × V, non-finite entries skipped), see
  /// FrameBox. Render frames the camera on its first positions if this was never called.
  void FrameCamera(const Eigen::Matrix3Xf& positions);
  /// Fits the camera to a box (world units, before any pose), as FrameBox does with the
  /// options' view angle, field of view, aspect and frame_margin.
  void FrameCamera(const Eigen::AlignedBox3f& box);
  /// Renders positions (3 × V) moved by the rigid `pose` (applied before the camera) and
  /// returns the image, valid until the next call. Normals are recomputed every frame.
  const Image& Render(const Eigen::Matrix3Xf& positions, const Eigen::Matrix4f& pose = Eigen::Matrix4f::Identity());

  const Camera& camera() const;
  const RenderOptions& options() const;
  /// MSAA samples actually in use (options.samples clamped to what the driver offers).
  int samples() const;
  /// GL_VERSION and GL_RENDERER of the context, e.g. "4.5 (Core Profile) Mesa 22.3.6 / llvmpipe …".
  std::string GlDescription() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace viaface::render
