#include "shaders.h"

namespace viaface::render {

const char* const kSkinVertexShader = R"glsl(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in float a_occlusion;  // baked ambient occlusion, 1 = open
uniform mat4 u_model_view;   // pose then camera
uniform mat3 u_normal_matrix;  // rotation part of u_model_view (rigid: no inverse-transpose needed)
uniform mat4 u_projection;
out vec3 v_normal;    // view space
out vec2 v_uv;
out float v_occlusion;
void main() {
  vec4 p = u_model_view * vec4(a_position, 1.0);
  v_normal = u_normal_matrix * a_normal;
  v_uv = a_uv;
  v_occlusion = a_occlusion;
  gl_Position = u_projection * p;
}
)glsl";

namespace {

// Lights live in view space. llvmpipe shades whole 4 × 4 blocks, so with a face's small
// triangles every fragment costs several shader runs; the shader is kept lean for that:
// - the view vector is taken as +z (the default 18° field of view bends it by at most 9°),
//   so the key light's half vector is a constant;
// - only the key light has a specular lobe; fill and rim are diffuse;
// - the output is linear: the framebuffer is GL_SRGB8_ALPHA8 with GL_FRAMEBUFFER_SRGB on, so
//   the sRGB encoding, blending and the multisample resolve happen in linear light.
// Wrapped diffuse: (n·l + w) / (1 + w), the cheap stand-in for subsurface scattering used in
// real-time skin (GPU Gems 1, ch. 16). The specular lobe is normalised by (s + 8) / 8
// (Blinn–Phong energy normalisation, Akenine-Möller et al., Real-Time Rendering) so changing
// shininess does not change the highlight's total energy much.
// Baked occlusion scales ambient and diffuse light; specular by its square, so a cavity (the
// mouth behind the teeth) has no highlights.
// Three-point light as in audiovisual speech recordings: a warm key from the upper front left,
// a cooler fill from the right at half the key, a rim from behind and above that only lights
// the silhouette. Sized so that skin of albedo sRGB (220, 170, 150) stays below 255 in its
// diffuse light (front, key-facing: ≈ sRGB 225 red) while the side away from the key falls to
// about half the light.
const char* const kFragmentShaderBody = R"glsl(
in vec3 v_normal;
in vec2 v_uv;
in float v_occlusion;
uniform vec3 u_base_color;  // linear RGB
uniform float u_specular;   // already times (shininess + 8) / 8
uniform float u_shininess;
uniform float u_wrap;
uniform bool u_two_sided;
uniform bool u_use_texture;
uniform float u_alpha_cutoff;
uniform sampler2D u_texture;  // sRGB texture: samples come back linear (alpha linear)
out vec4 o_color;

const vec3 kKeyDir = vec3(-0.4594, 0.5615, 0.7146);   // normalize(-0.45, 0.55, 0.70)
const vec3 kKeyHalf = vec3(-0.2484, 0.3036, 0.9199);  // normalize(kKeyDir + (0, 0, 1))
const vec3 kKeyColor = vec3(1.00, 0.96, 0.90) * 0.72;
const vec3 kFillDir = vec3(0.7036, -0.1005, 0.7036);  // normalize(0.70, -0.10, 0.70)
const vec3 kFillColor = vec3(0.84, 0.90, 1.00) * 0.36;
const vec3 kRimDir = vec3(0.2, 0.55, -0.81);          // behind and above
const vec3 kRimColor = vec3(1.00, 0.98, 0.95) * 0.50;
const vec3 kSkyAmbient = vec3(0.11, 0.115, 0.135);
const vec3 kGroundAmbient = vec3(0.055, 0.048, 0.044);

void main() {
  vec3 n = normalize(v_normal);
  if (u_two_sided && !gl_FrontFacing) n = -n;
  vec4 albedo = vec4(u_base_color, 1.0);
  if (u_use_texture) albedo *= texture(u_texture, vec2(v_uv.x, 1.0 - v_uv.y));
#if ALPHA_VARIANT == 1
  if (albedo.a < u_alpha_cutoff) discard;
#endif
  vec3 n_dot_l = vec3(dot(n, kKeyDir), dot(n, kFillDir), dot(n, kRimDir));
  vec3 diffuse = max((n_dot_l + u_wrap) / (1.0 + u_wrap), 0.0);
  float specular = u_specular * pow(max(dot(n, kKeyHalf), 0.0), u_shininess) * max(n_dot_l.x, 0.0);
  vec3 light = mix(kGroundAmbient, kSkyAmbient, 0.5 + 0.5 * n.y) + kKeyColor * diffuse.x + kFillColor * diffuse.y +
               kRimColor * diffuse.z;
  float occlusion = v_occlusion;
  vec3 color = (albedo.rgb * light + kKeyColor * (specular * occlusion)) * occlusion;
#if ALPHA_VARIANT == 0 || ALPHA_VARIANT == 1
  o_color = vec4(color, 1.0);
#elif ALPHA_VARIANT == 2
  // Anti-aliased alpha test (B. Golus, "Anti-aliased alpha test: the esoteric alpha to
  // coverage", 2017): alpha made a one-pixel ramp centred on the cutoff, so the samples covered
  // follow the edge the hard test would cut, smoothed over a pixel.
  o_color = vec4(color, clamp((albedo.a - u_alpha_cutoff) / max(fwidth(albedo.a), 1e-4) + 0.5, 0.0, 1.0));
#else
  o_color = vec4(color, albedo.a);
#endif
}
)glsl";

}  // namespace

std::string SkinFragmentShader(AlphaVariant variant) {
  return std::string("#version 330 core\n#define ALPHA_VARIANT ") + std::to_string(int(variant)) + "\n" +
         kFragmentShaderBody;
}

}  // namespace viaface::render
