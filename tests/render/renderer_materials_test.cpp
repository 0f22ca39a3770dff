// Pixel tests of the renderer's materials: texture alpha (mask, blend, draw order), baked
// occlusion, sRGB decoding and mipmaps, the default lights, and the checks on a topology.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "error_of.h"
#include "mesh_builder.h"
#include "viaface/render/render_benchmark.h"
#include "viaface/render/renderer.h"

namespace viaface::render {
namespace {

using namespace test;

// A width × height texture of one sRGB colour, opaque or with one alpha everywhere.
Image SolidTexture(int width, int height, std::uint8_t r, std::uint8_t g, std::uint8_t b, int alpha = -1) {
  Image image;
  image.width = width;
  image.height = height;
  for (int i = 0; i < width * height; ++i) image.rgb.insert(image.rgb.end(), {r, g, b});
  if (alpha >= 0) image.alpha.assign(std::size_t(width) * height, std::uint8_t(alpha));
  return image;
}

Eigen::Vector3f LinearAt(const Image& image, int x, int y) {
  const std::uint8_t* p = image.Pixel(x, y);
  return {SrgbToLinear(p[0]), SrgbToLinear(p[1]), SrgbToLinear(p[2])};
}

// The pixel where a world point lands.
Eigen::Vector2i PixelOf(const Renderer& renderer, Eigen::Vector3f point) {
  const RenderOptions& options = renderer.options();
  const Eigen::Vector3f p = ProjectToPixel(renderer.camera(), point, options.width, options.height);
  return {int(p.x()), int(p.y())};
}

Eigen::Vector3f LinearAt(const Image& image, Eigen::Vector2i pixel) { return LinearAt(image, pixel.x(), pixel.y()); }

int MaxChannelDifference(const std::uint8_t* a, const std::uint8_t* b) {
  int d = 0;
  for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(a[c]) - int(b[c])));
  return d;
}

constexpr float kRed[] = {0.8f, 0.05f, 0.05f};

// The front quad [-1, 1]² at z = 0 over a red opaque quad [-1.5, 1.5]² at z = -0.5.
struct FrontAndBack {
  MeshBuilder mesh;
  int front_material, back_material;
  FrontAndBack(Eigen::Vector3f front_color, const Image& texture, AlphaMode mode) {
    front_material = mesh.AddMaterial("front", front_color);
    back_material = mesh.AddMaterial("back", {kRed[0], kRed[1], kRed[2]});
    mesh.AddRectangle(mesh.AddPart("back", back_material), -1.5f, -1.5f, 1.5f, 1.5f, -0.5f);
    mesh.AddRectangle(mesh.AddPart("front", front_material), -1, -1, 1, 1, 0);
    mesh.topology.textures.push_back(texture);
    mesh.topology.materials[front_material].texture = 0;
    mesh.topology.materials[front_material].alpha_mode = mode;
  }
};

// --- kMask -----------------------------------------------------------------------------------

// Texels top-left and bottom-right transparent, the other two opaque. Bilinear alpha of this
// checker crosses 0.5 exactly on the cell borders, so a cut at 0.5 reproduces the four cells.
Image CheckerAlphaTexture() {
  Image texture = SolidTexture(2, 2, 255, 255, 255);
  texture.alpha = {0, 255, 255, 0};
  return texture;
}

void ExpectRedExactlyThroughTransparentCells(int samples) {
  FrontAndBack scene({0.05f, 0.7f, 0.05f}, CheckerAlphaTexture(), AlphaMode::kMask);
  Renderer renderer(scene.mesh.Topology(), SmallOptions(samples));
  const Image& image = renderer.Render(scene.mesh.Positions());
  const Eigen::Vector2i lo = PixelOf(renderer, {-1, 1, 0}), mid = PixelOf(renderer, {0, 0, 0}),
                        hi = PixelOf(renderer, {1, -1, 0});
  ASSERT_GT(mid.x() - lo.x(), 10) << "the cells are too small to test";
  int red = 0, green = 0;
  for (int y = lo.y() + 1; y < hi.y() - 1; ++y)
    for (int x = lo.x() + 1; x < hi.x() - 1; ++x) {
      if (std::abs(x - mid.x()) <= 1 || std::abs(y - mid.y()) <= 1) continue;  // the cut runs here
      const bool transparent_cell = (x < mid.x()) == (y < mid.y());  // top-left or bottom-right
      const std::uint8_t* p = image.Pixel(x, y);
      if (transparent_cell) {
        EXPECT_GT(p[0], p[1] + 80) << "red expected at " << x << "," << y;
        red += p[0] > p[1] + 80;
      } else {
        EXPECT_GT(p[1], p[0] + 80) << "green expected at " << x << "," << y;
        green += p[1] > p[0] + 80;
      }
    }
  EXPECT_GT(red, 400);
  EXPECT_GT(green, 400);
}

