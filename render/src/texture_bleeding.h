// Colour bled into the transparent texels of a texture with alpha, so that filtering and
// mipmaps do not mix in the colour an image editor leaves under alpha 0 (the renderer's
// textures, and the glTF export's).
#pragma once

#include <cstdint>
#include <vector>

#include "viaface/render/mesh.h"

namespace viaface::render {

/// Texels below this alpha (3 %) count as transparent when colour is bled: nearly invisible
/// themselves, but their colour would still weigh fully in the mipmaps' plain averages.
inline constexpr std::uint8_t kVisibleAlpha = 8;

/// The image interleaved into RGBA (width × height × 4; asserts an alpha plane). Transparent
/// texels (alpha < kVisibleAlpha) get the colour of the nearest visible ones (push-pull over a
/// 2 × 2 pyramid), alpha unchanged, so neither bilinear filtering at a card's edge nor the
/// coarser mipmap levels mix in the arbitrary colour (often black) under alpha 0, which would
/// draw dark fringes around eyelashes and hair strands.
std::vector<std::uint8_t> RgbaWithBledColour(const Image& image);

}  // namespace viaface::render
