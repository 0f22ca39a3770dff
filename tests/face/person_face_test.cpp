#include "viaface/face/person_face.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include "test_assets.h"
#include "viaface/base/error.h"
#include "viaface/base/file_reading.h"
#include "viaface/base/project_data.h"
#include "viaface/face/face_catalog.h"
#include "viaface/render/camera.h"
#include "viaface/render/png_io.h"
#include "viaface/render/renderer.h"

namespace viaface::face {
namespace {

namespace fs = std::filesystem;

fs::path PersonRecipe() { return base::ProjectDataDir() / "faces" / "person" / "recipe.json"; }

/// A built face through the catalog (the test cache under ctest: built once per run).
const FaceModel& Face(const fs::path& assets, const std::string& name, const std::string& hair = "") {
  static std::map<std::string, std::unique_ptr<FaceModel>> models;
  auto& slot = models[name + "/" + hair];
  if (!slot) {
    FaceCatalogOptions options;
    options.assets_dir = assets.string();
    options.hair = hair;
    slot = std::make_unique<FaceModel>(FaceModel::Load(ResolveFaceModel(name, options)));
  }
  return *slot;
}

const RigidDerivedGroup& Group(const FaceModel& model, const std::string& name) {
  for (const auto& g : model.derived().rigid)
    if (g.name == name) return g;
  ADD_FAILURE() << "no rigid group " << name;
  return model.derived().rigid.front();
}

int PartIndex(const render::MeshTopology& t, const std::string& name) {
  for (std::size_t i = 0; i < t.parts.size(); ++i)
    if (t.parts[i].name == name) return static_cast<int>(i);
  return -1;
}

Eigen::VectorXd PostureShape(const FaceModel& model, const std::string& posture) {
  for (int k = 0; k < model.posture_count(); ++k)
    if (model.posture_names()[k] == posture) return model.ShapeFromCoefficients(model.posture_coefficients().col(k));
  ADD_FAILURE() << "no posture " << posture;
  return model.mean();
}

Eigen::Vector3f MarkerPosition(const FaceModel& model, const Eigen::VectorXd& shape, const std::string& name) {
  const Eigen::VectorXd all = model.MarkersOfShape(shape);
  for (std::size_t i = 0; i < model.markers().size(); ++i)
    if (model.markers()[i].name == name) return all.segment<3>(3 * i).cast<float>();
  ADD_FAILURE() << "no marker " << name;
  return Eigen::Vector3f::Zero();
}

// ---- Pixels ----

constexpr int kWidth = 640, kHeight = 480;

/// Renders the model (or a changed copy of its topology) framed on the head of the mean shape.
struct Still {
  render::Image image;
  render::Camera camera;
};

Still Render(const FaceModel& model, const Eigen::VectorXd& shape, const render::MeshTopology& topology,
             const RenderExtras& extras = {}) {
  render::RenderOptions options;
  options.width = kWidth;
  options.height = kHeight;
  options.samples = 1;
  render::Renderer renderer(topology, options);
  // The head: everything above the chin line (y ≥ 620 mm) of the mean shape.
  const Eigen::Matrix3Xf rest = model.RenderPositions(model.mean());
  Eigen::AlignedBox3f box;
  for (Eigen::Index v = 0; v < rest.cols(); ++v)
    if (rest(1, v) >= 620.0f) box.extend(Eigen::Vector3f(rest.col(v)));
  renderer.FrameCamera(box);
  Still still{renderer.Render(model.RenderPositions(shape, extras)), renderer.camera()};
  return still;
}

Still Render(const FaceModel& model, const Eigen::VectorXd& shape, const RenderExtras& extras = {}) {
  return Render(model, shape, model.topology(), extras);
}

Eigen::Vector2i PixelOf(const Still& s, const Eigen::Vector3f& point) {
  const Eigen::Vector3f p = render::ProjectToPixel(s.camera, point, kWidth, kHeight);
  return {static_cast<int>(std::floor(p.x())), static_cast<int>(std::floor(p.y()))};
}

/// Mean colour (0 … 255) of the (2r + 1)² window around a pixel.
Eigen::Vector3d MeanColour(const render::Image& image, Eigen::Vector2i at, int r) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (int y = at.y() - r; y <= at.y() + r; ++y)
    for (int x = at.x() - r; x <= at.x() + r; ++x) {
      if (x < 0 || y < 0 || x >= image.width || y >= image.height) continue;
      const std::uint8_t* p = image.Pixel(x, y);
      sum += Eigen::Vector3d(p[0], p[1], p[2]);
      ++count;
    }
  return sum / std::max(count, 1);
}

double Luminance(const Eigen::Vector3d& c) { return 0.2126 * c.x() + 0.7152 * c.y() + 0.0722 * c.z(); }

/// Mean over the window's pixels of the RMS residual of the luminance in the 5 × 5
/// neighbourhood of each after the best plane is taken out: fine texture detail, blind to
/// shading (which is smooth, so nearly linear over 5 pixels).
double FineDetail(const render::Image& image, Eigen::Vector2i at, int r) {
  double total = 0.0;
  int count = 0;
  for (int y = at.y() - r; y <= at.y() + r; ++y)
    for (int x = at.x() - r; x <= at.x() + r; ++x) {
      // Least-squares plane a + b dx + c dy on the symmetric 5 × 5 grid: the three are decoupled.
      double sum = 0.0, sx = 0.0, sy = 0.0, sum2 = 0.0;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          const std::uint8_t* p = image.Pixel(x + dx, y + dy);
          const double l = Luminance(Eigen::Vector3d(p[0], p[1], p[2]));
          sum += l;
          sx += dx * l;
          sy += dy * l;
          sum2 += l * l;
        }
      const double grid2 = 50.0;  // Σ dx² over the grid
      const double residual = sum2 - sum * sum / 25.0 - sx * sx / grid2 - sy * sy / grid2;
      total += std::sqrt(std::max(0.0, residual / 25.0));
      ++count;
    }
  return total / count;
}

