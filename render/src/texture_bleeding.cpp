#include "texture_bleeding.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace viaface::render {

std::vector<std::uint8_t> RgbaWithBledColour(const Image& image) {
  assert(image.has_alpha());
  const int width = image.width, height = image.height;
  const std::size_t texels = std::size_t(width) * height;
  std::vector<std::uint8_t> rgba(4 * texels);
  for (std::size_t i = 0; i < texels; ++i) {
    std::copy_n(&image.rgb[3 * i], 3, &rgba[4 * i]);
    rgba[4 * i + 3] = image.alpha[i];
  }
  if (std::none_of(image.alpha.begin(), image.alpha.end(), [](std::uint8_t a) { return a < kVisibleAlpha; }))
    return rgba;
  struct Level {
    int width, height;
    std::vector<float> rgbw;  // per texel: r, g, b summed over visible texels below, their count
    float* At(int x, int y) { return &rgbw[4 * (std::size_t(y) * width + x)]; }
  };
  // Push: level 1 from the image's visible texels, then sums of 2 × 2 blocks up to 1 × 1.
  std::vector<Level> levels{{(width + 1) / 2, (height + 1) / 2, {}}};
  levels[0].rgbw.assign(std::size_t(4) * levels[0].width * levels[0].height, 0.0f);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::uint8_t* texel = &rgba[4 * (std::size_t(y) * width + x)];
      if (texel[3] < kVisibleAlpha) continue;
      float* sum = levels[0].At(x / 2, y / 2);
      for (int c = 0; c < 3; ++c) sum[c] += texel[c];
      sum[3] += 1;
    }
  while (levels.back().width > 1 || levels.back().height > 1) {
    Level& fine = levels.back();
    Level coarse{(fine.width + 1) / 2, (fine.height + 1) / 2, {}};
    coarse.rgbw.assign(std::size_t(4) * coarse.width * coarse.height, 0.0f);
    for (int y = 0; y < fine.height; ++y)
      for (int x = 0; x < fine.width; ++x)
        for (int c = 0; c < 4; ++c) coarse.At(x / 2, y / 2)[c] += fine.At(x, y)[c];
    levels.push_back(std::move(coarse));
  }
  // Pull: an empty texel takes its parent's mean (the parent filled first, if empty itself).
  for (std::size_t l = levels.size() - 1; l-- > 0;)
    for (int y = 0; y < levels[l].height; ++y)
      for (int x = 0; x < levels[l].width; ++x) {
        float* texel = levels[l].At(x, y);
        const float* parent = levels[l + 1].At(x / 2, y / 2);
        if (texel[3] > 0 || parent[3] <= 0) continue;
        for (int c = 0; c < 3; ++c) texel[c] = parent[c] / parent[3];
        texel[3] = 1;
      }
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      std::uint8_t* texel = &rgba[4 * (std::size_t(y) * width + x)];
      const float* parent = levels[0].At(x / 2, y / 2);
      if (texel[3] >= kVisibleAlpha || parent[3] <= 0) continue;  // visible, or the whole image is transparent
      for (int c = 0; c < 3; ++c) texel[c] = std::uint8_t(std::lround(std::clamp(parent[c] / parent[3], 0.0f, 255.0f)));
    }
  return rgba;
}

}  // namespace viaface::render
