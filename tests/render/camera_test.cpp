#include "viaface/render/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace viaface::render {
namespace {

std::vector<Eigen::Vector3f> Corners(const Eigen::AlignedBox3f& box) {
  std::vector<Eigen::Vector3f> corners;
  for (int i = 0; i < 8; ++i) corners.push_back(box.corner(Eigen::AlignedBox3f::CornerType(i)));
  return corners;
}

TEST(CameraTest, LookAtPutsTheEyeAtTheOriginAndTheTargetOnNegativeZ) {
  const Eigen::Vector3f eye(1, 2, 3), target(-2, 0.5f, -1);
  const Eigen::Matrix4f view = LookAtMatrix(eye, target, Eigen::Vector3f::UnitY());
  EXPECT_LT((view * eye.homogeneous()).head<3>().norm(), 1e-5f);
  const Eigen::Vector3f t = (view * target.homogeneous()).head<3>();
  EXPECT_NEAR(t.x(), 0, 1e-5f);
  EXPECT_NEAR(t.y(), 0, 1e-5f);
  EXPECT_NEAR(t.z(), -(target - eye).norm(), 1e-5f);
  // A rigid transform: the rotation block is orthonormal with det +1.
  const Eigen::Matrix3f r = view.topLeftCorner<3, 3>();
  EXPECT_LT((r * r.transpose() - Eigen::Matrix3f::Identity()).norm(), 1e-5f);
  EXPECT_NEAR(r.determinant(), 1, 1e-5f);
}

TEST(CameraTest, PerspectiveMapsTheNearAndFarPlanesToMinusOneAndOne) {
  const Eigen::Matrix4f p = PerspectiveMatrix(30, 1.5f, 2, 50);
  auto ndc = [&](Eigen::Vector3f v) {
    const Eigen::Vector4f c = p * v.homogeneous();
    return Eigen::Vector3f(c.head<3>() / c.w());
  };
  EXPECT_NEAR(ndc({0, 0, -2}).z(), -1, 1e-5f);
  EXPECT_NEAR(ndc({0, 0, -50}).z(), 1, 1e-5f);
  // A point on the top edge of the vertical field of view maps to y = 1.
  const float y = 10 * std::tan(15.0f * float(M_PI) / 180);
  EXPECT_NEAR(ndc({0, y, -10}).y(), 1, 1e-5f);
  EXPECT_NEAR(ndc({1.5f * y, 0, -10}).x(), 1, 1e-5f);
}

TEST(CameraTest, ComputeBoundsSkipsNonFinitePositions) {
  Eigen::Matrix3Xf positions(3, 3);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  positions << 1, -2, nan,  //
      0, 3, 100,            //
      5, 4, 100;
  const Eigen::AlignedBox3f box = ComputeBounds(positions);
  EXPECT_TRUE(box.min().isApprox(Eigen::Vector3f(-2, 0, 4)));
  EXPECT_TRUE(box.max().isApprox(Eigen::Vector3f(1, 3, 5)));
}

struct FramingCase {
  Eigen::Vector3f min, max;
  float yaw_deg, pitch_deg, aspect, fov_deg;
};

TEST(CameraTest, FramedBoxProjectsInsideTheViewportAndFillsItUpToTheMargin) {
  const FramingCase cases[] = {
      {{-80, -110, -60}, {80, 120, 70}, 0, 0, 4.0f / 3, 18},     // a head in mm
      {{10, 20, 30}, {11, 20.5f, 30.2f}, 0, 0, 16.0f / 9, 25},   // small, off-centre
      {{-1, -1, -1}, {1, 1, 1}, 35, -20, 1, 40},                 // a cube seen from below the side
      {{-5, -0.2f, -0.2f}, {5, 0.2f, 0.2f}, 0, 10, 0.5f, 18},    // a long bar in a portrait image
      {{-0.2f, -5, -0.2f}, {0.2f, 5, 0.2f}, -60, 30, 2, 60},     // a tall pole, wide fov
  };
  for (const FramingCase& c : cases) {
    const Eigen::AlignedBox3f box(c.min, c.max);
    CameraFraming framing;
    framing.yaw_deg = c.yaw_deg;
    framing.pitch_deg = c.pitch_deg;
    framing.aspect = c.aspect;
    framing.fov_deg = c.fov_deg;
    framing.margin = 1.2f;
    const Camera camera = FrameBox(box, framing);
    float extent = 0;  // largest |NDC x| or |NDC y| of any corner
    for (const Eigen::Vector3f& corner : Corners(box)) {
      const Eigen::Vector4f clip = camera.projection * camera.view * corner.homogeneous();
      ASSERT_GT(clip.w(), 0) << "corner behind the camera";
      const Eigen::Vector3f ndc = clip.head<3>() / clip.w();
      EXPECT_LE(std::abs(ndc.x()), 1 / framing.margin + 1e-4f);
      EXPECT_LE(std::abs(ndc.y()), 1 / framing.margin + 1e-4f);
      EXPECT_GT(ndc.z(), -1);
      EXPECT_LT(ndc.z(), 1);
      extent = std::max({extent, std::abs(ndc.x()), std::abs(ndc.y())});
      const Eigen::Vector3f pixel = ProjectToPixel(camera, corner, 640, 480);
      EXPECT_GE(pixel.x(), 0);
      EXPECT_LE(pixel.x(), 640);
      EXPECT_GE(pixel.y(), 0);
      EXPECT_LE(pixel.y(), 480);
    }
    // The fit is tight: some corner touches the margin.
    EXPECT_NEAR(extent, 1 / framing.margin, 1e-3f);
    // The centre of the box is the centre of the image.
    const Eigen::Vector3f centre = ProjectToPixel(camera, box.center(), 640, 480);
    EXPECT_NEAR(centre.x(), 320, 1e-2f);
    EXPECT_NEAR(centre.y(), 240, 1e-2f);
  }
}

TEST(CameraTest, YawMovesTheCameraTowardsPositiveXAndPitchAbove) {
  const Eigen::AlignedBox3f box(Eigen::Vector3f(-1, -1, -1), Eigen::Vector3f(1, 1, 1));
  CameraFraming framing;
  const Camera front = FrameBox(box, framing);
  EXPECT_NEAR(front.eye.x(), 0, 1e-5f);
  EXPECT_NEAR(front.eye.y(), 0, 1e-5f);
  EXPECT_GT(front.eye.z(), 1);
  framing.yaw_deg = 30;
  const Camera yawed = FrameBox(box, framing);
  EXPECT_GT(yawed.eye.x(), 0);
  EXPECT_NEAR(std::atan2(yawed.eye.x(), yawed.eye.z()) * 180 / float(M_PI), 30, 1e-3f);
  framing.yaw_deg = 0;
  framing.pitch_deg = 20;
  const Camera pitched = FrameBox(box, framing);
  EXPECT_GT(pitched.eye.y(), 0);
  // Up in the world still looks up in the image: a point above the centre is in the top half.
  EXPECT_LT(ProjectToPixel(pitched, Eigen::Vector3f(0, 0.5f, 0), 64, 48).y(), 24);
}

TEST(CameraTest, DegenerateBoxStillGivesAValidCamera) {
  const Eigen::AlignedBox3f point(Eigen::Vector3f(3, 4, 5), Eigen::Vector3f(3, 4, 5));
  const Camera camera = FrameBox(point, CameraFraming{});
  EXPECT_TRUE(camera.view.allFinite());
  EXPECT_TRUE(camera.projection.allFinite());
  EXPECT_GT(camera.far_plane, camera.near_plane);
  const Eigen::Vector3f pixel = ProjectToPixel(camera, Eigen::Vector3f(3, 4, 5), 64, 48);
  EXPECT_NEAR(pixel.x(), 32, 1e-3f);
  EXPECT_NEAR(pixel.y(), 24, 1e-3f);
}

}  // namespace
}  // namespace viaface::render
