#include "viaface/synth/animate.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <numbers>
#include <set>

#include "viaface/base/error.h"
#include "viaface/corpus/absolute_orientation.h"
#include "viaface/corpus/audio.h"
#include "viaface/corpus/corpus_stats.h"
#include "viaface/corpus/head_motion.h"
#include "viaface/corpus/labels.h"
#include "viaface/corpus/track_resampling.h"
#include "viaface/render/movie_writer.h"
#include "viaface/render/png_io.h"
#include "viaface/synth/face_acoustics.h"
#include "viaface/synth/face_motion.h"

namespace viaface::synth {
namespace {

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

Eigen::Matrix4f ToMatrix(const corpus::RigidTransform& t) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.topLeftCorner<3, 3>() = t.rotation.cast<float>();
  m.topRightCorner<3, 1>() = t.translation.cast<float>();
  return m;
}

FaceFrameOptions FaceFrameOptionsOf(const AnimateOptions& options) {
  return {.render = options.render, .framing = options.framing, .eyes = options.eyes, .seed = options.seed};
}

}  // namespace

// Faces are closed where the camera can see (the skin, the eyeballs, the teeth), so back faces
// are culled: the far half of the head is never rasterised, which on llvmpipe is most of a
// frame's cost (person at 640 x 480: 87 -> N frames/s). Cards seen from both sides (brows,
// lashes, hair) and the lip mesh are double-sided materials, which are never culled.
render::RenderOptions FaceRenderOptions(render::RenderOptions options) {
  options.cull_back_faces = true;
  return options;
}

std::pair<int, int> FrameRateAsRational(double fps) {
  if (std::abs(fps - std::round(fps)) < 1e-9) return {static_cast<int>(std::lround(fps)), 1};
  const double ntsc = fps * 1001.0;
  if (std::abs(ntsc - std::round(ntsc)) < 1e-3 * 1001.0) return {static_cast<int>(std::lround(ntsc)), 1001};
  return {static_cast<int>(std::lround(fps * 1000.0)), 1000};
}

FaceFrameRenderer::FaceFrameRenderer(const face::FaceModel& model, const FaceFrameOptions& options)
    : model_(model),
      landmarks_(FindFaceLandmarks(model)),
      framed_(FrameFace(landmarks_, options.framing, options.render)),
      renderer_(model.topology(), FaceRenderOptions(framed_.options)),
      eyes_(options.eyes, options.seed),
      coeffs_(Eigen::VectorXd::Zero(model.component_count())) {
  renderer_.FrameCamera(framed_.box);
}

void EstimateFrameCoefficients(const face::FaceModel& model, const Eigen::VectorXd& p, Eigen::VectorXd& coefficients) {
  const int markers = static_cast<int>(p.size() / 3);
  std::vector<bool> present(markers);
  int present_count = 0;
  for (int m = 0; m < markers; ++m) {
    present[m] = std::isfinite(p[3 * m]) && std::isfinite(p[3 * m + 1]) && std::isfinite(p[3 * m + 2]);
    present_count += present[m];
  }
  if (present_count == markers) {
    coefficients = model.CoefficientsFromFaceMarkers(p);
  } else if (present_count > 0) {
    coefficients = model.CoefficientsFromFaceMarkers(p, present);
  }  // else: hold the previous coefficients
}

face::RenderExtras GazeAtCamera(const FaceLandmarks& landmarks, const Eigen::Vector3f& camera_eye,
                                const Eigen::Matrix4f& head_pose) {
  face::RenderExtras extras;
  // The camera as the head sees it, from the middle of the eyes.
  const Eigen::Vector4f camera = head_pose.inverse() * camera_eye.homogeneous();
  const Eigen::Vector3d towards = camera.head<3>().cast<double>() - landmarks.eyes;
  constexpr double kDegrees = 180.0 / std::numbers::pi;
  extras.gaze_yaw_deg = kDegrees * std::atan2(towards.x(), towards.z());
  extras.gaze_pitch_deg = kDegrees * std::atan2(towards.y(), std::hypot(towards.x(), towards.z()));
  return extras;
}

