#include "shaders.h"

namespace viaface::render {

const char* const kSkinVertexShader = R"glsl(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
uniform mat4 u_model_view;   // pose then camera
uniform mat3 u_normal_matrix;  // rotation part of u_model_view (rigid: no inverse-transpose needed)
uniform mat4 u_projection;
out vec3 v_normal;    // view space
out vec2 v_uv;
void main() {
  vec4 p = u_model_view * vec4(a_position, 1.0);
  v_normal = u_normal_matrix * a_normal;
  v_uv = a_uv;
  gl_Position = u_projection * p;
}
)glsl";

// Lights live in view space. llvmpipe shades whole 4 × 4 blocks, so with a face's small
// triangles every fragment costs several shader runs; the shader is kept lean for that:
// - the view vector is taken as +z (the default 18° field of view bends it by at most 9°),
//   so the key light's half vector is a constant;
// - only the key light has a specular lobe; fill and rim are diffuse;
// - sRGB encoding uses a three-square-root fit of the 1/2.4 power above the linear toe (Ian
//   Taylor's fit, chilliant.com/rgb2hsv "sRGB approximations"); max error 0.0016, 0.4 of an
//   8-bit step, checked against the exact curve over [0, 1].
// Wrapped diffuse: (n·l + w) / (1 + w), the cheap stand-in for subsurface scattering used in
// real-time skin (GPU Gems 1, ch. 16). The specular lobe is normalised by (s + 8) / 8
// (Blinn–Phong energy normalisation, Akenine-Möller et al., Real-Time Rendering) so changing
// shininess does not change the highlight's total energy much.
const char* const kSkinFragmentShader = R"glsl(#version 330 core
in vec3 v_normal;
in vec2 v_uv;
uniform vec3 u_base_color;  // linear RGB
uniform float u_specular;   // already times (shininess + 8) / 8
uniform float u_shininess;
uniform float u_wrap;
uniform bool u_two_sided;
uniform bool u_use_texture;
uniform sampler2D u_texture;  // sRGB texture: samples come back linear
out vec4 o_color;

const vec3 kKeyDir = vec3(-0.4594, 0.5615, 0.7146);   // normalize(-0.45, 0.55, 0.70)
const vec3 kKeyHalf = vec3(-0.2484, 0.3036, 0.9199);  // normalize(kKeyDir + (0, 0, 1))
const vec3 kKeyColor = vec3(1.00, 0.96, 0.90) * 0.85;
const vec3 kFillDir = vec3(0.6470, 0.0647, 0.7597);   // normalize(0.65, 0.065, 0.76)
const vec3 kFillColor = vec3(0.78, 0.86, 1.00) * 0.28;
const vec3 kRimDir = vec3(0.2, 0.55, -0.81);          // behind and above
const vec3 kRimColor = vec3(1.00, 0.98, 0.95) * 0.50;
const vec3 kSkyAmbient = vec3(0.16, 0.17, 0.20);
const vec3 kGroundAmbient = vec3(0.08, 0.065, 0.06);

vec3 LinearToSrgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  vec3 s1 = sqrt(c), s2 = sqrt(s1), s3 = sqrt(s2);
  vec3 curve = clamp(0.585122381 * s1 + 0.783140355 * s2 - 0.368262736 * s3, 0.0, 1.0);
  return mix(c * 12.92, curve, step(vec3(0.0031308), c));
}

void main() {
  vec3 n = normalize(v_normal);
  if (u_two_sided && !gl_FrontFacing) n = -n;
  vec3 albedo = u_base_color;
  if (u_use_texture) albedo *= texture(u_texture, vec2(v_uv.x, 1.0 - v_uv.y)).rgb;
  vec3 n_dot_l = vec3(dot(n, kKeyDir), dot(n, kFillDir), dot(n, kRimDir));
  vec3 diffuse = max((n_dot_l + u_wrap) / (1.0 + u_wrap), 0.0);
  float specular = u_specular * pow(max(dot(n, kKeyHalf), 0.0), u_shininess) * max(n_dot_l.x, 0.0);
  vec3 light = mix(kGroundAmbient, kSkyAmbient, 0.5 + 0.5 * n.y) + kKeyColor * diffuse.x + kFillColor * diffuse.y +
               kRimColor * diffuse.z;
  vec3 color = albedo * light + kKeyColor * specular;
  o_color = vec4(LinearToSrgb(color), 1.0);
}
)glsl";

}  // namespace viaface::render
