// tinygltf comes from Debian as a shared library (libtinygltf.so, built with its stb_image and
// nlohmann-json), so this file only includes the declarations: no TINYGLTF_IMPLEMENTATION here.
#include "viaface/render/gltf_writer.h"

#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "texture_bleeding.h"
#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"
#include "viaface/render/png_io.h"

namespace viaface::render {
namespace {

constexpr int kArrayBuffer = TINYGLTF_TARGET_ARRAY_BUFFER;
constexpr int kElementArrayBuffer = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;

/// Builds the model's one buffer and its views; a view's name says what it holds (the summary's
/// view_bytes groups them by the part before the first '.').
class BufferBuilder {
 public:
  explicit BufferBuilder(tinygltf::Model& model) : model_(model) { model_.buffers.resize(1); }

  int AddView(const void* data, std::size_t bytes, const std::string& name, int target = 0) {
    auto& buffer = model_.buffers[0].data;
    buffer.resize((buffer.size() + 3) & ~std::size_t(3), 0);  // views 4-byte aligned
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buffer.size();
    view.byteLength = bytes;
    view.target = target;
    view.name = name;
    const auto* p = static_cast<const std::uint8_t*>(data);
    buffer.insert(buffer.end(), p, p + bytes);
    model_.bufferViews.push_back(std::move(view));
    return static_cast<int>(model_.bufferViews.size()) - 1;
  }

  /// A float accessor over `values` (count × components), with min and max.
  int AddFloats(const std::vector<float>& values, int type, int components, const std::string& name, int target) {
    tinygltf::Accessor accessor;
    accessor.bufferView = AddView(values.data(), values.size() * sizeof(float), name, target);
    accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    accessor.type = type;
    accessor.count = values.size() / components;
    accessor.name = name;
    SetMinMax(accessor, values, components);
    model_.accessors.push_back(std::move(accessor));
    return static_cast<int>(model_.accessors.size()) - 1;
  }

  static void SetMinMax(tinygltf::Accessor& accessor, const std::vector<float>& values, int components) {
    accessor.minValues.assign(components, std::numeric_limits<double>::infinity());
    accessor.maxValues.assign(components, -std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < values.size(); ++i) {
      const int c = static_cast<int>(i % components);
      accessor.minValues[c] = std::min<double>(accessor.minValues[c], values[i]);
      accessor.maxValues[c] = std::max<double>(accessor.maxValues[c], values[i]);
    }
  }

  tinygltf::Model& model() { return model_; }

