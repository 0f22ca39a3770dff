// The 52 ARKit blendshapes (Apple's ARFaceAnchor.BlendShapeLocation) on a rig that has them —
// the MakeHuman mesh with the TalkingHead ARKit targets, or ICT-FaceKit's ARKit-named shapes —
// and what each shape does to the face markers, for solving ARKit weights from marker motion.
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "viaface/face/blendshape_rig.h"
#include "viaface/face/face_model.h"

namespace viaface::face {

inline constexpr int kArkitShapeCount = 52;

/// Apple's 52 names (lower camel case, "eyeBlinkLeft") in the column order of the CSV files the
/// Live Link Face app writes: EyeBlinkLeft … EyeWideRight, JawForward, JawRight, JawLeft, JawOpen,
/// MouthClose, MouthFunnel, MouthPucker, MouthRight, MouthLeft, MouthSmileLeft … TongueOut.
/// Source: the header of real Live Link Face takes (github alexdjulin/LiveLinkFace-CSV-Retarget-
/// For-Motionbuilder, anim/S07-001.csv and csv/facial.csv, recorded with the app). The app's CSV
/// differs from Unreal's EARFaceBlendShape enum (AugmentedReality/ARTypes.h, the Live Link UDP
/// packet order) only in two swapped pairs: the enum has JawLeft before JawRight and MouthLeft
/// before MouthRight. "Left" is the subject's own left (+x of the model frame): the TalkingHead
/// mouthSmileLeft target moves the vertices at MOUTH_CORNER_L (data/faces/makehuman/markers.json).
/// Every weight vector and marker-delta matrix in viaface uses this order.
const std::array<std::string, kArkitShapeCount>& ArkitShapeNames();

/// Index of an ARKit name in ArkitShapeNames(), or -1.
int ArkitShapeIndex(std::string_view name);

/// The Live Link Face CSV column of a shape: the name with its first letter capitalised
/// ("eyeBlinkLeft" → "EyeBlinkLeft").
std::string LiveLinkColumnName(std::string_view arkit_name);

/// Shapes no face marker moves, so they are never solved from markers: the eyes' blinks and
/// looks (set from RenderExtras instead, see ArkitEyeWeights) and tongueOut.
bool IsArkitEyeOrTongueShape(std::string_view arkit_name);

/// ARKit eyeLook* weight per degree of gaze: weight 1 at kArkitEyeLookDegPerUnit. Chosen as 30°
/// because ARKit's eyeLook at 1.0 is about the eye's comfortable range (the oculomotor range is
/// ±45–50°, gaze beyond ±20–30° is usually taken over by the head), and real Live Link Face takes
/// agree within their noise: in csv/facial.csv above, eyeLookUpLeft 0.35 comes with LeftEyePitch
/// −0.154 rad (25°/unit), eyeLookDownLeft 0.22 with +0.136 rad (35°/unit), eyeLookInRight 0.44
/// with RightEyeYaw −0.207 rad (27°/unit).
inline constexpr double kArkitEyeLookDegPerUnit = 30.0;

/// The eye weights of a rendered frame (ArkitShapeNames order, the other 42 entries untouched):
/// eyeBlinkLeft/Right = blink; gaze_yaw_deg > 0 (eyes towards the subject's left) gives
/// eyeLookOutLeft and eyeLookInRight = yaw / kArkitEyeLookDegPerUnit, < 0 eyeLookInLeft and
/// eyeLookOutRight; gaze_pitch_deg > 0 (up) gives eyeLookUp*, < 0 eyeLookDown*; each clamped to
/// [0, 1]. weights: 52.
void SetArkitEyeWeights(const RenderExtras& extras, Eigen::VectorXd& weights);

/// An ARKit rig with its face markers. Markers sit on the base mesh (MarkerBinding, base-mesh
/// vertex numbering); a marker moves linearly with the weights: m(w) = rest + marker_deltas · w.
struct ArkitRig {
  std::string name;                         // "makehuman" | "ict"
  std::string units_note;                   // provenance, e.g. "ICT-FaceKit light, cm → mm"
  std::vector<MarkerBinding> markers;       // Mf face markers (markers.json order, role face)
  std::vector<std::string> marker_names;    // Mf, the same names
  Eigen::VectorXd rest_markers;             // 3Mf, mm: the markers on the base mesh
  Eigen::MatrixXd marker_deltas;            // 3Mf × 52, mm per unit weight (zero column: no shape)
  std::vector<bool> has_shape;              // 52: whether the rig has the shape
  /// The base mesh (mm) and one BlendShape per shape it has, named by its ARKit name, in
  /// ArkitShapeNames order (for exporting ARKit morph targets).
  BlendshapeRig mesh;

  int shape_count() const;  // how many of the 52 the rig has
};

/// The face markers of a shape (3 × N base-mesh positions, mm) by their bindings: 3Mf.
Eigen::VectorXd MarkersOnMesh(const std::vector<MarkerBinding>& markers, const Eigen::Matrix3Xd& positions);

/// Loads an ARKit rig by name, reading the rig's files as its face recipe
/// (data/faces/<name>/recipe.json) names them, from assets_dir (VIAFACE_ASSETS / --assets):
/// "makehuman": makehuman/base.obj (dm → mm) and all 52 ARKit targets of talkinghead-targets;
/// "ict": ICT-FaceKit light (cm → mm), its 33 ARKit-named OBJ shapes as 31 ARKit shapes (the
/// halves browInnerUp_L/_R and cheekPuff_L/_R add up to ARKit's one browInnerUp and cheekPuff;
/// per-vertex moves up to the recipe's shape_tolerance_mm are dropped as scan noise); 21 shapes
/// (brows but the inner, eye looks, squints, widens, cheekSquint*, noseSneer*, tongueOut) absent.
/// Throws InputError naming the rig and the file: an unknown name, a missing or malformed file.
ArkitRig LoadArkitRig(std::string_view name, const std::filesystem::path& assets_dir);

/// The rigs LoadArkitRig knows: {"makehuman", "ict"}.
const std::vector<std::string>& ArkitRigNames();

}  // namespace viaface::face