TEST(RendererMaskTest, OpaquePartShowsExactlyThroughTheTransparentCellsOfACheckerMask) {
  ExpectRedExactlyThroughTransparentCells(1);
}

TEST(RendererMaskTest, AlphaToCoverageUnderMultisamplingCutsTheSameCells) {
  ExpectRedExactlyThroughTransparentCells(4);
}

// Counts pixels between the two flat colours of a diagonal mask edge (neither within 6 levels).
int PixelsBetweenColoursAlongADiagonalCut(int samples) {
  Image texture = SolidTexture(64, 64, 255, 255, 255);
  texture.alpha.resize(64 * 64);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) texture.alpha[y * 64 + x] = x > y ? 255 : 0;
  FrontAndBack scene({0.05f, 0.7f, 0.05f}, texture, AlphaMode::kMask);
  Renderer renderer(scene.mesh.Topology(), SmallOptions(samples));
  const Image& image = renderer.Render(scene.mesh.Positions());
  const Eigen::Vector2i lo = PixelOf(renderer, {-0.8f, 0.8f, 0}), hi = PixelOf(renderer, {0.8f, -0.8f, 0});
  const Eigen::Vector2i red_at = PixelOf(renderer, {-0.6f, -0.6f, 0}), green_at = PixelOf(renderer, {0.6f, 0.6f, 0});
  const std::uint8_t* red = image.Pixel(red_at.x(), red_at.y());
  const std::uint8_t* green = image.Pixel(green_at.x(), green_at.y());
  EXPECT_GT(red[0], red[1] + 80);
  EXPECT_GT(green[1], green[0] + 80);
  int between = 0;
  for (int y = lo.y(); y <= hi.y(); ++y)
    for (int x = lo.x(); x <= hi.x(); ++x) {
      const std::uint8_t* p = image.Pixel(x, y);
      between += MaxChannelDifference(p, red) > 6 && MaxChannelDifference(p, green) > 6;
    }
  return between;
}

TEST(RendererMaskTest, AlphaToCoverageAntialiasesTheCutWhileTheHardCutDoesNot) {
  EXPECT_EQ(PixelsBetweenColoursAlongADiagonalCut(1), 0);
  EXPECT_GT(PixelsBetweenColoursAlongADiagonalCut(4), 15);  // the diagonal runs ~40 pixels
}

// --- kBlend ----------------------------------------------------------------------------------

// Linear colour at the centre of the front quad of a FrontAndBack scene, with `mode` and the
// front or the back part hidden as asked.
Eigen::Vector3f BlendSceneCentre(Eigen::Vector3f front_color, const Image& texture, AlphaMode mode,
                                 bool hide_front = false, bool hide_back = false) {
  FrontAndBack scene(front_color, texture, mode);
  if (hide_front) scene.mesh.topology.parts[1].name = "hidden";
  if (hide_back) scene.mesh.topology.parts[0].name = "hidden";
  Renderer renderer(scene.mesh.Topology(), SmallOptions(1));
  Eigen::Matrix3Xf frame(3, 2);
  frame << -1.5f, 1.5f, -1.5f, 1.5f, -0.5f, 0;
  renderer.FrameCamera(frame);  // the same view whichever part is hidden
  return LinearAt(renderer.Render(scene.mesh.Positions()), PixelOf(renderer, {0.1f, 0.1f, 0}));
}

TEST(RendererBlendTest, HalfTransparentBlueOverOpaqueRedIsTheirMixInLinearLight) {
  const Eigen::Vector3f blue(0.05f, 0.05f, 0.8f);
  const Image half = SolidTexture(4, 4, 255, 255, 255, 128);
  const Eigen::Vector3f red_alone = BlendSceneCentre(blue, half, AlphaMode::kBlend, /*hide_front=*/true);
  const Eigen::Vector3f blue_alone = BlendSceneCentre(blue, half, AlphaMode::kOpaque, false, /*hide_back=*/true);
  const Eigen::Vector3f mixed = BlendSceneCentre(blue, half, AlphaMode::kBlend);
  const float a = 128 / 255.0f;
  const Eigen::Vector3f expected = a * blue_alone + (1 - a) * red_alone;
  EXPECT_GT(red_alone.x(), 0.3f);
  EXPECT_GT(blue_alone.z(), 0.3f);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(mixed[c], expected[c], 0.01f + 0.02f * expected[c]) << "channel " << c;
  EXPECT_GT(mixed.x(), 0.3f * red_alone.x());  // both channels carry a good part of each
  EXPECT_GT(mixed.z(), 0.3f * blue_alone.z());
}