 private:
  tinygltf::Model& model_;
};

std::vector<float> Flatten(const Eigen::Matrix3Xf& m, float scale) {
  std::vector<float> out(m.size());
  for (Eigen::Index i = 0; i < m.size(); ++i) out[i] = m.data()[i] * scale;
  return out;
}

/// Whether a part goes into the file: it has triangles and is not hidden (a part or material
/// named "hidden" is not drawn by the renderer either, e.g. ICT-FaceKit's eye occlusion shells,
/// which would cover the eyes).
bool Drawn(const MeshTopology& topology, const MeshPart& part) {
  if (part.triangles.empty() || part.name == "hidden") return false;
  return part.material < 0 || part.material >= static_cast<int>(topology.materials.size()) ||
         topology.materials[part.material].name != "hidden";
}

/// Roughness whose GGX lobe matches Blinn–Phong of exponent n: α² = 2 / (n + 2), roughness = √α.
double RoughnessOfShininess(float shininess) {
  return std::clamp(std::pow(2.0 / (std::max(0.0f, shininess) + 2.0), 0.25), 0.0, 1.0);
}

/// Mean linear colour and alpha of an image's visible texels (sRGB decoded), for a material
/// written without its texture.
Eigen::Vector4f MeanTexel(const Image& image) {
  double sum[4] = {0, 0, 0, 0};
  std::size_t visible = 0;
  const std::size_t texels = std::size_t(image.width) * image.height;
  double decode[256];
  for (int v = 0; v < 256; ++v) {  // IEC 61966-2-1
    const double c = v / 255.0;
    decode[v] = c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  }
  for (std::size_t i = 0; i < texels; ++i) {
    const int alpha = image.has_alpha() ? image.alpha[i] : 255;
    if (alpha < kVisibleAlpha) continue;
    for (int c = 0; c < 3; ++c) sum[c] += decode[image.rgb[3 * i + c]];
    sum[3] += alpha / 255.0;
    ++visible;
  }
  if (visible == 0) return Eigen::Vector4f::Ones();
  return Eigen::Vector4f(sum[0] / visible, sum[1] / visible, sum[2] / visible, sum[3] / visible);
}

/// A texture as the renderer samples it: colour bled under transparent texels (alpha kept).
Image BledTexture(const Image& image) {
  if (!image.has_alpha()) return image;
  const std::vector<std::uint8_t> rgba = RgbaWithBledColour(image);
  Image bled = image;
  const std::size_t texels = std::size_t(image.width) * image.height;
  for (std::size_t i = 0; i < texels; ++i) std::memcpy(&bled.rgb[3 * i], &rgba[4 * i], 3);
  return bled;
}

/// The image scaled down to fit max_size × max_size (aspect kept), or as it is.
Image FittedTexture(const Image& image, int max_size) {
  const int longest = std::max(image.width, image.height);
  if (max_size <= 0 || longest <= max_size) return image;
  const double scale = double(max_size) / longest;
  return ResizeImage(image, std::max(1, int(std::lround(image.width * scale))),
                     std::max(1, int(std::lround(image.height * scale))));
}

/// Whether the image is opaque (alpha 255) at every texel that bilinear sampling of these
/// triangles reads: the texels whose centres lie within 1.5 texels of a triangle in texel space
/// (u × width, (1 − v) × height: image rows run down, the mesh's v up). False when a UV falls
/// outside the image (clamped sampling then reads its edge).
bool SampledTexelsOpaque(const Image& image, const MeshTopology& topology, const std::vector<const MeshPart*>& parts) {
  if (!image.has_alpha()) return true;
  constexpr double kMargin = 1.5;
  const double w = image.width, h = image.height;
  for (const MeshPart* part : parts) {
    for (std::size_t t = 0; t + 2 < part->triangles.size(); t += 3) {
      Eigen::Vector2d p[3];
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector2f uv = topology.uvs.col(part->triangles[t + k]);
        if (uv.x() < 0 || uv.x() > 1 || uv.y() < 0 || uv.y() > 1) return false;
        p[k] = Eigen::Vector2d(uv.x() * w, (1.0 - uv.y()) * h);
      }
      const double area = (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[1] - p[0]).y() * (p[2] - p[0]).x();
      const double sign = area < 0 ? -1.0 : 1.0;
      const int x0 = std::max(0, int(std::floor(std::min({p[0].x(), p[1].x(), p[2].x()}) - kMargin)));
      const int x1 = std::min(image.width - 1, int(std::ceil(std::max({p[0].x(), p[1].x(), p[2].x()}) + kMargin)));
      const int y0 = std::max(0, int(std::floor(std::min({p[0].y(), p[1].y(), p[2].y()}) - kMargin)));
      const int y1 = std::min(image.height - 1, int(std::ceil(std::max({p[0].y(), p[1].y(), p[2].y()}) + kMargin)));
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          if (image.alpha[std::size_t(y) * image.width + x] == 255) continue;
          // Inside the triangle grown by the margin: no edge has the texel's centre further out
          // than kMargin (a degenerate triangle keeps its whole grown bounding box).
          const Eigen::Vector2d c(x + 0.5, y + 0.5);
          bool inside = true;
          for (int k = 0; k < 3 && inside && std::abs(area) > 1e-12; ++k) {
            const Eigen::Vector2d a = p[k], e = p[(k + 1) % 3] - a;
            const double length = e.norm();
            if (length == 0) continue;
            inside = sign * (e.x() * (c - a).y() - e.y() * (c - a).x()) / length >= -kMargin;
          }
          if (inside) return false;
        }
    }
  }
  return true;
}

