#include "viaface/render/renderer.h"

// GL entry points: libOSMesa exports the whole GL API itself (glapi dispatch stubs that
// forward to the current context), so core functions are called directly with prototypes
// from glext.h and resolved at link time against -lOSMesa alone. OSMesaGetProcAddress
// returns working pointers too, but is not needed; never link libGL beside OSMesa.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/glext.h>
#include <malloc.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <mutex>
#include <string>
#include <vector>

#include "shaders.h"
#include "texture_bleeding.h"
#include "viaface/base/error.h"

namespace viaface::render {

namespace {

// llvmpipe frees and reallocates its large per-frame buffers (vertex outputs, scene bins) on
// every frame. With glibc's defaults those come from mmap or from heap top that free() trims
// back to the kernel, so every frame page-faults them in again: measured on this 2-core VM,
// that doubled the CPU time of a 10k-triangle frame (19 → 11 ms at 640 × 480). Keeping freed
// memory in the heap fixes it; the cost is a process that gives memory back less eagerly.
void KeepFreedMemoryForReuse() {
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);   // glibc's maximum on 64-bit
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
  });
}

bool IsHidden(const MeshTopology& topology, const MeshPart& part) {
  return part.name == "hidden" || topology.materials[part.material].name == "hidden";
}

std::string Quoted(const std::string& name) { return "'" + name + "'"; }

// Checks what the GL upload would otherwise read out of bounds or silently misdraw.
void ValidateTopology(const MeshTopology& topology) {
  for (std::size_t t = 0; t < topology.textures.size(); ++t) {
    const Image& image = topology.textures[t];
    const std::string place = "texture " + std::to_string(t);
    const std::size_t texels = std::size_t(std::max(image.width, 0)) * std::size_t(std::max(image.height, 0));
    if (image.width <= 0 || image.height <= 0)
      throw InputError("", place, "size " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                                      " is empty");
    if (image.rgb.size() != 3 * texels)
      throw InputError("", place, "rgb holds " + std::to_string(image.rgb.size()) + " bytes, not " +
                                      std::to_string(3 * texels) + " (" + std::to_string(image.width) + "x" +
                                      std::to_string(image.height) + "x3)");
    if (image.has_alpha() && image.alpha.size() != texels)
      throw InputError("", place, "alpha holds " + std::to_string(image.alpha.size()) + " bytes, not " +
                                      std::to_string(texels) + " (" + std::to_string(image.width) + "x" +
                                      std::to_string(image.height) + ", or empty for opaque)");
  }
  for (std::size_t m = 0; m < topology.materials.size(); ++m) {
    const Material& material = topology.materials[m];
    if (material.texture < -1 || material.texture >= int(topology.textures.size()))
      throw InputError("", "material " + std::to_string(m) + " " + Quoted(material.name),
                       "texture index " + std::to_string(material.texture) + " is out of range (the topology has " +
                           std::to_string(topology.textures.size()) + " textures; -1 for none)");
  }
  for (const MeshPart& part : topology.parts) {
    if (part.material < 0 || std::size_t(part.material) >= topology.materials.size())
      throw InputError("", "part " + Quoted(part.name),
                       "material index " + std::to_string(part.material) + " is out of range (the topology has " +
                           std::to_string(topology.materials.size()) + " materials)");
    if (part.triangles.size() % 3 != 0)
      throw InputError("", "part " + Quoted(part.name),
                       std::to_string(part.triangles.size()) + " triangle indices are not a multiple of 3");
    for (const std::uint32_t v : part.triangles)
      if (v >= std::uint32_t(topology.vertex_count))
        throw InputError("", "part " + Quoted(part.name),
                         "vertex index " + std::to_string(v) + " is out of range (vertex_count " +
                             std::to_string(topology.vertex_count) + ")");
  }
  const auto occlusion_size = topology.occlusion.size();
  if (occlusion_size != 0 && occlusion_size != topology.vertex_count)
    throw InputError("", "occlusion",
                     std::to_string(occlusion_size) + " values for " + std::to_string(topology.vertex_count) +
                         " vertices (one per vertex, or none)");
}

std::string GlErrorName(GLenum error) {
  switch (error) {
    case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
    case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
    case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
    default: return "GL error " + std::to_string(error);
  }
}

void CheckGl(const char* where) {
  const GLenum error = glGetError();
  if (error != GL_NO_ERROR) throw InputError(std::string("OpenGL: ") + where + ": " + GlErrorName(error));
}

