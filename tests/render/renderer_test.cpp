#include "viaface/render/renderer.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <vector>

#include "mesh_builder.h"
#include "viaface/render/render_benchmark.h"

namespace viaface::render {
namespace {

using namespace test;

// Mean position of non-background pixels.
Eigen::Vector2f ForegroundCentroid(const Image& image, const RenderOptions& options, int* count = nullptr) {
  Eigen::Vector2f sum = Eigen::Vector2f::Zero();
  int n = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (!IsBackground(image, x, y, options)) {
        sum += Eigen::Vector2f(x + 0.5f, y + 0.5f);
        ++n;
      }
  if (count) *count = n;
  return n ? Eigen::Vector2f(sum / float(n)) : Eigen::Vector2f(-1, -1);
}

TEST(ComputeVertexNormalsTest, FlatQuadHasUnitNormalsAlongPlusZ) {
  MeshBuilder mesh;
  auto& part = mesh.AddPart("skin", mesh.AddMaterial("skin", {1, 1, 1}));
  mesh.AddRectangle(part, -1, -2, 3, 4, 0.5f);
  const Eigen::Matrix3Xf n = ComputeVertexNormals(mesh.Topology(), mesh.Positions());
  for (int v = 0; v < n.cols(); ++v) EXPECT_LT((n.col(v) - Eigen::Vector3f::UnitZ()).norm(), 1e-6f);
}

TEST(ComputeVertexNormalsTest, SphereNormalsAreRadialAndUnusedVerticesGetPlusZ) {
  MeshBuilder mesh;
  auto& part = mesh.AddPart("skin", mesh.AddMaterial("skin", {1, 1, 1}));
  const Eigen::Vector3f centre(1, 2, 3);
  mesh.AddSphere(part, centre, 2.0f, 24, 48);
  mesh.AddVertex({-1, -1, -1});  // used by no triangle
  const Eigen::Matrix3Xf p = mesh.Positions();
  const Eigen::Matrix3Xf n = ComputeVertexNormals(mesh.Topology(), p);
  // Skip the poles, where the UV sphere's degenerate triangles meet.
  for (int v = 49; v < n.cols() - 50; ++v) {
    EXPECT_NEAR(n.col(v).norm(), 1, 1e-5f);
    EXPECT_GT(n.col(v).dot((p.col(v) - centre).normalized()), 0.995f) << v;
  }
  EXPECT_EQ(n.col(n.cols() - 1), Eigen::Vector3f::UnitZ());
}

TEST(ComputeVertexNormalsTest, FaceNormalsAreWeightedByArea) {
  // Vertex 0 is shared by a triangle of area 2 in the xy plane (normal +z) and one of area
  // 0.5 in the xz plane (normal −y... oriented so it is +y). Weighted sum: (0, 0.5, 2).
  MeshBuilder mesh;
  auto& part = mesh.AddPart("skin", mesh.AddMaterial("skin", {1, 1, 1}));
  const auto o = mesh.AddVertex({0, 0, 0}), a = mesh.AddVertex({2, 0, 0}), b = mesh.AddVertex({0, 2, 0}),
             c = mesh.AddVertex({0, 0, 1}), d = mesh.AddVertex({1, 0, 0});
  part.triangles = {o, a, b, o, c, d};  // (a−o)×(b−o) = (0,0,4); (c−o)×(d−o) = (0,1,0)
  const Eigen::Matrix3Xf n = ComputeVertexNormals(mesh.Topology(), mesh.Positions());
  EXPECT_LT((n.col(0) - Eigen::Vector3f(0, 1, 4).normalized()).norm(), 1e-6f);
}

TEST(RendererTest, CornersShowTheBackgroundAndTheCentreShowsTheObject) {
  MeshBuilder mesh;
  auto& part = mesh.AddPart("skin", mesh.AddMaterial("skin", {0.8f, 0.1f, 0.1f}));
  mesh.AddSphere(part, {0, 0, 0}, 1);
  const RenderOptions options = SmallOptions();
  Renderer renderer(mesh.Topology(), options);
  EXPECT_NE(renderer.GlDescription().find("Core"), std::string::npos) << renderer.GlDescription();
  const Image& image = renderer.Render(mesh.Positions());
  ASSERT_EQ(image.width, 96);
  ASSERT_EQ(image.height, 72);
  ASSERT_EQ(image.rgb.size(), 96u * 72 * 3);
  for (const auto& [x, y] : {std::pair{0, 0}, std::pair{95, 0}, std::pair{0, 71}, std::pair{95, 71}}) {
    EXPECT_TRUE(IsBackground(image, x, y, options, 0))
        << x << "," << y << ": " << int(image.Pixel(x, y)[0]) << " " << int(image.Pixel(x, y)[1]) << " "
        << int(image.Pixel(x, y)[2]);
  }
  const std::uint8_t* centre = image.Pixel(48, 36);
  EXPECT_GT(centre[0], 120);
  EXPECT_GT(centre[0], centre[1] + 60);
  EXPECT_GT(centre[0], centre[2] + 60);
}

TEST(RendererTest, KeyLightFromTheUpperLeftMakesThatSideBrighter) {
  MeshBuilder mesh;
  auto& part = mesh.AddPart("skin", mesh.AddMaterial("skin", {0.7f, 0.7f, 0.7f}, 0.1f));
  mesh.AddSphere(part, {0, 0, 0}, 1);
  const RenderOptions options = SmallOptions();
  Renderer renderer(mesh.Topology(), options);
  const Image& image = renderer.Render(mesh.Positions());
  const Eigen::Vector3f upper_left = ProjectToPixel(renderer.camera(), {-0.6f, 0.6f, 0.5f}, 96, 72);
  const Eigen::Vector3f lower_right = ProjectToPixel(renderer.camera(), {0.6f, -0.6f, 0.5f}, 96, 72);
  const float lit = Luma(image.Pixel(int(upper_left.x()), int(upper_left.y())));
  const float shadowed = Luma(image.Pixel(int(lower_right.x()), int(lower_right.y())));
  EXPECT_GT(lit, shadowed + 40) << lit << " vs " << shadowed;
  EXPECT_LT(lit, 255);  // not clipped
}

TEST(RendererTest, HiddenPartsAreNotDrawn) {
  MeshBuilder mesh;
  const int skin = mesh.AddMaterial("skin", {0.9f, 0.9f, 0.9f});
  const int hidden = mesh.AddMaterial("hidden", {0.9f, 0.9f, 0.9f});
  mesh.AddRectangle(mesh.AddPart("skin", skin), -1, -1, -0.34f, 1);
  mesh.AddRectangle(mesh.AddPart("hidden", skin), -0.33f, -1, 0.33f, 1);     // hidden by part name
  mesh.AddRectangle(mesh.AddPart("cheek", hidden), 0.34f, -1, 1, 1);        // hidden by material name
  const RenderOptions options = SmallOptions();
  Renderer renderer(mesh.Topology(), options);
  const Image& image = renderer.Render(mesh.Positions());
  const Camera& camera = renderer.camera();
  auto pixel_of = [&](float x, float y) { return ProjectToPixel(camera, {x, y, 0}, 96, 72); };
  const Eigen::Vector3f left = pixel_of(-0.7f, 0), middle = pixel_of(0, 0), right = pixel_of(0.7f, 0);
  EXPECT_FALSE(IsBackground(image, int(left.x()), int(left.y()), options, 10));
  EXPECT_TRUE(IsBackground(image, int(middle.x()), int(middle.y()), options, 0));
  EXPECT_TRUE(IsBackground(image, int(right.x()), int(right.y()), options, 0));
}

TEST(RendererTest, EachPartUsesItsOwnMaterial) {
  MeshBuilder mesh;
  mesh.AddRectangle(mesh.AddPart("lips", mesh.AddMaterial("lips", {0.8f, 0.05f, 0.05f})), -1, -1, 0, 1);
  mesh.AddRectangle(mesh.AddPart("iris", mesh.AddMaterial("iris", {0.05f, 0.1f, 0.8f})), 0, -1, 1, 1);
  Renderer renderer(mesh.Topology(), SmallOptions());
  const Image& image = renderer.Render(mesh.Positions());
  const Eigen::Vector3f left = ProjectToPixel(renderer.camera(), {-0.5f, 0, 0}, 96, 72);
  const Eigen::Vector3f right = ProjectToPixel(renderer.camera(), {0.5f, 0, 0}, 96, 72);
  const std::uint8_t* l = image.Pixel(int(left.x()), int(left.y()));
  const std::uint8_t* r = image.Pixel(int(right.x()), int(right.y()));
  EXPECT_GT(l[0], l[2] + 80);
  EXPECT_GT(r[2], r[0] + 80);
}

// Counts pixels that are neither background nor the flat interior colour of the triangle.
int IntermediatePixels(int samples) {
  MeshBuilder mesh;
  auto& part = mesh.AddPart("skin", mesh.AddMaterial("skin", {0.9f, 0.9f, 0.9f}));
  mesh.AddTriangle(part, {-1, -0.8f, 0}, {1, -0.5f, 0}, {-0.2f, 1, 0});  // edges at odd slopes
  const RenderOptions options = SmallOptions(samples);
  Renderer renderer(mesh.Topology(), options);
  EXPECT_EQ(renderer.samples(), samples);
  const Image& image = renderer.Render(mesh.Positions());
  const Eigen::Vector3f inside = ProjectToPixel(renderer.camera(), {-0.1f, -0.1f, 0}, 96, 72);
  const std::uint8_t* interior = image.Pixel(int(inside.x()), int(inside.y()));
  const std::uint8_t* background = image.Pixel(0, 0);
  int count = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* p = image.Pixel(x, y);
      int to_interior = 0, to_background = 0;
      for (int c = 0; c < 3; ++c) {
        to_interior = std::max(to_interior, std::abs(int(p[c]) - int(interior[c])));
        to_background = std::max(to_background, std::abs(int(p[c]) - int(background[c])));
      }
      if (to_interior > 6 && to_background > 6) ++count;
    }
  return count;
}

TEST(RendererTest, MultisamplingBlendsEdgesWhileSingleSamplingDoesNot) {
  EXPECT_EQ(IntermediatePixels(1), 0);
  EXPECT_GT(IntermediatePixels(4), 40);  // the three edges run ~200 pixels in all
}

TEST(RendererTest, RowsAreTopDown) {
  MeshBuilder mesh;
  auto& part = mesh.AddPart("skin", mesh.AddMaterial("skin", {0.9f, 0.9f, 0.9f}));
  mesh.AddTriangle(part, {-0.5f, 0.2f, 0}, {0.5f, 0.2f, 0}, {0, 0.9f, 0});  // above y = 0
  const RenderOptions options = SmallOptions();
  Renderer renderer(mesh.Topology(), options);
  Eigen::Matrix3Xf frame_bounds(3, 2);
  frame_bounds << -1, 1, -1, 1, 0, 0;
  renderer.FrameCamera(frame_bounds);  // the square [-1, 1]², so y = 0 is the middle row
  const Image& image = renderer.Render(mesh.Positions());
  int top = 0, bottom = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (!IsBackground(image, x, y, options)) (y < image.height / 2 ? top : bottom)++;
  EXPECT_GT(top, 200);
  EXPECT_EQ(bottom, 0);
}

TEST(RendererTest, PoseTranslationMovesTheMeshInTheImage) {
  MeshBuilder mesh;
  auto& part = mesh.AddPart("skin", mesh.AddMaterial("skin", {0.9f, 0.9f, 0.9f}));
  mesh.AddRectangle(part, -0.2f, -0.2f, 0.2f, 0.2f);
  const RenderOptions options = SmallOptions();
  Renderer renderer(mesh.Topology(), options);
  Eigen::Matrix3Xf frame_bounds(3, 2);
  frame_bounds << -1, 1, -1, 1, 0, 0;
  renderer.FrameCamera(frame_bounds);
  const Eigen::Vector2f still = ForegroundCentroid(renderer.Render(mesh.Positions()), options);
  EXPECT_NEAR(still.x(), 48, 0.5f);
  EXPECT_NEAR(still.y(), 36, 0.5f);
  Eigen::Matrix4f pose = Eigen::Matrix4f::Identity();
  pose.block<3, 1>(0, 3) = Eigen::Vector3f(0.5f, -0.4f, 0);  // right and down
  const Eigen::Vector2f moved = ForegroundCentroid(renderer.Render(mesh.Positions(), pose), options);
  const Eigen::Vector3f expected = ProjectToPixel(renderer.camera(), {0.5f, -0.4f, 0}, 96, 72);
  EXPECT_NEAR(moved.x(), expected.x(), 0.75f);
  EXPECT_NEAR(moved.y(), expected.y(), 0.75f);
  EXPECT_GT(moved.x(), still.x() + 10);
  EXPECT_GT(moved.y(), still.y() + 8);
}

TEST(RendererTest, FrameCameraKeepsTheWholeMeshInView) {
  struct Case {
    Eigen::Vector3f lo, hi;
    float yaw_deg, pitch_deg;
  };
  const Case cases[] = {{{-80, -110, -60}, {80, 120, 70}, 0, 0},
                        {{100, 5, -3}, {102, 9, 1}, 25, 10},
                        {{-5, -0.3f, -0.3f}, {5, 0.3f, 0.3f}, 0, 0},
                        {{-0.3f, -5, -0.3f}, {0.3f, 5, 0.3f}, -40, -15}};
  for (const Case& c : cases) {
    MeshBuilder mesh;
    mesh.AddBox(mesh.AddPart("skin", mesh.AddMaterial("skin", {0.9f, 0.9f, 0.9f})), c.lo, c.hi);
    RenderOptions options = SmallOptions();
    options.yaw_deg = c.yaw_deg;
    options.pitch_deg = c.pitch_deg;
    Renderer renderer(mesh.Topology(), options);
    const Image& image = renderer.Render(mesh.Positions());  // framed on its first positions
    int x_min = image.width, x_max = -1, y_min = image.height, y_max = -1;
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x)
        if (!IsBackground(image, x, y, options)) {
          x_min = std::min(x_min, x), x_max = std::max(x_max, x);
          y_min = std::min(y_min, y), y_max = std::max(y_max, y);
        }
    EXPECT_GT(x_min, 0);
    EXPECT_GT(y_min, 0);
    EXPECT_LT(x_max, image.width - 1);
    EXPECT_LT(y_max, image.height - 1);
    // ...and fills a good part of it.
    EXPECT_TRUE(x_max - x_min > 0.5 * image.width || y_max - y_min > 0.5 * image.height)
        << x_min << ".." << x_max << " × " << y_min << ".." << y_max;
  }
}

