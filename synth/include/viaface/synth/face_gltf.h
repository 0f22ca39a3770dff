// A talking face's motion as glTF 2.0 (.glb): the face mesh with its materials and textures,
// morph targets (the model's principal components and its blink, or an ARKit rig's 52 shapes)
// with their weights per frame, and the rigid head motion as the node's rotation and
// translation. Units: the face is in mm, glTF in metres (× 0.001); the axes agree (+y up, +z
// towards the viewer — glTF's front —, +x the subject's left), so nothing is turned.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "viaface/face/arkit_rig.h"
#include "viaface/face/face_model.h"
#include "viaface/render/gltf_writer.h"
#include "viaface/render/mesh.h"
#include "viaface/synth/face_motion.h"

namespace viaface::synth {

struct FaceGlbOptions {
  /// kPca: the model's components (FaceMotionGlb). kArkit: an ARKit rig's targets with solved
  /// weights, made by FaceMotionGlbArkit (FaceMotionGlb refuses it: it has no rig).
  /// kPcaSplit: each component as two targets, pcK+ and pcK− (the component and its negative),
  /// weighted max(w, 0) and max(−w, 0) of w = α_k / s_k with s_k the motion's largest |α_k| (at
  /// least σk): every weight in [0, 1], for importers that clamp to that range (Blender's glTF
  /// importer clamps negative shape-key values to 0: KhronosGroup/glTF-Blender-IO issue #1364).
  /// Exact: the two weights interpolate linearly to the signed one between keys.
  enum class Morphs { kPca, kPcaSplit, kArkit } morphs = Morphs::kPca;
  std::string audio_file;  // the audio's file name beside the .glb (extras "audio"), or empty
  /// Embed the face's textures (JPEG where no alpha is needed, PNG otherwise: GltfScene's
  /// jpeg_textures); false: materials with the textures' mean colours.
  bool textures = true;
  /// Largest side (texels) of an embedded texture, larger ones scaled down; 0: as they are (the
  /// person face's skin is 2048², its other textures 512–1024²).
  int max_texture_size = 0;
  /// Vertices whose offset in a target has no component above this (mm) are not stored in it
  /// (sparse accessors): 0.01 mm is far below what a viewer can show of a face filling a screen.
  double morph_tolerance_mm = 0.01;
};

/// The model's render vertices (model then derived, 3 × (N + D)) as a rest shape and linear
/// morph targets: component k's target is the central difference
/// (RenderPositions(μ + σk ek) − RenderPositions(μ − σk ek)) / 2 with σk = √component_variance(k),
/// exact for the model's vertices and the passive derived rows (RenderPositions is linear in the
/// coefficients there) and a secant of the rigid groups' motion (the lower teeth follow the jaw by
/// Horn's method); weight α_k / σk, so a weight of ±1 is one standard deviation of the postures.
/// The blink target is RenderPositions(μ, blink 1) − RenderPositions(μ), weight RenderExtras::blink.
/// The eyes stay as in the rest shape (no gaze: the movie's gaze follows its camera, which a
/// glTF viewer does not have).
struct FaceMorphBasis {
  std::vector<std::string> names;        // "pc1" … "pcC", then "blink" when the face has a blink shape
  Eigen::Matrix3Xf rest;                 // 3 × (N + D), mm: RenderPositions(mean)
  std::vector<Eigen::Matrix3Xf> deltas;  // per target, 3 × (N + D), mm
  Eigen::VectorXd scale;                 // C: σk, the coefficient a weight of 1 stands for
  bool has_blink() const { return names.size() > static_cast<std::size_t>(scale.size()); }
};
FaceMorphBasis LineariseFaceMorphs(const face::FaceModel& model);

/// The targets' weights per frame: F × T (α_fk / σk, then blink_f). Asserts C matches the basis.
Eigen::MatrixXf FaceMorphWeights(const FaceMorphBasis& basis, const FaceMotion& motion);

/// How far the glb's linear morphing lands from the renderer's RenderPositions (blink applied,
/// gaze not) over a motion: the largest distance of any vertex in any frame.
struct MorphLinearisationError {
  double max_mm = 0.0;
  int frame = -1, vertex = -1;  // where it is largest
};
MorphLinearisationError MeasureMorphLinearisation(const face::FaceModel& model, const FaceMorphBasis& basis,
                                                  const FaceMotion& motion);

/// What a viewer should show of a face to frame it as the movie's head framing does (framing.h,
/// Framing::kHead: crown — or the hair's top — to chin filling 85–90 % of the height), in the
/// model's frame, mm: the point to look at and turn about, the field of view, and the height and
/// width seen at that point's depth (a camera at distance d sees 2 d tan(fov / 2): d is the
/// movie's camera distance; the width holds the ears with kWidthFill's margin, for tall windows).
/// head: the head's box (chin to the hair's top, ear to ear, the depth of everything drawn).
struct FaceView {
  Eigen::Vector3d centre_mm = Eigen::Vector3d::Zero();
  double height_mm = 0, width_mm = 0, fov_deg = 0;
  Eigen::AlignedBox3d head;
};
/// FrameFace(model, kHead) at the default RenderOptions, front view. Throws as FindFaceLandmarks.
FaceView HeadViewOfFace(const face::FaceModel& model);
/// The view as scene extras, in metres: "view_centre" [x, y, z], "view_height", "view_width",
/// "view_fov_deg" (degrees, vertical) and "head_box" [x0, y0, z0, x1, y1, z1]. web/src/viewer.js
/// frames by them; without them it frames the bounding box.
void AddViewExtras(const FaceView& view, render::GltfScene& scene);

/// The .glb of a motion with the model's components (and blink) as morph targets, the head
/// poses as the node's animation, scene extras naming the face, fps, frames, the morph kind, the
/// scales σk ("coefficient_scales", comma-separated), the audio file and the head view
/// (AddViewExtras of HeadViewOfFace). options.morphs kArkit: UsageError (use FaceMotionGlbArkit).
/// Asserts the motion's C matches the model.
std::vector<std::uint8_t> FaceMotionGlb(const face::FaceModel& model, const FaceMotion& motion,
                                        const FaceGlbOptions& options);

/// An ARKit rig as plain data, for `--morphs arkit`: its mesh in the face's frame (mm) and its
/// targets in Apple's order.
struct ArkitMeshMorphs {
  std::string name;                      // the rig's name (extras "face")
  render::MeshTopology topology;
  Eigen::Matrix3Xf positions;            // 3 × V rest positions, mm
  std::vector<std::string> names;        // the targets' names (Apple's 52: "eyeBlinkLeft", …)
  std::vector<Eigen::Matrix3Xf> deltas;  // per target, 3 × V, mm
};
/// The ARKit rig's mesh as its face recipe cuts it (data/faces/<rig>/recipe.json: the head's
/// polygons with their materials, not the whole MakeHuman body), with each of the rig's shapes
/// (ArkitRig::mesh.shapes) as a target on the kept vertices. Throws InputError as BuildRigFace.
ArkitMeshMorphs ArkitMeshMorphsOfRig(const face::ArkitRig& rig, const std::filesystem::path& assets_dir);
/// The solved weights (F × 52, Apple's order) of the rig's own targets (ArkitMeshMorphs::names).
Eigen::MatrixXd ArkitTargetWeights(const ArkitMeshMorphs& morphs, const Eigen::MatrixXd& arkit_weights);

/// The .glb of an ARKit rig driven by solved weights (F × T, T = rig.names.size(), usually in
/// [0, 1]) with the motion's head poses, fps and audio. Asserts F = motion.frames().
std::vector<std::uint8_t> FaceMotionGlbArkit(const ArkitMeshMorphs& rig, const Eigen::MatrixXd& weights,
                                             const FaceMotion& motion, const FaceGlbOptions& options);

}  // namespace viaface::synth