GLuint CompileShader(GLenum type, const char* source, const char* name) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    glDeleteShader(shader);
    throw InputError(std::string("OpenGL: compiling the ") + name + " shader: " + log);
  }
  return shader;
}

}  // namespace

struct Renderer::State {
  MeshTopology topology;
  RenderOptions options;
  Camera camera;
  bool framed = false;
  int samples = 1;
  std::string gl_description;

  OSMesaContext context = nullptr;
  std::vector<std::uint8_t> dummy_buffer;  // OSMesa wants a colour buffer to make current; we draw into FBOs
  GLuint vao = 0, position_vbo = 0, normal_vbo = 0, uv_vbo = 0, occlusion_vbo = 0, index_buffer = 0;
  GLuint msaa_fbo = 0, msaa_color = 0, msaa_depth = 0;    // samples > 1 only
  GLuint resolve_fbo = 0, resolve_color = 0, resolve_depth = 0;
  std::vector<GLuint> textures;  // one per topology texture
  struct Program {
    GLuint id = 0;
    GLint model_view = -1, normal_matrix = -1, projection = -1, base_color = -1, specular = -1, shininess = -1,
          wrap = -1, two_sided = -1, use_texture = -1, alpha_cutoff = -1, texture = -1;
  };
  Program programs[4];  // by AlphaVariant; made only for the variants some part uses
  struct DrawPart {
    int part;  // index into topology.parts
    int material;
    AlphaVariant variant;
    GLsizei index_count;
    std::size_t index_offset_bytes;
  };
  std::vector<DrawPart> depth_parts;  // pass 1: opaque and mask, writing depth
  std::vector<DrawPart> blend_parts;  // pass 2: blended, depth tested but not written
  bool triangles_sorted = false;

  std::vector<std::uint8_t> rgba;  // read-back, bottom-up
  Image image;

  void MakeCurrent() {
    if (OSMesaGetCurrentContext() == context) return;
    if (!OSMesaMakeCurrent(context, dummy_buffer.data(), GL_UNSIGNED_BYTE, 1, 1))
      throw InputError("OSMesa: OSMesaMakeCurrent failed");
  }

  void CreateContext() {
    // Core profile: llvmpipe in Mesa 22 offers 4.5; older Mesa stops at 3.3.
    for (const auto& [major, minor] : {std::pair{4, 5}, std::pair{3, 3}}) {
      const int attributes[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                                OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                                OSMESA_CONTEXT_MAJOR_VERSION, major, OSMESA_CONTEXT_MINOR_VERSION, minor, 0};
      context = OSMesaCreateContextAttribs(attributes, nullptr);
      if (context != nullptr) break;
    }
    if (context == nullptr)
      throw InputError(
          "OSMesa: cannot create an OpenGL core-profile context (asked for 4.5, then 3.3); is libOSMesa "
          "(Mesa llvmpipe) installed, and is GALLIUM_DRIVER unset or 'llvmpipe'?");
    dummy_buffer.assign(4, 0);
    MakeCurrent();
    const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    if (version == nullptr)
      throw InputError("OSMesa: the context answers no GL_VERSION (GL calls are not reaching it; is libGL linked?)");
    gl_description = std::string(version) + " / " + (renderer ? renderer : "?");
  }

  // The variant a material is drawn with: kBlend and kMask need a texture with alpha (and uvs
  // to sample it), else they are opaque.
  AlphaVariant VariantOf(const Material& material) const {
    const bool has_alpha = uv_vbo != 0 && material.texture >= 0 && topology.textures[material.texture].has_alpha();
    if (!has_alpha || material.alpha_mode == AlphaMode::kOpaque) return AlphaVariant::kOpaque;
    if (material.alpha_mode == AlphaMode::kBlend) return AlphaVariant::kBlend;
    return samples > 1 ? AlphaVariant::kCoverage : AlphaVariant::kTest;
  }

