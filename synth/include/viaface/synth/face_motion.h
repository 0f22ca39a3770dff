// The motion a movie shows, kept frame by frame for the exports (ARKit weights, viseme tracks,
// glTF, the web viewer): the same markers, coefficients, head poses, blinks and gaze that were
// rendered, the phones on the movie's clock and the movie's audio.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "viaface/corpus/audio.h"
#include "viaface/face/face_model.h"
#include "viaface/frontend/speech.h"

namespace viaface::synth {

struct FaceMotion {
  double fps = 60.0;
  std::string face;                          // the face model's name
  std::vector<std::string> marker_names;     // Mf: the model's face markers (FaceMarkerIndices() order)
  Eigen::MatrixXd face_markers;              // F × 3Mf, mm, head fixed, model frame (NaN: a gap)
  Eigen::MatrixXd coefficients;              // F × C: the estimator's output, what the movie shows
  std::vector<Eigen::Matrix4f> head_pose;    // F: the rigid head pose rendered (model frame, mm)
  std::vector<face::RenderExtras> extras;    // F: blink and gaze rendered
  /// On the movie's clock (frame f at f / fps); say always has them, animate when labels are given.
  std::vector<frontend::PhoneSegment> phones, words;
  std::string language;                      // "en" | "ja" | "" (unknown: animate)
  corpus::Audio audio;                       // the movie's audio; rate 0 and no samples when silent

  int frames() const { return static_cast<int>(face_markers.rows()); }
  double duration_s() const { return frames() / fps; }
};

/// Appends frames as they are rendered (one FaceMotion, growing).
class FaceMotionRecorder {
 public:
  FaceMotionRecorder(const face::FaceModel& model, double fps);
  void AddFrame(const Eigen::VectorXd& face_markers, const Eigen::VectorXd& coefficients,
                const Eigen::Matrix4f& head_pose, const face::RenderExtras& extras);
  FaceMotion& motion() { return motion_; }
  /// The motion with its matrices cut to the frames added.
  FaceMotion Finish();

 private:
  FaceMotion motion_;
  int frames_ = 0;
};

}  // namespace viaface::synth