/// Adds topology texture `index` as a glTF texture (image, bufferView, the one sampler) and
/// returns it; `opaque` is set to whether it went in as JPEG (no alpha).
int AddTexture(const GltfScene& scene, int index, BufferBuilder& buffers, bool& opaque) {
  tinygltf::Model& model = buffers.model();
  const MeshTopology& topology = scene.topology;
  if (model.samplers.empty()) {
    tinygltf::Sampler sampler;  // as the renderer samples
    sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
    sampler.wrapS = sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    model.samplers.push_back(sampler);
  }
  std::vector<const MeshPart*> parts;
  bool only_opaque_materials = true;
  for (const MeshPart& part : topology.parts) {
    if (!Drawn(topology, part) || part.material < 0 || part.material >= int(topology.materials.size())) continue;
    const Material& material = topology.materials[part.material];
    if (material.texture != index) continue;
    parts.push_back(&part);
    only_opaque_materials = only_opaque_materials && material.alpha_mode == AlphaMode::kOpaque;
  }
  const Image image = FittedTexture(BledTexture(topology.textures[index]), scene.max_texture_size);
  opaque = scene.jpeg_textures &&
           (only_opaque_materials || (topology.uvs.cols() > 0 && SampledTexelsOpaque(image, topology, parts)));
  const std::string name = "texture" + std::to_string(index);
  const std::vector<std::uint8_t> bytes = opaque ? EncodeJpeg(image, scene.jpeg, name) : EncodePng(image, name);
  tinygltf::Image gltf_image;
  gltf_image.name = name;
  gltf_image.mimeType = opaque ? "image/jpeg" : "image/png";
  gltf_image.bufferView = buffers.AddView(bytes.data(), bytes.size(), "image." + name);
  model.images.push_back(std::move(gltf_image));
  tinygltf::Texture texture;
  texture.sampler = 0;
  texture.source = static_cast<int>(model.images.size()) - 1;
  model.textures.push_back(texture);
  return static_cast<int>(model.textures.size()) - 1;
}

/// The glTF materials of the materials that non-empty parts use (the validator calls others
/// unused); returns the glTF index of each topology material, −1 for those left out.
std::vector<int> AddMaterials(const GltfScene& scene, BufferBuilder& buffers) {
  tinygltf::Model& model = buffers.model();
  const MeshTopology& topology = scene.topology;
  std::vector<int> index(topology.materials.size(), -1);
  for (const MeshPart& part : topology.parts)
    if (Drawn(topology, part) && part.material >= 0 && part.material < static_cast<int>(index.size()))
      index[part.material] = 0;
  // glTF texture of each topology texture (−1: not yet added), and whether it went in opaque.
  std::vector<int> texture_of_image(topology.textures.size(), -1);
  std::vector<bool> opaque_image(topology.textures.size(), false);
  for (std::size_t i = 0; i < topology.materials.size(); ++i) {
    if (index[i] < 0) continue;
    index[i] = static_cast<int>(model.materials.size());
    const Material& m = topology.materials[i];
    tinygltf::Material material;
    material.name = m.name;
    material.emissiveFactor = {0.0, 0.0, 0.0};  // tinygltf writes an empty array otherwise
    Eigen::Vector4f factor(m.base_color.x(), m.base_color.y(), m.base_color.z(), 1.0f);
    AlphaMode alpha = m.alpha_mode;
    const bool has_texture = m.texture >= 0 && m.texture < static_cast<int>(topology.textures.size());
    if (has_texture && scene.textures) {
      if (texture_of_image[m.texture] < 0) {
        bool opaque = false;
        texture_of_image[m.texture] = AddTexture(scene, m.texture, buffers, opaque);
        opaque_image[m.texture] = opaque;
      }
      if (opaque_image[m.texture]) alpha = AlphaMode::kOpaque;  // its alpha is 255 wherever it is seen
      material.pbrMetallicRoughness.baseColorTexture.index = texture_of_image[m.texture];
    } else if (has_texture) {
      const Eigen::Vector4f mean = MeanTexel(topology.textures[m.texture]);
      factor.head<3>() = factor.head<3>().cwiseProduct(mean.head<3>());
      if (alpha == AlphaMode::kMask) alpha = AlphaMode::kOpaque;
      if (alpha == AlphaMode::kBlend) factor[3] = mean[3];
    }
    material.pbrMetallicRoughness.baseColorFactor = {factor[0], factor[1], factor[2], factor[3]};
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = RoughnessOfShininess(m.shininess);
    material.alphaMode = alpha == AlphaMode::kOpaque ? "OPAQUE" : alpha == AlphaMode::kMask ? "MASK" : "BLEND";
    material.alphaCutoff = alpha == AlphaMode::kMask ? m.alpha_cutoff : 0.5;  // 0.5: not written
    material.doubleSided = m.double_sided;
    model.materials.push_back(std::move(material));
  }
  return index;
}

