// The built-in generated head: a generic adult head the project makes itself, with the paper's
// lip mesh and its 8 key postures made by a small articulatory model (jaw, rounding, spreading…).
#pragma once

#include <array>
#include <vector>

#include "viaface/face/builtin_head_params.h"
#include "viaface/face/face_model.h"

namespace viaface::face {

/// The paper's lip mesh: three contours of 40 nodes (outer, mid, inner) joined across by
/// cubic splines sampled at 15 rows, giving 600 render-only vertices.
inline constexpr int kLipContourNodes = 40;
inline constexpr int kLipMeshRows = 15;

/// Where the parts of the generated head live, for tests and tools.
/// Contour node k: 0 = left mouth corner (x > 0), 1…19 upper lip towards the subject's right,
/// 20 = right corner, 21…39 lower lip back towards the left.
/// Derived (lip-mesh) vertex N + k·15 + j is contour node k, row j across (0 = outer, 14 = inner).
struct BuiltinHeadLayout {
  std::array<int, kLipContourNodes> outer_contour{};  // model vertex indices (also the skin's mouth rim)
  std::array<int, kLipContourNodes> mid_contour{};
  std::array<int, kLipContourNodes> inner_contour{};
  int skin_begin = 0, skin_end = 0;    // model vertices [begin, end) of the skin surface (incl. rim)
  std::vector<double> jaw_deg;         // K: each posture's jaw opening
};

struct BuiltinHead {
  FaceModelSource source;
  BuiltinHeadLayout layout;
};

/// The generated head with its layout. Deterministic: same params, identical arrays.
BuiltinHead MakeBuiltinHead(const BuiltinHeadParams& params = {});

/// Name "builtin", the 8 canonical postures (a i u e o open relaxed clenched), the 23 canonical
/// markers, topology with materials over N model + 600 derived lip-mesh vertices.
FaceModelSource MakeBuiltinHeadSource(const BuiltinHeadParams& params = {});

}  // namespace viaface::face
