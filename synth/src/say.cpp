// `viaface say`: text → phones → codex units → minimum-jerk markers → face → movie, chunk by
// chunk (the steps are in say_steps.h). What is kept across chunks is small (phone and word
// labels, via points); frames, audio and trajectories live for one chunk only, so memory stays
// bounded for any text.

#include "viaface/synth/say.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <utility>

#include "say_markers.h"
#include "say_steps.h"
#include "viaface/base/error.h"
#include "viaface/codex/min_jerk_spline.h"
#include "viaface/synth/viapoint_coding.h"

namespace viaface::synth {

SayAudio SayAudioFromString(std::string_view text) {
  if (text == "tts") return SayAudio::kTts;
  if (text == "face") return SayAudio::kFace;
  if (text == "none") return SayAudio::kNone;
  throw UsageError("--audio '" + std::string(text) + "': expected tts, face or none");
}

MarkerRetarget RetargetToModel(const codex::Codex& codex, const face::FaceModel& model, const std::string& codex_name) {
  const codex::CodexChannels& ch = codex.channels();
  MarkerRetarget r;
  r.names = FaceMarkerNames(model);
  std::map<std::string, int> model_index;
  for (std::size_t j = 0; j < r.names.size(); ++j) model_index[r.names[j]] = static_cast<int>(j);
  std::map<std::string, int> codex_index;
  for (std::size_t m = 0; m < ch.marker_names.size(); ++m) {
    if (!model_index.count(ch.marker_names[m]))
      throw InputError(codex_name, "markers",
                       "the codex's face marker " + ch.marker_names[m] + " is not a face marker of the face model '" +
                           model.name() + "'; use a codex built for a face with the same marker set");
    codex_index[ch.marker_names[m]] = static_cast<int>(m);
  }
  r.source.assign(r.names.size(), -1);
  for (std::size_t j = 0; j < r.names.size(); ++j) {
    const auto it = codex_index.find(r.names[j]);
    if (it != codex_index.end()) r.source[j] = it->second;
  }
  r.offset = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(r.names.size()));
  r.identity = ch.basis == codex::ChannelBasis::kFaceCoefficients && !ch.model_fingerprint.empty() &&
               ch.model_fingerprint == FaceModelFingerprint(model);
  if (r.identity || ch.neutral_markers.size() != 3 * static_cast<Eigen::Index>(ch.marker_names.size())) {
    // No neutral face to measure displacements from: the markers are taken as they are.
    if (!r.identity) r.rest = "none (the codex has no neutral markers)";
    return r;
  }
  // The model's rest: its "relaxed" posture (closed, at ease: what the codex's neutral, the
  // mean over pause frames, is), else the mean of its postures.
  Eigen::VectorXd rest = model.face_marker_mean();
  r.rest = "face-marker mean";
  const auto& postures = model.posture_names();
  const auto relaxed = std::find(postures.begin(), postures.end(), "relaxed");
  if (relaxed != postures.end()) {
    rest += model.marker_basis() * model.posture_coefficients().col(relaxed - postures.begin());
    r.rest = "relaxed posture";
  }
  for (std::size_t j = 0; j < r.names.size(); ++j)
    if (r.source[j] >= 0)
      r.offset.segment<3>(3 * j) = rest.segment<3>(3 * j) - ch.neutral_markers.segment<3>(3 * r.source[j]);
  return r;
}

PhoneTrajectory SynthesiseTrajectory(const codex::Codex& codex, const std::vector<codex::TargetPhone>& phones,
                                     double fps, const codex::SelectionOptions& selection,
                                     const face::FaceModel* retarget_to, bool close_bilabials) {
  if (phones.empty()) throw InputError("unit selection", "", "no phones to synthesise");
  PhoneTrajectory result;
  result.selection = codex::SelectUnits(codex, phones, selection);
  if (close_bilabials)
    result.closures = EnforceBilabialClosure(codex, phones, result.selection.via, fps, phones.front().start_s);
  const double start = phones.front().start_s;
  const double duration = phones.back().end_s - start;
  const int frames = std::max(1, static_cast<int>(std::lround(duration * fps)));
  const codex::MinJerkSpline spline(result.selection.via);
  result.channels = spline.Sample(fps, start, frames);

  const codex::CodexChannels& ch = codex.channels();
  const Eigen::MatrixXd codex_markers = detail::CodexMarkersOfChannels(ch, result.channels);
  corpus::MarkerTrack& track = result.markers;
  track.rate_hz = fps;
  track.start_time_s = start;
  if (retarget_to == nullptr) {
    for (const auto& name : ch.marker_names) track.markers.push_back({name, corpus::MarkerRole::kFace});
    track.positions = codex_markers;
  } else {
    const MarkerRetarget retarget = RetargetToModel(codex, *retarget_to);
    for (const auto& name : retarget.names) track.markers.push_back({name, corpus::MarkerRole::kFace});
    track.positions = detail::ApplyRetarget(retarget, codex_markers);
  }
  return result;
}

SaySummary SayToMovie(const face::FaceModel& model, const codex::Codex& codex, const std::string& codex_name,
                      const std::string& text, const std::filesystem::path& output, const SayOptions& options) {
  detail::CheckSayOptions(options);
  SaySummary summary;
  const detail::SayPlan plan = detail::PlanSay(text, options, summary);
  const detail::SayInputs inputs = detail::CheckSayInputs(model, codex, codex_name, options, summary);
  detail::FirstSpeech first = detail::SpeakFirstChunk(plan, options, summary);
  const int audio_rate_hz = first.audio_rate_hz;
  detail::SayOutputs outputs(output, options, audio_rate_hz, inputs.retarget.names);
  detail::ChunkRenderer renderer(model, codex, plan, inputs, options, audio_rate_hz, outputs, summary);
  detail::ViaSequence via(!options.also.vpt.empty());
  detail::ChunkStream stream(codex, plan, inputs, options, std::move(first), via, summary);
  for (std::optional<detail::SayChunk> chunk = stream.First(); chunk;) {
    std::optional<detail::SayChunk> following = stream.After(*chunk);  // before rendering: see ChunkStream
    renderer.Render(*chunk, via);
    chunk = std::move(following);
  }
  const corpus::Labels labels = renderer.Finish();
  detail::CommitSay(outputs, labels, via, codex, options, summary);
  if (options.exports.any()) summary.exports = WriteMotionExports(options.exports, model, renderer.TakeMotion(labels));
  return summary;
}

}  // namespace viaface::synth
