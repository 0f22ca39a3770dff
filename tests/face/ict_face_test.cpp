// The ICT face as a viewer sees it: lips in lip colour, eyes with iris, pupil and sclera, a blink.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "test_assets.h"
#include "viaface/face/face_catalog.h"
#include "viaface/render/camera.h"
#include "viaface/render/png_io.h"
#include "viaface/render/renderer.h"

namespace viaface::face {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 640, kHeight = 480;

const FaceModel& Ict(const fs::path& assets) {
  static std::unique_ptr<FaceModel> model;
  if (!model) {
    FaceCatalogOptions options;
    options.assets_dir = assets.string();
    model = std::make_unique<FaceModel>(FaceModel::Load(ResolveFaceModel("ict", options)));
  }
  return *model;
}

struct Still {
  render::Image image;
  render::Camera camera;
};

/// The model framed on the box of its mean-shape vertices within `box`.
Still Render(const FaceModel& model, const Eigen::VectorXd& shape, const Eigen::AlignedBox3f& box) {
  render::RenderOptions options;
  options.width = kWidth;
  options.height = kHeight;
  render::Renderer renderer(model.topology(), options);
  const Eigen::Matrix3Xf rest = model.RenderPositions(model.mean());
  Eigen::AlignedBox3f framed;
  for (Eigen::Index v = 0; v < rest.cols(); ++v)
    if (box.contains(Eigen::Vector3f(rest.col(v)))) framed.extend(Eigen::Vector3f(rest.col(v)));
  renderer.FrameCamera(framed);
  Still still{renderer.Render(model.RenderPositions(shape)), renderer.camera()};
  if (const char* dir = std::getenv("VIAFACE_TEST_STILLS"); dir != nullptr && *dir != '\0')
    render::WritePng(fs::path(dir) / ("ict_" + std::to_string(int(box.min().y())) + ".png"), still.image);
  return still;
}

Eigen::Vector3d ColourAt(const Still& s, const Eigen::Vector3f& point, int r = 1) {
  const Eigen::Vector3f p = render::ProjectToPixel(s.camera, point, kWidth, kHeight);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (int y = int(p.y()) - r; y <= int(p.y()) + r; ++y)
    for (int x = int(p.x()) - r; x <= int(p.x()) + r; ++x) {
      const std::uint8_t* c = s.image.Pixel(x, y);
      sum += Eigen::Vector3d(c[0], c[1], c[2]);
      ++count;
    }
  return sum / count;
}

double Luminance(const Eigen::Vector3d& c) { return 0.2126 * c.x() + 0.7152 * c.y() + 0.0722 * c.z(); }

Eigen::Vector3f Vertex(const FaceModel& model, int v) { return model.mean().segment<3>(3 * v).cast<float>(); }

// ICT vertex indices (ict-facekit/README.md, vertex_indices.json; the recipe keeps every
// vertex, so base and model numbering agree): the inner eyeballs' front poles, the lower lip's
// middle (Multi-PIE landmark 57) and a cheek point.
constexpr int kLeftPole = 22680, kRightPole = 24250, kLowerLip = 5518;

TEST(IctFaceDataTest, EyesShowAPupilABrownIrisAndWhiteSclera) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const FaceModel& ict = Ict(assets);
  const Still s = Render(ict, ict.mean(), Eigen::AlignedBox3f(Eigen::Vector3f(-60, 20, -1e9), Eigen::Vector3f(60, 60, 1e9)));
  for (int pole : {kLeftPole, kRightPole}) {
    const Eigen::Vector3f p = Vertex(ict, pole);
    const Eigen::Vector3d pupil = ColourAt(s, p, 0);
    Eigen::Vector3d iris = Eigen::Vector3d::Zero();
    for (float dx : {-3.5f, 3.5f}) iris += 0.5 * ColourAt(s, p + Eigen::Vector3f(dx, 0, -0.3f), 0);
    const Eigen::Vector3d sclera = ColourAt(s, p + Eigen::Vector3f(p.x() > 0 ? 9.0f : -9.0f, 0, -3), 1);
    std::printf("pole %d: pupil %.0f %.0f %.0f, iris %.0f %.0f %.0f, sclera %.0f %.0f %.0f\n", pole, pupil.x(), pupil.y(),
                pupil.z(), iris.x(), iris.y(), iris.z(), sclera.x(), sclera.y(), sclera.z());
    EXPECT_LT(Luminance(pupil), Luminance(iris)) << pole;
    EXPECT_GT(iris.x(), iris.z() + 25.0) << pole << ": brown";
    EXPECT_GT(Luminance(sclera), Luminance(iris) + 30.0) << pole << ": sclera white beside the iris";
  }
}

