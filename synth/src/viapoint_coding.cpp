// Marker tracks ↔ via-point channels (face markers or face-model coefficients).
#include "viaface/synth/viapoint_coding.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <limits>
#include <set>

#include "viaface/base/checksum.h"
#include "viaface/base/error.h"
#include "viaface/codex/min_jerk_spline.h"
#include "viaface/corpus/head_motion.h"

namespace viaface::synth {
namespace {

constexpr const char* kAxes[3] = {"x", "y", "z"};

// A fingerprint: SHA-256 over tagged parts, cut to 128 bits (32 hex digits).
class Fingerprint {
 public:
  void Add(const std::string& text) {
    hash_.Add(text);
    hash_.Add("\0", 1);  // separator, so "ab"+"c" differs from "a"+"bc"
  }
  // Doubles as IEEE bytes; the project only builds on little-endian machines (as the .vfm files).
  void Add(const Eigen::MatrixXd& m) {
    const std::int64_t shape[2] = {m.rows(), m.cols()};
    hash_.Add(shape, sizeof shape);
    hash_.Add(m.data(), sizeof(double) * static_cast<std::size_t>(m.size()));
  }
  std::string Hex128() { return hash_.Hex().substr(0, 32); }

 private:
  base::Sha256 hash_;
};

std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::vector<std::string> MarkerChannelNames(const std::vector<std::string>& markers) {
  std::vector<std::string> names;
  for (const auto& m : markers)
    for (const char* axis : kAxes) names.push_back(m + "." + axis);
  return names;
}

// Marker names from NAME.x, NAME.y, NAME.z channel triples; throws InputError otherwise.
std::vector<std::string> MarkerNamesOfChannels(const std::vector<std::string>& channels, const std::string& stream_name) {
  if (channels.size() % 3 != 0)
    throw InputError(stream_name, "header", std::to_string(channels.size()) +
                                                " marker channels is not a multiple of 3 (x, y, z per marker)");
  std::vector<std::string> markers;
  for (std::size_t i = 0; i < channels.size(); i += 3) {
    const auto dot = channels[i].rfind('.');
    const std::string name = dot == std::string::npos ? "" : channels[i].substr(0, dot);
    for (int a = 0; a < 3; ++a)
      if (name.empty() || channels[i + a] != name + "." + kAxes[a])
        throw InputError(stream_name, "header",
                         "marker channel '" + channels[i + a] + "' is not in NAME.x, NAME.y, NAME.z order");
    markers.push_back(name);
  }
  return markers;
}

// The face markers of a track in the track's frame with head motion removed by role (no model).
void PlainFaceMarkers(const corpus::MarkerTrack& input, const std::string& track_name,
                      const std::vector<std::string>& wanted, ViaPointChannels& out) {
  corpus::MarkerTrack track = input;
  const auto head = track.IndicesWithRole(corpus::MarkerRole::kHead);
  if (!head.empty()) {
    if (head.size() < 3)
      throw InputError(track_name, "header",
                       "only " + std::to_string(head.size()) +
                           " head marker(s); head-motion removal needs at least 3 non-collinear ones");
    track = corpus::RemoveHeadMotion(track, corpus::EstimateHeadMotion(track));
  }
  std::vector<int> keep;
  if (wanted.empty()) {
    keep = track.IndicesWithRole(corpus::MarkerRole::kFace);
  } else {
    std::vector<std::string> missing;
    for (const auto& name : wanted) {
      const int m = track.IndexOf(name);
      if (m < 0) missing.push_back(name);
      else if (track.markers[m].role == corpus::MarkerRole::kHead)
        throw InputError(track_name, "header", "marker '" + name + "' is a head marker, not a face marker");
      else keep.push_back(m);
    }
    if (!missing.empty()) {
      std::vector<std::string> have;
      for (const auto& info : track.markers) have.push_back(info.name);
      throw InputError(track_name, "header", "no marker named " + Join(missing) + " (the track has " + Join(have) + ")");
    }
  }
  if (keep.empty()) throw InputError(track_name, "header", "the track has no face markers");
  out.reference_markers.resize(track.frame_count(), 3 * static_cast<Eigen::Index>(keep.size()));
  for (std::size_t j = 0; j < keep.size(); ++j) {
    out.marker_names.push_back(track.markers[keep[j]].name);
    out.reference_markers.middleCols(3 * j, 3) = track.positions.middleCols(3 * keep[j], 3);
  }
}

// Whether PrepareFaceDrive can take the track for this model: every face marker of the model is
// there and no head marker is one the model does not know (it would be dropped silently).
bool TrackMatchesModel(const corpus::MarkerTrack& track, const face::FaceModel& model) {
  std::set<std::string> known;
  for (const auto& b : model.markers()) known.insert(b.name);
  for (const auto& name : FaceMarkerNames(model))
    if (track.IndexOf(name) < 0) return false;
  for (int h : track.IndicesWithRole(corpus::MarkerRole::kHead))
    if (!known.count(track.markers[h].name)) return false;
  return true;
}

FaceDrive DriveOf(const corpus::MarkerTrack& track, const face::FaceModel& model, const std::string& track_name) {
  std::set<std::string> known;
  for (const auto& b : model.markers()) known.insert(b.name);
  AnimateOptions options;
  options.fps = track.rate_hz;  // no resampling: the channels keep the recording's frames
  options.head.kind = HeadMode::Kind::kFixed;
  for (const auto& info : track.markers)
    if (!known.count(info.name)) options.ignore_markers.push_back(info.name);
  return PrepareFaceDrive(track, model, options, track_name);
}

void CheckFingerprint(const codex::ViaPointStream& stream, const std::string& expected, const std::string& what,
                      const std::string& stream_name) {
  if (stream.header.model_fingerprint != expected)
    throw InputError(stream_name, "header",
                     "the stream belongs to '" + stream.header.model_name + "' (fingerprint " +
                         stream.header.model_fingerprint + ") but " + what + " has fingerprint " + expected +
                         "; decode with the face model the stream was encoded with");
}

}  // namespace

Eigen::MatrixXd ViaPointChannels::MarkersOfChannels(const Eigen::MatrixXd& rows) const {
  if (output_map.size() == 0) return rows;
  Eigen::MatrixXd markers = rows * output_map.transpose();
  if (output_offset.size() > 0) markers.rowwise() += output_offset.transpose();
  return markers;
}

std::vector<std::string> FaceMarkerNames(const face::FaceModel& model) {
  std::vector<std::string> names;
  for (int i : model.FaceMarkerIndices()) names.push_back(model.markers()[i].name);
  return names;
}

std::string FaceModelFingerprint(const face::FaceModel& model) {
  Fingerprint hash;
  hash.Add(std::string("viaface face model fingerprint 1"));
  hash.Add(Eigen::MatrixXd(model.mean()));
  hash.Add(model.components());
  hash.Add(Eigen::MatrixXd(model.face_marker_mean()));
  hash.Add(model.marker_basis());
  for (const auto& name : FaceMarkerNames(model)) hash.Add(name);
  return hash.Hex128();
}

std::string MarkerSetFingerprint(const std::vector<std::string>& marker_names) {
  Fingerprint hash;
  hash.Add(std::string("viaface marker set fingerprint 1"));
  for (const auto& name : marker_names) hash.Add(name);
  return hash.Hex128();
}

ViaPointChannels ChannelsFromTrack(const corpus::MarkerTrack& track, const std::string& track_name,
                                   const ViaPointChannelOptions& options) {
  if (track.frame_count() == 0) throw InputError(track_name, "", "the marker track has no frames");
  if (!(options.tick_rate_hz > 0)) throw std::invalid_argument("ChannelsFromTrack: tick rate must be positive");
  const bool coefficients = options.basis == codex::ChannelBasis::kFaceCoefficients;
  if (coefficients && options.model == nullptr)
    throw UsageError("the coefficient basis needs a face model (--face)");

  ViaPointChannels out;
  out.rate_hz = track.rate_hz;
  out.start_time_s = track.start_time_s;
  const face::FaceModel* model = options.model;
  const bool through_model =
      model != nullptr && (coefficients || (options.markers.empty() && TrackMatchesModel(track, *model)));
  if (through_model) {
    const FaceDrive drive = DriveOf(track, *model, track_name);
    out.reference_markers = drive.face_markers;
    out.marker_names = FaceMarkerNames(*model);
  } else {
    PlainFaceMarkers(track, track_name, options.markers, out);
  }
  const Eigen::Index frames = out.reference_markers.rows();
  const int markers = static_cast<int>(out.marker_names.size());

  auto& header = out.header;
  header.basis = options.basis;
  header.tick_rate_hz = options.tick_rate_hz;
  header.start_time_s = track.start_time_s;
  header.duration_s = frames / track.rate_hz;
  if (!coefficients) {
    out.channels = out.reference_markers;
    header.model_name = through_model ? model->name() : "marker set of " + std::to_string(markers) + " markers";
    header.model_fingerprint = MarkerSetFingerprint(out.marker_names);
    header.channel_names = MarkerChannelNames(out.marker_names);
    return out;
  }

  // Coefficients per frame, α = A_S (p − μp) with the estimator of the frame's gap pattern
  // (eqs. 11–12; re-derived from the present markers so a gap never pulls towards the mean).
  const int c = model->component_count();
  out.channels.setConstant(frames, c, std::numeric_limits<double>::quiet_NaN());
  std::map<std::vector<bool>, Eigen::MatrixXd> estimators;
  const Eigen::VectorXd& mean = model->face_marker_mean();
  for (Eigen::Index f = 0; f < frames; ++f) {
    std::vector<bool> present(markers);
    Eigen::VectorXd centred = Eigen::VectorXd::Zero(3 * markers);
    bool any = false;
    for (int m = 0; m < markers; ++m) {
      const Eigen::Vector3d p = out.reference_markers.row(f).segment<3>(3 * m).transpose();
      present[m] = p.allFinite();
      if (present[m]) centred.segment<3>(3 * m) = p - mean.segment<3>(3 * m);
      any = any || present[m];
    }
    if (!any) continue;  // no marker seen: a gap in every coefficient
    auto it = estimators.find(present);
    if (it == estimators.end()) it = estimators.emplace(present, model->EstimatorForPresentMarkers(present)).first;
    out.channels.row(f) = (it->second * centred).transpose();
  }
  out.output_map = model->marker_basis();
  out.output_offset = mean;
  header.model_name = model->name();
  header.model_fingerprint = FaceModelFingerprint(*model);
  for (int j = 0; j < c; ++j) header.channel_names.push_back(std::string("c").append(std::to_string(j + 1)));
  return out;
}

codex::EncoderOptions ViaPointEncoderOptions(const ViaPointChannels& channels, double error_bound,
                                             codex::ErrorMeasure measure) {
  codex::EncoderOptions options;
  options.header = channels.header;
  options.extraction.error_bound = error_bound;
  options.extraction.error.measure = measure;
  options.extraction.error.channels_per_point = 3;
  options.extraction.error.output_map = channels.output_map;
  // min_interval_s stays 0: the encoder's default (1/15 s, relaxed to one frame or tick only
  // when the motion needs it) keeps quantisation errors from being amplified.
  options.extraction.min_interval_s = 0.0;
  return options;
}

codex::RateDistortionInput ToRateDistortionInput(const ViaPointChannels& channels, const std::string& name) {
  codex::RateDistortionInput input;
  input.name = name;
  input.channels = channels.channels;
  input.rate_hz = channels.rate_hz;
  input.output_map = channels.output_map;
  input.output_offset = channels.output_offset;
  input.reference_markers = channels.reference_markers;
  input.header = channels.header;
  return input;
}

corpus::MarkerTrack DecodeViaPointMarkers(const codex::ViaPointStream& stream, double rate_hz, const face::FaceModel* model,
                                          const std::string& stream_name) {
  if (!(rate_hz > 0)) throw std::invalid_argument("DecodeViaPointMarkers: rate must be positive");
  const auto& header = stream.header;
  std::vector<std::string> names;
  Eigen::MatrixXd map;
  Eigen::VectorXd offset;
  if (header.basis == codex::ChannelBasis::kMarkers) {
    names = MarkerNamesOfChannels(header.channel_names, stream_name);
    CheckFingerprint(stream, MarkerSetFingerprint(names), "its own marker names", stream_name);
    if (model != nullptr) {
      // A marker stream made through a face model holds exactly that model's face markers.
      const auto model_names = FaceMarkerNames(*model);
      CheckFingerprint(stream, MarkerSetFingerprint(model_names), "the markers of face model '" + model->name() + "'",
                       stream_name);
    }
  } else {
    if (model == nullptr)
      throw InputError(stream_name, "header",
                       "the stream holds coefficients of face model '" + header.model_name +
                           "'; give that face model (--face) to decode it");
    CheckFingerprint(stream, FaceModelFingerprint(*model), "face model '" + model->name() + "'", stream_name);
    if (static_cast<int>(header.channel_names.size()) != model->component_count())
      throw InputError(stream_name, "header",
                       std::to_string(header.channel_names.size()) + " coefficient channels, but face model '" +
                           model->name() + "' has " + std::to_string(model->component_count()) + " components");
    names = FaceMarkerNames(*model);
    map = model->marker_basis();
    offset = model->face_marker_mean();
  }

  const int frames = std::max(1, static_cast<int>(std::lround(header.duration_s * rate_hz)));
  const int channel_count = static_cast<int>(header.channel_names.size());
  Eigen::MatrixXd channels;
  if (stream.array_count() == 0) {
    channels.setConstant(frames, channel_count, std::numeric_limits<double>::quiet_NaN());
  } else {
    const codex::MinJerkSpline spline(codex::Dequantise(stream));
    channels = spline.Sample(rate_hz, header.start_time_s, frames);
  }
  corpus::MarkerTrack track;
  track.rate_hz = rate_hz;
  track.start_time_s = header.start_time_s;
  for (const auto& n : names) track.markers.push_back({n, corpus::MarkerRole::kFace});
  if (map.size() == 0) {
    track.positions = channels;
  } else {
    track.positions = channels * map.transpose();
    track.positions.rowwise() += offset.transpose();
  }
  return track;
}

FaceDrive FaceDriveFromViaPoints(const codex::ViaPointStream& stream, const face::FaceModel& model, double fps,
                                 const std::string& stream_name) {
  const bool marker_basis = stream.header.basis == codex::ChannelBasis::kMarkers;
  // A marker stream is matched to the model by name (a marker set may hold more than the
  // model's face markers, or come in another order); a coefficient stream by fingerprint.
  const corpus::MarkerTrack decoded = DecodeViaPointMarkers(stream, fps, marker_basis ? nullptr : &model, stream_name);
  const auto names = FaceMarkerNames(model);
  FaceDrive drive;
  drive.fps = fps;
  drive.face_markers.resize(decoded.frame_count(), 3 * static_cast<Eigen::Index>(names.size()));
  std::vector<std::string> missing;
  for (std::size_t j = 0; j < names.size(); ++j) {
    const int m = decoded.IndexOf(names[j]);
    if (m < 0) {
      missing.push_back(names[j]);
      continue;
    }
    drive.face_markers.middleCols(3 * j, 3) = decoded.positions.middleCols(3 * m, 3);
  }
  if (!missing.empty())
    throw InputError(stream_name, "header",
                     "face marker" + std::string(missing.size() > 1 ? "s " : " ") + Join(missing) +
                         " missing from the stream (face model '" + model.name() + "' needs all of its face markers)");
  drive.head_pose.assign(decoded.frame_count(), Eigen::Matrix4f::Identity());
  for (Eigen::Index f = 0; f < drive.face_markers.rows(); ++f)
    drive.frames_without_markers += !drive.face_markers.row(f).array().isFinite().any();
  return drive;
}

}  // namespace viaface::synth
