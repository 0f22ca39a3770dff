#include "viaface/face/arkit_rig.h"

#include <algorithm>
#include <cctype>
#include <map>

#include "viaface/base/error.h"
#include "viaface/base/project_data.h"
#include "viaface/face/obj_io.h"
#include "viaface/face/posture_set_import.h"

namespace viaface::face {

namespace {

/// The sum of sparse shapes (ICT's left and right halves of one ARKit shape).
BlendShape SumOfShapes(const std::string& name, const std::vector<BlendShape>& parts) {
  std::map<int, Eigen::Vector3d> sum;
  for (const BlendShape& part : parts)
    for (std::size_t i = 0; i < part.vertices.size(); ++i) {
      auto [it, added] = sum.try_emplace(part.vertices[i], Eigen::Vector3d::Zero());
      it->second += part.deltas_mm.col(static_cast<Eigen::Index>(i));
    }
  BlendShape shape;
  shape.name = name;
  shape.deltas_mm.resize(3, static_cast<Eigen::Index>(sum.size()));
  for (const auto& [vertex, delta] : sum) {
    shape.deltas_mm.col(static_cast<Eigen::Index>(shape.vertices.size())) = delta;
    shape.vertices.push_back(vertex);
  }
  return shape;
}

/// ICT-FaceKit's file stems for an ARKit name: "mouthSmileLeft" → {"mouthSmile_L"}, "mouthLeft" → {"mouthLeft"},
/// "browInnerUp" → {"browInnerUp_L", "browInnerUp_R"} (ICT splits it), "jawOpen" → {"jawOpen"}.
std::vector<std::string> IctStemsOf(const std::string& arkit) {
  auto ends = [&](std::string_view suffix) { return arkit.ends_with(suffix); };
  // jawLeft, mouthRight, …: one shape that moves the whole jaw or mouth sideways, not a half.
  if (arkit == "jawLeft" || arkit == "jawRight" || arkit == "mouthLeft" || arkit == "mouthRight") return {arkit};
  if (ends("Left")) return {arkit.substr(0, arkit.size() - 4) + "_L"};
  if (ends("Right")) return {arkit.substr(0, arkit.size() - 5) + "_R"};
  if (arkit == "browInnerUp" || arkit == "cheekPuff") return {arkit + "_L", arkit + "_R"};
  return {arkit};
}

/// The shape of an ARKit name from the rig's files, or false when the rig does not have it.
bool LoadShape(const PostureRecipe& recipe, const std::filesystem::path& assets_dir, const std::string& arkit,
               const ObjMesh& base, BlendShape& shape) {
  if (recipe.shape_format == "target") {
    for (const auto& dir : recipe.shape_dirs) {
      const auto file = assets_dir / dir / (arkit + ".target");
      if (!std::filesystem::exists(file)) continue;
      shape = ReadTargetFile(file, base.vertex_count(), recipe.units_to_mm);
      shape.name = arkit;
      return true;
    }
    return false;
  }
  std::vector<BlendShape> parts;
  for (const std::string& stem : IctStemsOf(arkit)) {
    const auto file = assets_dir / recipe.shape_dirs.at(0) / (stem + ".obj");
    if (!std::filesystem::exists(file)) return false;
    const ObjMesh mesh = ReadObj(file, {.scale_to_mm = recipe.units_to_mm, .read_uvs = false});
    parts.push_back(BlendShapeFromMeshes(arkit, base, mesh, file, recipe.shape_tolerance_mm));
  }
  shape = parts.size() == 1 ? std::move(parts[0]) : SumOfShapes(arkit, parts);
  return true;
}

/// The face markers' displacement by one sparse shape: 3Mf.
Eigen::VectorXd MarkerDeltasOf(const std::vector<MarkerBinding>& markers, const BlendShape& shape) {
  std::map<int, Eigen::Index> column;
  for (std::size_t i = 0; i < shape.vertices.size(); ++i) column[shape.vertices[i]] = static_cast<Eigen::Index>(i);
  Eigen::VectorXd deltas = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(markers.size()));
  for (std::size_t m = 0; m < markers.size(); ++m)
    for (int k = 0; k < 3; ++k) {
      const auto it = column.find(markers[m].vertices[k]);
      if (it != column.end()) deltas.segment<3>(3 * Eigen::Index(m)) += markers[m].weights[k] * shape.deltas_mm.col(it->second);
    }
  return deltas;
}

}  // namespace

const std::array<std::string, kArkitShapeCount>& ArkitShapeNames() {
  static const std::array<std::string, kArkitShapeCount> names = {
      "eyeBlinkLeft",      "eyeLookDownLeft",    "eyeLookInLeft",     "eyeLookOutLeft",   "eyeLookUpLeft",
      "eyeSquintLeft",     "eyeWideLeft",        "eyeBlinkRight",     "eyeLookDownRight", "eyeLookInRight",
      "eyeLookOutRight",   "eyeLookUpRight",     "eyeSquintRight",    "eyeWideRight",     "jawForward",
      "jawRight",          "jawLeft",            "jawOpen",           "mouthClose",       "mouthFunnel",
      "mouthPucker",       "mouthRight",         "mouthLeft",         "mouthSmileLeft",   "mouthSmileRight",
      "mouthFrownLeft",    "mouthFrownRight",    "mouthDimpleLeft",   "mouthDimpleRight", "mouthStretchLeft",
      "mouthStretchRight", "mouthRollLower",     "mouthRollUpper",    "mouthShrugLower",  "mouthShrugUpper",
      "mouthPressLeft",    "mouthPressRight",    "mouthLowerDownLeft", "mouthLowerDownRight", "mouthUpperUpLeft",
      "mouthUpperUpRight", "browDownLeft",       "browDownRight",     "browInnerUp",      "browOuterUpLeft",
      "browOuterUpRight",  "cheekPuff",          "cheekSquintLeft",   "cheekSquintRight", "noseSneerLeft",
      "noseSneerRight",    "tongueOut"};
  return names;
}

