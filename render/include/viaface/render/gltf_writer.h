// glTF 2.0 binary (.glb) files of one animated mesh — materials, embedded textures (JPEG where
// no alpha is needed, PNG otherwise), morph targets and one sampled animation — through tinygltf;
// and a summary read back from a file.
// Generic: knows nothing of faces (synth/face_gltf.h makes the faces' scenes).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "viaface/render/jpeg_io.h"
#include "viaface/render/mesh.h"

namespace viaface::render {

/// A morph target: offsets from the rest positions (positions only: no normal offsets, so
/// the lighting of a morphed vertex keeps its rest normal; they would double the targets' size).
struct GltfMorphTarget {
  std::string name;
  Eigen::Matrix3Xf deltas;  // 3 × V, scene units
};

/// One animation sampled at a fixed rate, every channel LINEAR: key f at f / fps for f < F, then a
/// hold key at F / fps repeating frame F − 1, so the animation lasts F / fps (a movie's length:
/// its last frame is shown for 1 / fps).
struct GltfAnimation {
  std::string name = "motion";
  double fps = 60.0;
  Eigen::MatrixXf weights;            // F × T morph weights (T = the scene's targets), or empty
  /// F rigid poses of the mesh's node (rotation, translation in scene units; world = pose · p),
  /// or empty. Written as the node's rotation (unit quaternions, sign-continuous) and translation.
  std::vector<Eigen::Matrix4f> pose;
  int frames() const { return weights.rows() > 0 ? static_cast<int>(weights.rows()) : static_cast<int>(pose.size()); }
};

/// A value of the scene's extras (scenes[0].extras: three.js puts them in gltf.scene.userData,
/// Blender in the scene's custom properties): a string, a number or an array of numbers.
using GltfExtraValue = std::variant<std::string, double, std::vector<double>>;

/// Everything a .glb holds. Axes are glTF's: +y up, +z the front, +x the model's left.
struct GltfScene {
  std::string name = "mesh";           // of the node and the mesh
  MeshTopology topology;               // a primitive per drawn part (triangles, not "hidden"), one vertex buffer
  Eigen::Matrix3Xf positions;          // 3 × V rest positions, scene units
  Eigen::Matrix3Xf normals;            // 3 × V unit normals, or empty: ComputeVertexNormals of positions
  std::vector<GltfMorphTarget> morphs;  // names also in mesh.extras.targetNames (three.js, Blender)
  GltfAnimation animation;             // no frames: no animation
  double metres_per_unit = 1.0;        // positions, offsets and translations are scaled by it (mm: 0.001)
  /// Embed the topology's textures (colour bled under transparent texels, as the renderer does).
  /// false: materials without textures, their base colour multiplied by the mean colour of the
  /// texture's visible texels, MASK materials made OPAQUE, BLEND ones given the mean alpha.
  bool textures = true;
  /// A texture whose alpha changes nothing — it has none, only OPAQUE materials use it, or it is
  /// 255 at every texel the mesh samples (the UV triangles of its parts and 1.5 texels around
  /// them, which bilinear filtering reaches) — is embedded as JPEG with `jpeg` (image/jpeg, glTF
  /// core), its MASK and BLEND materials made OPAQUE; the others as PNG (RGBA). false: all PNG.
  bool jpeg_textures = true;
  JpegOptions jpeg;
  /// Largest side (texels) of an embedded texture: a larger one is scaled down to fit (area
  /// average, aspect kept) before it is encoded. 0: textures at their own size.
  int max_texture_size = 0;
  /// Morph targets are sparse accessors holding only the vertices with an offset component above
  /// this (scene units); the others count as not moving.
  float morph_tolerance = 0.0f;
  std::string generator = "viaface";   // asset.generator
  std::vector<std::pair<std::string, GltfExtraValue>> extras;
};

/// The .glb bytes: one buffer (the BIN chunk), 4-byte aligned views. Materials map to PBR
/// metallic-roughness: baseColorFactor = base_color (linear RGB, alpha 1), metallic 0, roughness
/// (2 / (n + 2))^¼ of the Blinn–Phong exponent n (the GGX α = roughness² whose lobe matches
/// Blinn–Phong's, α² = 2 / (n + 2): Walter et al. 2007, "Microfacet models for refraction"),
/// alphaMode and alphaCutoff from AlphaMode, doubleSided; UV v flipped (glTF's origin is the
/// image's top left). Asserts consistent sizes (positions, normals, deltas 3 × V; weights F × T;
/// pose empty or F). Throws InputError when tinygltf fails.
std::vector<std::uint8_t> EncodeGlb(const GltfScene& scene);

/// EncodeGlb written atomically (base::WriteFileAtomically: `path` is never half written).
void WriteGlb(const std::filesystem::path& path, const GltfScene& scene);

/// What a .glb holds, read back with tinygltf's loader (for tests and checks).
struct GltfSummary {
  std::size_t bytes = 0;  // the file's size
  std::string generator;
  int nodes = 0, meshes = 0, primitives = 0, materials = 0, textures = 0, images = 0;
  std::vector<std::string> alpha_modes;         // per material
  struct ImageData {
    std::string name, mime_type;
    std::vector<std::uint8_t> bytes;            // the embedded file (PNG or JPEG), undecoded
  };
  std::vector<ImageData> image_data;            // per image
  std::vector<bool> textured;                   // per material: has a baseColorTexture
  int vertex_count = 0;                         // of the first primitive of the first mesh
  Eigen::Matrix3Xf positions;                   // its POSITION, 3 × V, metres
  std::vector<std::string> target_names;        // the first mesh's extras.targetNames
  int target_count = 0;                         // morph targets of its first primitive
  std::vector<Eigen::Matrix3Xf> target_deltas;  // 3 × V each, metres, sparse accessors expanded
  std::vector<int> target_stored_vertices;      // per target: vertices stored (sparse count, or V)
  int animations = 0;
  double animation_duration_s = 0.0;            // the latest key of any sampler of the first animation
  int animation_keys = 0;                       // of its first sampler
  std::vector<std::string> channels;            // "NODE.PATH" of the first animation, e.g. "head.weights"
  Eigen::MatrixXf weights;                      // keys × T of its weights channel, or empty
  Eigen::MatrixXf rotations;                    // keys × 4 (x, y, z, w) of its rotation channel, or empty
  Eigen::MatrixXf translations;                 // keys × 3, metres, of its translation channel, or empty
  /// scenes[0].extras: strings as they are, numbers as %.17g, arrays of numbers comma-separated.
  std::map<std::string, std::string> extras;
  /// Bytes of the buffer views by what they hold: "mesh" (positions, normals, UVs, indices),
  /// "morph", "animation", "image".
  std::map<std::string, std::size_t> view_bytes;
};

/// Throws InputError naming the file when it is missing or tinygltf cannot load it.
GltfSummary ReadGlbSummary(const std::filesystem::path& path);

}  // namespace viaface::render
