#include "viaface/synth/face_motion.h"

#include <algorithm>

#include "viaface/synth/animate.h"
#include "viaface/synth/framing.h"

namespace viaface::synth {

FaceMotionRecorder::FaceMotionRecorder(const face::FaceModel& model, double fps) {
  motion_.fps = fps;
  motion_.face = model.name();
  for (int i : model.FaceMarkerIndices()) motion_.marker_names.push_back(model.markers()[i].name);
  motion_.face_markers.resize(0, 3 * static_cast<Eigen::Index>(motion_.marker_names.size()));
  motion_.coefficients.resize(0, model.component_count());
}

void FaceMotionRecorder::AddFrame(const Eigen::VectorXd& face_markers, const Eigen::VectorXd& coefficients,
                                  const Eigen::Matrix4f& head_pose, const face::RenderExtras& extras) {
  // Rows grow geometrically (conservativeResize keeps them), so a long movie costs O(F) copies.
  if (frames_ == motion_.face_markers.rows()) {
    const Eigen::Index rows = std::max<Eigen::Index>(64, 2 * motion_.face_markers.rows());
    motion_.face_markers.conservativeResize(rows, face_markers.size());
    motion_.coefficients.conservativeResize(rows, coefficients.size());
  }
  motion_.face_markers.row(frames_) = face_markers.transpose();
  motion_.coefficients.row(frames_) = coefficients.transpose();
  motion_.head_pose.push_back(head_pose);
  motion_.extras.push_back(extras);
  ++frames_;
}

FaceMotion FaceMotionRecorder::Finish() {
  motion_.face_markers.conservativeResize(frames_, motion_.face_markers.cols());
  motion_.coefficients.conservativeResize(frames_, motion_.coefficients.cols());
  return std::move(motion_);
}

FaceMotion FaceMotionOfDrive(const face::FaceModel& model, const FaceDrive& drive, const AnimateOptions& options) {
  const int frames = static_cast<int>(drive.face_markers.rows());
  FaceMotionRecorder recorder(model, drive.fps);
  // As FaceFrameRenderer does it, without the renderer: the same camera (so the same gaze), the
  // same seeded blinks and saccades, the same estimator holding through frames without markers.
  const FaceLandmarks landmarks = FindFaceLandmarks(model);
  const FramedCamera framed = FrameFace(landmarks, options.framing, options.render);
  EyeMotion eyes(options.eyes, options.seed);
  Eigen::VectorXd coefficients = Eigen::VectorXd::Zero(model.component_count());
  for (int f = 0; f < frames; ++f) {
    const Eigen::VectorXd markers = drive.face_markers.row(f).transpose();
    EstimateFrameCoefficients(model, markers, coefficients);
    face::RenderExtras extras = eyes.At(f / drive.fps);
    if (options.eyes.gaze.enabled) {
      const face::RenderExtras camera = GazeAtCamera(landmarks, framed.camera.eye, drive.head_pose[f]);
      extras.gaze_yaw_deg += camera.gaze_yaw_deg;
      extras.gaze_pitch_deg += camera.gaze_pitch_deg;
    }
    recorder.AddFrame(markers, coefficients, drive.head_pose[f], extras);
    if (options.progress) options.progress(f + 1, frames);
  }
  return recorder.Finish();
}

}  // namespace viaface::synth