TEST(RendererBlendTest, BlendedPartBehindAnOpaquePartIsHidden) {
  MeshBuilder mesh;
  const int red = mesh.AddMaterial("red", {kRed[0], kRed[1], kRed[2]});
  const int blue = mesh.AddMaterial("blue", {0.05f, 0.05f, 0.8f});
  mesh.AddRectangle(mesh.AddPart("blue", blue), -1, -1, 1, 1, -0.5f);  // behind, drawn last
  mesh.AddRectangle(mesh.AddPart("red", red), -1.5f, -1.5f, 1.5f, 1.5f, 0);
  mesh.topology.textures.push_back(SolidTexture(4, 4, 255, 255, 255, 200));
  mesh.topology.materials[blue].texture = 0;
  mesh.topology.materials[blue].alpha_mode = AlphaMode::kBlend;
  mesh.topology.materials[blue].draw_order = 100;
  MeshTopology red_only = mesh.Topology();
  red_only.parts[0].name = "hidden";
  const RenderOptions options = SmallOptions(1);
  Renderer with_blue(mesh.Topology(), options), without_blue(red_only, options);
  without_blue.FrameCamera(ComputeBounds(mesh.Positions()));
  const Image& a = with_blue.Render(mesh.Positions());
  const Image& b = without_blue.Render(mesh.Positions());
  EXPECT_EQ(a.rgb, b.rgb);
}

// Red and blue half-transparent quads over the background, red first in the topology.
Eigen::Vector3f TwoBlendedQuads(int red_order, int blue_order) {
  MeshBuilder mesh;
  const int red = mesh.AddMaterial("red", {kRed[0], kRed[1], kRed[2]});
  const int blue = mesh.AddMaterial("blue", {0.05f, 0.05f, 0.8f});
  mesh.AddRectangle(mesh.AddPart("red", red), -1, -1, 1, 1, 0);
  mesh.AddRectangle(mesh.AddPart("blue", blue), -1, -1, 1, 1, 0.01f);
  mesh.topology.textures.push_back(SolidTexture(4, 4, 255, 255, 255, 128));
  for (const int m : {red, blue}) {
    mesh.topology.materials[m].texture = 0;
    mesh.topology.materials[m].alpha_mode = AlphaMode::kBlend;
  }
  mesh.topology.materials[red].draw_order = red_order;
  mesh.topology.materials[blue].draw_order = blue_order;
  Renderer renderer(mesh.Topology(), SmallOptions(1));
  return LinearAt(renderer.Render(mesh.Positions()), PixelOf(renderer, {0, 0, 0}));
}

TEST(RendererBlendTest, BlendedPartsAreDrawnInDrawOrderNotTopologyOrder) {
  const Eigen::Vector3f blue_last = TwoBlendedQuads(5, 50), red_last = TwoBlendedQuads(50, 5);
  // The part drawn last weighs a, the one before it a (1 − a): here 0.50 against 0.25.
  EXPECT_GT(blue_last.z(), 1.5f * red_last.z());
  EXPECT_GT(red_last.x(), 1.5f * blue_last.x());
  // Exactly: last = a·top + (1 − a)·(a·under + (1 − a)·background), in linear light.
  const Eigen::Vector3f red_lit = BlendSceneCentre({kRed[0], kRed[1], kRed[2]}, SolidTexture(1, 1, 255, 255, 255),
                                                   AlphaMode::kOpaque, false, true);
  const Eigen::Vector3f blue_lit = BlendSceneCentre({0.05f, 0.05f, 0.8f}, SolidTexture(1, 1, 255, 255, 255),
                                                    AlphaMode::kOpaque, false, true);
  const Eigen::Vector3f background = RenderOptions().background;
  const float a = 128 / 255.0f;
  const Eigen::Vector3f expected = a * blue_lit + (1 - a) * (a * red_lit + (1 - a) * background);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(blue_last[c], expected[c], 0.01f + 0.02f * expected[c]) << "channel " << c;
}

TEST(RendererBlendTest, TrianglesOfOneBlendedPartAreDrawnFarthestFirst) {
  // One part, two half-transparent quads, the near red one first in the triangle list: drawn in
  // list order the far blue one would land on top. Farthest first, red must weigh the most.
  MeshBuilder mesh;
  const int card = mesh.AddMaterial("card", {1, 1, 1});
  MeshPart& part = mesh.AddPart("cards", card);
  mesh.AddRectangle(part, -1, -1, 1, 1, 0.5f);
  mesh.AddRectangle(part, -1, -1, 1, 1, 0);
  mesh.topology.textures.push_back(SolidTexture(4, 4, 255, 255, 255, 128));
  mesh.topology.materials[card].texture = 0;
  mesh.topology.materials[card].alpha_mode = AlphaMode::kBlend;
  MeshTopology topology = mesh.Topology();
  // Colour by texture coordinates: a 2 × 1 texture, red on the left, blue on the right.
  topology.textures[0] = SolidTexture(2, 1, 255, 0, 0, 128);
  topology.textures[0].rgb = {255, 0, 0, 0, 0, 255};
  for (int v = 0; v < 4; ++v) topology.uvs(0, v) = 0.25f;  // near quad: red
  for (int v = 4; v < 8; ++v) topology.uvs(0, v) = 0.75f;  // far quad: blue
  Renderer renderer(topology, SmallOptions(1));
  const Eigen::Vector3f c = LinearAt(renderer.Render(mesh.Positions()), PixelOf(renderer, {0, 0, 0}));
  EXPECT_GT(c.x(), 1.5f * c.z()) << c.transpose();
}

