// GLSL sources of the renderer's skin material (GLSL 330 core).
#pragma once

namespace viaface::render {

/// Vertex attributes: 0 position, 1 normal, 2 uv.
extern const char* const kSkinVertexShader;
/// Blinn–Phong (key light) with wrapped diffuse (key, fill, rim), hemisphere ambient; sRGB output.
extern const char* const kSkinFragmentShader;

}  // namespace viaface::render
