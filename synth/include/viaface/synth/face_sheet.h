// `viaface face sheet`: a contact sheet of a face model, its key postures and a blink side by
// side, to look at a face (an import, a new rig) in one image.
#pragma once

#include <string>
#include <vector>

#include "viaface/face/face_model.h"
#include "viaface/render/mesh.h"
#include "viaface/render/renderer.h"
#include "viaface/synth/framing.h"

namespace viaface::synth {

struct FaceSheetOptions {
  render::RenderOptions cell;          // one cell: size, background, MSAA
  Framing framing = Framing::kHead;
  int columns = 3;
  FaceSheetOptions() { cell.width = 320, cell.height = 240, cell.samples = 4; }
};

/// K postures in posture_names() order (shape = ShapeFromCoefficients(posture_coefficients().col(k))),
/// then a blink: the "relaxed" posture (else the mean) with RenderExtras::blink = 1, or with open
/// eyes when the face has no blink shape. Row-major cells of columns × ceil((K + 1) / columns),
/// unused cells in the background colour; head fixed, eyes on the camera.
struct FaceSheet {
  render::Image image;             // (columns · cell width) × (rows · cell height)
  std::vector<std::string> cells;  // what each cell shows, in order: the posture names, then "blink"
  bool blink_closed = false;       // false: the face has no blink shape (the last cell's eyes are open)
};
/// Throws InputError when the OpenGL context cannot be made.
FaceSheet MakeFaceSheet(const face::FaceModel& model, const FaceSheetOptions& options = {});

}  // namespace viaface::synth
