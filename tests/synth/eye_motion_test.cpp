#include "viaface/synth/eye_motion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "small_corpus.h"
#include "viaface/render/camera.h"
#include "viaface/synth/animate.h"
#include "viaface/synth/face_sheet.h"

namespace viaface::synth {
namespace {

constexpr double kFps = 60.0;

struct Blink {
  double start_s = 0, shut_s = 0, end_s = 0;  // first frame > 0, first frame at 1, first frame back at 0
};

// The blinks of `seconds` of a schedule sampled at 60 fps (blink closure > 0 marks one).
std::vector<Blink> Blinks(EyeMotion& eyes, double seconds) {
  std::vector<Blink> out;
  bool in = false;
  for (int f = 0; f < seconds * kFps; ++f) {
    const double t = f / kFps, b = eyes.At(t).blink;
    if (b > 0 && !in) out.push_back({t, -1, -1}), in = true;
    if (in && b >= 1.0 && out.back().shut_s < 0) out.back().shut_s = t;
    if (in && b <= 0) out.back().end_s = t, in = false;
  }
  if (in) out.pop_back();
  return out;
}

EyeMotionOptions BlinksOnly() {
  EyeMotionOptions options;
  options.gaze.enabled = false;
  return options;
}

// Bentivoglio et al. (1997): 26 /min in conversation, 17 at rest; a speaker 23 /min. Ten minutes
// of blinks at the configured rate, never two within the minimum interval.
TEST(EyeMotion, BlinksAtTheSpeakingRateWithAMinimumInterval) {
  EyeMotion eyes(BlinksOnly(), 7);
  const std::vector<Blink> blinks = Blinks(eyes, 600.0);
  const double rate = blinks.size() / 10.0;
  EXPECT_NEAR(rate, 23.0, 3.0);
  double shortest = 1e9;
  for (std::size_t i = 1; i < blinks.size(); ++i) shortest = std::min(shortest, blinks[i].start_s - blinks[i - 1].start_s);
  EXPECT_GE(shortest, 1.0 - 1.0 / kFps);
  ASSERT_GT(blinks.front().start_s, 0.1) << "a blink on the first frame";
}

// VanderWerf et al. (2003): the lids come down fast and go up about twice as slowly; ~ 0.27 s.
TEST(EyeMotion, LidsCloseFastAndOpenSlowly) {
  EyeMotion eyes(BlinksOnly(), 3);
  const std::vector<Blink> blinks = Blinks(eyes, 30.0);
  ASSERT_GE(blinks.size(), 5u);
  for (const Blink& b : blinks) {
    ASSERT_GT(b.shut_s, 0) << "a blink that never shuts the lids";
    const double down = b.shut_s - b.start_s, total = b.end_s - b.start_s;
    EXPECT_NEAR(down, 0.09, 1.5 / kFps);
    EXPECT_NEAR(total, BlinkOptions{}.duration_s(), 1.5 / kFps);
    EXPECT_GT(total - down - BlinkOptions{}.closed_s, 1.3 * down) << "opening is not slower than closing";
  }
}

TEST(EyeMotion, TheSameSeedGivesTheSameEyesInAnyOrderAndAnotherSeedOthers) {
  EyeMotion forward({}, 11), backward({}, 11), other({}, 12);
  std::vector<face::RenderExtras> ahead;
  for (int f = 0; f < 1200; ++f) ahead.push_back(forward.At(f / kFps));
  int differ = 0;
  for (int f = 1199; f >= 0; --f) {
    const face::RenderExtras e = backward.At(f / kFps), o = other.At(f / kFps);
    EXPECT_EQ(e.blink, ahead[f].blink) << f;
    EXPECT_EQ(e.gaze_yaw_deg, ahead[f].gaze_yaw_deg) << f;
    EXPECT_EQ(e.gaze_pitch_deg, ahead[f].gaze_pitch_deg) << f;
    differ += o.blink != e.blink || o.gaze_yaw_deg != e.gaze_yaw_deg;
  }
  EXPECT_GT(differ, 100);
}

// Saccades of 1–3° away from the camera (or back to it), 50 ms each, held 1–4 s in between, the
// eyes on the camera most of the time.
TEST(EyeMotion, GazeHoldsFixationsJoinedByQuickSaccades) {
  EyeMotionOptions options;
  options.blink.enabled = false;
  EyeMotion eyes(options, 5);
  std::vector<double> changes;  // times at which a saccade starts
  double at_camera = 0, largest = 0, previous_yaw = 0, previous_pitch = 0;
  bool moving = false;
  const int frames = static_cast<int>(300 * kFps);
  for (int f = 0; f < frames; ++f) {
    const face::RenderExtras e = eyes.At(f / kFps);
    EXPECT_EQ(e.blink, 0.0);
    const double amplitude = std::hypot(e.gaze_yaw_deg, e.gaze_pitch_deg);
    largest = std::max(largest, amplitude);
    at_camera += amplitude < 1e-9;
    const bool step = e.gaze_yaw_deg != previous_yaw || e.gaze_pitch_deg != previous_pitch;
    if (step && !moving) changes.push_back(f / kFps);
    moving = step;
    previous_yaw = e.gaze_yaw_deg, previous_pitch = e.gaze_pitch_deg;
  }
  EXPECT_LE(largest, 3.0 + 1e-9);
  EXPECT_GT(at_camera / frames, 0.4) << "the eyes are not mostly on the camera";
  ASSERT_GT(changes.size(), 40u);
  for (std::size_t i = 1; i < changes.size(); ++i) EXPECT_GE(changes[i] - changes[i - 1], 1.0 - 1.0 / kFps);
  // Each saccade lasts at most 50 ms: three frames at 60 fps.
  EyeMotion again(options, 5);
  for (double start : changes) {
    const face::RenderExtras settled = again.At(start + 0.05 + 1e-9), later = again.At(start + 0.9);
    EXPECT_EQ(settled.gaze_yaw_deg, later.gaze_yaw_deg);
  }
}

TEST(EyeMotion, OffIsStill) {
  EyeMotionOptions options;
  options.blink.enabled = options.gaze.enabled = false;
  EyeMotion eyes(options);
  for (int f = 0; f < 6000; f += 7) {
    const face::RenderExtras e = eyes.At(f / kFps);
    EXPECT_EQ(e.blink, 0.0);
    EXPECT_EQ(e.gaze_yaw_deg, 0.0);
    EXPECT_EQ(e.gaze_pitch_deg, 0.0);
  }
}

// The built-in face with a synthetic blink shape: the skin around the eyes pulled 6 mm down.
const face::FaceModel& BlinkingFace() {
  static const face::FaceModel model = [] {
    face::FaceModelSource source = face::MakeBuiltinHeadSource();
    const auto& builtin = testing::BuiltinFace();
    const FaceLandmarks l = FindFaceLandmarks(builtin);
    const Eigen::Index n = source.postures.rows() / 3;
    source.blink_shape = Eigen::VectorXd::Zero(3 * n);
    const Eigen::VectorXd& mean = builtin.mean();
    for (Eigen::Index v = 0; v < n; ++v) {
      const Eigen::Vector3d p = mean.segment<3>(3 * v);
      if (std::abs(p.y() - l.eyes.y()) < 12.0 && std::abs(std::abs(p.x() - l.centre_x) - 32.0) < 18.0 && p.z() > l.eyes.z() - 10)
        source.blink_shape[3 * v + 1] = -6.0;
    }
    source.name = "builtin-blinking";
    return face::FaceModel::Build(std::move(source));
  }();
  return model;
}

double MeanDifference(const render::Image& a, const render::Image& b, const Eigen::AlignedBox2f& box) {
  double sum = 0;
  int n = 0;
  for (int y = std::max(0, int(box.min().y())); y < std::min(a.height, int(box.max().y())); ++y)
    for (int x = std::max(0, int(box.min().x())); x < std::min(a.width, int(box.max().x())); ++x, ++n)
      for (int c = 0; c < 3; ++c) sum += std::abs(int(a.Pixel(x, y)[c]) - int(b.Pixel(x, y)[c])) / 255.0;
  return n ? sum / (3 * n) : 0.0;
}

// A blink is drawn outside the PCA face: the eyes change, the markers and the mouth do not.
TEST(FaceFrameRenderer, ABlinkClosesTheEyesAndLeavesTheMouthAndMarkersAlone) {
  const face::FaceModel& model = BlinkingFace();
  ASSERT_EQ(model.blink_shape().size(), model.mean().size());
  FaceFrameOptions on, off;
  on.render.width = off.render.width = 320;
  on.render.height = off.render.height = 240;
  on.eyes.gaze.enabled = off.eyes.gaze.enabled = false;
  off.eyes.blink.enabled = false;
  // The first moment the lids are shut in the default schedule.
  EyeMotion schedule(on.eyes, on.seed);
  double shut = -1;
  for (int f = 0; f < 600 && shut < 0; ++f)
    if (schedule.At(f / 60.0).blink >= 1.0) shut = f / 60.0;
  ASSERT_GE(shut, 0);

  FaceFrameRenderer blinking(model, on), open(model, off);
  const Eigen::VectorXd markers = model.FaceMarkersOfShape(model.mean());
  const Eigen::VectorXd shape_blinking = blinking.Shape(markers), shape_open = open.Shape(markers);
  EXPECT_TRUE(shape_blinking.isApprox(shape_open)) << "the blink went into the PCA shape";
  const render::Image a = blinking.Render(markers, Eigen::Matrix4f::Identity(), shut);
  const render::Image b = open.Render(markers, Eigen::Matrix4f::Identity(), shut);

  const FaceLandmarks& l = blinking.landmarks();
  const auto& camera = blinking.framed().camera;
  auto box_around = [&](const Eigen::Vector3d& p, float half_w, float half_h) {
    const Eigen::Vector3f c = render::ProjectToPixel(camera, p.cast<float>(), 320, 240);
    return Eigen::AlignedBox2f(Eigen::Vector2f(c.x() - half_w, c.y() - half_h), Eigen::Vector2f(c.x() + half_w, c.y() + half_h));
  };
  const double eyes = MeanDifference(a, b, box_around(l.eyes, 40, 12));
  const double mouth = MeanDifference(a, b, box_around(0.5 * (l.lip_left + l.lip_right), 25, 15));
  EXPECT_GT(eyes, 0.01) << "the lids did not move";
  EXPECT_EQ(mouth, 0.0) << "the blink moved the mouth";
  // Half a second later the eyes are open again: the same image as without blinks.
  const render::Image c = blinking.Render(markers, Eigen::Matrix4f::Identity(), shut + 0.5);
  EXPECT_EQ(c.rgb, b.rgb);
}

// The contact sheet's last cell is the relaxed face with the lids shut when the face has a blink
// shape: it differs from the relaxed cell around the eyes only.
TEST(MakeFaceSheet, TheBlinkCellShutsTheLidsOfAFaceWithABlinkShape) {
  FaceSheetOptions options;
  options.cell.width = 160;
  options.cell.height = 120;
  options.cell.samples = 1;
  const FaceSheet sheet = MakeFaceSheet(BlinkingFace(), options);
  ASSERT_TRUE(sheet.blink_closed);
  ASSERT_EQ(sheet.cells.size(), 9u);
  EXPECT_EQ(sheet.cells[6], "relaxed");
  EXPECT_EQ(sheet.cells[8], "blink");
  EXPECT_EQ(sheet.image.width, 480);
  EXPECT_EQ(sheet.image.height, 360);
  render::Image relaxed, blink;
  for (const auto& [image, cell] : {std::pair{&relaxed, 6}, std::pair{&blink, 8}}) {
    image->width = 160, image->height = 120;
    for (int y = 0; y < 120; ++y)
      for (int x = 0; x < 160; ++x) {
        const auto* p = sheet.image.Pixel((cell % 3) * 160 + x, (cell / 3) * 120 + y);
        image->rgb.insert(image->rgb.end(), p, p + 3);
      }
  }
  FaceFrameOptions frame;
  frame.render = options.cell;
  FaceFrameRenderer faces(BlinkingFace(), frame);
  auto box_around = [&](const Eigen::Vector3d& p, float half_w, float half_h) {
    const Eigen::Vector3f c = render::ProjectToPixel(faces.framed().camera, p.cast<float>(), 160, 120);
    return Eigen::AlignedBox2f(Eigen::Vector2f(c.x() - half_w, c.y() - half_h), Eigen::Vector2f(c.x() + half_w, c.y() + half_h));
  };
  const FaceLandmarks& l = faces.landmarks();
  EXPECT_GT(MeanDifference(relaxed, blink, box_around(l.eyes, 20, 6)), 0.01);
  EXPECT_EQ(MeanDifference(relaxed, blink, box_around(0.5 * (l.lip_left + l.lip_right), 12, 8)), 0.0);
}

}  // namespace
}  // namespace viaface::synth