  void CreateProgram(AlphaVariant variant) {
    Program& program = programs[int(variant)];
    if (program.id != 0) return;
    const std::string fragment_source = SkinFragmentShader(variant);
    const GLuint vs = CompileShader(GL_VERTEX_SHADER, kSkinVertexShader, "vertex");
    const GLuint fs = CompileShader(GL_FRAGMENT_SHADER, fragment_source.c_str(), "fragment");
    program.id = glCreateProgram();
    glAttachShader(program.id, vs);
    glAttachShader(program.id, fs);
    glLinkProgram(program.id);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(program.id, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[2048] = {};
      glGetProgramInfoLog(program.id, sizeof log, nullptr, log);
      throw InputError(std::string("OpenGL: linking the shader program: ") + log);
    }
    auto location = [&](const char* name) { return glGetUniformLocation(program.id, name); };
    program.model_view = location("u_model_view");
    program.normal_matrix = location("u_normal_matrix");
    program.projection = location("u_projection");
    program.base_color = location("u_base_color");
    program.specular = location("u_specular");
    program.shininess = location("u_shininess");
    program.wrap = location("u_wrap");
    program.two_sided = location("u_two_sided");
    program.use_texture = location("u_use_texture");
    program.alpha_cutoff = location("u_alpha_cutoff");
    program.texture = location("u_texture");
    glUseProgram(program.id);
    glUniform1i(program.texture, 0);
    glUseProgram(0);
  }