TEST(RendererBlendTest, MaskAndBlendWithoutTextureAlphaDrawOpaque) {
  const Eigen::Vector3f blue(0.05f, 0.05f, 0.8f);
  const Image opaque = SolidTexture(4, 4, 255, 255, 255);
  const Eigen::Vector3f reference = BlendSceneCentre(blue, opaque, AlphaMode::kOpaque);
  for (const AlphaMode mode : {AlphaMode::kMask, AlphaMode::kBlend}) {
    const Eigen::Vector3f c = BlendSceneCentre(blue, opaque, mode);
    EXPECT_LT((c - reference).cwiseAbs().maxCoeff(), 1e-6f) << int(mode);
  }
}

TEST(RendererBlendTest, TransparentTexelsDoNotDarkenTheEdgeOfACard) {
  // A white card whose right half is transparent and black underneath, over a white opaque
  // quad lit alike: where bilinear filtering mixes the two texels the card must stay white
  // (its transparent texels take the visible colour), not go grey from the hidden black.
  MeshBuilder mesh;
  const int back = mesh.AddMaterial("back", {0.6f, 0.6f, 0.6f});
  const int card = mesh.AddMaterial("card", {0.6f, 0.6f, 0.6f});
  mesh.AddRectangle(mesh.AddPart("back", back), -1.5f, -1.5f, 1.5f, 1.5f, -0.5f);
  mesh.AddRectangle(mesh.AddPart("card", card), -1, -1, 1, 1, 0);
  Image texture = SolidTexture(2, 1, 255, 255, 255);
  texture.rgb = {255, 255, 255, 0, 0, 0};
  texture.alpha = {255, 0};
  mesh.topology.textures.push_back(texture);
  mesh.topology.materials[card].texture = 0;
  mesh.topology.materials[card].alpha_mode = AlphaMode::kBlend;
  Renderer renderer(mesh.Topology(), SmallOptions(1));
  const Image& image = renderer.Render(mesh.Positions());
  const Eigen::Vector2i lo = PixelOf(renderer, {-0.9f, 0.9f, 0}), hi = PixelOf(renderer, {0.9f, -0.9f, 0});
  const std::uint8_t* reference = image.Pixel(lo.x(), lo.y());
  for (int y = lo.y(); y <= hi.y(); ++y)
    for (int x = lo.x(); x <= hi.x(); ++x)
      ASSERT_LE(MaxChannelDifference(image.Pixel(x, y), reference), 2) << x << "," << y;
}

// --- Baked occlusion -------------------------------------------------------------------------

Eigen::Vector3f QuadCentreWithOcclusion(float occlusion, float specular, int samples = 1) {
  MeshBuilder mesh;
  const int material = mesh.AddMaterial("skin", {0.5f, 0.4f, 0.3f}, specular);
  mesh.topology.materials[material].shininess = 2;  // a broad lobe over the whole quad
  mesh.AddRectangle(mesh.AddPart("skin", material), -1, -1, 1, 1);
  MeshTopology topology = mesh.Topology();
  topology.occlusion = Eigen::VectorXf::Constant(topology.vertex_count, occlusion);
  Renderer renderer(topology, SmallOptions(samples));
  return LinearAt(renderer.Render(mesh.Positions()), PixelOf(renderer, {0, 0, 0}));
}

TEST(RendererOcclusionTest, OcclusionScalesDiffuseAndAmbientLightByItsValue) {
  const Eigen::Vector3f open = QuadCentreWithOcclusion(1.0f, 0), shut = QuadCentreWithOcclusion(0.2f, 0);
  EXPECT_LT(open.maxCoeff(), 0.95f) << "clipped";
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(shut[c] / open[c], 0.2f, 0.012f) << "channel " << c;
}

TEST(RendererOcclusionTest, OcclusionScalesSpecularLightByItsSquare) {
  const float kSpecular = 0.5f;
  const Eigen::Vector3f highlight_open = QuadCentreWithOcclusion(1, kSpecular) - QuadCentreWithOcclusion(1, 0);
  const Eigen::Vector3f highlight_half = QuadCentreWithOcclusion(0.5f, kSpecular) - QuadCentreWithOcclusion(0.5f, 0);
  ASSERT_GT(highlight_open.minCoeff(), 0.1f);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(highlight_half[c] / highlight_open[c], 0.25f, 0.04f) << "channel " << c;
}