int ArkitShapeIndex(std::string_view name) {
  const auto& names = ArkitShapeNames();
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

std::string LiveLinkColumnName(std::string_view arkit_name) {
  std::string column(arkit_name);
  if (!column.empty()) column[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(column[0])));
  return column;
}

bool IsArkitEyeOrTongueShape(std::string_view arkit_name) {
  return arkit_name.starts_with("eyeBlink") || arkit_name.starts_with("eyeLook") || arkit_name == "tongueOut";
}

void SetArkitEyeWeights(const RenderExtras& extras, Eigen::VectorXd& weights) {
  auto set = [&](const char* name, double value) { weights(ArkitShapeIndex(name)) = std::clamp(value, 0.0, 1.0); };
  set("eyeBlinkLeft", extras.blink);
  set("eyeBlinkRight", extras.blink);
  const double yaw = extras.gaze_yaw_deg / kArkitEyeLookDegPerUnit, pitch = extras.gaze_pitch_deg / kArkitEyeLookDegPerUnit;
  // Towards the subject's left (+x): the left eye looks out, the right eye in.
  set("eyeLookOutLeft", yaw);
  set("eyeLookInRight", yaw);
  set("eyeLookInLeft", -yaw);
  set("eyeLookOutRight", -yaw);
  set("eyeLookUpLeft", pitch);
  set("eyeLookUpRight", pitch);
  set("eyeLookDownLeft", -pitch);
  set("eyeLookDownRight", -pitch);
}

int ArkitRig::shape_count() const { return static_cast<int>(std::count(has_shape.begin(), has_shape.end(), true)); }

Eigen::VectorXd MarkersOnMesh(const std::vector<MarkerBinding>& markers, const Eigen::Matrix3Xd& positions) {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(markers.size()));
  for (std::size_t m = 0; m < markers.size(); ++m)
    for (int k = 0; k < 3; ++k) out.segment<3>(3 * Eigen::Index(m)) += markers[m].weights[k] * positions.col(markers[m].vertices[k]);
  return out;
}

const std::vector<std::string>& ArkitRigNames() {
  static const std::vector<std::string> names = {"makehuman", "ict"};
  return names;
}

ArkitRig LoadArkitRig(std::string_view name, const std::filesystem::path& assets_dir) {
  const auto& known = ArkitRigNames();
  if (std::find(known.begin(), known.end(), name) == known.end())
    throw InputError("", "ARKit rig '" + std::string(name) + "'", "unknown (known: makehuman, ict)");
  const PostureRecipe recipe = ReadPostureRecipe(base::ProjectDataDir() / "faces" / std::string(name) / "recipe.json");
  ArkitRig rig;
  rig.name = std::string(name);
  rig.units_note = recipe.units_note;
  const auto base_file = assets_dir / recipe.rig_base;
  if (!std::filesystem::is_regular_file(base_file))
    throw InputError(base_file.string(), "ARKit rig '" + rig.name + "'", "missing (pass --assets DIR or set VIAFACE_ASSETS)");
  rig.mesh.base = ReadObj(base_file, {.scale_to_mm = recipe.units_to_mm});
  for (MarkerBinding& marker : ReadMarkerFile(recipe.markers, rig.mesh.base.vertex_count()))
    if (marker.role == corpus::MarkerRole::kFace) {
      rig.marker_names.push_back(marker.name);
      rig.markers.push_back(std::move(marker));
    }
  rig.rest_markers = MarkersOnMesh(rig.markers, rig.mesh.base.positions);
  rig.marker_deltas = Eigen::MatrixXd::Zero(rig.rest_markers.size(), kArkitShapeCount);
  rig.has_shape.assign(kArkitShapeCount, false);
  for (int s = 0; s < kArkitShapeCount; ++s) {
    BlendShape shape;
    if (!LoadShape(recipe, assets_dir, ArkitShapeNames()[s], rig.mesh.base, shape)) continue;
    rig.marker_deltas.col(s) = MarkerDeltasOf(rig.markers, shape);
    rig.has_shape[s] = true;
    rig.mesh.shapes.push_back(std::move(shape));
  }
  // MakeHuman's TalkingHead set has every shape: a missing one is a broken asset folder.
  if (recipe.shape_format == "target" && rig.shape_count() != kArkitShapeCount)
    for (int s = 0; s < kArkitShapeCount; ++s)
      if (!rig.has_shape[s])
        throw InputError((assets_dir / recipe.shape_dirs.at(0) / (ArkitShapeNames()[s] + ".target")).string(),
                         "ARKit rig '" + rig.name + "'", "missing");
  if (rig.shape_count() == 0)
    throw InputError((assets_dir / recipe.shape_dirs.at(0)).string(), "ARKit rig '" + rig.name + "'", "no ARKit shape found");
  return rig;
}

}  // namespace viaface::face