  void CreateBuffers() {
    const auto vertex_bytes = GLsizeiptr(sizeof(float) * 3 * topology.vertex_count);
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glGenBuffers(1, &position_vbo);
    glBindBuffer(GL_ARRAY_BUFFER, position_vbo);
    glBufferData(GL_ARRAY_BUFFER, vertex_bytes, nullptr, GL_STREAM_DRAW);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(0);
    glGenBuffers(1, &normal_vbo);
    glBindBuffer(GL_ARRAY_BUFFER, normal_vbo);
    glBufferData(GL_ARRAY_BUFFER, vertex_bytes, nullptr, GL_STREAM_DRAW);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(1);
    if (topology.uvs.cols() == topology.vertex_count && topology.vertex_count > 0) {
      glGenBuffers(1, &uv_vbo);
      glBindBuffer(GL_ARRAY_BUFFER, uv_vbo);
      glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(sizeof(float) * 2 * topology.vertex_count), topology.uvs.data(),
                   GL_STATIC_DRAW);
      glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
      glEnableVertexAttribArray(2);
    } else {
      glVertexAttrib2f(2, 0.0f, 0.0f);
    }
    // Occlusion: a buffer when baked, else the constant 1 (the current value of a disabled
    // attribute array; context state, so set once for this renderer's own context).
    if (topology.occlusion.size() > 0) {
      const Eigen::VectorXf occlusion = topology.occlusion.cwiseMax(0.0f).cwiseMin(1.0f);
      glGenBuffers(1, &occlusion_vbo);
      glBindBuffer(GL_ARRAY_BUFFER, occlusion_vbo);
      glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(sizeof(float) * topology.vertex_count), occlusion.data(),
                   GL_STATIC_DRAW);
      glVertexAttribPointer(3, 1, GL_FLOAT, GL_FALSE, 0, nullptr);
      glEnableVertexAttribArray(3);
    } else {
      glVertexAttrib1f(3, 1.0f);
    }

    std::vector<std::uint32_t> indices;
    for (std::size_t p = 0; p < topology.parts.size(); ++p) {
      const MeshPart& part = topology.parts[p];
      if (IsHidden(topology, part) || part.triangles.empty()) continue;
      const AlphaVariant variant = VariantOf(topology.materials[part.material]);
      (variant == AlphaVariant::kBlend ? blend_parts : depth_parts)
          .push_back({int(p), part.material, variant, GLsizei(part.triangles.size()),
                      indices.size() * sizeof(std::uint32_t)});
      indices.insert(indices.end(), part.triangles.begin(), part.triangles.end());
    }
    // Pass 1 by draw_order; within one draw_order opaque parts before mask parts and larger parts
    // first (order there changes only which of two coincident surfaces wins, and this way the skin
    // hides most of the mouth and eye sockets first, so llvmpipe's early depth test skips shading
    // blocks that are already covered). Pass 2 by draw_order alone, ties in topology order.
    const auto draw_order = [&](const DrawPart& part) { return topology.materials[part.material].draw_order; };
    std::stable_sort(depth_parts.begin(), depth_parts.end(), [&](const DrawPart& a, const DrawPart& b) {
      if (draw_order(a) != draw_order(b)) return draw_order(a) < draw_order(b);
      const bool a_mask = a.variant != AlphaVariant::kOpaque, b_mask = b.variant != AlphaVariant::kOpaque;
      if (a_mask != b_mask) return b_mask;
      return a.index_count > b.index_count;
    });
    std::stable_sort(blend_parts.begin(), blend_parts.end(),
                     [&](const DrawPart& a, const DrawPart& b) { return draw_order(a) < draw_order(b); });
    for (const auto* parts : {&depth_parts, &blend_parts})
      for (const DrawPart& part : *parts) CreateProgram(part.variant);
    glGenBuffers(1, &index_buffer);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, index_buffer);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(indices.size() * sizeof(std::uint32_t)), indices.data(),
                 GL_STATIC_DRAW);
    glBindVertexArray(0);
    CheckGl("creating vertex buffers");
  }

  // Reorders each part's triangles by the view depth of their centres in this frame. Pass 1:
  // runs of kDepthSortRun consecutive triangles (neighbours in the mesh, so llvmpipe's vertex
  // cache still works), nearest run first, so the surface facing the camera is drawn before what
  // it hides (the back of the head, the inside of the mouth) and the early depth test skips
  // shading those (measured: 15–25 % less CPU time for a 41k-triangle head at 640 × 480;
  // sorting single triangles costs more in vertex work than it saves). Pass 2: single
  // triangles, farthest first, the painter's order for overlapping hair cards. Done once: speech
  // and head motion move the mesh too little to spoil the order much, and in pass 1 any order is
  // correct.
  void SortTrianglesByDepth(const Eigen::Matrix3Xf& positions, const Eigen::Matrix4f& model_view) {
    constexpr std::size_t kDepthSortRun = 16;
    const Eigen::RowVectorXf depth =  // view-space z (the camera looks down −z: larger is nearer)
        (model_view.row(2).head<3>() * positions).array() + model_view(2, 3);
    std::vector<std::uint32_t> order, sorted;
    std::vector<float> key;
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, index_buffer);
    for (const auto* parts : {&depth_parts, &blend_parts})
      for (const DrawPart& draw_part : *parts) {
        const bool near_first = parts == &depth_parts;
        const std::size_t run = near_first ? kDepthSortRun : 1;
        const std::vector<std::uint32_t>& triangles = topology.parts[draw_part.part].triangles;
        const std::size_t count = triangles.size() / 3, runs = (count + run - 1) / run;
        key.assign(runs, 0.0f);
        for (std::size_t t = 0; t < count; ++t)
          key[t / run] += depth[triangles[3 * t]] + depth[triangles[3 * t + 1]] + depth[triangles[3 * t + 2]];
        for (std::size_t r = 0; r < runs; ++r) key[r] /= float(std::min(run, count - r * run));
        order.resize(runs);
        for (std::size_t r = 0; r < runs; ++r) order[r] = std::uint32_t(r);
        std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
          return near_first ? key[a] > key[b] : key[a] < key[b];
        });
        sorted.clear();
        for (const std::uint32_t r : order)
          sorted.insert(sorted.end(), triangles.begin() + 3 * r * run,
                        triangles.begin() + 3 * std::min(count, (r + 1) * run));
        glBufferSubData(GL_ELEMENT_ARRAY_BUFFER, GLintptr(draw_part.index_offset_bytes),
                        GLsizeiptr(sorted.size() * sizeof(std::uint32_t)), sorted.data());
      }
    triangles_sorted = true;
  }

  void CreateTextures() {
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    for (const Image& image : topology.textures) {
      GLuint texture = 0;
      glGenTextures(1, &texture);
      glBindTexture(GL_TEXTURE_2D, texture);
      // Image rows are top-down, so t = 0 is the top row; the shader samples (u, 1 − v). sRGB
      // formats: the sampler decodes RGB to linear (alpha stays linear), before filtering, and
      // Mesa builds the mipmaps in linear light too (a test checks it).
      if (image.has_alpha()) {
        const std::vector<std::uint8_t> rgba = RgbaWithBledColour(image);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, image.width, image.height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                     rgba.data());
      } else {
        glTexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8, image.width, image.height, 0, GL_RGB, GL_UNSIGNED_BYTE,
                     image.rgb.data());
      }
      glGenerateMipmap(GL_TEXTURE_2D);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      textures.push_back(texture);
    }
    CheckGl("creating textures");
  }

  void CreateFramebuffers() {
    const int width = options.width, height = options.height;
    GLint max_size = 0, max_samples = 1;
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    if (width > max_size || height > max_size)
      throw InputError("OpenGL: image size " + std::to_string(width) + "x" + std::to_string(height) +
                        " exceeds the driver's limit of " + std::to_string(max_size));
    samples = std::clamp(options.samples, 1, std::max(1, max_samples));

    auto check_complete = [](const char* which) {
      const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
      if (status != GL_FRAMEBUFFER_COMPLETE)
        throw InputError(std::string("OpenGL: the ") + which + " framebuffer is incomplete (status " +
                          std::to_string(status) + ")");
    };
    glGenFramebuffers(1, &resolve_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, resolve_fbo);
    glGenRenderbuffers(1, &resolve_color);
    glBindRenderbuffer(GL_RENDERBUFFER, resolve_color);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_SRGB8_ALPHA8, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolve_color);
    if (samples == 1) {  // draw straight into the single-sample buffer
      glGenRenderbuffers(1, &resolve_depth);
      glBindRenderbuffer(GL_RENDERBUFFER, resolve_depth);
      glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, resolve_depth);
    }
    check_complete("read-back");
    if (samples > 1) {
      glGenFramebuffers(1, &msaa_fbo);
      glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo);
      glGenRenderbuffers(1, &msaa_color);
      glBindRenderbuffer(GL_RENDERBUFFER, msaa_color);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_SRGB8_ALPHA8, width, height);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, msaa_color);
      glGenRenderbuffers(1, &msaa_depth);
      glBindRenderbuffer(GL_RENDERBUFFER, msaa_depth);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, width, height);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, msaa_depth);
      check_complete("multisample");
    }
    CheckGl("creating framebuffers");
    rgba.resize(std::size_t(4) * width * height);
    image.width = width;
    image.height = height;
    image.rgb.assign(std::size_t(3) * width * height, 0);
  }

  void Destroy() {
    if (context == nullptr) return;
    if (OSMesaMakeCurrent(context, dummy_buffer.data(), GL_UNSIGNED_BYTE, 1, 1)) {
      glDeleteTextures(GLsizei(textures.size()), textures.data());
      const GLuint buffers[] = {position_vbo, normal_vbo, uv_vbo, occlusion_vbo, index_buffer};
      glDeleteBuffers(5, buffers);
      glDeleteVertexArrays(1, &vao);
      for (const Program& program : programs) glDeleteProgram(program.id);
      const GLuint framebuffers[] = {msaa_fbo, resolve_fbo};
      glDeleteFramebuffers(2, framebuffers);
      const GLuint renderbuffers[] = {msaa_color, msaa_depth, resolve_color, resolve_depth};
      glDeleteRenderbuffers(4, renderbuffers);
    }
    OSMesaDestroyContext(context);
    context = nullptr;
  }
};