/// A morph target as a sparse accessor (count V, no bufferView: zero but at the stored vertices).
int AddSparseTarget(const GltfMorphTarget& target, float scale, float tolerance, BufferBuilder& buffers) {
  const Eigen::Index vertices = target.deltas.cols();
  std::vector<std::uint32_t> indices;
  std::vector<float> values;
  for (Eigen::Index v = 0; v < vertices; ++v) {
    if (target.deltas.col(v).cwiseAbs().maxCoeff() <= tolerance) continue;
    indices.push_back(static_cast<std::uint32_t>(v));
    for (int c = 0; c < 3; ++c) values.push_back(target.deltas(c, v) * scale);
  }
  if (indices.empty()) {  // glTF wants at least one sparse element
    indices.push_back(0);
    for (int c = 0; c < 3; ++c) values.push_back(target.deltas(c, 0) * scale);
  }
  tinygltf::Accessor accessor;
  accessor.name = "morph." + target.name;
  accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  accessor.type = TINYGLTF_TYPE_VEC3;
  accessor.count = static_cast<std::size_t>(vertices);
  // min and max of the expanded accessor: the stored values, and zero when any vertex is left out.
  std::vector<float> bounds = values;
  if (indices.size() < static_cast<std::size_t>(vertices)) bounds.insert(bounds.end(), {0.0f, 0.0f, 0.0f});
  BufferBuilder::SetMinMax(accessor, bounds, 3);
  accessor.sparse.isSparse = true;
  accessor.sparse.count = static_cast<int>(indices.size());
  const std::string name = "morph." + target.name;
  if (vertices <= 65536) {
    std::vector<std::uint16_t> shorts(indices.begin(), indices.end());
    accessor.sparse.indices.bufferView = buffers.AddView(shorts.data(), shorts.size() * 2, name + ".indices");
    accessor.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  } else {
    accessor.sparse.indices.bufferView = buffers.AddView(indices.data(), indices.size() * 4, name + ".indices");
    accessor.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  }
  accessor.sparse.indices.byteOffset = 0;
  accessor.sparse.values.bufferView = buffers.AddView(values.data(), values.size() * sizeof(float), name + ".values");
  accessor.sparse.values.byteOffset = 0;
  buffers.model().accessors.push_back(std::move(accessor));
  return static_cast<int>(buffers.model().accessors.size()) - 1;
}

