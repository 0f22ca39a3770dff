// glTF export: a scene written to .glb and read back through tinygltf's own loader gives the
// planted mesh, morph targets (sparse), materials, textures (JPEG where the alpha changes nothing,
// PNG otherwise; scaled down to a cap), animation keys and extras; hidden parts are left out.
#include "viaface/render/gltf_writer.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>

#include "mesh_builder.h"
#include "scratch_folder.h"
#include "viaface/base/error.h"
#include "viaface/render/jpeg_io.h"
#include "viaface/render/png_io.h"

namespace viaface::render {
namespace {

/// A textured quad (with alpha, MASK) and an untextured box (BLEND, double-sided), in mm, with
/// two morph targets (one moving one quad corner, one moving the whole box) and a 5-frame animation.
GltfScene PlantedScene() {
  test::MeshBuilder mesh;
  const int skin = mesh.AddMaterial("skin", {0.8f, 0.6f, 0.5f});
  const int glass = mesh.AddMaterial("glass", {0.2f, 0.3f, 0.9f});
  mesh.AddRectangle(mesh.AddPart("quad", skin), -10, -10, 10, 10);
  mesh.AddBox(mesh.AddPart("box", glass), {20, 0, 0}, {30, 10, 10});
  mesh.AddPart("empty", glass);
  MeshTopology topology = mesh.Topology();
  topology.materials[skin].texture = 0;
  topology.materials[skin].alpha_mode = AlphaMode::kMask;
  topology.materials[skin].alpha_cutoff = 0.3f;
  topology.materials[glass].alpha_mode = AlphaMode::kBlend;
  topology.materials[glass].double_sided = true;
  Image image;
  image.width = 4;
  image.height = 2;
  image.rgb.assign(4 * 2 * 3, 200);
  image.alpha = {255, 255, 0, 0, 255, 255, 255, 255};
  topology.textures.push_back(image);

  GltfScene scene;
  scene.name = "thing";
  scene.topology = topology;
  scene.positions = mesh.Positions();
  const int vertices = static_cast<int>(scene.positions.cols());
  GltfMorphTarget corner{"corner", Eigen::Matrix3Xf::Zero(3, vertices)};
  corner.deltas.col(2) = Eigen::Vector3f(1, 2, 3);
  GltfMorphTarget lift{"lift", Eigen::Matrix3Xf::Zero(3, vertices)};
  for (int v = 4; v < vertices; ++v) lift.deltas.col(v) = Eigen::Vector3f(0, 5, 0);
  lift.deltas.col(5).x() = 1e-4f;  // within the tolerance: still stored, as y moves
  scene.morphs = {corner, lift};
  scene.morph_tolerance = 1e-3f;
  scene.metres_per_unit = 0.001;
  scene.animation.fps = 25;
  scene.animation.weights.resize(5, 2);
  for (int f = 0; f < 5; ++f) {
    scene.animation.weights(f, 0) = 0.25f * f;
    scene.animation.weights(f, 1) = -0.5f * f;
    Eigen::Matrix4f pose = Eigen::Matrix4f::Identity();
    pose.topLeftCorner<3, 3>() = Eigen::AngleAxisf(0.1f * f, Eigen::Vector3f::UnitY()).toRotationMatrix();
    pose.topRightCorner<3, 1>() = Eigen::Vector3f(f, 0, -2.0f * f);  // mm
    scene.animation.pose.push_back(pose);
  }
  scene.extras = {{"audio", std::string("take.wav")}, {"fps", 25.0}};
  return scene;
}

class GltfWriterTest : public ::testing::Test {
 protected:
  testing::ScratchFolder scratch_{"gltf-writer"};
};

TEST_F(GltfWriterTest, AGlbReadBackHoldsThePlantedMeshInMetres) {
  const GltfScene scene = PlantedScene();
  WriteGlb(scratch_ / "thing.glb", scene);
  const GltfSummary summary = ReadGlbSummary(scratch_ / "thing.glb");
  EXPECT_EQ(summary.bytes, std::filesystem::file_size(scratch_ / "thing.glb"));
  EXPECT_EQ(summary.generator, "viaface");
  EXPECT_EQ(summary.nodes, 1);
  EXPECT_EQ(summary.meshes, 1);
  EXPECT_EQ(summary.primitives, 2);  // the empty part is left out
  EXPECT_EQ(summary.vertex_count, scene.positions.cols());
  EXPECT_LT((summary.positions - scene.positions * 1e-3f).cwiseAbs().maxCoeff(), 1e-9f);
  EXPECT_EQ(summary.extras.at("audio"), "take.wav");
  EXPECT_EQ(summary.extras.at("fps"), "25");
}

TEST_F(GltfWriterTest, MorphTargetsAreSparseAndKeepTheirNamesAndOffsets) {
  const GltfScene scene = PlantedScene();
  WriteGlb(scratch_ / "thing.glb", scene);
  const GltfSummary summary = ReadGlbSummary(scratch_ / "thing.glb");
  ASSERT_EQ(summary.target_count, 2);
  EXPECT_EQ(summary.target_names, (std::vector<std::string>{"corner", "lift"}));
  EXPECT_EQ(summary.target_stored_vertices, (std::vector<int>{1, int(scene.positions.cols()) - 4}));
  for (int t = 0; t < 2; ++t)
    EXPECT_LT((summary.target_deltas[t] - scene.morphs[t].deltas * 1e-3f).cwiseAbs().maxCoeff(), 1e-9f) << t;
}

TEST_F(GltfWriterTest, MaterialsKeepAlphaModesAndTheTextureIsEmbedded) {
  WriteGlb(scratch_ / "thing.glb", PlantedScene());
  const GltfSummary summary = ReadGlbSummary(scratch_ / "thing.glb");
  EXPECT_EQ(summary.alpha_modes, (std::vector<std::string>{"MASK", "BLEND"}));
  EXPECT_EQ(summary.textured, (std::vector<bool>{true, false}));
  EXPECT_EQ(summary.images, 1);
  EXPECT_EQ(summary.textures, 1);
  EXPECT_GT(summary.view_bytes.at("image"), 8u);  // a PNG: signature and chunks
}

TEST_F(GltfWriterTest, ATextureWithTransparentTexelsTheMeshSamplesStaysPngWithItsAlpha) {
  WriteGlb(scratch_ / "thing.glb", PlantedScene());  // the quad's UVs span the whole 4 × 2 texture
  const GltfSummary summary = ReadGlbSummary(scratch_ / "thing.glb");
  ASSERT_EQ(summary.image_data.size(), 1u);
  EXPECT_EQ(summary.image_data[0].mime_type, "image/png");
  const Image image = DecodePng(summary.image_data[0].bytes);
  EXPECT_EQ(image.alpha, (std::vector<std::uint8_t>{255, 255, 0, 0, 255, 255, 255, 255}));
}

TEST_F(GltfWriterTest, AnOpaqueMaterialsTextureIsEmbeddedAsJpeg) {
  GltfScene scene = PlantedScene();
  scene.topology.materials[0].alpha_mode = AlphaMode::kOpaque;  // its alpha is then ignored
  WriteGlb(scratch_ / "opaque.glb", scene);
  const GltfSummary summary = ReadGlbSummary(scratch_ / "opaque.glb");
  ASSERT_EQ(summary.image_data.size(), 1u);
  EXPECT_EQ(summary.image_data[0].mime_type, "image/jpeg");
  const Image image = DecodeJpeg(summary.image_data[0].bytes);
  ASSERT_EQ(image.width, 4);
  ASSERT_EQ(image.height, 2);
  for (std::uint8_t c : image.rgb) EXPECT_NEAR(c, 200, 2);
  EXPECT_EQ(summary.alpha_modes[0], "OPAQUE");
  scene.jpeg_textures = false;
  WriteGlb(scratch_ / "png.glb", scene);
  EXPECT_EQ(ReadGlbSummary(scratch_ / "png.glb").image_data[0].mime_type, "image/png");
}

/// The planted scene with a 64 × 64 texture transparent from column 32 on, the quad's UVs
/// spanning u ∈ [0, u_max].
GltfScene HalfTransparentScene(float u_max) {
  GltfScene scene = PlantedScene();
  Image& image = scene.topology.textures[0];
  image.width = image.height = 64;
  image.rgb.assign(64 * 64 * 3, 120);
  image.alpha.assign(64 * 64, 255);
  for (int y = 0; y < 64; ++y)
    for (int x = 32; x < 64; ++x) image.alpha[y * 64 + x] = 0;
  for (int v = 0; v < 4; ++v) scene.topology.uvs(0, v) *= u_max;
  return scene;
}

TEST_F(GltfWriterTest, AMaskTextureOpaqueWhereverTheMeshSamplesItBecomesJpegAndTheMaterialOpaque) {
  // u ≤ 0.45: texel x ≤ 28.8, 3.7 texels from the first transparent centre (32.5): JPEG.
  WriteGlb(scratch_ / "left.glb", HalfTransparentScene(0.45f));
  const GltfSummary left = ReadGlbSummary(scratch_ / "left.glb");
  EXPECT_EQ(left.image_data.at(0).mime_type, "image/jpeg");
  EXPECT_EQ(left.alpha_modes, (std::vector<std::string>{"OPAQUE", "BLEND"}));
  // u ≤ 0.49: texel x ≤ 31.4, 1.1 texels from it — bilinear filtering reaches it: PNG, MASK.
  WriteGlb(scratch_ / "edge.glb", HalfTransparentScene(0.49f));
  const GltfSummary edge = ReadGlbSummary(scratch_ / "edge.glb");
  EXPECT_EQ(edge.image_data.at(0).mime_type, "image/png");
  EXPECT_EQ(edge.alpha_modes, (std::vector<std::string>{"MASK", "BLEND"}));
}

TEST_F(GltfWriterTest, ATextureOverTheSizeCapIsScaledDownKeepingItsAspect) {
  GltfScene scene = HalfTransparentScene(1.0f);
  scene.max_texture_size = 16;
  WriteGlb(scratch_ / "small.glb", scene);
  const Image image = DecodePng(ReadGlbSummary(scratch_ / "small.glb").image_data.at(0).bytes);
  EXPECT_EQ(image.width, 16);
  EXPECT_EQ(image.height, 16);
  ASSERT_TRUE(image.has_alpha());
  EXPECT_EQ(image.alpha[3], 255);   // x 3 of 16: the opaque half
  EXPECT_EQ(image.alpha[12], 0);    // x 12: the transparent half
  scene.max_texture_size = 64;      // not over the cap: as it is
  WriteGlb(scratch_ / "same.glb", scene);
  EXPECT_EQ(DecodePng(ReadGlbSummary(scratch_ / "same.glb").image_data.at(0).bytes).width, 64);
}

TEST_F(GltfWriterTest, HiddenPartsAreLeftOutAsTheRendererLeavesThemOut) {
  GltfScene scene = PlantedScene();
  // A third part over the quad's vertices, named "hidden".
  MeshPart hidden;
  hidden.name = "hidden";
  hidden.material = 1;
  hidden.triangles = {0, 1, 2};
  scene.topology.parts.push_back(hidden);
  WriteGlb(scratch_ / "hidden.glb", scene);
  EXPECT_EQ(ReadGlbSummary(scratch_ / "hidden.glb").primitives, 2);
  scene.topology.parts.back().name = "shell";
  scene.topology.materials[1].name = "hidden";  // the box's material: the box goes too
  WriteGlb(scratch_ / "hidden-material.glb", scene);
  const GltfSummary summary = ReadGlbSummary(scratch_ / "hidden-material.glb");
  EXPECT_EQ(summary.primitives, 1);
  EXPECT_EQ(summary.materials, 1);
}

TEST_F(GltfWriterTest, ArraysOfNumbersInTheExtrasReadBackCommaSeparated) {
  GltfScene scene = PlantedScene();
  scene.extras.emplace_back("view_centre", std::vector<double>{0.5, -1.25, 2});
  WriteGlb(scratch_ / "extras.glb", scene);
  EXPECT_EQ(ReadGlbSummary(scratch_ / "extras.glb").extras.at("view_centre"), "0.5,-1.25,2");
}

TEST_F(GltfWriterTest, WithoutTexturesTheMaterialTakesTheTexturesMeanColourAndIsOpaque) {
  GltfScene scene = PlantedScene();
  scene.textures = false;
  WriteGlb(scratch_ / "plain.glb", scene);
  const GltfSummary summary = ReadGlbSummary(scratch_ / "plain.glb");
  EXPECT_EQ(summary.images, 0);
  EXPECT_EQ(summary.view_bytes.count("image"), 0u);
  EXPECT_EQ(summary.alpha_modes, (std::vector<std::string>{"OPAQUE", "BLEND"}));
}

TEST_F(GltfWriterTest, TheAnimationLastsFramesOverFpsWithAHoldKey) {
  const GltfScene scene = PlantedScene();
  WriteGlb(scratch_ / "thing.glb", scene);
  const GltfSummary summary = ReadGlbSummary(scratch_ / "thing.glb");
  ASSERT_EQ(summary.animations, 1);
  EXPECT_NEAR(summary.animation_duration_s, 5 / 25.0, 1e-6);
  EXPECT_EQ(summary.animation_keys, 6);
  EXPECT_EQ(summary.channels, (std::vector<std::string>{"thing.weights", "thing.rotation", "thing.translation"}));
  ASSERT_EQ(summary.weights.rows(), 6);
  ASSERT_EQ(summary.weights.cols(), 2);
  EXPECT_FLOAT_EQ(summary.weights(3, 0), 0.75f);
  EXPECT_FLOAT_EQ(summary.weights(3, 1), -1.5f);
  EXPECT_FLOAT_EQ(summary.weights(5, 0), summary.weights(4, 0));  // the hold key
  // Frame 3: 0.3 rad about y, translation (3, 0, −6) mm in metres.
  const Eigen::Quaternionf q(summary.rotations(3, 3), summary.rotations(3, 0), summary.rotations(3, 1),
                             summary.rotations(3, 2));
  EXPECT_NEAR(q.angularDistance(Eigen::Quaternionf(Eigen::AngleAxisf(0.3f, Eigen::Vector3f::UnitY()))), 0.0, 1e-5);
  EXPECT_NEAR(summary.translations(3, 0), 0.003f, 1e-7);
  EXPECT_NEAR(summary.translations(3, 2), -0.006f, 1e-7);
}

TEST_F(GltfWriterTest, QuaternionsStaySignContinuousThroughAHalfTurn) {
  GltfScene scene = PlantedScene();
  for (int f = 0; f < 5; ++f)  // 0 to 4 × 80°: past 180°, where Eigen's quaternion would flip sign
    scene.animation.pose[f].topLeftCorner<3, 3>() =
        Eigen::AngleAxisf(f * 1.4f, Eigen::Vector3f::UnitY()).toRotationMatrix();
  WriteGlb(scratch_ / "turn.glb", scene);
  const GltfSummary summary = ReadGlbSummary(scratch_ / "turn.glb");
  for (int k = 1; k < summary.rotations.rows(); ++k)
    EXPECT_GT(summary.rotations.row(k).dot(summary.rotations.row(k - 1)), 0.0f) << k;
}

TEST_F(GltfWriterTest, AFileThatIsNotGlbIsRefusedNamingIt) {
  std::ofstream(scratch_ / "bad.glb") << "glTF but not really";
  try {
    ReadGlbSummary(scratch_ / "bad.glb");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.glb"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadGlbSummary(scratch_ / "missing.glb"), InputError);
}

}  // namespace
}  // namespace viaface::render
