// The `animate` pipeline: measured marker trajectories drive the face model, which is
// rendered offscreen and muxed with the recording's audio (the paper's core path).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "viaface/acoustics/face_acoustic_model.h"
#include "viaface/corpus/audio.h"
#include "viaface/corpus/marker_track.h"
#include "viaface/face/face_model.h"
#include "viaface/frontend/speech.h"
#include "viaface/render/renderer.h"
#include "viaface/synth/eye_motion.h"
#include "viaface/synth/framing.h"
#include "viaface/synth/motion_exports.h"

namespace viaface::synth {

/// What happens to the rigid head motion at render time: animate's measured motion, say's motion
/// driven by the voice (voice_head_motion.h).
struct HeadMode {
  enum class Kind { kNatural, kFixed, kScaled } kind = Kind::kNatural;
  double scale = 1.0;  // kScaled: rotation angle and translation multiplied by this
};
/// Parses "natural", "fixed" or "scaled:K" (K ≥ 0); throws UsageError otherwise.
HeadMode ParseHeadMode(const std::string& text);

struct AnimateOptions {
  double fps = 60.0;                    // output frame rate; the track is resampled if it differs
  render::RenderOptions render;         // size, background, view angle, MSAA
  Framing framing = Framing::kHead;     // the camera (framing.h)
  EyeMotionOptions eyes;                // blinks and gaze (eye_motion.h)
  std::uint64_t seed = kDefaultSeed;    // of the blinks and gaze
  HeadMode head;
  /// Audio longer or shorter than the markers by at most this is trimmed or padded with
  /// silence to the movie's length; a larger mismatch is refused (InputError).
  double audio_tolerance_s = 0.5;
  std::vector<std::string> ignore_markers;  // track markers to drop instead of refusing them
  std::string x264_preset = "veryfast";
  int crf = 20;
  std::function<void(int done, int total)> progress;  // called after each frame, may be empty
  /// --also arkit, visemes, glb, web: made from the motion after the movie (motion_exports.h).
  MotionExports exports;
  /// The recording's phones and words on the markers' clock (--labels), for the viseme tracks.
  std::vector<frontend::PhoneSegment> phones, words;
};

/// The face track after head-motion removal and registration into the model's frame:
/// per output frame the face-marker vector (3Mf, NaN gaps), the head pose for rendering,
/// and how many frames had no face marker at all (those hold the previous shape).
struct FaceDrive {
  double fps = 60.0;
  Eigen::MatrixXd face_markers;                     // F × 3Mf, in the model's marker order
  std::vector<Eigen::Matrix4f> head_pose;           // F, model frame; identity when fixed
  int frames_without_markers = 0;
  bool had_head_markers = false;
};

/// Maps a measured track onto the model: marker names matched (unknown or missing face
/// markers refused, naming them), head motion removed by Horn's method against the reference
/// frame, the head frame registered onto the model's head markers, the track resampled to fps.
FaceDrive PrepareFaceDrive(const corpus::MarkerTrack& track, const face::FaceModel& model,
                           const AnimateOptions& options, const std::string& track_name);

struct AnimateSummary {
  int frames = 0;
  double duration_s = 0.0;
  double audio_adjust_s = 0.0;   // > 0: audio padded by this much; < 0: trimmed
  int frames_without_markers = 0;
  ExportOutcome exports;         // what options.exports wrote, and what failed
};

/// How FaceFrameRenderer draws: the renderer's options (size, view, background, MSAA), the
/// camera's framing, and the blinks and gaze added to every frame.
struct FaceFrameOptions {
  render::RenderOptions render;
  Framing framing = Framing::kHead;
  EyeMotionOptions eyes;
  std::uint64_t seed = kDefaultSeed;
};

/// The renderer options every face is drawn with: `options` with back faces culled (faces are
/// closed where the camera sees them; double-sided materials are never culled).
render::RenderOptions FaceRenderOptions(render::RenderOptions options);

/// The gap-aware estimator of one frame (eqs. 11–12): face_markers (3Mf, the model's
/// FaceMarkerIndices() order, NaN gaps) → `coefficients` (C), re-derived from the present markers
/// when some are missing, and left as they are (the previous frame's) when none is present.
void EstimateFrameCoefficients(const face::FaceModel& model, const Eigen::VectorXd& face_markers,
                               Eigen::VectorXd& coefficients);

/// The gaze (RenderExtras yaw and pitch, degrees; blink 0) that puts the eyes on a camera at
/// `camera_eye` (model frame, mm) from a head in this pose, seen from the eyes' midpoint.
face::RenderExtras GazeAtCamera(const FaceLandmarks& landmarks, const Eigen::Vector3f& camera_eye,
                                const Eigen::Matrix4f& head_pose);

/// Face-marker frames → rendered images, one frame at a time: the gap-aware estimator
/// (eqs. 11–15; a frame with no face marker at all holds the previous shape), the model's
/// render positions with the frame's blink and gaze (outside the PCA face: they never move the
/// markers), and an offscreen renderer whose camera is framed on the face (FrameFace). The gaze
/// is the EyeMotion offset from the camera's direction as seen from the eyes in the head's
/// frame, so the eyes stay on the camera while the head moves. Shared by animate and say, so
/// both draw the same face from the same markers. One thread.
class FaceFrameRenderer {
 public:
  /// Throws InputError when the OpenGL context cannot be made.
  FaceFrameRenderer(const face::FaceModel& model, const FaceFrameOptions& options);
  /// The shape (3N) of one frame of face markers (3Mf, the model's FaceMarkerIndices() order,
  /// NaN gaps). Updates the held coefficients.
  Eigen::VectorXd Shape(const Eigen::VectorXd& face_markers);
  /// The blink and gaze of the frame at time_s (movie clock) seen with this head pose.
  face::RenderExtras Extras(double time_s, const Eigen::Matrix4f& head_pose);
  /// Open eyes looking at the camera from a head in this pose (no gaze when gaze is disabled).
  face::RenderExtras LookingAtCamera(const Eigen::Matrix4f& head_pose = Eigen::Matrix4f::Identity()) const;
  /// The frame at time_s rendered with the rigid head pose (model frame); valid until the next call.
  const render::Image& Render(const Eigen::VectorXd& face_markers, const Eigen::Matrix4f& head_pose, double time_s);
  /// A shape (3N) rendered with the given extras, no schedule involved (stills, contact sheets).
  const render::Image& RenderShape(const Eigen::VectorXd& shape, const face::RenderExtras& extras,
                                   const Eigen::Matrix4f& head_pose = Eigen::Matrix4f::Identity());
  /// Every frame Render draws is also added to `recorder` (null: none), for the exports.
  void RecordInto(FaceMotionRecorder* recorder) { recorder_ = recorder; }
  /// The coefficients of the last Shape (C).
  const Eigen::VectorXd& coefficients() const { return coeffs_; }
  render::Renderer& renderer() { return renderer_; }
  const FaceLandmarks& landmarks() const { return landmarks_; }
  const FramedCamera& framed() const { return framed_; }