void AddMesh(const GltfScene& scene, const std::vector<int>& material_index, BufferBuilder& buffers) {
  tinygltf::Model& model = buffers.model();
  const MeshTopology& topology = scene.topology;
  const int vertices = static_cast<int>(scene.positions.cols());
  const float scale = static_cast<float>(scene.metres_per_unit);
  const Eigen::Matrix3Xf normals =
      scene.normals.cols() > 0 ? scene.normals : ComputeVertexNormals(topology, scene.positions);
  std::map<std::string, int> attributes;
  attributes["POSITION"] = buffers.AddFloats(Flatten(scene.positions, scale), TINYGLTF_TYPE_VEC3, 3, "mesh.positions", kArrayBuffer);
  attributes["NORMAL"] = buffers.AddFloats(Flatten(normals, 1.0f), TINYGLTF_TYPE_VEC3, 3, "mesh.normals", kArrayBuffer);
  auto material_of = [&](const MeshPart& part) {
    return part.material >= 0 && part.material < static_cast<int>(material_index.size()) ? material_index[part.material]
                                                                                          : -1;
  };
  auto textured = [&](const MeshPart& part) {
    const int material = material_of(part);
    return material >= 0 && model.materials[material].pbrMetallicRoughness.baseColorTexture.index >= 0;
  };
  if (topology.uvs.cols() == vertices && std::any_of(topology.parts.begin(), topology.parts.end(), textured)) {
    std::vector<float> uvs(2 * std::size_t(vertices));
    for (int v = 0; v < vertices; ++v) {
      uvs[2 * v] = topology.uvs(0, v);
      uvs[2 * v + 1] = 1.0f - topology.uvs(1, v);  // glTF's v runs down from the image's top
    }
    attributes["TEXCOORD_0"] = buffers.AddFloats(uvs, TINYGLTF_TYPE_VEC2, 2, "mesh.uvs", kArrayBuffer);
  }
  std::vector<std::map<std::string, int>> targets;
  tinygltf::Value::Array names;
  for (const GltfMorphTarget& target : scene.morphs) {
    targets.push_back({{"POSITION", AddSparseTarget(target, scale, scene.morph_tolerance, buffers)}});
    names.emplace_back(target.name);
  }

  tinygltf::Mesh mesh;
  mesh.name = scene.name;
  for (std::size_t p = 0; p < topology.parts.size(); ++p) {
    const MeshPart& part = topology.parts[p];
    if (!Drawn(topology, part)) continue;
    tinygltf::Accessor indices;
    indices.name = "mesh.indices." + part.name;
    indices.type = TINYGLTF_TYPE_SCALAR;
    indices.count = part.triangles.size();
    const std::uint32_t largest = *std::max_element(part.triangles.begin(), part.triangles.end());
    indices.minValues = {double(*std::min_element(part.triangles.begin(), part.triangles.end()))};
    indices.maxValues = {double(largest)};
    if (largest < 65535) {  // 65535 is primitive restart, not an index
      std::vector<std::uint16_t> shorts(part.triangles.begin(), part.triangles.end());
      indices.bufferView = buffers.AddView(shorts.data(), shorts.size() * 2, indices.name, kElementArrayBuffer);
      indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    } else {
      indices.bufferView =
          buffers.AddView(part.triangles.data(), part.triangles.size() * 4, indices.name, kElementArrayBuffer);
      indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    }
    model.accessors.push_back(std::move(indices));
    tinygltf::Primitive primitive;
    primitive.attributes = attributes;
    // UVs only where the material samples a texture (elsewhere the validator calls them unused).
    if (!textured(part)) primitive.attributes.erase("TEXCOORD_0");
    primitive.indices = static_cast<int>(model.accessors.size()) - 1;
    primitive.material = material_of(part);
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    primitive.targets = targets;
    mesh.primitives.push_back(std::move(primitive));
  }
  if (!scene.morphs.empty()) {
    mesh.weights.assign(scene.morphs.size(), 0.0);
    mesh.extras = tinygltf::Value(tinygltf::Value::Object{{"targetNames", tinygltf::Value(names)}});
  }
  model.meshes.push_back(std::move(mesh));
}

/// Times f / fps for f < F and the hold key F / fps.
std::vector<float> KeyTimes(int frames, double fps) {
  std::vector<float> times(frames + 1);
  for (int f = 0; f <= frames; ++f) times[f] = static_cast<float>(f / fps);
  return times;
}

void AddChannel(tinygltf::Animation& animation, int input, int output, const std::string& path) {
  tinygltf::AnimationSampler sampler;
  sampler.input = input;
  sampler.output = output;
  sampler.interpolation = "LINEAR";
  animation.samplers.push_back(sampler);
  tinygltf::AnimationChannel channel;
  channel.sampler = static_cast<int>(animation.samplers.size()) - 1;
  channel.target_node = 0;
  channel.target_path = path;
  animation.channels.push_back(channel);
}