/// Saves a still when VIAFACE_TEST_STILLS names a folder (to look at what the test saw).
void MaybeSave(const Still& s, const std::string& name) {
  const char* dir = std::getenv("VIAFACE_TEST_STILLS");
  if (dir != nullptr && *dir != '\0') render::WritePng(fs::path(dir) / (name + ".png"), s.image);
}

TEST(PersonFaceDataTest, HasTheMakehumanMarkersAndEstimatorAndABodyThatBarelyMoves) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const FaceModel& person = Face(assets, "person");
  const FaceModel& makehuman = Face(assets, "makehuman");
  // The person keeps more of the body (down to y = 400 mm instead of 600), which the TalkingHead
  // targets move by a fraction of a millimetre: the marker side of the model is the makehuman
  // face's to within 1e-4 mm, its estimator to 0.1 % of its largest gain.
  ASSERT_GT(person.vertex_count(), makehuman.vertex_count());
  EXPECT_EQ(person.posture_names(), makehuman.posture_names());
  ASSERT_EQ(person.component_count(), makehuman.component_count());
  ASSERT_EQ(person.markers().size(), makehuman.markers().size());
  EXPECT_LT((person.MarkersOfShape(person.mean()) - makehuman.MarkersOfShape(makehuman.mean())).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((person.face_marker_mean() - makehuman.face_marker_mean()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((person.marker_basis() - makehuman.marker_basis()).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((person.estimator() - makehuman.estimator()).cwiseAbs().maxCoeff(),
            1e-3 * makehuman.estimator().cwiseAbs().maxCoeff());
  // Each posture's face markers agree to 0.01 mm.
  for (int k = 0; k < person.posture_count(); ++k) {
    const Eigen::VectorXd p = person.FaceMarkersOfShape(person.ShapeFromCoefficients(person.posture_coefficients().col(k)));
    const Eigen::VectorXd m =
        makehuman.FaceMarkersOfShape(makehuman.ShapeFromCoefficients(makehuman.posture_coefficients().col(k)));
    EXPECT_LT((p - m).cwiseAbs().maxCoeff(), 0.01) << person.posture_names()[k];
  }
  // Below the makehuman cut (the shoulders and chest) no posture moves a vertex by 0.5 mm.
  double most = 0;
  for (int k = 0; k < person.posture_count(); ++k) {
    const Eigen::VectorXd moved = person.ShapeFromCoefficients(person.posture_coefficients().col(k)) - person.mean();
    for (int v = 0; v < person.vertex_count(); ++v)
      if (person.mean()[3 * v + 1] < 580.0) most = std::max(most, moved.segment<3>(3 * v).norm());
  }
  EXPECT_LT(most, 0.5);
}

TEST(PersonFaceDataTest, EveryVertexHasAUvAndSeamAndProxyRowsRideOnModelVertices) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const FaceModel& person = Face(assets, "person");
  const render::MeshTopology& t = person.topology();
  const int n = person.vertex_count(), d = person.derived().count();
  EXPECT_GT(d, 2000 + 4000);  // ≥ 2,262 seam copies in part, the proxies' thousands
  EXPECT_EQ(t.vertex_count, n + d);
  EXPECT_EQ(t.uvs.cols(), n + d);
  EXPECT_EQ(t.occlusion.size(), n + d);
  EXPECT_EQ(person.derived().offsets.cols(), d);
  // Every row's weights sum to 1 (barycentric .mhclo weights; seam copies weigh 1).
  for (int r = 0; r < d; ++r) EXPECT_NEAR(person.derived().weights.row(r).sum(), 1.0, 1e-4) << "row " << r;
  for (const char* part : {"head_and_neck", "eyes", "teeth", "tongue", "eyebrows", "eyelashes", "hair"})
    EXPECT_GE(PartIndex(t, part), 0) << part;
  // The helpers are not drawn: no triangle uses a helper's model vertex (they come after the body).
  for (const auto& part : t.parts) {
    const render::Material& m = t.materials[part.material];
    EXPECT_NE(m.name, "hidden") << part.name;
  }
  // Textures: the skin at 2048², the others at most 1024²; the cards keep their alpha.
  const render::Material& skin = t.materials[t.parts[PartIndex(t, "head_and_neck")].material];
  ASSERT_GE(skin.texture, 0);
  EXPECT_EQ(t.textures[skin.texture].width, 2048);
  EXPECT_FALSE(t.textures[skin.texture].has_alpha());
  for (const char* part : {"eyebrows", "eyelashes", "hair"}) {
    const render::Material& m = t.materials[t.parts[PartIndex(t, part)].material];
    ASSERT_GE(m.texture, 0) << part;
    EXPECT_TRUE(t.textures[m.texture].has_alpha()) << part;
    EXPECT_LE(t.textures[m.texture].width, 1024) << part;
    EXPECT_TRUE(m.double_sided) << part;
  }
  EXPECT_EQ(t.materials[t.parts[PartIndex(t, "eyebrows")].material].alpha_mode, render::AlphaMode::kBlend);
  EXPECT_EQ(t.materials[t.parts[PartIndex(t, "eyebrows")].material].draw_order, 5);
  EXPECT_EQ(t.materials[t.parts[PartIndex(t, "hair")].material].alpha_mode, render::AlphaMode::kMask);
  EXPECT_EQ(t.materials[t.parts[PartIndex(t, "teeth")].material].alpha_mode, render::AlphaMode::kMask);
}

TEST(PersonFaceDataTest, LowerTeethFollowTheJawRigidlyWhenTheMouthOpens) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const FaceModel& person = Face(assets, "person");
  const RigidDerivedGroup& lower = Group(person, "lower_teeth");
  EXPECT_EQ(lower.kind, RigidDerivedGroup::Kind::kFollowAnchors);
  EXPECT_EQ(lower.anchors.size(), 68u);  // helper-lower-teeth
  EXPECT_GT(lower.count, 1884);           // 1,884 proxy vertices, more with their UV seams
  const int n = person.vertex_count();
  const Eigen::Matrix3Xf rest = person.RenderPositions(person.mean());
  const auto start = std::chrono::steady_clock::now();
  const Eigen::Matrix3Xf open = person.RenderPositions(PostureShape(person, "open"));
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::printf("RenderPositions of person: %.3f ms for %d vertices\n", ms, int(rest.cols()));
  const auto rows_rest = rest.middleCols(n + lower.first, lower.count);
  const auto rows_open = open.middleCols(n + lower.first, lower.count);
  // Down with the jaw …
  EXPECT_LT(rows_open.row(1).mean() - rows_rest.row(1).mean(), -5.0f);
  // … rigidly: inter-vertex distances kept (a sample of pairs), to 1e-3 mm.
  double worst = 0.0;
  for (int i = 0; i < lower.count; i += 13)
    for (int j = i + 7; j < lower.count; j += 101)
      worst = std::max(worst, std::abs(double((rows_open.col(i) - rows_open.col(j)).norm()) -
                                       double((rows_rest.col(i) - rows_rest.col(j)).norm())));
  EXPECT_LT(worst, 1e-3);
}

TEST(PersonFaceDataTest, EyesTurnAboutTheEyeballCentres) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const FaceModel& person = Face(assets, "person");
  const int n = person.vertex_count();
  const Eigen::Matrix3Xf rest = person.RenderPositions(person.mean());
  const Eigen::Matrix3Xf turned = person.RenderPositions(person.mean(), {.gaze_yaw_deg = 25.0});
  for (const char* name : {"eye_l", "eye_r"}) {
    const RigidDerivedGroup& eye = Group(person, name);
    EXPECT_EQ(eye.kind, RigidDerivedGroup::Kind::kEye);
    // The subject's left eye is at +x; the centre sits at eye height (715–742 mm) inside the ball.
    EXPECT_EQ(eye.pivot.x() > 0.0, std::string(name) == "eye_l") << name;
    EXPECT_GT(eye.pivot.y(), 715.0);
    EXPECT_LT(eye.pivot.y(), 742.0);
    const auto rows = rest.middleCols(n + eye.first, eye.count);
    double far = 0.0, near = 1e9;
    for (Eigen::Index i = 0; i < rows.cols(); ++i) {
      const double r = (rows.col(i).cast<double>() - eye.pivot).norm();
      far = std::max(far, r);
      near = std::min(near, r);
    }
    EXPECT_LT(far, 17.0) << name;  // the eyeball's radius, ~12.5 mm, and the cornea's bulge
    EXPECT_GT(near, 9.0) << name;
    // The front pole turns towards +x; every vertex keeps its distance to the pivot.
    Eigen::Index front = 0;
    rows.row(2).maxCoeff(&front);
    EXPECT_GT(turned(0, n + eye.first + front) - rest(0, n + eye.first + front), 3.0f) << name;
    for (Eigen::Index i = 0; i < rows.cols(); i += 17)
      EXPECT_NEAR((turned.col(n + eye.first + i).cast<double>() - eye.pivot).norm(),
                  (rows.col(i).cast<double>() - eye.pivot).norm(), 1e-3);
  }
}

