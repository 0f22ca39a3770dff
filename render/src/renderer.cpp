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

float LinearToSrgb(float c) {
  c = std::clamp(c, 0.0f, 1.0f);
  return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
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
  GLuint program = 0, vao = 0, position_vbo = 0, normal_vbo = 0, uv_vbo = 0, index_buffer = 0;
  GLuint msaa_fbo = 0, msaa_color = 0, msaa_depth = 0;    // samples > 1 only
  GLuint resolve_fbo = 0, resolve_color = 0, resolve_depth = 0;
  std::vector<GLuint> textures;  // one per topology texture
  struct DrawPart {
    int material;
    GLsizei index_count;
    std::size_t index_offset_bytes;
  };
  std::vector<DrawPart> draw_parts;
  struct Uniforms {
    GLint model_view, normal_matrix, projection, base_color, specular, shininess, wrap, two_sided, use_texture,
        texture;
  } uniforms{};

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

  void CreateProgram() {
    const GLuint vs = CompileShader(GL_VERTEX_SHADER, kSkinVertexShader, "vertex");
    const GLuint fs = CompileShader(GL_FRAGMENT_SHADER, kSkinFragmentShader, "fragment");
    program = glCreateProgram();
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[2048] = {};
      glGetProgramInfoLog(program, sizeof log, nullptr, log);
      throw InputError(std::string("OpenGL: linking the shader program: ") + log);
    }
    auto location = [&](const char* name) { return glGetUniformLocation(program, name); };
    uniforms = {location("u_model_view"), location("u_normal_matrix"), location("u_projection"),
                location("u_base_color"), location("u_specular"),      location("u_shininess"),
                location("u_wrap"),       location("u_two_sided"),     location("u_use_texture"),
                location("u_texture")};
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

    std::vector<std::uint32_t> indices;
    for (const MeshPart& part : topology.parts) {
      if (IsHidden(topology, part) || part.triangles.empty()) continue;
      draw_parts.push_back({part.material, GLsizei(part.triangles.size()), indices.size() * sizeof(std::uint32_t)});
      indices.insert(indices.end(), part.triangles.begin(), part.triangles.end());
    }
    // Largest parts first: the skin then hides most of the mouth and eye sockets behind it, and
    // llvmpipe's early depth test skips shading blocks that are already covered.
    std::stable_sort(draw_parts.begin(), draw_parts.end(),
                     [](const DrawPart& a, const DrawPart& b) { return a.index_count > b.index_count; });
    glGenBuffers(1, &index_buffer);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, index_buffer);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(indices.size() * sizeof(std::uint32_t)), indices.data(),
                 GL_STATIC_DRAW);
    glBindVertexArray(0);
    CheckGl("creating vertex buffers");
  }

  void CreateTextures() {
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    for (const Image& image : topology.textures) {
      assert(image.width > 0 && image.height > 0 && image.rgb.size() == std::size_t(3) * image.width * image.height);
      GLuint texture = 0;
      glGenTextures(1, &texture);
      glBindTexture(GL_TEXTURE_2D, texture);
      // Image rows are top-down, so t = 0 is the top row; the shader samples (u, 1 − v).
      glTexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8, image.width, image.height, 0, GL_RGB, GL_UNSIGNED_BYTE,
                   image.rgb.data());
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
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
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
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, width, height);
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
      const GLuint buffers[] = {position_vbo, normal_vbo, uv_vbo, index_buffer};
      glDeleteBuffers(4, buffers);
      glDeleteVertexArrays(1, &vao);
      glDeleteProgram(program);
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
  for (const MeshPart& part : topology.parts) {
    assert(part.material >= 0 && std::size_t(part.material) < topology.materials.size());
    assert(part.triangles.size() % 3 == 0);
    for (const std::uint32_t v : part.triangles) assert(v < std::uint32_t(topology.vertex_count));
  }
  for (const Material& material : topology.materials)
    assert(material.texture < 0 || std::size_t(material.texture) < topology.textures.size());
  KeepFreedMemoryForReuse();
  State& s = *state_;
  s.topology = topology;
  s.options = options;
  try {
    s.CreateContext();
    s.CreateProgram();
    s.CreateBuffers();
    s.CreateTextures();
    s.CreateFramebuffers();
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
  glClearColor(LinearToSrgb(s.options.background.x()), LinearToSrgb(s.options.background.y()),
               LinearToSrgb(s.options.background.z()), 1.0f);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);

  const Eigen::Matrix4f model_view = s.camera.view * pose;
  const Eigen::Matrix3f normal_matrix = model_view.topLeftCorner<3, 3>();
  glUseProgram(s.program);
  glUniformMatrix4fv(s.uniforms.model_view, 1, GL_FALSE, model_view.data());
  glUniformMatrix3fv(s.uniforms.normal_matrix, 1, GL_FALSE, normal_matrix.data());
  glUniformMatrix4fv(s.uniforms.projection, 1, GL_FALSE, s.camera.projection.data());
  glUniform1i(s.uniforms.texture, 0);
  glActiveTexture(GL_TEXTURE0);
  const bool has_uvs = s.uv_vbo != 0;
  glBindVertexArray(s.vao);
  for (const State::DrawPart& part : s.draw_parts) {
    const Material& material = s.topology.materials[part.material];
    const bool textured = has_uvs && material.texture >= 0;
    glUniform3fv(s.uniforms.base_color, 1, material.base_color.data());
    glUniform1f(s.uniforms.specular, material.specular * (std::max(material.shininess, 1.0f) + 8) / 8);
    glUniform1f(s.uniforms.shininess, std::max(material.shininess, 1.0f));
    glUniform1f(s.uniforms.wrap, material.wrap);
    glUniform1i(s.uniforms.two_sided, material.double_sided);
    glUniform1i(s.uniforms.use_texture, textured);
    if (textured) glBindTexture(GL_TEXTURE_2D, s.textures[material.texture]);
    if (s.options.cull_back_faces && !material.double_sided) {
      glEnable(GL_CULL_FACE);
      glCullFace(GL_BACK);
    } else {
      glDisable(GL_CULL_FACE);
    }
    glDrawElements(GL_TRIANGLES, part.index_count, GL_UNSIGNED_INT,
                   reinterpret_cast<const void*>(part.index_offset_bytes));
  }
  glBindVertexArray(0);

  if (s.samples > 1) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, s.msaa_fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, s.resolve_fbo);
    glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  glBindFramebuffer(GL_READ_FRAMEBUFFER, s.resolve_fbo);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, s.rgba.data());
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