TEST(RendererOcclusionTest, TopologyWithoutOcclusionIsLitAsFullyOpen) {
  MeshBuilder mesh;
  mesh.AddRectangle(mesh.AddPart("skin", mesh.AddMaterial("skin", {0.5f, 0.4f, 0.3f})), -1, -1, 1, 1);
  Renderer renderer(mesh.Topology(), SmallOptions(1));
  const Eigen::Vector3f none = LinearAt(renderer.Render(mesh.Positions()), PixelOf(renderer, {0, 0, 0}));
  EXPECT_LT((none - QuadCentreWithOcclusion(1.0f, 0)).cwiseAbs().maxCoeff(), 1e-6f);
}

// --- sRGB textures and mipmaps ---------------------------------------------------------------

TEST(RendererTextureTest, SrgbTextureOf188RendersLikeBaseColourOneHalf) {
  // sRGB 188 decodes to linear 0.503; lit in linear, it must match base_color 0.5 untextured.
  auto centre = [](Eigen::Vector3f base_color, const Image* texture, AlphaMode mode) {
    MeshBuilder mesh;
    mesh.AddRectangle(mesh.AddPart("skin", mesh.AddMaterial("skin", base_color)), -1, -1, 1, 1);
    if (texture) {
      mesh.topology.textures.push_back(*texture);
      mesh.topology.materials[0].texture = 0;
      mesh.topology.materials[0].alpha_mode = mode;
    }
    Renderer renderer(mesh.Topology(), SmallOptions(1));
    const Image& image = renderer.Render(mesh.Positions());
    const Eigen::Vector2i at = PixelOf(renderer, {0, 0, 0});
    const std::uint8_t* p = image.Pixel(at.x(), at.y());
    return std::vector<int>{p[0], p[1], p[2]};
  };
  const std::vector<int> reference = centre({0.5f, 0.5f, 0.5f}, nullptr, AlphaMode::kOpaque);
  const Image rgb = SolidTexture(8, 8, 188, 188, 188), rgba = SolidTexture(8, 8, 188, 188, 188, 255);
  for (const auto& [texture, mode] : {std::pair{&rgb, AlphaMode::kOpaque}, std::pair{&rgba, AlphaMode::kMask},
                                      std::pair{&rgba, AlphaMode::kBlend}}) {
    const std::vector<int> textured = centre({1, 1, 1}, texture, mode);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(textured[c], reference[c], 2) << "channel " << c << ", alpha " << texture->has_alpha();
  }
}

// Pixels of a small far quad textured with a one-texel black/white checker (texture
// size × size texels over about 20 × 20 pixels), and the same quad untextured at base 0.5.
void ExpectDistantCheckerAveragesToMidGrey(bool with_alpha) {
  constexpr int kSize = 512;
  Image texture = SolidTexture(kSize, kSize, 0, 0, 0, with_alpha ? 255 : -1);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x)
      if ((x + y) % 2) std::fill_n(texture.rgb.begin() + 3 * (std::size_t(y) * kSize + x), 3, std::uint8_t(255));
  RenderOptions options = SmallOptions(1);
  options.width = 192;
  options.height = 144;
  auto render = [&](const Image* texture, Eigen::Vector3f base_color) {
    MeshBuilder mesh;
    mesh.AddRectangle(mesh.AddPart("skin", mesh.AddMaterial("skin", base_color)), -1, -1, 1, 1);
    if (texture) {
      mesh.topology.textures.push_back(*texture);
      mesh.topology.materials[0].texture = 0;
    }
    Renderer renderer(mesh.Topology(), options);
    renderer.FrameCamera(Eigen::AlignedBox3f(Eigen::Vector3f(-6, -6, 0), Eigen::Vector3f(6, 6, 0)));
    const Image image = renderer.Render(mesh.Positions());
    return std::pair{image, PixelOf(renderer, {-0.8f, 0.8f, 0})};
  };
  const auto [checker, corner] = render(&texture, {1, 1, 1});
  const auto [grey, unused] = render(nullptr, {0.5f, 0.5f, 0.5f});
  const int span = 2 * (options.width / 2 - corner.x());
  ASSERT_GE(span, 12) << "quad too small";
  ASSERT_LE(span, 40) << "quad too large for a minified checker";
  const std::uint8_t* expected = grey.Pixel(options.width / 2, options.height / 2);
  EXPECT_NEAR(expected[1], 188 * 0.98, 12) << "lit base 0.5 is mid grey";  // lights sum to about 1
  int lo = 255, hi = 0;
  for (int y = corner.y(); y < options.height - corner.y(); ++y)
    for (int x = corner.x(); x < options.width - corner.x(); ++x) {
      EXPECT_LE(MaxChannelDifference(checker.Pixel(x, y), grey.Pixel(x, y)), 3) << x << "," << y;
      lo = std::min<int>(lo, checker.Pixel(x, y)[1]);
      hi = std::max<int>(hi, checker.Pixel(x, y)[1]);
    }
  EXPECT_LE(hi - lo, 4) << "aliasing: the checker shows through";
}

TEST(RendererTextureTest, MipmapsAverageADistantCheckerToMidGreyInLinearLight) {
  ExpectDistantCheckerAveragesToMidGrey(false);
}