TEST(PersonFaceDataTest, BlinkClosesTheLidsWithoutMovingTheFaceMarkers) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const FaceModel& person = Face(assets, "person");
  const Eigen::VectorXd& blink = person.blink_shape();
  ASSERT_EQ(blink.size(), 3 * person.vertex_count());
  const Eigen::VectorXd before = person.FaceMarkersOfShape(person.mean());
  const Eigen::VectorXd after = person.FaceMarkersOfShape(person.mean() + blink);
  for (Eigen::Index m = 0; m < before.size() / 3; ++m)
    EXPECT_LT((after.segment<3>(3 * m) - before.segment<3>(3 * m)).norm(), 0.05) << "face marker " << m;
  // An upper lid comes down several mm; the lashes ride on it.
  double lowest = 0.0;
  for (Eigen::Index v = 0; v < person.vertex_count(); ++v) lowest = std::min(lowest, blink(3 * v + 1));
  EXPECT_LT(lowest, -5.0);
  const render::MeshTopology& t = person.topology();
  const auto& lashes = t.parts[PartIndex(t, "eyelashes")].triangles;
  const Eigen::Matrix3Xf open = person.RenderPositions(person.mean());
  const Eigen::Matrix3Xf shut = person.RenderPositions(person.mean(), {.blink = 1.0});
  float lash_drop = 0.0f;
  for (std::uint32_t v : lashes) lash_drop = std::min(lash_drop, shut(1, v) - open(1, v));
  EXPECT_LT(lash_drop, -5.0f);
}