 private:
  const face::FaceModel& model_;
  FaceLandmarks landmarks_;
  FramedCamera framed_;
  render::Renderer renderer_;
  EyeMotion eyes_;
  Eigen::VectorXd coeffs_;  // C: the last estimated coefficients (held through empty frames)
  FaceMotionRecorder* recorder_ = nullptr;
};

/// The motion `animate` would render from a drive, without rendering (for `viaface export`):
/// the gap-aware estimator of FaceFrameRenderer::Shape, the head poses of the drive, and the
/// blinks and gaze of the seeded EyeMotion (seen from a camera framed as options.framing says).
FaceMotion FaceMotionOfDrive(const face::FaceModel& model, const FaceDrive& drive, const AnimateOptions& options);

/// A frame rate as the encoder's rational fps_num / fps_den: integers exactly, NTSC-style
/// rates (29.97 …) as N/1001, anything else in thousandths.
std::pair<int, int> FrameRateAsRational(double fps);

/// Renders the whole movie (.mp4: H.264 + AAC; .mkv: H.264 + PCM) with the audio in the file
/// at audio_path, or silent when it is empty. Rendering and encoding overlap (the writer
/// encodes on its own thread).
AnimateSummary AnimateToMovie(const face::FaceModel& model, const FaceDrive& drive,
                              const std::optional<std::filesystem::path>& audio_path,
                              const std::filesystem::path& output, const AnimateOptions& options);
/// The same with audio already in memory; audio_name names it in errors.
AnimateSummary AnimateToMovie(const face::FaceModel& model, const FaceDrive& drive, corpus::Audio audio,
                              const std::string& audio_name, const std::filesystem::path& output,
                              const AnimateOptions& options);

/// Speech from the face motion of a marker track alone (`animate --audio face`).
struct TrackSpeech {
  corpus::Audio audio;          // lasts frames / frame_rate_hz seconds
  int frames = 0;               // of the model's inputs, at the model's frame rate
  double frame_rate_hz = 0;
  bool voicing_from_labels = false;
};
/// The track's inputs read as the model was trained (CorpusOptionsOfModel with `face`, then
/// FaceInputsFromTrack: head motion removed, registered into the face model's frame, resampled
/// to the model's rate) and checked against the model (CheckModelInputs), then
/// SpeechFromFaceMarkers. Excitation: from the phone (and word) labels when `phones` is not
/// empty (times on the track's clock; ExcitationFromPhones in the model's language), else
/// ExcitationFromLogRms of the predicted log RMS, since measured markers alone say nothing of
/// voicing. A model of another marker set (markers the track lacks) is refused by
/// CheckModelInputs, naming the model's set and the track's; a coefficient model needs
/// `face` to be its own face model (fingerprint). `face` may be null for a marker model
/// (head motion then removed by marker role).
TrackSpeech SpeechFromTrack(const acoustics::FaceAcousticModel& acoustic_model, const std::string& model_name,
                            const corpus::MarkerTrack& track, const std::string& track_name, const face::FaceModel* face,
                            const std::vector<frontend::PhoneSegment>& phones = {}, const std::vector<frontend::PhoneSegment>& words = {},
                            int output_rate_hz = 16000);

/// The phone tier (and the word tier, if any) of a label file (TextGrid, .lab, .json) as
/// segments for SpeechFromTrack. Throws InputError(path, …) when there is no phone tier or it
/// is empty.
struct LabelSegments {
  std::vector<frontend::PhoneSegment> phones, words;
};
LabelSegments ReadLabelSegments(const std::filesystem::path& path);

/// Renders the frame at time_s to a PNG still.
void AnimateStill(const face::FaceModel& model, const FaceDrive& drive, double time_s,
                  const std::filesystem::path& output, const AnimateOptions& options);

}  // namespace viaface::synth