Eigen::VectorXd FaceFrameRenderer::Shape(const Eigen::VectorXd& p) {
  EstimateFrameCoefficients(model_, p, coeffs_);
  return model_.ShapeFromCoefficients(coeffs_);
}

face::RenderExtras FaceFrameRenderer::LookingAtCamera(const Eigen::Matrix4f& head_pose) const {
  if (!eyes_.options().gaze.enabled) return {};
  return GazeAtCamera(landmarks_, framed_.camera.eye, head_pose);
}

face::RenderExtras FaceFrameRenderer::Extras(double time_s, const Eigen::Matrix4f& head_pose) {
  face::RenderExtras extras = eyes_.At(std::max(0.0, time_s));
  const face::RenderExtras camera = LookingAtCamera(head_pose);
  extras.gaze_yaw_deg += camera.gaze_yaw_deg;
  extras.gaze_pitch_deg += camera.gaze_pitch_deg;
  return extras;
}

const render::Image& FaceFrameRenderer::Render(const Eigen::VectorXd& face_markers, const Eigen::Matrix4f& head_pose,
                                               double time_s) {
  const Eigen::VectorXd shape = Shape(face_markers);
  const face::RenderExtras extras = Extras(time_s, head_pose);
  if (recorder_ != nullptr) recorder_->AddFrame(face_markers, coeffs_, head_pose, extras);
  return renderer_.Render(model_.RenderPositions(shape, extras), head_pose);
}

const render::Image& FaceFrameRenderer::RenderShape(const Eigen::VectorXd& shape, const face::RenderExtras& extras,
                                                    const Eigen::Matrix4f& head_pose) {
  return renderer_.Render(model_.RenderPositions(shape, extras), head_pose);
}

HeadMode ParseHeadMode(const std::string& text) {
  HeadMode mode;
  if (text == "natural") return mode;
  if (text == "fixed") {
    mode.kind = HeadMode::Kind::kFixed;
    return mode;
  }
  if (text.rfind("scaled:", 0) == 0) {
    const std::string number = text.substr(7);
    char* end = nullptr;
    const double k = std::strtod(number.c_str(), &end);
    if (!number.empty() && end == number.c_str() + number.size() && std::isfinite(k) && k >= 0.0) {
      mode.kind = HeadMode::Kind::kScaled;
      mode.scale = k;
      return mode;
    }
  }
  throw UsageError("--head '" + text + "': expected natural, fixed or scaled:K with K >= 0");
}