TEST(RendererTest, TexturesFollowTheObjConventionVUp) {
  MeshBuilder mesh;
  auto& part = mesh.AddPart("skin", mesh.AddMaterial("skin", {1, 1, 1}));
  mesh.AddRectangle(part, -1, -1, 1, 1);
  MeshTopology topology = mesh.Topology();
  topology.uvs.resize(2, 4);
  topology.uvs << 0, 1, 1, 0,  //
      0, 0, 1, 1;                // v = 1 at the top of the quad
  Image texture;  // top row red, bottom row blue
  texture.width = 2;
  texture.height = 2;
  texture.rgb = {255, 0, 0, 255, 0, 0, 0, 0, 255, 0, 0, 255};
  topology.textures.push_back(texture);
  topology.materials[0].texture = 0;
  Renderer renderer(topology, SmallOptions());
  const Image& image = renderer.Render(mesh.Positions());
  const Eigen::Vector3f top = ProjectToPixel(renderer.camera(), {0, 0.6f, 0}, 96, 72);
  const Eigen::Vector3f bottom = ProjectToPixel(renderer.camera(), {0, -0.6f, 0}, 96, 72);
  const std::uint8_t* t = image.Pixel(int(top.x()), int(top.y()));
  const std::uint8_t* b = image.Pixel(int(bottom.x()), int(bottom.y()));
  EXPECT_GT(t[0], t[2] + 80);
  EXPECT_GT(b[2], b[0] + 80);
}

