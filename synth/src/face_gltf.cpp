#include "viaface/synth/face_gltf.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "viaface/base/error.h"
#include "viaface/base/project_data.h"
#include "viaface/face/blendshape_rig.h"
#include "viaface/synth/framing.h"

namespace viaface::synth {
namespace {

constexpr double kMetresPerMm = 0.001;

std::string_view MorphsName(FaceGlbOptions::Morphs morphs) {
  switch (morphs) {
    case FaceGlbOptions::Morphs::kPca: return "pca";
    case FaceGlbOptions::Morphs::kPcaSplit: return "pca-split";
    case FaceGlbOptions::Morphs::kArkit: return "arkit";
  }
  return "pca";
}

// kPcaSplit (face_gltf.h): component k becomes pcK+ and pcK−, scaled so the motion's weights fit
// [0, 1]; the blink stays as it is.
void SplitComponents(FaceMorphBasis& basis, Eigen::MatrixXf& weights) {
  const Eigen::Index components = basis.scale.size();
  FaceMorphBasis split;
  split.rest = basis.rest;
  Eigen::MatrixXf split_weights(weights.rows(), weights.cols() + components);
  for (Eigen::Index k = 0; k < components; ++k) {
    const float largest = std::max(1.0f, weights.col(k).cwiseAbs().maxCoeff());
    split.names.push_back(basis.names[k] + "+");
    split.names.push_back(basis.names[k] + "-");
    split.deltas.push_back(largest * basis.deltas[k]);
    split.deltas.push_back(-largest * basis.deltas[k]);
    split_weights.col(2 * k) = (weights.col(k) / largest).cwiseMax(0.0f);
    split_weights.col(2 * k + 1) = (-weights.col(k) / largest).cwiseMax(0.0f);
  }
  for (Eigen::Index t = components; t < weights.cols(); ++t) {
    split.names.push_back(basis.names[t]);
    split.deltas.push_back(basis.deltas[t]);
    split_weights.col(components + t) = weights.col(t);
  }
  split.scale = basis.scale;
  for (Eigen::Index k = 0; k < components; ++k)
    split.scale[k] *= std::max(1.0f, weights.col(k).cwiseAbs().maxCoeff());
  basis = std::move(split);
  weights = std::move(split_weights);
}

/// What every face glb shares: the motion's head poses and fps, the options, the extras.
render::GltfScene FaceScene(const std::string& name, const FaceMotion& motion, const FaceGlbOptions& options) {
  render::GltfScene scene;
  scene.name = "head";
  scene.metres_per_unit = kMetresPerMm;
  scene.textures = options.textures;
  scene.max_texture_size = options.max_texture_size;
  scene.morph_tolerance = static_cast<float>(options.morph_tolerance_mm);
  scene.generator = "viaface";
  scene.animation.name = "speech";
  scene.animation.fps = motion.fps;
  scene.animation.pose = motion.head_pose;
  scene.extras = {{"generator", std::string("viaface")},
                  {"face", name},
                  {"morphs", std::string(MorphsName(options.morphs))},
                  {"fps", motion.fps},
                  {"frames", double(motion.frames())},
                  {"duration_s", motion.duration_s()}};
  if (!options.audio_file.empty()) scene.extras.emplace_back("audio", options.audio_file);
  return scene;
}

}  // namespace

FaceView HeadViewOfFace(const face::FaceModel& model) {
  const FaceLandmarks l = FindFaceLandmarks(model);
  render::RenderOptions options;  // the movie's defaults: 640 × 480 and its field of view
  const FramedCamera framed = FrameFace(l, Framing::kHead, options);
  FaceView view;
  view.centre_mm = framed.camera.target.cast<double>();
  const double distance = (framed.camera.eye - framed.camera.target).cast<double>().norm();
  view.fov_deg = options.fov_deg;
  view.height_mm = 2.0 * distance * std::tan(view.fov_deg * std::numbers::pi / 360.0);
  view.width_mm = 2.0 * l.half_width / kWidthFill;
  view.head = Eigen::AlignedBox3d(Eigen::Vector3d(l.centre_x - l.half_width, l.chin.y(), l.z_min),
                                  Eigen::Vector3d(l.centre_x + l.half_width, std::max(l.top.y(), l.crown.y()), l.z_max));
  return view;
}

void AddViewExtras(const FaceView& view, render::GltfScene& scene) {
  // Metres rounded to the micrometre: the float camera's last digits say nothing.
  auto metres = [](double mm) { return std::round(mm * 1000.0) / 1e6; };
  const Eigen::Vector3d c = view.centre_mm;
  scene.extras.emplace_back("view_centre", std::vector<double>{metres(c.x()), metres(c.y()), metres(c.z())});
  scene.extras.emplace_back("view_height", metres(view.height_mm));
  scene.extras.emplace_back("view_width", metres(view.width_mm));
  scene.extras.emplace_back("view_fov_deg", view.fov_deg);
  const Eigen::Vector3d lo = view.head.min(), hi = view.head.max();
  scene.extras.emplace_back("head_box", std::vector<double>{metres(lo.x()), metres(lo.y()), metres(lo.z()),
                                                            metres(hi.x()), metres(hi.y()), metres(hi.z())});
}

FaceMorphBasis LineariseFaceMorphs(const face::FaceModel& model) {
  FaceMorphBasis basis;
  const int components = model.component_count();
  basis.rest = model.RenderPositions(model.mean());
  basis.scale = model.component_variance().cwiseMax(0.0).cwiseSqrt();
  for (int k = 0; k < components; ++k) {
    const double s = basis.scale[k] > 0 ? basis.scale[k] : 1.0;
    basis.scale[k] = s;
    Eigen::VectorXd up = Eigen::VectorXd::Zero(components), down = up;
    up[k] = s;
    down[k] = -s;
    basis.names.push_back("pc" + std::to_string(k + 1));
    basis.deltas.push_back(0.5f * (model.RenderPositions(model.ShapeFromCoefficients(up)) -
                                   model.RenderPositions(model.ShapeFromCoefficients(down))));
  }
  if (model.blink_shape().size() > 0) {
    face::RenderExtras closed;
    closed.blink = 1.0;
    basis.names.push_back("blink");
    basis.deltas.push_back(model.RenderPositions(model.mean(), closed) - basis.rest);
  }
  return basis;
}

Eigen::MatrixXf FaceMorphWeights(const FaceMorphBasis& basis, const FaceMotion& motion) {
  const Eigen::Index components = basis.scale.size();
  assert(motion.coefficients.cols() == components);
  Eigen::MatrixXf weights(motion.frames(), basis.names.size());
  for (int f = 0; f < motion.frames(); ++f) {
    for (Eigen::Index k = 0; k < components; ++k) weights(f, k) = float(motion.coefficients(f, k) / basis.scale[k]);
    if (basis.has_blink()) weights(f, components) = float(motion.extras[f].blink);
  }
  return weights;
}

MorphLinearisationError MeasureMorphLinearisation(const face::FaceModel& model, const FaceMorphBasis& basis,
                                                  const FaceMotion& motion) {
  MorphLinearisationError error;
  const Eigen::MatrixXf weights = FaceMorphWeights(basis, motion);
  for (int f = 0; f < motion.frames(); ++f) {
    face::RenderExtras extras;
    extras.blink = motion.extras[f].blink;
    const Eigen::Matrix3Xf exact =
        model.RenderPositions(model.ShapeFromCoefficients(motion.coefficients.row(f).transpose()), extras);
    Eigen::Matrix3Xf linear = basis.rest;
    for (std::size_t t = 0; t < basis.deltas.size(); ++t) linear += weights(f, t) * basis.deltas[t];
    Eigen::Index vertex = 0;
    const double distance = (exact - linear).colwise().norm().maxCoeff(&vertex);
    if (distance > error.max_mm) error = {distance, f, static_cast<int>(vertex)};
  }
  return error;
}

std::vector<std::uint8_t> FaceMotionGlb(const face::FaceModel& model, const FaceMotion& motion,
                                        const FaceGlbOptions& options) {
  if (options.morphs == FaceGlbOptions::Morphs::kArkit)
    throw UsageError("--morphs arkit needs the face's ARKit rig and solved weights (FaceMotionGlbArkit)");
  assert(motion.coefficients.cols() == model.component_count());
  FaceMorphBasis basis = LineariseFaceMorphs(model);
  Eigen::MatrixXf weights = FaceMorphWeights(basis, motion);
  if (options.morphs == FaceGlbOptions::Morphs::kPcaSplit) SplitComponents(basis, weights);
  render::GltfScene scene = FaceScene(model.name(), motion, options);
  scene.topology = model.topology();
  scene.positions = basis.rest;
  for (std::size_t t = 0; t < basis.names.size(); ++t) scene.morphs.push_back({basis.names[t], basis.deltas[t]});
  scene.animation.weights = std::move(weights);
  std::string scales;
  for (Eigen::Index k = 0; k < basis.scale.size(); ++k) {
    char text[32];
    std::snprintf(text, sizeof text, "%s%.9g", k ? "," : "", basis.scale[k]);
    scales += text;
  }
  scene.extras.emplace_back("coefficient_scales", scales);
  AddViewExtras(HeadViewOfFace(model), scene);
  return render::EncodeGlb(scene);
}

std::vector<std::uint8_t> FaceMotionGlbArkit(const ArkitMeshMorphs& rig, const Eigen::MatrixXd& weights,
                                             const FaceMotion& motion, const FaceGlbOptions& options) {
  assert(weights.rows() == motion.frames());
  assert(weights.cols() == static_cast<Eigen::Index>(rig.names.size()) && rig.deltas.size() == rig.names.size());
  FaceGlbOptions arkit = options;
  arkit.morphs = FaceGlbOptions::Morphs::kArkit;
  render::GltfScene scene = FaceScene(rig.name, motion, arkit);
  scene.topology = rig.topology;
  scene.positions = rig.positions;
  for (std::size_t t = 0; t < rig.names.size(); ++t) scene.morphs.push_back({rig.names[t], rig.deltas[t]});
  scene.animation.weights = weights.cast<float>();
  return render::EncodeGlb(scene);
}

ArkitMeshMorphs ArkitMeshMorphsOfRig(const face::ArkitRig& rig, const std::filesystem::path& assets_dir) {
  const face::PostureRecipe recipe =
      face::ReadPostureRecipe(base::ProjectDataDir() / "faces" / rig.name / "recipe.json");
  face::RigFaceSummary summary;
  const face::FaceModelSource source = face::BuildRigFace(recipe, assets_dir, &summary);
  const auto& kept = summary.base_vertex_of;  // model vertex → base-mesh vertex
  const int n = static_cast<int>(kept.size());
  const int derived = source.derived.count();
  ArkitMeshMorphs morphs;
  morphs.name = rig.name;
  morphs.topology = source.topology;
  // Model vertices from the rig's base mesh, derived rows (seam copies, proxies) riding on them.
  auto with_derived = [&](const Eigen::Matrix3Xd& model) {
    Eigen::Matrix3Xf all(3, n + derived);
    all.leftCols(n) = model.cast<float>();
    if (derived > 0) {
      Eigen::Matrix3Xd rows = (source.derived.weights * model.transpose()).transpose();
      all.rightCols(derived) = rows.cast<float>();
    }
    return all;
  };
  Eigen::Matrix3Xd rest(3, n);
  for (int v = 0; v < n; ++v) rest.col(v) = rig.mesh.base.positions.col(kept[v]);
  morphs.positions = with_derived(rest);
  if (derived > 0 && source.derived.offsets.cols() == derived) morphs.positions.rightCols(derived) += source.derived.offsets.cast<float>();
  std::vector<int> model_of(rig.mesh.base.positions.cols(), -1);
  for (int v = 0; v < n; ++v) model_of[kept[v]] = v;
  for (const face::BlendShape& shape : rig.mesh.shapes) {
    Eigen::Matrix3Xd delta = Eigen::Matrix3Xd::Zero(3, n);
    for (std::size_t i = 0; i < shape.vertices.size(); ++i)
      if (const int v = model_of[shape.vertices[i]]; v >= 0) delta.col(v) = shape.deltas_mm.col(i);
    morphs.names.push_back(shape.name);
    morphs.deltas.push_back(with_derived(delta));
  }
  return morphs;
}

Eigen::MatrixXd ArkitTargetWeights(const ArkitMeshMorphs& morphs, const Eigen::MatrixXd& arkit_weights) {
  Eigen::MatrixXd weights(arkit_weights.rows(), static_cast<Eigen::Index>(morphs.names.size()));
  for (std::size_t t = 0; t < morphs.names.size(); ++t) {
    const int column = face::ArkitShapeIndex(morphs.names[t]);
    assert(column >= 0);
    weights.col(static_cast<Eigen::Index>(t)) = arkit_weights.col(column);
  }
  return weights;
}

}  // namespace viaface::synth