FaceDrive PrepareFaceDrive(const corpus::MarkerTrack& input, const face::FaceModel& model, const AnimateOptions& options,
                           const std::string& track_name) {
  if (input.frame_count() == 0) throw InputError(track_name, "", "the marker track has no frames");
  const auto& bindings = model.markers();
  std::map<std::string, int> model_index;
  for (int i = 0; i < static_cast<int>(bindings.size()); ++i) model_index[bindings[i].name] = i;
  const std::set<std::string> ignored(options.ignore_markers.begin(), options.ignore_markers.end());

  // Keep the track's markers that the model knows, with the model's roles.
  std::vector<int> keep;
  std::vector<std::string> unknown;
  for (int m = 0; m < input.marker_count(); ++m) {
    const auto& name = input.markers[m].name;
    if (ignored.count(name)) continue;
    if (model_index.count(name)) keep.push_back(m);
    else unknown.push_back(name);
  }
  if (!unknown.empty()) {
    std::vector<std::string> known;
    for (const auto& b : bindings) known.push_back(b.name);
    throw InputError(track_name, "header",
                     "unknown marker name" + std::string(unknown.size() > 1 ? "s " : " ") + JoinNames(unknown) +
                         " (face model '" + model.name() + "' has " + JoinNames(known) +
                         "); map them to the model's names or drop them with --ignore-markers");
  }
  corpus::MarkerTrack track = input.Select(keep);
  for (auto& info : track.markers) info.role = bindings[model_index[info.name]].role;

  std::vector<std::string> missing;
  for (int i : model.FaceMarkerIndices())
    if (track.IndexOf(bindings[i].name) < 0) missing.push_back(bindings[i].name);
  if (!missing.empty())
    throw InputError(track_name, "header", "face marker" + std::string(missing.size() > 1 ? "s " : " ") +
                                               JoinNames(missing) + " missing (the face model '" + model.name() +
                                               "' needs all of its face markers)");

  if (std::abs(track.rate_hz - options.fps) > 1e-9) track = corpus::ResampleTrack(track, options.fps);

  FaceDrive drive;
  drive.fps = options.fps;
  const int frames = track.frame_count();
  drive.head_pose.assign(frames, Eigen::Matrix4f::Identity());

  const auto head_in_track = track.IndicesWithRole(corpus::MarkerRole::kHead);
  corpus::MarkerTrack face_frame = track;
  corpus::RigidTransform to_model;  // identity: markers already in the model's frame
  if (!head_in_track.empty()) {
    if (head_in_track.size() < 3)
      throw InputError(track_name, "header",
                       "only " + std::to_string(head_in_track.size()) +
                           " head marker(s); head-motion removal needs at least 3 non-collinear ones");
    const corpus::HeadMotion motion = corpus::EstimateHeadMotion(track);
    face_frame = corpus::RemoveHeadMotion(track, motion);
    // Register the recording's head frame onto the model's head markers.
    const Eigen::VectorXd rest = model.MarkersOfShape(model.mean());
    std::vector<int> usable;  // head markers seen in the reference frame
    for (int h = 0; h < static_cast<int>(head_in_track.size()); ++h)
      if (motion.reference_head_markers.col(h).allFinite()) usable.push_back(h);
    Eigen::Matrix3Xd recorded_head(3, usable.size()), model_head(3, usable.size());
    for (std::size_t u = 0; u < usable.size(); ++u) {
      recorded_head.col(u) = motion.reference_head_markers.col(usable[u]);
      model_head.col(u) = rest.segment<3>(3 * model_index[track.markers[head_in_track[usable[u]]].name]);
    }
    to_model = corpus::AbsoluteOrientation(recorded_head, model_head);
    drive.had_head_markers = true;
    if (options.head.kind != HeadMode::Kind::kFixed) {
      const double k = options.head.kind == HeadMode::Kind::kScaled ? options.head.scale : 1.0;
      const Eigen::Matrix4f forward = ToMatrix(to_model);
      const Eigen::Matrix4f back = forward.inverse();
      for (int f = 0; f < frames; ++f)
        drive.head_pose[f] = forward * ToMatrix(corpus::ScaleHeadPose(motion.pose[f], k)) * back;
    }
  }

  const auto face = model.FaceMarkerIndices();
  drive.face_markers.resize(frames, 3 * static_cast<Eigen::Index>(face.size()));
  for (std::size_t j = 0; j < face.size(); ++j) {
    const int m = face_frame.IndexOf(bindings[face[j]].name);
    for (int f = 0; f < frames; ++f) {
      Eigen::Vector3d p = face_frame.Position(f, m);
      if (p.allFinite()) p = to_model.rotation * p + to_model.translation;
      drive.face_markers.row(f).segment<3>(3 * j) = p.transpose();
    }
  }
  for (int f = 0; f < frames; ++f) {
    bool any = false;
    for (Eigen::Index c = 0; c < drive.face_markers.cols() && !any; ++c) any = std::isfinite(drive.face_markers(f, c));
    drive.frames_without_markers += !any;
  }
  if (drive.frames_without_markers == frames)
    throw InputError(track_name, "", "every face marker is missing in every frame");
  return drive;
}

AnimateSummary AnimateToMovie(const face::FaceModel& model, const FaceDrive& drive,
                              const std::optional<std::filesystem::path>& audio_path,
                              const std::filesystem::path& output, const AnimateOptions& options) {
  corpus::Audio audio;  // rate 0: no audio stream
  if (audio_path) audio = corpus::ReadAudio(*audio_path);
  return AnimateToMovie(model, drive, std::move(audio), audio_path ? audio_path->string() : "", output, options);
}