TEST(RendererTest, OutputIsSrgbEncodedLinearLight) {
  // Same normal, same lights: without specular, linear radiance is proportional to albedo, so
  // decoding the sRGB bytes must give back the 4 : 1 albedo ratio (writing linear values
  // unencoded would decode to roughly 4^2.2 ≈ 20 : 1).
  MeshBuilder mesh;
  mesh.AddRectangle(mesh.AddPart("a", mesh.AddMaterial("a", {0.6f, 0.6f, 0.6f})), -1, -1, 0, 1);
  mesh.AddRectangle(mesh.AddPart("b", mesh.AddMaterial("b", {0.15f, 0.15f, 0.15f})), 0, -1, 1, 1);
  Renderer renderer(mesh.Topology(), SmallOptions());
  const Image& image = renderer.Render(mesh.Positions());
  const Eigen::Vector3f left = ProjectToPixel(renderer.camera(), {-0.5f, 0, 0}, 96, 72);
  const Eigen::Vector3f right = ProjectToPixel(renderer.camera(), {0.5f, 0, 0}, 96, 72);
  const std::uint8_t* bright = image.Pixel(int(left.x()), int(left.y()));
  const std::uint8_t* dark = image.Pixel(int(right.x()), int(right.y()));
  ASSERT_LT(bright[1], 250) << "clipped";
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(SrgbToLinear(bright[c]) / SrgbToLinear(dark[c]), 4.0f, 0.12f) << c;
}