// Pixels. Checks marked (render branch) need the renderer to honour texture alpha and baked
// occlusion (issue 13's renderer work); the others pass on the opaque renderer too.

TEST(PersonFaceDataTest, SkinTextureGivesTheCheekFineDetailAndTheLipsTheirColour) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const FaceModel& person = Face(assets, "person");
  // Without the texture: the same skin in the albedo's mean colour.
  render::MeshTopology plain = person.topology();
  render::Material& skin = plain.materials[plain.parts[PartIndex(plain, "head_and_neck")].material];
  const render::Image& albedo = plain.textures[skin.texture];
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < albedo.rgb.size(); i += 3) mean += Eigen::Vector3d(albedo.rgb[i], albedo.rgb[i + 1], albedo.rgb[i + 2]);
  mean /= 255.0 * double(albedo.rgb.size() / 3);
  skin.base_color = skin.base_color.cwiseProduct(mean.array().pow(2.2).matrix().cast<float>());  // sRGB → linear, roughly
  skin.texture = -1;
  const Still textured = Render(person, person.mean());
  const Still untextured = Render(person, person.mean(), plain);
  MaybeSave(textured, "person_neutral");
  MaybeSave(untextured, "person_untextured");
  // Fine detail on the cheek: the albedo's pores and mottling against 8-bit shading noise.
  // (The kit's albedo is smooth: measured 0.60 against 0.25; the plain 5 × 5 standard deviation,
  // which keeps the shading gradient, gives 2.5 against 1.6.)
  const Eigen::Vector2i cheek = PixelOf(textured, MarkerPosition(person, person.mean(), "CHEEK_L"));
  const double with = FineDetail(textured.image, cheek, 6), without = FineDetail(untextured.image, cheek, 6);
  std::printf("cheek fine detail: textured %.2f, untextured %.2f\n", with, without);
  EXPECT_GT(with, 2.0 * without);
  // The lips are painted in the albedo: redder than the cheek only with the texture.
  auto redness = [](const Eigen::Vector3d& c) { return (c.x() - c.y()) / (c.x() + c.y()); };
  const Eigen::Vector2i lip = PixelOf(textured, MarkerPosition(person, person.mean(), "LIP_LOWER") + Eigen::Vector3f(0, 1, 0));
  const double lip_with = redness(MeanColour(textured.image, lip, 2)) - redness(MeanColour(textured.image, cheek, 2));
  const double lip_without = redness(MeanColour(untextured.image, lip, 2)) - redness(MeanColour(untextured.image, cheek, 2));
  std::printf("lip redness over the cheek: textured %.3f, untextured %.3f\n", lip_with, lip_without);
  EXPECT_GT(lip_with, 0.05);
  EXPECT_GT(lip_with - lip_without, 0.05);  // the lights alone tint the lower lip a little
}