TEST(IctFaceDataTest, LipsAreRedderThanTheSkinAroundThem) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const FaceModel& ict = Ict(assets);
  const Still s = Render(ict, ict.mean(), Eigen::AlignedBox3f(Eigen::Vector3f(-40, -70, -1e9), Eigen::Vector3f(40, -10, 1e9)));
  auto redness = [](const Eigen::Vector3d& c) { return (c.x() - c.y()) / (c.x() + c.y()); };
  const Eigen::Vector3f lip = Vertex(ict, kLowerLip) + Eigen::Vector3f(0, 1.5f, 0);
  const Eigen::Vector3f chin = Vertex(ict, kLowerLip) + Eigen::Vector3f(0, -12, -3);
  const double lip_red = redness(ColourAt(s, lip, 2)), chin_red = redness(ColourAt(s, chin, 2));
  std::printf("redness: lower lip %.3f, below it %.3f\n", lip_red, chin_red);
  EXPECT_GT(lip_red, chin_red + 0.06);
}

TEST(IctFaceDataTest, MouthCavityIsDarkerThanTheLipsWhenOpen) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const FaceModel& ict = Ict(assets);
  int open = -1;
  for (int k = 0; k < ict.posture_count(); ++k)
    if (ict.posture_names()[k] == "open") open = k;
  ASSERT_GE(open, 0);
  const Eigen::VectorXd shape = ict.ShapeFromCoefficients(ict.posture_coefficients().col(open));
  const Still s = Render(ict, shape, Eigen::AlignedBox3f(Eigen::Vector3f(-40, -70, -1e9), Eigen::Vector3f(40, -10, 1e9)));
  // The mouth's centre in the open posture: half way between the LIP_UPPER and LIP_LOWER markers.
  Eigen::Vector3f upper = Eigen::Vector3f::Zero(), lower = Eigen::Vector3f::Zero();
  const Eigen::VectorXd markers = ict.MarkersOfShape(shape);
  for (std::size_t i = 0; i < ict.markers().size(); ++i) {
    if (ict.markers()[i].name == "LIP_UPPER") upper = markers.segment<3>(3 * i).cast<float>();
    if (ict.markers()[i].name == "LIP_LOWER") lower = markers.segment<3>(3 * i).cast<float>();
  }
  const double cavity = Luminance(ColourAt(s, 0.5f * (upper + lower), 2));
  const double lip = Luminance(ColourAt(s, lower, 2));
  std::printf("open mouth: cavity %.1f, lower lip %.1f\n", cavity, lip);
  EXPECT_LT(cavity, 0.6 * lip);
}

TEST(IctFaceDataTest, BlinkClosesTheLidsWithoutMovingTheLipMarkers) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const FaceModel& ict = Ict(assets);
  ASSERT_EQ(ict.blink_shape().size(), 3 * ict.vertex_count());
  EXPECT_LT(ict.blink_shape().minCoeff(), -5.0);  // an upper lid comes down several mm
  const Eigen::VectorXd before = ict.FaceMarkersOfShape(ict.mean());
  const Eigen::VectorXd after = ict.FaceMarkersOfShape(ict.mean() + ict.blink_shape());
  EXPECT_LT((after - before).cwiseAbs().maxCoeff(), 0.05);
}

}  // namespace
}  // namespace viaface::face