AnimateSummary AnimateToMovie(const face::FaceModel& model, const FaceDrive& drive, corpus::Audio audio,
                              const std::string& audio_name, const std::filesystem::path& output,
                              const AnimateOptions& options) {
  AnimateSummary summary;
  summary.frames = static_cast<int>(drive.face_markers.rows());
  summary.duration_s = summary.frames / drive.fps;
  summary.frames_without_markers = drive.frames_without_markers;

  // Audio first: a mismatch is refused before anything is rendered or written.
  const bool has_audio = audio.rate_hz > 0;
  if (has_audio) {
    const double difference = audio.duration_s() - summary.duration_s;
    if (std::abs(difference) > options.audio_tolerance_s) {
      char message[256];
      std::snprintf(message, sizeof message,
                    "audio lasts %.3f s but the markers last %.3f s (%.3f s apart, more than the %.3f s "
                    "tolerance); trim the recording or raise --audio-tolerance",
                    audio.duration_s(), summary.duration_s, std::abs(difference), options.audio_tolerance_s);
      throw InputError(audio_name, "", message);
    }
    const auto wanted = static_cast<std::size_t>(std::llround(summary.duration_s * audio.rate_hz));
    summary.audio_adjust_s = (static_cast<double>(wanted) - static_cast<double>(audio.samples.size())) / audio.rate_hz;
    audio.samples.resize(wanted, 0.0f);  // pad with silence or trim to the movie's length
  }

  render::MovieOptions movie;
  movie.width = options.render.width;
  movie.height = options.render.height;
  std::tie(movie.fps_num, movie.fps_den) = FrameRateAsRational(drive.fps);
  movie.x264_preset = options.x264_preset;
  movie.crf = options.crf;
  movie.audio_rate_hz = has_audio ? audio.rate_hz : 0;
  render::MovieWriter writer(output, movie);

  FaceFrameRenderer faces(model, FaceFrameOptionsOf(options));
  std::optional<FaceMotionRecorder> recorder;
  if (options.exports.any()) {
    recorder.emplace(model, drive.fps);
    faces.RecordInto(&*recorder);
  }
  std::size_t audio_written = 0;
  for (int f = 0; f < summary.frames; ++f) {
    writer.AddFrame(faces.Render(drive.face_markers.row(f).transpose(), drive.head_pose[f], f / drive.fps));
    if (has_audio) {  // the audio of this frame's span, so the muxer never waits long
      const auto until = std::min(audio.samples.size(),
                                  static_cast<std::size_t>(std::llround((f + 1) / drive.fps * audio.rate_hz)));
      if (until > audio_written) writer.AddAudio(audio.samples.data() + audio_written, until - audio_written);
      audio_written = until;
    }
    if (options.progress) options.progress(f + 1, summary.frames);
  }
  if (has_audio && audio_written < audio.samples.size())
    writer.AddAudio(audio.samples.data() + audio_written, audio.samples.size() - audio_written);
  writer.Finish();
  if (recorder) {
    FaceMotion motion = recorder->Finish();
    motion.phones = options.phones;
    motion.words = options.words;
    if (has_audio && (options.exports.glb || options.exports.web)) motion.audio = std::move(audio);
    summary.exports = WriteMotionExports(options.exports, model, motion);
  }
  return summary;
}

