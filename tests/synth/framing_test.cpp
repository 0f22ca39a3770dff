#include "viaface/synth/framing.h"

#include <gtest/gtest.h>

#include "small_corpus.h"
#include "viaface/base/error.h"
#include "viaface/render/camera.h"
#include "viaface/synth/animate.h"

namespace viaface::synth {
namespace {

const face::FaceModel& Model() { return testing::BuiltinFace(); }

render::RenderOptions Size(int width, int height) {
  render::RenderOptions options;
  options.width = width;
  options.height = height;
  return options;
}

Eigen::Vector3f Pixel(const FramedCamera& framed, const Eigen::Vector3d& point) {
  return render::ProjectToPixel(framed.camera, point.cast<float>(), framed.options.width, framed.options.height);
}

// The span of the lip markers (x, pixels) in a frame.
double LipSpanPixels(const FramedCamera& framed) {
  const Eigen::VectorXd markers = Model().MarkersOfShape(Model().mean());
  double lo = 1e9, hi = -1e9;
  for (std::size_t m = 0; m < Model().markers().size(); ++m) {
    const auto& name = Model().markers()[m].name;
    if (name.rfind("LIP_", 0) != 0 && name.rfind("MOUTH_CORNER", 0) != 0) continue;
    const double x = Pixel(framed, markers.segment<3>(3 * m)).x();
    lo = std::min(lo, x), hi = std::max(hi, x);
  }
  return hi - lo;
}

TEST(FindFaceLandmarks, CrownAboveTheEyesAboveTheNoseAboveTheLipsAboveTheChin) {
  const FaceLandmarks l = FindFaceLandmarks(Model());
  EXPECT_GT(l.crown.y(), l.eyes.y());
  EXPECT_GT(l.eyes.y(), l.nose_tip.y());
  EXPECT_GT(l.nose_tip.y(), l.lip_left.y());
  EXPECT_GT(l.lip_left.y(), l.chin.y());
  EXPECT_GT(l.lip_left.x(), l.lip_right.x());
  // An adult head: crown to chin 200–260 mm, ears 130–180 mm apart, the nose the most forward point.
  EXPECT_GT(l.crown.y() - l.chin.y(), 200.0);
  EXPECT_LT(l.crown.y() - l.chin.y(), 260.0);
  EXPECT_GT(2 * l.half_width, 130.0);
  EXPECT_LT(2 * l.half_width, 180.0);
  EXPECT_NEAR(l.nose_tip.z(), l.z_max, 5.0);
  EXPECT_NEAR(l.nose_tip.x(), l.centre_x, 2.0);
  EXPECT_LT(l.neck_pivot.z(), l.chin.z() - 40.0) << "the pivot is behind the jaw";
}

// The framing of audiovisual speech recordings at 4:3 and 16:9: crown to chin about 85 % of the
// height, both inside (5 % above the crown, 10 % below the chin for the jaw), with a level camera
// on the face's midline.
TEST(FrameFace, HeadFillsMostOfTheHeightAtFourThirdsAndSixteenNinths) {
  const FaceLandmarks l = FindFaceLandmarks(Model());
  for (const auto& [w, h] : {std::pair{640, 480}, std::pair{1280, 720}, std::pair{320, 240}}) {
    const FramedCamera framed = FrameFace(l, Framing::kHead, Size(w, h));
    const Eigen::Vector3f crown = Pixel(framed, l.crown), chin = Pixel(framed, l.chin);
    const double extent = (chin.y() - crown.y()) / h;
    EXPECT_GE(extent, 0.80) << w << "x" << h;
    EXPECT_NEAR(extent, kHeadFill, 0.01) << w << "x" << h;
    EXPECT_GT(crown.y(), 0) << w << "x" << h;
    EXPECT_LT(chin.y(), h) << w << "x" << h;
    EXPECT_NEAR(crown.y() / h, kHeadHeadroom, 0.01) << w << "x" << h;
    EXPECT_NEAR(chin.y() / h, kHeadHeadroom + kHeadFill, 0.01) << w << "x" << h;
    EXPECT_NEAR(Pixel(framed, l.nose_tip).x(), w / 2.0, 0.01 * w) << "not centred on the face";
    // Level: the camera's up is world up, its eye on the face's midline.
    EXPECT_NEAR(framed.camera.view(1, 1), 1.0f, 1e-5f);
    EXPECT_NEAR(framed.camera.eye.x(), l.centre_x, 1e-3);
    EXPECT_NEAR(framed.camera.eye.y(), framed.camera.target.y(), 1e-3);
    // The whole depth of the face lies between the near and far planes.
    const float distance = (framed.camera.eye - framed.camera.target).norm();
    EXPECT_LT(framed.camera.near_plane, framed.camera.eye.z() - l.z_max);
    EXPECT_GT(framed.camera.far_plane, framed.camera.eye.z() - l.z_min);
    EXPECT_GT(distance, 0);
  }
}

// Speech opens the jaw below the mean face's chin: every posture's chin stays in the frame.
TEST(FrameFace, TheOpenJawStaysInTheFrame) {
  const FaceLandmarks l = FindFaceLandmarks(Model());
  const FramedCamera framed = FrameFace(l, Framing::kHead, Size(640, 480));
  double lowest_px = 0;
  for (int k = 0; k < Model().posture_count(); ++k) {
    const Eigen::Matrix3Xf p = Model().RenderPositions(Model().ShapeFromCoefficients(Model().posture_coefficients().col(k)));
    for (Eigen::Index v = 0; v < Model().vertex_count(); ++v)
      if (std::abs(p(0, v) - l.centre_x) < 20 && p(2, v) > l.chin.z() - 15 && p(1, v) < l.chin.y() + 30 && p(1, v) > l.chin.y() - 60)
        lowest_px = std::max(lowest_px, double(Pixel(framed, p.col(v).cast<double>()).y()));
  }
  EXPECT_GT(lowest_px, Pixel(framed, l.chin).y() + 5) << "no posture lowers the chin";
  EXPECT_LT(lowest_px, 480.0) << "the open jaw leaves the frame";
}

TEST(FrameFace, ShouldersShowTheHeadAtAboutHalfTheHeightWithTheNeckBelow) {
  const FaceLandmarks l = FindFaceLandmarks(Model());
  const FramedCamera framed = FrameFace(l, Framing::kShoulders, Size(640, 480));
  const Eigen::Vector3f crown = Pixel(framed, l.crown), chin = Pixel(framed, l.chin);
  EXPECT_NEAR((chin.y() - crown.y()) / 480.0, kShouldersFill, 0.01);
  EXPECT_NEAR(crown.y() / 480.0, kShouldersHeadroom, 0.01);
  EXPECT_LT(chin.y(), 0.7 * 480) << "room for the neck below";
}

TEST(FrameFace, MouthPutsTheLipsAcrossAtLeastFortyPercentOfTheWidth) {
  const FaceLandmarks l = FindFaceLandmarks(Model());
  for (const auto& [w, h] : {std::pair{640, 480}, std::pair{1280, 720}}) {
    const FramedCamera framed = FrameFace(l, Framing::kMouth, Size(w, h));
    EXPECT_GE(LipSpanPixels(framed) / w, 0.40) << w << "x" << h;
    const Eigen::Vector3f lips = Pixel(framed, 0.5 * (l.lip_left + l.lip_right));
    EXPECT_GT(lips.y(), 0);
    EXPECT_LT(lips.y(), h);
    const FramedCamera head = FrameFace(l, Framing::kHead, Size(w, h));
    EXPECT_GT(LipSpanPixels(framed), 2.5 * LipSpanPixels(head)) << "mouth framing is not closer";
  }
  // At 4:3 the lips of every posture, wide open too, and the front of the chin at rest are in the
  // frame.
  const FramedCamera framed = FrameFace(l, Framing::kMouth, Size(640, 480));
  for (int k = 0; k < Model().posture_count(); ++k) {
    const Eigen::VectorXd markers = Model().MarkersOfShape(Model().ShapeFromCoefficients(Model().posture_coefficients().col(k)));
    for (std::size_t m = 0; m < Model().markers().size(); ++m) {
      const auto& name = Model().markers()[m].name;
      if (name.rfind("LIP_", 0) != 0 && name.rfind("MOUTH_CORNER", 0) != 0 &&
          !(name == "CHIN" && Model().posture_names()[k] == "relaxed"))
        continue;
      const Eigen::Vector3f p = Pixel(framed, markers.segment<3>(3 * m));
      EXPECT_GT(p.x(), 0) << name << " of " << Model().posture_names()[k];
      EXPECT_LT(p.x(), 640) << name << " of " << Model().posture_names()[k];
      EXPECT_GT(p.y(), 0) << name << " of " << Model().posture_names()[k];
      EXPECT_LT(p.y(), 480) << name << " of " << Model().posture_names()[k];
    }
  }
}

TEST(FrameFace, ATallFrameIsFilledByTheFaceWidth) {
  const FaceLandmarks l = FindFaceLandmarks(Model());
  const FramedCamera framed = FrameFace(l, Framing::kHead, Size(240, 480));
  const Eigen::Vector3d ear(l.centre_x + l.half_width, l.crown.y() - 100, l.width_z);
  const Eigen::Vector3d other(l.centre_x - l.half_width, l.crown.y() - 100, l.width_z);
  EXPECT_NEAR((Pixel(framed, ear).x() - Pixel(framed, other).x()) / 240.0, kWidthFill, 0.01);
  EXPECT_GT(Pixel(framed, l.crown).y(), 0);
}

TEST(FaceFrameRenderer, UsesTheFramedCamera) {
  FaceFrameOptions options;
  options.render = Size(160, 120);
  FaceFrameRenderer faces(Model(), options);
  const render::Camera& camera = faces.renderer().camera();
  EXPECT_TRUE(camera.eye.isApprox(faces.framed().camera.eye, 1e-5f));
  EXPECT_TRUE(camera.projection.isApprox(faces.framed().camera.projection, 1e-5f));
}

TEST(ParseFraming, ThreeNamesAndAUsageError) {
  EXPECT_EQ(ParseFraming("head"), Framing::kHead);
  EXPECT_EQ(ParseFraming("shoulders"), Framing::kShoulders);
  EXPECT_EQ(ParseFraming("mouth"), Framing::kMouth);
  for (Framing f : {Framing::kHead, Framing::kShoulders, Framing::kMouth})
    EXPECT_EQ(ParseFraming(std::string(ToString(f))), f);
  EXPECT_THROW(ParseFraming("torso"), UsageError);
}

}  // namespace
}  // namespace viaface::synth