TEST(RendererTextureTest, MipmapsOfTexturesWithAlphaAverageInLinearLightToo) {
  ExpectDistantCheckerAveragesToMidGrey(true);
}

TEST(RendererTextureTest, MultisampleResolveAveragesInLinearLight) {
  // A lit quad's edges over a black background: each edge pixel's value is k/4 of the inside's
  // in linear light (k of 4 samples covered), not in sRGB code values.
  MeshBuilder mesh;
  mesh.AddTriangle(mesh.AddPart("skin", mesh.AddMaterial("skin", {0.9f, 0.9f, 0.9f})), {-1, -0.8f, 0},
                   {1, -0.5f, 0}, {-0.2f, 1, 0});
  RenderOptions options = SmallOptions(4);
  options.background = Eigen::Vector3f::Zero();
  Renderer renderer(mesh.Topology(), options);
  const Image& image = renderer.Render(mesh.Positions());
  const float inside = LinearAt(image, PixelOf(renderer, {-0.1f, -0.1f, 0})).y();
  int edge_pixels = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const float fraction = LinearAt(image, x, y).y() / inside;
      if (fraction < 0.1f || fraction > 0.9f) continue;
      ++edge_pixels;
      EXPECT_NEAR(fraction * 4, std::round(fraction * 4), 0.05f) << x << "," << y << ": " << fraction;
    }
  EXPECT_GT(edge_pixels, 40);
}

// --- Default lights --------------------------------------------------------------------------

struct SphereShot {
  Image image;
  Camera camera;
  std::vector<Eigen::Vector2i> inside;  // pixels well inside the sphere's outline
  // The pixel where the unit sphere's normal is `normal` (that is, the point `normal`).
  Eigen::Vector2i At(Eigen::Vector3f normal) const {
    const Eigen::Vector3f p = ProjectToPixel(camera, normal.normalized(), image.width, image.height);
    return {int(p.x()), int(p.y())};
  }
};

// A unit sphere, textured with one sRGB colour, under the default lights at 192 × 144.
SphereShot RenderSphere(std::uint8_t r, std::uint8_t g, std::uint8_t b, float specular, float shininess) {
  MeshBuilder mesh;
  const int skin = mesh.AddMaterial("skin", {1, 1, 1}, specular);
  mesh.topology.materials[skin].shininess = shininess;
  mesh.AddSphere(mesh.AddPart("skin", skin), {0, 0, 0}, 1, 64, 128);
  mesh.topology.textures.push_back(SolidTexture(4, 4, r, g, b));
  mesh.topology.materials[skin].texture = 0;
  RenderOptions options = SmallOptions(1);
  options.width = 192;
  options.height = 144;
  Renderer renderer(mesh.Topology(), options);
  SphereShot shot{renderer.Render(mesh.Positions()), renderer.camera(), {}};
  const Eigen::Vector2i centre = PixelOf(renderer, {0, 0, 0});
  const float radius = float(centre.y() - PixelOf(renderer, {0, 1, 0}).y());
  for (int y = 0; y < options.height; ++y)
    for (int x = 0; x < options.width; ++x)
      if (std::hypot(x + 0.5f - centre.x(), y + 0.5f - centre.y()) < 0.95f * radius) shot.inside.push_back({x, y});
  return shot;
}

TEST(RendererLightingTest, SkinUnderTheDefaultLightsNeitherClipsNorLooksFlat) {
  // Albedo sRGB (220, 170, 150), the light skin the face's texture averages to.
  for (const float specular : {0.0f, 0.1f}) {  // matte, and the default skin sheen
    const SphereShot shot = RenderSphere(220, 170, 150, specular, 20);
    int max_red = 0;
    for (const Eigen::Vector2i& p : shot.inside) max_red = std::max<int>(max_red, shot.image.Pixel(p.x(), p.y())[0]);
    EXPECT_LT(max_red, 250) << "specular " << specular;
    EXPECT_GT(max_red, 210) << "specular " << specular << ": underexposed";
  }
  // Modelling: where the skin faces the key light against where it faces away from it (the
  // mirror point, lit by the fill), in linear light. Soft, as in speech recordings, but not flat.
  const SphereShot shot = RenderSphere(220, 170, 150, 0, 20);
  const Eigen::Vector2i lit = shot.At({-0.45f, 0.55f, 0.70f}), shadowed = shot.At({0.45f, -0.55f, 0.70f});
  const float ratio = LinearAt(shot.image, lit).sum() / LinearAt(shot.image, shadowed).sum();
  EXPECT_GT(ratio, 1.5f) << "flat";
  EXPECT_LT(ratio, 3.0f) << "harsh";
  // The rim light from behind brightens the top edge over the bottom one.
  const float top = LinearAt(shot.image, shot.At({0, 0.93f, 0.37f})).sum();
  const float bottom = LinearAt(shot.image, shot.At({0, -0.93f, 0.37f})).sum();
  EXPECT_GT(top, 1.5f * bottom);
}