TrackSpeech SpeechFromTrack(const acoustics::FaceAcousticModel& acoustic_model, const std::string& model_name,
                            const corpus::MarkerTrack& track, const std::string& track_name, const face::FaceModel* face,
                            const std::vector<frontend::PhoneSegment>& phones, const std::vector<frontend::PhoneSegment>& words,
                            int output_rate_hz) {
  const FaceAcousticCorpusOptions options = CorpusOptionsOfModel(acoustic_model, face);
  FaceInputs inputs;
  try {
    inputs = FaceInputsFromTrack(track, track_name, options.inputs, options.frame_rate_hz);
  } catch (const InputError&) {
    // A model of another marker set fails in the track's marker lookup, which names only the
    // track; say it in the model's terms, with both sets, when that is the cause.
    if (options.inputs.basis == FaceAcousticBasis::kMarkers) {
      std::vector<std::string> offered;
      for (const auto& marker : track.markers)
        if (marker.role == corpus::MarkerRole::kFace)
          for (const char* axis : {".x", ".y", ".z"}) offered.push_back(marker.name + axis);
      const std::set<std::string> have(offered.begin(), offered.end());
      const auto& wanted = acoustic_model.input_names();
      if (std::any_of(wanted.begin(), wanted.end(), [&](const std::string& name) { return !have.count(name); }))
        CheckModelInputs(acoustic_model, offered, model_name);  // throws, naming both sets
    }
    throw;
  }
  CheckModelInputs(acoustic_model, inputs.names, model_name, inputs.face_fingerprint);

  TrackSpeech out;
  out.frames = static_cast<int>(inputs.inputs.rows());
  out.frame_rate_hz = inputs.frame_rate_hz;
  acoustics::ExcitationTrack excitation;
  if (!phones.empty()) {
    // Labels are on the track's clock; the inputs start at its first frame.
    auto shifted = [&](const std::vector<frontend::PhoneSegment>& segments) {
      std::vector<frontend::PhoneSegment> result = segments;
      for (auto& s : result) {
        s.start_s -= inputs.start_time_s;
        s.end_s -= inputs.start_time_s;
      }
      return result;
    };
    ExcitationOptions excitation_options;
    excitation_options.contour = ContourOptionsOfModel(acoustic_model);
    excitation = ExcitationFromPhones(shifted(phones), LanguageOfModel(acoustic_model), shifted(words), out.frames,
                                      inputs.frame_rate_hz, excitation_options);
    out.voicing_from_labels = true;
  } else {
    const Eigen::MatrixXd predicted = acoustic_model.Predict(inputs.inputs);
    excitation = ExcitationFromLogRms(predicted.col(predicted.cols() - 1), inputs.frame_rate_hz,
                                      ContourOptionsOfModel(acoustic_model));
  }
  out.audio = SpeechFromFaceMarkers(acoustic_model, inputs.inputs, inputs.frame_rate_hz, excitation, output_rate_hz);
  return out;
}

LabelSegments ReadLabelSegments(const std::filesystem::path& path) {
  const corpus::Labels labels = corpus::ReadLabels(path);
  const corpus::LabelTier* phone_tier = corpus::FindPhoneTier(labels);
  if (phone_tier == nullptr || phone_tier->labels.empty()) throw InputError(path.string(), "", "no phone tier");
  LabelSegments out;
  for (const auto& l : phone_tier->labels) out.phones.push_back({l.text, l.start_s, l.end_s});
  if (const corpus::LabelTier* word_tier = corpus::FindWordTier(labels))
    for (const auto& l : word_tier->labels) out.words.push_back({l.text, l.start_s, l.end_s});
  return out;
}

void AnimateStill(const face::FaceModel& model, const FaceDrive& drive, double time_s, const std::filesystem::path& output,
                  const AnimateOptions& options) {
  const int frames = static_cast<int>(drive.face_markers.rows());
  const double duration = frames / drive.fps;
  if (!(time_s >= 0.0 && time_s <= duration))
    throw UsageError("--still " + std::to_string(time_s) + ": the markers span 0 to " + std::to_string(duration) + " s");
  const int frame = std::clamp(static_cast<int>(std::lround(time_s * drive.fps)), 0, frames - 1);
  FaceFrameRenderer faces(model, FaceFrameOptionsOf(options));
  // The estimator is memoryless except for frames without markers: walk back to the last
  // frame that had any, so a still matches the movie frame exactly.
  int start = frame;
  while (start > 0 && !drive.face_markers.row(start).array().isFinite().any()) --start;
  for (int f = start; f < frame; ++f) faces.Shape(drive.face_markers.row(f).transpose());
  render::WritePng(output, faces.Render(drive.face_markers.row(frame).transpose(), drive.head_pose[frame], frame / drive.fps));
}

}  // namespace viaface::synth