Renderer::Renderer(const MeshTopology& topology, const RenderOptions& options) : state_(std::make_unique<State>()) {
  assert(options.width > 0 && options.height > 0 && options.fov_deg > 0 && options.fov_deg < 180);
  assert(topology.vertex_count >= 0);
  ValidateTopology(topology);
  KeepFreedMemoryForReuse();
  State& s = *state_;
  s.topology = topology;
  s.options = options;
  try {
    s.CreateContext();
    s.CreateFramebuffers();  // first: the shader variant of mask parts depends on the samples
    s.CreateBuffers();
    s.CreateTextures();
  } catch (...) {
    s.Destroy();
    throw;
  }
}

Renderer::~Renderer() { state_->Destroy(); }

void Renderer::FrameCamera(const Eigen::Matrix3Xf& positions) { FrameCamera(ComputeBounds(positions)); }

void Renderer::FrameCamera(const Eigen::AlignedBox3f& box) {
  State& s = *state_;
  CameraFraming framing;
  framing.fov_deg = s.options.fov_deg;
  framing.aspect = float(s.options.width) / float(s.options.height);
  framing.yaw_deg = s.options.yaw_deg;
  framing.pitch_deg = s.options.pitch_deg;
  framing.margin = s.options.frame_margin;
  s.camera = FrameBox(box, framing);
  s.framed = true;
}