void AddAnimation(const GltfScene& scene, BufferBuilder& buffers) {
  const GltfAnimation& a = scene.animation;
  const int frames = a.frames();
  if (frames == 0) return;
  tinygltf::Animation animation;
  animation.name = a.name;
  const int input = buffers.AddFloats(KeyTimes(frames, a.fps), TINYGLTF_TYPE_SCALAR, 1, "animation.times", 0);
  auto frame = [&](int key) { return std::min(key, frames - 1); };  // the hold key repeats the last frame
  if (a.weights.rows() > 0) {
    std::vector<float> weights;
    weights.reserve(std::size_t(frames + 1) * a.weights.cols());
    for (int key = 0; key <= frames; ++key)
      for (Eigen::Index t = 0; t < a.weights.cols(); ++t) weights.push_back(a.weights(frame(key), t));
    const int output = buffers.AddFloats(weights, TINYGLTF_TYPE_SCALAR, 1, "animation.weights", 0);
    AddChannel(animation, input, output, "weights");
  }
  if (!a.pose.empty()) {
    std::vector<float> rotations, translations;
    Eigen::Quaternionf previous = Eigen::Quaternionf::Identity();
    for (int key = 0; key <= frames; ++key) {
      const Eigen::Matrix4f& pose = a.pose[frame(key)];
      Eigen::Quaternionf q(Eigen::Matrix3f(pose.topLeftCorner<3, 3>()));
      q.normalize();
      if (q.dot(previous) < 0) q.coeffs() = -q.coeffs();  // q and −q are one rotation: keep the path short
      previous = q;
      rotations.insert(rotations.end(), {q.x(), q.y(), q.z(), q.w()});
      for (int c = 0; c < 3; ++c) translations.push_back(pose(c, 3) * static_cast<float>(scene.metres_per_unit));
    }
    AddChannel(animation, input, buffers.AddFloats(rotations, TINYGLTF_TYPE_VEC4, 4, "animation.rotations", 0),
               "rotation");
    AddChannel(animation, input, buffers.AddFloats(translations, TINYGLTF_TYPE_VEC3, 3, "animation.translations", 0),
               "translation");
  }
  buffers.model().animations.push_back(std::move(animation));
}

void CheckSizes(const GltfScene& scene) {
  const Eigen::Index vertices = scene.positions.cols();
  assert(scene.topology.vertex_count == vertices);
  assert(scene.normals.cols() == 0 || scene.normals.cols() == vertices);
  for (const auto& target : scene.morphs) assert(target.deltas.cols() == vertices);
  assert(scene.animation.weights.rows() == 0 ||
         scene.animation.weights.cols() == static_cast<Eigen::Index>(scene.morphs.size()));
  assert(scene.animation.weights.rows() == 0 || scene.animation.pose.empty() ||
         static_cast<Eigen::Index>(scene.animation.pose.size()) == scene.animation.weights.rows());
  assert(scene.animation.fps > 0);
  (void)vertices;
}

}  // namespace

std::vector<std::uint8_t> EncodeGlb(const GltfScene& scene) {
  CheckSizes(scene);
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = scene.generator;
  BufferBuilder buffers(model);
  const std::vector<int> material_index = AddMaterials(scene, buffers);
  AddMesh(scene, material_index, buffers);
  AddAnimation(scene, buffers);

  tinygltf::Node node;
  node.name = scene.name;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene gltf_scene;
  gltf_scene.name = scene.name;
  gltf_scene.nodes = {0};
  if (!scene.extras.empty()) {
    tinygltf::Value::Object extras;
    for (const auto& [key, value] : scene.extras) {
      if (const auto* number = std::get_if<double>(&value)) {
        extras[key] = tinygltf::Value(*number);
      } else if (const auto* numbers = std::get_if<std::vector<double>>(&value)) {
        tinygltf::Value::Array array;
        for (double x : *numbers) array.emplace_back(x);
        extras[key] = tinygltf::Value(std::move(array));
      } else {
        extras[key] = tinygltf::Value(std::get<std::string>(value));
      }
    }
    gltf_scene.extras = tinygltf::Value(std::move(extras));
  }
  model.scenes.push_back(gltf_scene);
  model.defaultScene = 0;
  model.buffers[0].data.resize((model.buffers[0].data.size() + 3) & ~std::size_t(3), 0);

  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, out, false, true) || !out)
    throw InputError(scene.name + ".glb", "encoding", "tinygltf could not write the glTF");
  const std::string bytes = out.str();
  return {bytes.begin(), bytes.end()};
}