TEST(RendererLightingTest, GlossyMaterialShowsASmallBrightHighlightTowardsTheKeyLight) {
  // Specular 1, shininess 200: an eye's cornea.
  const SphereShot matte = RenderSphere(90, 70, 60, 0, 200), glossy = RenderSphere(90, 70, 60, 1, 200);
  int lifted = 0, saturated = 0;
  Eigen::Vector2f saturated_sum = Eigen::Vector2f::Zero();
  for (const Eigen::Vector2i& p : glossy.inside) {
    const int g = glossy.image.Pixel(p.x(), p.y())[1];
    lifted += g - int(matte.image.Pixel(p.x(), p.y())[1]) > 40;
    if (g >= 250) {
      ++saturated;
      saturated_sum += p.cast<float>();
    }
  }
  const int disc = int(glossy.inside.size());
  EXPECT_GE(saturated, 8);
  EXPECT_LT(saturated, disc / 20) << "not small: " << saturated << " of " << disc;
  EXPECT_LT(lifted, disc / 10) << "not small: " << lifted << " of " << disc;
  // At the key light's half vector (−0.25, 0.30, 0.92): up and to the left of the centre.
  const Eigen::Vector2f centre = saturated_sum / float(std::max(saturated, 1));
  const Eigen::Vector2i expected = glossy.At({-0.2484f, 0.3036f, 0.9199f});
  EXPECT_NEAR(centre.x(), expected.x() + 0.5f, 2);
  EXPECT_NEAR(centre.y(), expected.y() + 0.5f, 2);
}

// --- Checks on the topology ------------------------------------------------------------------

MeshTopology OneTexturedQuad() {
  MeshBuilder mesh;
  mesh.AddRectangle(mesh.AddPart("brows", mesh.AddMaterial("eyebrow", {1, 1, 1})), -1, -1, 1, 1);
  mesh.topology.textures.push_back(SolidTexture(4, 2, 0, 0, 0, 0));
  mesh.topology.materials[0].texture = 0;
  return mesh.Topology();
}

TEST(RendererValidationTest, TextureWhoseAlphaIsNotWidthByHeightIsAnInputError) {
  MeshTopology topology = OneTexturedQuad();
  topology.textures[0].alpha.resize(7);
  const InputError error = viaface::testing::ThrownError([&] { Renderer renderer(topology, SmallOptions(1)); });
  EXPECT_EQ(error.place(), "texture 0");
  EXPECT_NE(error.cause().find("alpha holds 7 bytes, not 8 (4x2"), std::string::npos) << error.what();
}

TEST(RendererValidationTest, TextureWhoseRgbIsNotWidthByHeightByThreeIsAnInputError) {
  MeshTopology topology = OneTexturedQuad();
  topology.textures[0].rgb.resize(23);
  const InputError error = viaface::testing::ThrownError([&] { Renderer renderer(topology, SmallOptions(1)); });
  EXPECT_EQ(error.place(), "texture 0");
  EXPECT_NE(error.cause().find("rgb holds 23 bytes, not 24 (4x2x3)"), std::string::npos) << error.what();
}

TEST(RendererValidationTest, OcclusionOfTheWrongSizeIsAnInputError) {
  MeshTopology topology = OneTexturedQuad();
  topology.occlusion = Eigen::VectorXf::Ones(3);
  const InputError error = viaface::testing::ThrownError([&] { Renderer renderer(topology, SmallOptions(1)); });
  EXPECT_EQ(error.place(), "occlusion");
  EXPECT_NE(error.cause().find("3 values for 4 vertices"), std::string::npos) << error.what();
}

TEST(RendererValidationTest, MaterialTextureIndexOutOfRangeIsAnInputErrorNamingTheMaterial) {
  MeshTopology topology = OneTexturedQuad();
  topology.materials[0].texture = 1;
  const InputError error = viaface::testing::ThrownError([&] { Renderer renderer(topology, SmallOptions(1)); });
  EXPECT_EQ(error.place(), "material 0 'eyebrow'");
  EXPECT_NE(error.cause().find("texture index 1 is out of range (the topology has 1 textures"), std::string::npos)
      << error.what();
}

TEST(RendererValidationTest, PartMaterialAndVertexIndicesOutOfRangeAreInputErrorsNamingThePart) {
  MeshTopology topology = OneTexturedQuad();
  topology.parts[0].material = 2;
  EXPECT_EQ(viaface::testing::ErrorOf([&] { Renderer renderer(topology, SmallOptions(1)); }),
            "part 'brows': material index 2 is out of range (the topology has 1 materials)");
  topology.parts[0].material = 0;
  topology.parts[0].triangles[4] = 4;
  EXPECT_EQ(viaface::testing::ErrorOf([&] { Renderer renderer(topology, SmallOptions(1)); }),
            "part 'brows': vertex index 4 is out of range (vertex_count 4)");
}