TEST(RendererTest, DoubleSidedMaterialsAreLitFromBehindAndCulledBackFacesVanish) {
  auto render_back = [](bool double_sided, bool cull) {
    MeshBuilder mesh;
    mesh.AddRectangle(mesh.AddPart("skin", mesh.AddMaterial("skin", {0.7f, 0.7f, 0.7f})), -1, -1, 1, 1);
    MeshTopology topology = mesh.Topology();
    topology.materials[0].double_sided = double_sided;
    RenderOptions options = SmallOptions();
    options.yaw_deg = 180;  // look at the quad's back (its normal is +z)
    options.cull_back_faces = cull;
    Renderer renderer(topology, options);
    const Image& image = renderer.Render(mesh.Positions());
    const std::uint8_t* p = image.Pixel(48, 36);
    return std::pair{Luma(p), IsBackground(image, 48, 36, options, 0)};
  };
  const auto [two_sided, two_sided_is_background] = render_back(true, false);
  const auto [one_sided, one_sided_is_background] = render_back(false, false);
  EXPECT_FALSE(two_sided_is_background);
  EXPECT_FALSE(one_sided_is_background);
  EXPECT_GT(two_sided, one_sided + 30) << "the flipped normal faces the key light";
  EXPECT_TRUE(render_back(false, true).second) << "a culled back face shows the background";
  EXPECT_FALSE(render_back(true, true).second) << "double-sided materials are never culled";
}