TEST(PersonFaceDataTest, IrisIsBrownAroundThePupilAndTheScleraBrightBesideIt) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const FaceModel& person = Face(assets, "person");
  const Still still = Render(person, person.mean());
  const int n = person.vertex_count();
  const Eigen::Matrix3Xf rest = person.RenderPositions(person.mean());
  for (const char* name : {"eye_l", "eye_r"}) {
    const RigidDerivedGroup& eye = Group(person, name);
    const auto rows = rest.middleCols(n + eye.first, eye.count);
    Eigen::Index front = 0;
    rows.row(2).maxCoeff(&front);
    const Eigen::Vector3f pole = rows.col(front);  // the pupil's centre
    // The iris: a ring 3 mm around the pupil (the iris is ~11 mm across, the pupil ~3).
    Eigen::Vector3d iris = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3f& d : {Eigen::Vector3f(3, 0, -0.5f), Eigen::Vector3f(-3, 0, -0.5f), Eigen::Vector3f(0, 3, -0.5f),
                                     Eigen::Vector3f(0, -3, -0.5f)})
      iris += MeanColour(still.image, PixelOf(still, pole + d), 0) / 4.0;
    std::printf("%s iris colour %.0f %.0f %.0f\n", name, iris.x(), iris.y(), iris.z());
    EXPECT_GT(iris.x(), iris.z() + 25.0) << name << ": brown, R > B";
    // The sclera 8 mm to either side of the pupil.
    for (float side : {-8.0f, 8.0f}) {
      const Eigen::Vector3d sclera = MeanColour(still.image, PixelOf(still, pole + Eigen::Vector3f(side, 0, -3)), 1);
      EXPECT_GT(Luminance(sclera), Luminance(iris) + 40.0) << name << " side " << side;
    }
  }
}