// --- Frame time (run by hand: --gtest_also_run_disabled_tests) -------------------------------

// A head-sized scene of about 41k triangles: a 2048² textured skin sphere (32k), two glossy
// textured eyes, and 2000 alpha-blended hair cards (4k) with a 40 %-opaque RGBA texture.
TEST(RendererBenchmark, DISABLED_FrameTimeOfATexturedHeadWithBlendedHair) {
  MeshBuilder mesh;
  const int skin = mesh.AddMaterial("skin", {1, 1, 1}, 0.1f);
  const int eye = mesh.AddMaterial("eye", {1, 1, 1}, 1.0f);
  const int hair = mesh.AddMaterial("hair", {1, 1, 1}, 0.05f);
  mesh.topology.materials[eye].shininess = 200;
  mesh.AddSphere(mesh.AddPart("skin", skin), {0, 0, 0}, 90, 90, 180);
  mesh.AddSphere(mesh.AddPart("eye_l", eye), {-32, 25, 80}, 12, 24, 48);
  mesh.AddSphere(mesh.AddPart("eye_r", eye), {32, 25, 80}, 12, 24, 48);
  MeshPart& cards = mesh.AddPart("hair", hair);
  for (int i = 0; i < 2000; ++i) {  // cards over the crown, down to 63° from the top, facing outwards
    const float phi = 2.4f * i, theta = 0.1f + float(i) / 2000;
    const Eigen::Vector3f n(std::sin(theta) * std::sin(phi), std::cos(theta), std::sin(theta) * std::cos(phi));
    const Eigen::Vector3f t = n.cross(Eigen::Vector3f::UnitX()).normalized() * 8, b = n.cross(t).normalized() * 3;
    const Eigen::Vector3f c = n * 93;
    const auto p0 = mesh.AddVertex(c - b - t, {0, 0}), p1 = mesh.AddVertex(c + b - t, {1, 0}),
               p2 = mesh.AddVertex(c + b + t, {1, 1}), p3 = mesh.AddVertex(c - b + t, {0, 1});
    cards.triangles.insert(cards.triangles.end(), {p0, p1, p2, p0, p2, p3});
  }
  Image skin_texture = SolidTexture(2048, 2048, 220, 170, 150);
  for (std::size_t i = 0; i < skin_texture.rgb.size(); ++i)  // pores: a little hashed noise
    skin_texture.rgb[i] += std::uint8_t(((i * 2654435761u) >> 13) & 15);
  Image hair_texture = SolidTexture(1024, 1024, 70, 45, 30, 0);
  for (int y = 0; y < 1024; ++y)
    for (int x = 0; x < 1024; ++x) hair_texture.alpha[y * 1024 + x] = (x / 8 + y / 64) % 5 < 2 ? 230 : 0;  // 40 %
  mesh.topology.textures = {skin_texture, SolidTexture(512, 512, 80, 110, 150), hair_texture};
  mesh.topology.materials[skin].texture = 0;
  mesh.topology.materials[eye].texture = 1;
  mesh.topology.materials[hair].texture = 2;
  mesh.topology.materials[hair].alpha_mode = AlphaMode::kBlend;
  mesh.topology.materials[hair].double_sided = true;
  mesh.topology.materials[hair].draw_order = 50;
  MeshTopology topology = mesh.Topology();
  topology.occlusion = Eigen::VectorXf::Constant(topology.vertex_count, 0.9f);
  std::size_t triangles = 0;
  for (const MeshPart& part : topology.parts) triangles += part.triangles.size() / 3;
  // A few frames of a moving jaw-sized displacement so normals and uploads change each frame.
  std::vector<Eigen::Matrix3Xf> frames;
  for (int f = 0; f < 8; ++f) {
    Eigen::Matrix3Xf p = mesh.Positions();
    p.row(1).array() += 0.5f * std::sin(0.7f * f) * (p.row(2).array() > 60).cast<float>();
    frames.push_back(p);
  }
  for (const auto& [width, height] : {std::pair{640, 480}, std::pair{1280, 720}})
    for (const int samples : {1, 4})
      for (const bool cull : {false, true}) {
        RenderOptions options;
        options.width = width;
        options.height = height;
        options.samples = samples;
        options.cull_back_faces = cull;
        options.yaw_deg = 20;  // some hair cards in view
        const RenderBenchResult result = BenchmarkRender(topology, frames, options, samples > 1 ? 40 : 120);
        std::printf("%zu triangles, %dx%d, %d samples, back faces %s: %.2f ms/frame wall (%.0f frames/s), "
                    "%.2f ms CPU\n",
                    triangles, width, height, samples, cull ? "culled" : "drawn ", 1000 / result.render_fps,
                    result.render_fps, result.cpu_ms_per_frame);
      }
}

}  // namespace
}  // namespace viaface::render