void WriteGlb(const std::filesystem::path& path, const GltfScene& scene) {
  const std::vector<std::uint8_t> bytes = EncodeGlb(scene);
  base::WriteFileAtomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

namespace {

/// Image data is not decoded when reading a summary: only its presence matters.
bool SkipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

/// The floats of an accessor (count × components), sparse elements applied.
std::vector<float> ReadFloats(const tinygltf::Model& model, int index, const std::string& file) {
  const tinygltf::Accessor& accessor = model.accessors.at(index);
  if (accessor.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
    throw InputError(file, "accessor " + std::to_string(index), "not FLOAT");
  const int components = tinygltf::GetNumComponentsInType(accessor.type);
  std::vector<float> values(accessor.count * components, 0.0f);
  auto bytes_of = [&](int view, std::size_t offset) {
    const tinygltf::BufferView& v = model.bufferViews.at(view);
    return model.buffers.at(v.buffer).data.data() + v.byteOffset + offset;
  };
  if (accessor.bufferView >= 0) {
    const int stride = accessor.ByteStride(model.bufferViews.at(accessor.bufferView));
    const std::uint8_t* base = bytes_of(accessor.bufferView, accessor.byteOffset);
    for (std::size_t i = 0; i < accessor.count; ++i) std::memcpy(&values[i * components], base + i * stride, components * 4);
  }
  if (accessor.sparse.isSparse) {
    const auto& sparse = accessor.sparse;
    const std::uint8_t* indices = bytes_of(sparse.indices.bufferView, sparse.indices.byteOffset);
    const std::uint8_t* stored = bytes_of(sparse.values.bufferView, sparse.values.byteOffset);
    for (int i = 0; i < sparse.count; ++i) {
      std::uint32_t at = 0;
      if (sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
        std::uint16_t s;
        std::memcpy(&s, indices + 2 * i, 2);
        at = s;
      } else if (sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
        std::memcpy(&at, indices + 4 * i, 4);
      } else {
        at = indices[i];
      }
      if (at >= accessor.count) throw InputError(file, "accessor " + std::to_string(index), "sparse index out of range");
      std::memcpy(&values[at * components], stored + std::size_t(i) * components * 4, components * 4);
    }
  }
  return values;
}

Eigen::MatrixXf AsRows(const std::vector<float>& values, int columns) {
  Eigen::MatrixXf m(values.size() / columns, columns);
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (int c = 0; c < columns; ++c) m(r, c) = values[r * columns + c];
  return m;
}

std::string ValueText(const tinygltf::Value& value) {
  if (value.IsString()) return value.Get<std::string>();
  if (value.IsNumber()) {
    char text[64];
    std::snprintf(text, sizeof text, "%.17g", value.GetNumberAsDouble());
    return text;
  }
  if (value.IsBool()) return value.Get<bool>() ? "true" : "false";
  if (value.IsArray()) {
    std::string text;
    for (std::size_t i = 0; i < value.ArrayLen(); ++i) {
      if (i > 0) text.append(",");
      text.append(ValueText(value.Get(int(i))));
    }
    return text;
  }
  return "(" + std::string(value.IsObject() ? "object" : "null") + ")";
}

void SummariseMesh(const tinygltf::Model& model, const std::string& file, GltfSummary& summary) {
  const tinygltf::Mesh& mesh = model.meshes[0];
  if (mesh.extras.Has("targetNames")) {
    const tinygltf::Value& names = mesh.extras.Get("targetNames");
    for (std::size_t i = 0; i < names.ArrayLen(); ++i) summary.target_names.push_back(names.Get(int(i)).Get<std::string>());
  }
  if (mesh.primitives.empty()) return;
  const tinygltf::Primitive& primitive = mesh.primitives[0];
  const auto position = primitive.attributes.find("POSITION");
  if (position == primitive.attributes.end()) throw InputError(file, "mesh 0", "the first primitive has no POSITION");
  const std::vector<float> positions = ReadFloats(model, position->second, file);
  summary.vertex_count = static_cast<int>(positions.size() / 3);
  summary.positions = Eigen::Map<const Eigen::Matrix3Xf>(positions.data(), 3, summary.vertex_count);
  summary.target_count = static_cast<int>(primitive.targets.size());
  for (const auto& target : primitive.targets) {
    const auto offsets = target.find("POSITION");
    if (offsets == target.end()) throw InputError(file, "mesh 0", "a morph target without POSITION");
    const std::vector<float> deltas = ReadFloats(model, offsets->second, file);
    summary.target_deltas.push_back(Eigen::Map<const Eigen::Matrix3Xf>(deltas.data(), 3, deltas.size() / 3));
    const tinygltf::Accessor& accessor = model.accessors[offsets->second];
    summary.target_stored_vertices.push_back(accessor.sparse.isSparse ? accessor.sparse.count : int(accessor.count));
  }
}

void SummariseAnimation(const tinygltf::Model& model, const std::string& file, GltfSummary& summary) {
  const tinygltf::Animation& animation = model.animations[0];
  for (const auto& sampler : animation.samplers) {
    const tinygltf::Accessor& input = model.accessors.at(sampler.input);
    if (!input.maxValues.empty()) summary.animation_duration_s = std::max(summary.animation_duration_s, input.maxValues[0]);
  }
  if (!animation.samplers.empty()) summary.animation_keys = int(model.accessors.at(animation.samplers[0].input).count);
  for (const auto& channel : animation.channels) {
    const std::string node = channel.target_node >= 0 ? model.nodes.at(channel.target_node).name : "?";
    summary.channels.push_back(node + "." + channel.target_path);
    const std::vector<float> output = ReadFloats(model, animation.samplers.at(channel.sampler).output, file);
    if (channel.target_path == "weights" && summary.animation_keys > 0)
      summary.weights = AsRows(output, static_cast<int>(output.size() / summary.animation_keys));
    if (channel.target_path == "rotation") summary.rotations = AsRows(output, 4);
    if (channel.target_path == "translation") summary.translations = AsRows(output, 3);
  }
}

}  // namespace

GltfSummary ReadGlbSummary(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code error;
  const auto size = std::filesystem::file_size(path, error);
  if (error) throw InputError(file, "", error.message());
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(SkipImage, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  if (!loader.LoadBinaryFromFile(&model, &err, &warn, file))
    throw InputError(file, "", "not a readable glTF binary: " + (err.empty() ? warn : err));

  GltfSummary summary;
  summary.bytes = size;
  summary.generator = model.asset.generator;
  summary.nodes = static_cast<int>(model.nodes.size());
  summary.meshes = static_cast<int>(model.meshes.size());
  for (const auto& mesh : model.meshes) summary.primitives += static_cast<int>(mesh.primitives.size());
  summary.materials = static_cast<int>(model.materials.size());
  summary.textures = static_cast<int>(model.textures.size());
  summary.images = static_cast<int>(model.images.size());
  for (const auto& image : model.images) {
    GltfSummary::ImageData data{image.name, image.mimeType, {}};
    if (image.bufferView >= 0) {
      const tinygltf::BufferView& view = model.bufferViews.at(image.bufferView);
      const auto* begin = model.buffers.at(view.buffer).data.data() + view.byteOffset;
      data.bytes.assign(begin, begin + view.byteLength);
    }
    summary.image_data.push_back(std::move(data));
  }
  for (const auto& material : model.materials) {
    summary.alpha_modes.push_back(material.alphaMode);
    summary.textured.push_back(material.pbrMetallicRoughness.baseColorTexture.index >= 0);
  }
  if (!model.meshes.empty()) SummariseMesh(model, file, summary);
  summary.animations = static_cast<int>(model.animations.size());
  if (!model.animations.empty()) SummariseAnimation(model, file, summary);
  if (!model.scenes.empty() && model.scenes[0].extras.IsObject())
    for (const auto& key : model.scenes[0].extras.Keys()) summary.extras[key] = ValueText(model.scenes[0].extras.Get(key));
  for (const auto& view : model.bufferViews)
    summary.view_bytes[view.name.substr(0, view.name.find('.'))] += view.byteLength;
  return summary;
}

}  // namespace viaface::render