TEST(PersonFaceDataTest, BrowsAndHairDarkenTheBrowRidgeAndTheScalp) {  // (render branch)
  VIAFACE_REQUIRE_ASSETS(assets);
  const FaceModel& person = Face(assets, "person");
  const FaceModel& bald = Face(assets, "person", "none");
  const Still with = Render(person, person.mean());
  const Still without = Render(bald, bald.mean());
  MaybeSave(without, "person_hair_none");
  render::MeshTopology no_brows = bald.topology();
  no_brows.materials[no_brows.parts[PartIndex(no_brows, "eyebrows")].material].name = "hidden";
  const Still browless = Render(bald, bald.mean(), no_brows);
  const int n = person.vertex_count();
  const Eigen::Matrix3Xf rest = bald.RenderPositions(bald.mean());
  // The brows: pixels inside each side's projected card that the brows make clearly darker.
  const auto& brow = bald.topology().parts[PartIndex(bald.topology(), "eyebrows")].triangles;
  for (float sign : {-1.0f, 1.0f}) {
    Eigen::AlignedBox2i card;
    for (std::uint32_t v : brow)
      if (rest(0, v) * sign > 0.0f) card.extend(PixelOf(with, rest.col(v)));
    ASSERT_FALSE(card.isEmpty());
    int darker = 0, pixels = 0;
    for (int y = card.min().y(); y <= card.max().y(); ++y)
      for (int x = card.min().x(); x <= card.max().x(); ++x) {
        const std::uint8_t* a = without.image.Pixel(x, y);
        const std::uint8_t* b = browless.image.Pixel(x, y);
        darker += Luminance(Eigen::Vector3d(b[0], b[1], b[2])) - Luminance(Eigen::Vector3d(a[0], a[1], a[2])) > 10.0;
        ++pixels;
      }
    std::printf("brow (x sign %+.0f): %d of %d pixels of the card darker by > 10\n", sign, darker, pixels);
    EXPECT_GT(darker, 30) << "brow at x sign " << sign;  // measured 57 and 69
  }
  // The scalp: 20 mm below the top of the head, seen from the front.
  float top = -1e9f;
  for (Eigen::Index v = 0; v < n; ++v) top = std::max(top, rest(1, v));
  const Eigen::Vector2i scalp = PixelOf(with, Eigen::Vector3f(0.0f, top - 20.0f, 100.0f));
  const double hair_l = Luminance(MeanColour(with.image, scalp, 4));
  const double skin_l = Luminance(MeanColour(without.image, scalp, 4));
  std::printf("scalp luminance: hair %.1f, bald %.1f\n", hair_l, skin_l);
  EXPECT_LT(hair_l, skin_l - 25.0);
}

