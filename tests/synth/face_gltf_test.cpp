// The face's glb: round trip through tinygltf (targets, names, vertices in metres at the mean
// face, animation length, channels), the linearised morph targets against the renderer's
// RenderPositions, FaceMotionOfDrive against the estimator, the ARKit path, and the person face's
// textures and sizes (a DataTest).
#include "viaface/synth/face_gltf.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "scratch_folder.h"
#include "small_corpus.h"
#include "test_assets.h"
#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"
#include "viaface/face/face_catalog.h"
#include "viaface/synth/animate.h"
#include "viaface/synth/eye_motion.h"
#include "viaface/synth/framing.h"

namespace viaface::synth {
namespace {

namespace fs = std::filesystem;

/// A motion of `seconds` at `fps` that walks through the model's key postures (one a half
/// second, eased between), with the head turning ±4° and swaying ±3 mm, and a blink each 2 s.
FaceMotion PosturesMotion(const face::FaceModel& model, double seconds, double fps) {
  FaceMotionRecorder recorder(model, fps);
  const int frames = static_cast<int>(std::lround(seconds * fps));
  const Eigen::MatrixXd& postures = model.posture_coefficients();
  for (int f = 0; f < frames; ++f) {
    const double t = f / fps, u = t / 0.5;
    const int k = static_cast<int>(u) % model.posture_count(), next = (k + 1) % model.posture_count();
    const double blend = MinimumJerkStep(u - std::floor(u));
    const Eigen::VectorXd coefficients = (1 - blend) * postures.col(k) + blend * postures.col(next);
    Eigen::Matrix4f pose = Eigen::Matrix4f::Identity();
    pose.topLeftCorner<3, 3>() =
        Eigen::AngleAxisf(float(4.0 * std::numbers::pi / 180 * std::sin(t)), Eigen::Vector3f::UnitY()).toRotationMatrix();
    pose.topRightCorner<3, 1>() = Eigen::Vector3f(float(3 * std::sin(2 * t)), 0, 0);
    face::RenderExtras extras;
    extras.blink = std::max(0.0, 1.0 - std::abs(std::fmod(t, 2.0) - 1.0) / 0.15);
    recorder.AddFrame(model.FaceMarkersOfShape(model.ShapeFromCoefficients(coefficients)), coefficients, pose, extras);
  }
  return recorder.Finish();
}

class FaceGltfTest : public ::testing::Test {
 protected:
  static const face::FaceModel& Model() { return testing::BuiltinFace(); }
  testing::ScratchFolder scratch_{"face-gltf"};
};

TEST_F(FaceGltfTest, AGlbRoundTripHoldsTheComponentsTheMeanFaceAndTheMotion) {
  const face::FaceModel& model = Model();
  const FaceMotion motion = PosturesMotion(model, 3.0, 30.0);
  FaceGlbOptions options;
  options.audio_file = "take.wav";
  const std::vector<std::uint8_t> glb = FaceMotionGlb(model, motion, options);
  base::WriteFileAtomically(scratch_ / "face.glb", std::string_view(reinterpret_cast<const char*>(glb.data()), glb.size()));
  const render::GltfSummary summary = render::ReadGlbSummary(scratch_ / "face.glb");

  const int blink = model.blink_shape().size() > 0 ? 1 : 0;
  EXPECT_EQ(summary.target_count, model.component_count() + blink);
  std::vector<std::string> names;
  for (int k = 1; k <= model.component_count(); ++k) names.push_back("pc" + std::to_string(k));
  if (blink) names.push_back("blink");
  EXPECT_EQ(summary.target_names, names);
  EXPECT_NEAR(summary.animation_duration_s, motion.duration_s(), 1.0 / motion.fps);
  EXPECT_EQ(summary.channels, (std::vector<std::string>{"head.weights", "head.rotation", "head.translation"}));
  EXPECT_EQ(summary.vertex_count, model.topology().vertex_count);
  // The model's own vertices at rest are the mean face, in metres.
  const Eigen::Map<const Eigen::Matrix3Xd> mean(model.mean().data(), 3, model.vertex_count());
  EXPECT_LT((summary.positions.leftCols(model.vertex_count()).cast<double>() - 1e-3 * mean).cwiseAbs().maxCoeff(), 1e-7);
  // Frame 20's weights are its coefficients over the scales.
  const FaceMorphBasis basis = LineariseFaceMorphs(model);
  for (int k = 0; k < model.component_count(); ++k)
    EXPECT_NEAR(summary.weights(20, k), motion.coefficients(20, k) / basis.scale[k], 1e-5) << k;
  EXPECT_EQ(summary.extras.at("audio"), "take.wav");
  EXPECT_EQ(summary.extras.at("morphs"), "pca");
  EXPECT_EQ(summary.extras.at("face"), model.name());
}

/// Numbers of a comma-separated extras value.
std::vector<double> Numbers(const std::string& text) {
  std::vector<double> numbers;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) numbers.push_back(std::stod(item));
  return numbers;
}

/// The head view read back from a glb's extras puts the crown (or the hair's top) and the chin
/// where the movie's head framing puts them: seen from view_centre + d z with d the distance at
/// which view_height fills view_fov_deg, their heights in the frame (NDC, −1 bottom to 1 top)
/// are the framing's — crown 0.90 and chin −0.80 (kHeadHeadroom, kHeadFill), or with hair its top
/// 0.96 and the chin −0.84 (kHairHeadroom, kHairFill) —; and head_box spans chin to top.
void ExpectTheMoviesHeadFraming(const face::FaceModel& model, const render::GltfSummary& summary) {
  const std::vector<double> centre = Numbers(summary.extras.at("view_centre"));
  ASSERT_EQ(centre.size(), 3u);
  const double height = std::stod(summary.extras.at("view_height"));
  const double fov = std::stod(summary.extras.at("view_fov_deg"));
  const double t = std::tan(fov * std::numbers::pi / 360.0), distance = height / 2 / t;
  const Eigen::Vector3d eye = 1000.0 * Eigen::Vector3d(centre[0], centre[1], centre[2] + distance);  // mm
  auto ndc = [&](const Eigen::Vector3d& p) { return (p.y() - eye.y()) / ((eye.z() - p.z()) * t); };
  const FaceLandmarks l = FindFaceLandmarks(model);
  const bool hair = l.top.y() - l.crown.y() > 0.01 * (l.crown.y() - l.chin.y());
  const double top = hair ? 1 - 2 * kHairHeadroom : 1 - 2 * kHeadHeadroom;
  const double chin = top - 2 * (hair ? kHairFill : kHeadFill);
  EXPECT_NEAR(ndc(hair ? l.top : l.crown), top, 0.01) << model.name();
  EXPECT_NEAR(ndc(l.chin), chin, 0.01) << model.name();
  EXPECT_NEAR(centre[0] * 1000, l.centre_x, 0.01);
  const std::vector<double> box = Numbers(summary.extras.at("head_box"));
  ASSERT_EQ(box.size(), 6u);
  EXPECT_NEAR(box[1] * 1000, l.chin.y(), 0.01);
  EXPECT_NEAR(box[4] * 1000, std::max(l.top.y(), l.crown.y()), 0.01);
  EXPECT_GT(std::stod(summary.extras.at("view_width")) * 1000, 2 * l.half_width);  // the ears fit across
}

TEST_F(FaceGltfTest, TheSceneExtrasFrameTheHeadAsTheMovieDoes) {
  const face::FaceModel& model = Model();
  const std::vector<std::uint8_t> glb = FaceMotionGlb(model, PosturesMotion(model, 0.5, 30.0), {});
  base::WriteFileAtomically(scratch_ / "view.glb", std::string_view(reinterpret_cast<const char*>(glb.data()), glb.size()));
  ExpectTheMoviesHeadFraming(model, render::ReadGlbSummary(scratch_ / "view.glb"));
}

// pca-split gives every frame the same shape as pca (the halves recompose the signed weight),
// with every weight in [0, 1].
TEST_F(FaceGltfTest, SplitComponentsGiveTheSameShapesWithWeightsInTheUnitRange) {
  const face::FaceModel& model = Model();
  const FaceMotion motion = PosturesMotion(model, 2.0, 30.0);
  auto summary_of = [&](FaceGlbOptions::Morphs morphs, const char* name) {
    FaceGlbOptions options;
    options.morphs = morphs;
    options.morph_tolerance_mm = 0;  // every vertex stored: the sums compare exactly
    const std::vector<std::uint8_t> glb = FaceMotionGlb(model, motion, options);
    base::WriteFileAtomically(scratch_ / name, std::string_view(reinterpret_cast<const char*>(glb.data()), glb.size()));
    return render::ReadGlbSummary(scratch_ / name);
  };
  const render::GltfSummary signed_ = summary_of(FaceGlbOptions::Morphs::kPca, "signed.glb");
  const render::GltfSummary split = summary_of(FaceGlbOptions::Morphs::kPcaSplit, "split.glb");
  const int components = model.component_count();
  ASSERT_EQ(split.target_count, signed_.target_count + components);
  EXPECT_LT(signed_.weights.minCoeff(), -0.1f) << "the motion should need negative weights";
  EXPECT_GE(split.weights.minCoeff(), 0.0f);
  EXPECT_LE(split.weights.maxCoeff(), 1.0f + 1e-6f);
  auto shape = [](const render::GltfSummary& s, int key) {
    Eigen::Matrix3Xf p = s.positions;
    for (int t = 0; t < s.target_count; ++t) p += s.weights(key, t) * s.target_deltas[t];
    return p;
  };
  for (int key = 0; key < signed_.weights.rows(); key += 7)
    EXPECT_LT((shape(split, key) - shape(signed_, key)).cwiseAbs().maxCoeff(), 1e-6f) << "key " << key;  // metres
}

TEST_F(FaceGltfTest, TheLinearTargetsReproduceRenderPositionsAndOnlyTheRigidGroupsDiffer) {
  const face::FaceModel& model = Model();
  const FaceMotion motion = PosturesMotion(model, 4.0, 30.0);
  const FaceMorphBasis basis = LineariseFaceMorphs(model);
  const MorphLinearisationError error = MeasureMorphLinearisation(model, basis, motion);
  std::printf("builtin: linearised morph targets within %.4f mm of RenderPositions (frame %d, vertex %d)\n",
              error.max_mm, error.frame, error.vertex);
  EXPECT_LT(error.max_mm, 0.5);
  // Outside the rigid groups the model is linear: the worst vertex must be in one of them, or the
  // error is at float rounding.
  bool in_rigid = false;
  for (const auto& group : model.derived().rigid)
    in_rigid |= error.vertex >= model.vertex_count() + group.first &&
                error.vertex < model.vertex_count() + group.first + group.count;
  EXPECT_TRUE(in_rigid || error.max_mm < 1e-3) << error.vertex;
}

TEST_F(FaceGltfTest, MotionOfADriveFollowsTheEstimatorAndHoldsThroughAFrameWithoutMarkers) {
  const face::FaceModel& model = Model();
  const FaceMotion posed = PosturesMotion(model, 1.0, 30.0);
  FaceDrive drive;
  drive.fps = 30.0;
  drive.face_markers = posed.face_markers;
  drive.face_markers.row(10).setConstant(std::numeric_limits<double>::quiet_NaN());
  drive.head_pose = posed.head_pose;
  AnimateOptions options;
  options.fps = 30.0;
  const FaceMotion motion = FaceMotionOfDrive(model, drive, options);
  ASSERT_EQ(motion.frames(), posed.frames());
  EXPECT_EQ(motion.coefficients.cols(), model.component_count());
  EXPECT_EQ(motion.marker_names.size(), model.FaceMarkerIndices().size());
  EXPECT_EQ(motion.face, model.name());
  // The ridge estimator recovers a posture's coefficients from its own markers to ~1e-6 relative.
  const double tolerance = 1e-5 * posed.coefficients.cwiseAbs().maxCoeff();
  for (int f : {0, 9, 20})
    EXPECT_LT((motion.coefficients.row(f) - posed.coefficients.row(f)).cwiseAbs().maxCoeff(), tolerance) << f;
  EXPECT_EQ(motion.coefficients.row(10), motion.coefficients.row(9));  // held
  // Gaze on the camera: straight ahead when the head is still, about −4° · sin t in yaw as it turns.
  const FaceLandmarks landmarks = FindFaceLandmarks(model);
  const FramedCamera framed = FrameFace(landmarks, options.framing, options.render);
  const face::RenderExtras at_camera = GazeAtCamera(landmarks, framed.camera.eye, drive.head_pose[20]);
  EXPECT_NEAR(motion.extras[20].gaze_yaw_deg, at_camera.gaze_yaw_deg, 3.0);  // + a saccade of at most 3°
  EXPECT_EQ(motion.head_pose[20], drive.head_pose[20]);
}

TEST_F(FaceGltfTest, AnArkitRigIsWrittenWithItsNamesAndSolvedWeights) {
  const face::FaceModel& model = Model();
  const FaceMotion motion = PosturesMotion(model, 1.0, 30.0);
  ArkitMeshMorphs rig;
  rig.name = "rig";
  rig.topology = model.topology();
  rig.positions = model.RenderPositions(model.mean());
  rig.names = {"jawOpen", "mouthSmileLeft"};
  const FaceMorphBasis basis = LineariseFaceMorphs(model);
  rig.deltas = {basis.deltas[0], basis.deltas[1]};
  Eigen::MatrixXd weights = Eigen::MatrixXd::Zero(motion.frames(), 2);
  for (int f = 0; f < motion.frames(); ++f) weights(f, 0) = f / double(motion.frames()), weights(f, 1) = 0.5;
  const std::vector<std::uint8_t> glb = FaceMotionGlbArkit(rig, weights, motion, {});
  base::WriteFileAtomically(scratch_ / "rig.glb", std::string_view(reinterpret_cast<const char*>(glb.data()), glb.size()));
  const render::GltfSummary summary = render::ReadGlbSummary(scratch_ / "rig.glb");
  EXPECT_EQ(summary.target_names, rig.names);
  EXPECT_EQ(summary.extras.at("morphs"), "arkit");
  EXPECT_NEAR(summary.weights(15, 0), 0.5, 1e-6);
  EXPECT_NEAR(summary.weights(15, 1), 0.5, 1e-6);
}

TEST_F(FaceGltfTest, ArkitMorphsWithoutARigAreAUsageError) {
  FaceGlbOptions options;
  options.morphs = FaceGlbOptions::Morphs::kArkit;
  EXPECT_THROW(FaceMotionGlb(Model(), PosturesMotion(Model(), 0.2, 30.0), options), UsageError);
}

/// glb bytes and export time of a 10 s motion at 60 fps, printed (the figures in the report).
/// Returns the linearisation error (mm).
double MeasureTenSeconds(const face::FaceModel& model, const fs::path& folder) {
  const FaceMotion motion = PosturesMotion(model, 10.0, 60.0);
  for (bool textures : {true, false}) {
    FaceGlbOptions options;
    options.textures = textures;
    const auto start = std::chrono::steady_clock::now();
    const std::vector<std::uint8_t> glb = FaceMotionGlb(model, motion, options);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const fs::path path = folder / (model.name() + (textures ? "-textured.glb" : "-plain.glb"));
    base::WriteFileAtomically(path, std::string_view(reinterpret_cast<const char*>(glb.data()), glb.size()));
    const render::GltfSummary summary = render::ReadGlbSummary(path);
    std::printf("%s, 10 s at 60 fps, textures %s: %zu bytes (mesh %zu, morph %zu, animation %zu, image %zu), "
                "%d vertices, stored per target:",
                model.name().c_str(), textures ? "on" : "off", glb.size(), summary.view_bytes.count("mesh") ? summary.view_bytes.at("mesh") : 0,
                summary.view_bytes.count("morph") ? summary.view_bytes.at("morph") : 0,
                summary.view_bytes.count("animation") ? summary.view_bytes.at("animation") : 0,
                summary.view_bytes.count("image") ? summary.view_bytes.at("image") : 0, summary.vertex_count);
    for (int n : summary.target_stored_vertices) std::printf(" %d", n);
    std::printf("; %.3f s to encode\n", seconds);
    // The mesh and motion well under 2 MB; the person face's textures (2048² skin) in ~2.4 MB.
    EXPECT_LT(glb.size() - (summary.view_bytes.count("image") ? summary.view_bytes.at("image") : 0), 2'000'000u);
    EXPECT_LT(glb.size(), 4'000'000u);
  }
  const MorphLinearisationError error = MeasureMorphLinearisation(model, LineariseFaceMorphs(model), motion);
  std::string group = "no rigid group";
  for (const auto& g : model.derived().rigid)
    if (error.vertex >= model.vertex_count() + g.first && error.vertex < model.vertex_count() + g.first + g.count)
      group = g.name;
  std::printf("%s: linearisation within %.4f mm (frame %d, vertex %d: %s)\n", model.name().c_str(), error.max_mm,
              error.frame, error.vertex, group.c_str());
  return error.max_mm;
}

TEST_F(FaceGltfTest, TenSecondsOfTheBuiltinFaceFitInTwoMegabytes) { MeasureTenSeconds(Model(), scratch_.path()); }

TEST(FaceGltfDataTest, ThePersonFaceCarriesItsTexturesAndFitsTheSizeTarget) {
  VIAFACE_REQUIRE_ASSETS(assets);
  face::FaceCatalogOptions catalog;
  catalog.assets_dir = assets.string();
  const face::FaceModel model = face::FaceModel::Load(face::ResolveFaceModel("person", catalog));
  testing::ScratchFolder scratch("face-gltf-person");
  const std::vector<std::uint8_t> glb = FaceMotionGlb(model, PosturesMotion(model, 1.0, 30.0), {});
  base::WriteFileAtomically(scratch / "person.glb", std::string_view(reinterpret_cast<const char*>(glb.data()), glb.size()));
  const render::GltfSummary summary = render::ReadGlbSummary(scratch / "person.glb");
  EXPECT_GE(summary.images, 1);
  EXPECT_LE(summary.materials, static_cast<int>(model.topology().materials.size()));  // unused ones left out
  int textured = 0;
  for (bool t : summary.textured) textured += t;
  EXPECT_GE(textured, 1);
  const std::set<std::string> modes(summary.alpha_modes.begin(), summary.alpha_modes.end());
  EXPECT_TRUE(modes.count("BLEND") || modes.count("MASK"));  // hair, lashes, brows are cut-outs or blended
  // The opaque skin and tongue, and the eyes (whose transparent texels no drawn triangle
  // samples), as JPEG; hair, brows, lashes and teeth need their alpha: PNG.
  std::map<std::string, std::string> mime;
  for (const auto& image : summary.image_data) mime[image.name] = image.mime_type;
  for (const auto& expected : std::map<std::string, std::string>{{"skin", "image/jpeg"}, {"hair", "image/png"}}) {
    const std::string& name = expected.first;  // not a structured binding: clang 14 cannot capture one
    const std::string& material = expected.second;
    const auto& materials = model.topology().materials;
    const auto m = std::find_if(materials.begin(), materials.end(), [&](const auto& x) { return x.name == name; });
    ASSERT_NE(m, materials.end()) << name;
    EXPECT_EQ(mime.at("texture" + std::to_string(m->texture)), material) << name;
  }
  EXPECT_LT(summary.view_bytes.at("image"), 3'000'000u);  // 9.1 MB of PNGs before
  ExpectTheMoviesHeadFraming(model, summary);
  // The lower teeth turn with the jaw (Horn), which a morph target can only follow along the
  // chord: 2.28 mm at the widest posture, measured; the bound keeps it from growing unnoticed.
  EXPECT_LT(MeasureTenSeconds(model, scratch.path()), 3.0);
}

}  // namespace
}  // namespace viaface::synth