TEST(RendererTest, TwoRenderersInOneThreadEachDrawTheirOwnMesh) {
  MeshBuilder red_mesh, blue_mesh;
  red_mesh.AddRectangle(red_mesh.AddPart("a", red_mesh.AddMaterial("a", {0.8f, 0.05f, 0.05f})), -1, -1, 1, 1);
  blue_mesh.AddRectangle(blue_mesh.AddPart("b", blue_mesh.AddMaterial("b", {0.05f, 0.05f, 0.8f})), -1, -1, 1, 1);
  Renderer red(red_mesh.Topology(), SmallOptions());
  Renderer blue(blue_mesh.Topology(), SmallOptions(1));
  for (int round = 0; round < 2; ++round) {
    const Image& r = red.Render(red_mesh.Positions());
    EXPECT_GT(r.Pixel(48, 36)[0], r.Pixel(48, 36)[2] + 80);
    const Image& b = blue.Render(blue_mesh.Positions());
    EXPECT_GT(b.Pixel(48, 36)[2], b.Pixel(48, 36)[0] + 80);
  }
}

TEST(RendererTest, BenchmarkRendersTheRequestedFrames) {
  MeshBuilder mesh;
  mesh.AddSphere(mesh.AddPart("skin", mesh.AddMaterial("skin", {0.8f, 0.6f, 0.5f})), {0, 0, 0}, 1, 12, 24);
  const RenderBenchResult result = BenchmarkRender(mesh.Topology(), {mesh.Positions()}, SmallOptions(), 10);
  EXPECT_EQ(result.frames, 10);
  EXPECT_GT(result.render_fps, 0);
  EXPECT_TRUE(std::isfinite(result.render_fps));
}

}  // namespace
}  // namespace viaface::render