TEST(PersonFaceDataTest, MouthCavityIsDarkerThanTheLipsWhenOpen) {  // (render branch: occlusion)
  VIAFACE_REQUIRE_ASSETS(assets);
  const FaceModel& person = Face(assets, "person");
  const Eigen::VectorXd open = PostureShape(person, "open");
  const Still still = Render(person, open);
  MaybeSave(still, "person_open");
  const Eigen::Vector3f upper = MarkerPosition(person, open, "LIP_UPPER");
  const Eigen::Vector3f lower = MarkerPosition(person, open, "LIP_LOWER");
  // Between the lips, half way down the gap, the cavity (back of the tongue, palate).
  const Eigen::Vector2i gap = PixelOf(still, 0.5f * (upper + lower));
  const double cavity = Luminance(MeanColour(still.image, gap, 2));
  const double lip = Luminance(MeanColour(still.image, PixelOf(still, lower), 2));
  std::printf("open mouth: cavity %.1f, lower lip %.1f\n", cavity, lip);
  EXPECT_LT(cavity, lip - 15.0);
}

// ---- Bad inputs ----

/// An assets folder of links to the real sets, with the kit's files linked one by one so that a
/// test can remove or replace one.
fs::path LinkedAssets(const fs::path& assets, const std::string& name) {
  const fs::path dir = testing::ScratchDir(name);
  fs::create_directory_symlink(assets / "makehuman", dir / "makehuman");
  fs::create_directory_symlink(assets / "talkinghead-targets", dir / "talkinghead-targets");
  for (const auto& entry : fs::recursive_directory_iterator(assets / "makehuman-kit")) {
    const fs::path rel = fs::relative(entry.path(), assets / "makehuman-kit");
    if (entry.is_directory()) {
      fs::create_directories(dir / "makehuman-kit" / rel);
    } else {
      fs::create_symlink(entry.path(), dir / "makehuman-kit" / rel);
    }
  }
  return dir;
}

std::string BuildError(const fs::path& assets, const PersonFaceOptions& options = {}) {
  try {
    BuildPersonFace(PersonRecipe(), assets, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PersonFaceDataTest, MissingOrCorruptTextureIsRefusedNamingTheFile) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const fs::path dir = LinkedAssets(assets, "person-bad-texture");
  const fs::path skin = dir / "makehuman-kit" / "skins" / "young_lightskinned_female_diffuse3.png";
  fs::remove(skin);
  std::string error = BuildError(dir);
  EXPECT_NE(error.find(skin.string()), std::string::npos) << error;
  EXPECT_NE(error.find("missing"), std::string::npos) << error;
  // Half a PNG.
  const std::string bytes = base::ReadWholeFile(assets / "makehuman-kit" / "skins" / "young_lightskinned_female_diffuse3.png");
  std::ofstream(skin, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  error = BuildError(dir);
  EXPECT_NE(error.find(skin.string()), std::string::npos) << error;
  // A missing proxy mesh names the mesh.
  const fs::path tongue = dir / "makehuman-kit" / "tongue" / "tongue01" / "tongue01.obj";
  fs::remove(tongue);
  error = BuildError(dir, {.skin = "light-male"});
  EXPECT_NE(error.find(tongue.string()), std::string::npos) << error;
  fs::remove_all(dir);
}

TEST(PersonFaceDataTest, UnknownSkinIsRefusedListingTheValidNames) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const std::string error = BuildError(assets, {.skin = "blue"});
  EXPECT_NE(error.find("skin 'blue': unknown (valid: light-female, light-male, dark-male)"), std::string::npos) << error;
  EXPECT_NE(BuildError(assets, {.hair = "afro"}).find("hair 'afro': unknown (valid: short02, none)"), std::string::npos);
}

TEST(PersonFace, ChoicesComeFromTheRecipe) {
  const PersonFaceChoices c = ReadPersonFaceChoices(PersonRecipe());
  EXPECT_EQ(c.skins, (std::vector<std::string>{"light-female", "light-male", "dark-male"}));
  EXPECT_EQ(c.hairs, (std::vector<std::string>{"short02", "none"}));
  EXPECT_EQ(c.default_skin, "light-female");
  EXPECT_EQ(c.default_hair, "short02");
}

}  // namespace
}  // namespace viaface::face
