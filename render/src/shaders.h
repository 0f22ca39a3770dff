// GLSL sources of the renderer's skin material (GLSL 330 core), in one variant per alpha mode.
#pragma once

#include <string>

namespace viaface::render {

/// How a fragment shader variant treats its texture's alpha (each variant is a program of its
/// own: llvmpipe gives up early depth writes for a whole program once it can discard).
enum class AlphaVariant {
  kOpaque,     // alpha ignored, writes 1
  kTest,       // discards alpha < u_alpha_cutoff (kMask without multisampling)
  kCoverage,   // alpha sharpened around u_alpha_cutoff, for GL_SAMPLE_ALPHA_TO_COVERAGE (kMask, MSAA)
  kBlend,      // writes the texture's alpha, for blending over what is behind (kBlend)
};

/// Vertex attributes: 0 position, 1 normal, 2 uv, 3 baked ambient occlusion.
extern const char* const kSkinVertexShader;
/// Blinn–Phong (key light) with wrapped diffuse (key, fill, rim), hemisphere ambient, scaled
/// by occlusion; writes linear RGB (the sRGB framebuffer encodes it) and the variant's alpha.
std::string SkinFragmentShader(AlphaVariant variant);

}  // namespace viaface::render