const Image& Renderer::Render(const Eigen::Matrix3Xf& positions, const Eigen::Matrix4f& pose) {
  State& s = *state_;
  assert(positions.cols() == s.topology.vertex_count);
  if (!s.framed) FrameCamera(positions);
  s.MakeCurrent();
  const int width = s.options.width, height = s.options.height;

  const Eigen::Matrix3Xf normals = ComputeVertexNormals(s.topology, positions);
  const auto vertex_bytes = GLsizeiptr(sizeof(float) * 3 * s.topology.vertex_count);
  glBindBuffer(GL_ARRAY_BUFFER, s.position_vbo);
  glBufferSubData(GL_ARRAY_BUFFER, 0, vertex_bytes, positions.data());
  glBindBuffer(GL_ARRAY_BUFFER, s.normal_vbo);
  glBufferSubData(GL_ARRAY_BUFFER, 0, vertex_bytes, normals.data());

  glBindFramebuffer(GL_FRAMEBUFFER, s.samples > 1 ? s.msaa_fbo : s.resolve_fbo);
  glViewport(0, 0, width, height);
  glEnable(GL_FRAMEBUFFER_SRGB);  // shaders write linear RGB; clear, blend and resolve in linear too
  glClearColor(s.options.background.x(), s.options.background.y(), s.options.background.z(), 1.0f);
  glClearDepth(1.0);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);

  const Eigen::Matrix4f model_view = s.camera.view * pose;
  const Eigen::Matrix3f normal_matrix = model_view.topLeftCorner<3, 3>();
  if (!s.triangles_sorted) s.SortTrianglesByDepth(positions, model_view);
  for (const State::Program& program : s.programs) {
    if (program.id == 0) continue;
    glUseProgram(program.id);
    glUniformMatrix4fv(program.model_view, 1, GL_FALSE, model_view.data());
    glUniformMatrix3fv(program.normal_matrix, 1, GL_FALSE, normal_matrix.data());
    glUniformMatrix4fv(program.projection, 1, GL_FALSE, s.camera.projection.data());
  }
  glActiveTexture(GL_TEXTURE0);
  glBindVertexArray(s.vao);
  GLuint current_program = 0;
  auto draw = [&](const State::DrawPart& part) {
    const Material& material = s.topology.materials[part.material];
    const State::Program& program = s.programs[int(part.variant)];
    if (program.id != current_program) glUseProgram(current_program = program.id);
    const bool textured = s.uv_vbo != 0 && material.texture >= 0;
    glUniform3fv(program.base_color, 1, material.base_color.data());
    glUniform1f(program.specular, material.specular * (std::max(material.shininess, 1.0f) + 8) / 8);
    glUniform1f(program.shininess, std::max(material.shininess, 1.0f));
    glUniform1f(program.wrap, material.wrap);
    glUniform1i(program.two_sided, material.double_sided);
    glUniform1i(program.use_texture, textured);
    if (program.alpha_cutoff >= 0) glUniform1f(program.alpha_cutoff, material.alpha_cutoff);
    if (textured) glBindTexture(GL_TEXTURE_2D, s.textures[material.texture]);
    if (s.options.cull_back_faces && !material.double_sided) {
      glEnable(GL_CULL_FACE);
      glCullFace(GL_BACK);
    } else {
      glDisable(GL_CULL_FACE);
    }
    if (part.variant == AlphaVariant::kCoverage) glEnable(GL_SAMPLE_ALPHA_TO_COVERAGE);
    glDrawElements(GL_TRIANGLES, part.index_count, GL_UNSIGNED_INT,
                   reinterpret_cast<const void*>(part.index_offset_bytes));
    if (part.variant == AlphaVariant::kCoverage) glDisable(GL_SAMPLE_ALPHA_TO_COVERAGE);
  };
  // Pass 1: opaque and mask parts write depth. Pass 2: blended parts over them, in draw_order,
  // hidden where an opaque part is in front, each other's depth not written.
  glDisable(GL_BLEND);
  for (const State::DrawPart& part : s.depth_parts) draw(part);
  if (!s.blend_parts.empty()) {
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    for (const State::DrawPart& part : s.blend_parts) draw(part);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
  }
  glBindVertexArray(0);

  if (s.samples > 1) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, s.msaa_fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, s.resolve_fbo);
    glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  glBindFramebuffer(GL_READ_FRAMEBUFFER, s.resolve_fbo);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, s.rgba.data());  // sRGB bytes, unconverted
  CheckGl("rendering a frame");

  // OpenGL rows are bottom-up; Image rows are top-down.
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* src = s.rgba.data() + std::size_t(4) * width * (height - 1 - y);
    std::uint8_t* dst = s.image.rgb.data() + std::size_t(3) * width * y;
    for (int x = 0; x < width; ++x) {
      dst[3 * x] = src[4 * x];
      dst[3 * x + 1] = src[4 * x + 1];
      dst[3 * x + 2] = src[4 * x + 2];
    }
  }
  return s.image;
}

const Camera& Renderer::camera() const { return state_->camera; }
const RenderOptions& Renderer::options() const { return state_->options; }
int Renderer::samples() const { return state_->samples; }
std::string Renderer::GlDescription() const { return state_->gl_description; }

}  // namespace viaface::render
