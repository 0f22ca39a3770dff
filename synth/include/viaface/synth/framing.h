// The camera of a talking-face movie, framed as audiovisual speech recordings are: the head
// filling the frame (or head and shoulders, or the mouth alone for lip-reading stimuli), the
// camera level with the face and centred on it. Found from the face's markers and mesh, so it
// works for any face model without per-face constants.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <string_view>

#include "viaface/face/face_model.h"
#include "viaface/render/camera.h"
#include "viaface/render/renderer.h"

namespace viaface::synth {

/// head: crown to chin fills kHeadFill (85 %) of the frame height, kHeadHeadroom (5 %) of it
/// above the crown, so 10 % below the chin: room for the jaw, whose opening lowers the chin by
/// 16–22 mm (7–9 % of the head) in the open posture of builtin, ict and makehuman. shoulders:
/// the head fills kShouldersFill (55 %) with kShouldersHeadroom (10 %) above the crown, so the
/// neck and what the mesh has of the shoulders show below. mouth: the nose tip to the chin of the
/// open jaw fill kMouthFill of the height, centred, and the lip corners at least kMouthLipWidth
/// of the width (the camera comes closer when the frame would leave them smaller, as at 4:3 and
/// wider: the nose tip and the open chin are then cut by a few millimetres). The camera looks horizontally (pitch 0) at the face's horizontal centre; the frame
/// is height-driven unless the face is too wide for it (then kWidthFill of the width).
enum class Framing { kHead, kShoulders, kMouth };
inline constexpr double kHeadFill = 0.85, kHeadHeadroom = 0.05;
/// head framing of a face with hair above the crown: hair top to chin fills kHairFill with
/// kHairHeadroom above it (8 % below the chin); crown to chin still ≥ 80 % for hair up to 12 % of
/// the head's height.
inline constexpr double kHairFill = 0.90, kHairHeadroom = 0.02;
inline constexpr double kShouldersFill = 0.55, kShouldersHeadroom = 0.10;
inline constexpr double kMouthFill = 0.95, kMouthLipWidth = 0.42;
inline constexpr double kWidthFill = 0.95;

/// "head" | "shoulders" | "mouth"; UsageError (naming --framing) otherwise.
Framing ParseFraming(const std::string& text);
std::string_view ToString(Framing framing);

/// The points of a face that framing uses, in the model's frame (mm), of its mean shape.
struct FaceLandmarks {
  Eigen::Vector3d crown;        // the highest skin vertex (parts of material "skin"; all drawn ones if none)
  Eigen::Vector3d top;          // the highest drawn vertex (the hair's top; the crown when bald)
  /// The bottom of the chin (menton): the lowest skin vertex within 20 mm of the midline, at most
  /// 15 mm behind and 40 mm below the lowest chin marker (CHIN*; else the lowest face marker),
  /// which sits on the front of the chin 8–19 mm higher on builtin, ict and makehuman.
  Eigen::Vector3d chin;
  Eigen::Vector3d open_chin;    // the lowest chin marker over the key postures (the jaw open)
  Eigen::Vector3d nose_tip;     // the most forward skin vertex near the midline between the lips and the forehead
  Eigen::Vector3d lip_left, lip_right;  // the lip markers (LIP_*, MOUTH_CORNER_*) furthest apart in x
  double centre_x = 0;          // horizontal centre of the face (mean x of the face markers)
  double half_width = 0;        // of the skin between chin and crown (ears included), about centre_x
  double width_z = 0;           // depth of that widest skin vertex
  double z_min = 0, z_max = 0;  // depth range of everything drawn (for the camera's near and far planes)
  Eigen::Vector3d neck_pivot;   // where head motion turns: level with the mouth corners, 30 mm behind the temples
  Eigen::Vector3d eyes;         // midpoint of the eyes' pivots (RigidDerivedGroup kEye), or between the
                                // temple markers at their height when the face has none
};
/// Throws InputError(model name, "framing", …) for a face with no face markers or no drawn vertex.
FaceLandmarks FindFaceLandmarks(const face::FaceModel& model);

/// The box and render options that make Renderer::FrameCamera (render/camera.h FrameBox) put
/// the camera where `framing` wants it for these options' size, field of view and a front view
/// (yaw = pitch = 0; a view angle turns the camera about the box's centre as FrameBox does).
/// The box spans the face's whole depth, so no pose of a few degrees is clipped; frame_margin
/// is set to 1 (the fill is in the box).
struct FramedCamera {
  Eigen::AlignedBox3f box;
  render::RenderOptions options;  // the input options with frame_margin = 1
  render::Camera camera;          // render::FrameBox of the box: what the renderer will use
};
FramedCamera FrameFace(const FaceLandmarks& landmarks, Framing framing, const render::RenderOptions& options);
FramedCamera FrameFace(const face::FaceModel& model, Framing framing, const render::RenderOptions& options);

}  // namespace viaface::synth
