#include "viaface/synth/face_sheet.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "viaface/synth/animate.h"

namespace viaface::synth {
namespace {

std::uint8_t SrgbByte(float linear) {
  const float v = std::clamp(linear, 0.0f, 1.0f);
  const float s = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
  return static_cast<std::uint8_t>(std::lround(255.0f * s));
}

}  // namespace

FaceSheet MakeFaceSheet(const face::FaceModel& model, const FaceSheetOptions& options) {
  FaceSheet sheet;
  const int postures = model.posture_count();
  const int columns = std::max(1, options.columns);
  const int rows = (postures + 1 + columns - 1) / columns;
  const int w = options.cell.width, h = options.cell.height;
  sheet.image.width = columns * w;
  sheet.image.height = rows * h;
  sheet.image.rgb.resize(std::size_t(3) * sheet.image.width * sheet.image.height);
  for (std::size_t i = 0; i < sheet.image.rgb.size(); ++i) sheet.image.rgb[i] = SrgbByte(options.cell.background[int(i % 3)]);

  FaceFrameOptions frame;
  frame.render = options.cell;
  frame.framing = options.framing;
  frame.eyes.blink.enabled = false;  // cells are still: no schedule
  FaceFrameRenderer faces(model, frame);
  auto place = [&](int cell, const render::Image& image) {
    const int x0 = (cell % columns) * w, y0 = (cell / columns) * h;
    for (int y = 0; y < h; ++y)
      std::memcpy(&sheet.image.rgb[3 * (std::size_t(y0 + y) * sheet.image.width + x0)], image.Pixel(0, y),
                  std::size_t(3) * w);
  };
  const face::RenderExtras open = faces.LookingAtCamera();
  for (int k = 0; k < postures; ++k) {
    place(k, faces.RenderShape(model.ShapeFromCoefficients(model.posture_coefficients().col(k)), open));
    sheet.cells.push_back(model.posture_names()[k]);
  }
  const auto& names = model.posture_names();
  const auto relaxed = std::find(names.begin(), names.end(), "relaxed");
  const Eigen::VectorXd rest = relaxed == names.end()
                                   ? model.mean()
                                   : model.ShapeFromCoefficients(model.posture_coefficients().col(relaxed - names.begin()));
  face::RenderExtras blink = open;
  sheet.blink_closed = model.blink_shape().size() == model.mean().size();
  blink.blink = sheet.blink_closed ? 1.0 : 0.0;
  place(postures, faces.RenderShape(rest, blink));
  sheet.cells.push_back("blink");
  return sheet;
}

}  // namespace viaface::synth
