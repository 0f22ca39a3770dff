// `viaface say`: text → phones → codex units → minimum-jerk markers → face → movie, chunk by
// chunk. What is kept across chunks is small (phone and word labels, via points); frames,
// audio and trajectories live for one chunk only, so memory stays bounded for any text.

#include "viaface/synth/say.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <future>
#include <limits>
#include <Eigen/Dense>
#include <map>
#include <memory>
#include <optional>

#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"
#include "viaface/codex/min_jerk_spline.h"
#include "viaface/codex/phone_classes.h"
#include "viaface/codex/viapoint_encoder.h"
#include "viaface/codex/viapoint_stream.h"
#include "viaface/corpus/audio.h"
#include "viaface/corpus/head_motion.h"
#include "viaface/corpus/labels.h"
#include "viaface/corpus/marker_csv.h"
#include "viaface/corpus/rigid_transform.h"
#include "viaface/corpus/textgrid.h"
#include "viaface/frontend/text_chunking.h"
#include "viaface/render/movie_writer.h"
#include "viaface/synth/face_acoustics.h"
#include "viaface/synth/phone_mapping.h"
#include "viaface/synth/viapoint_coding.h"

namespace viaface::synth {
namespace {

Eigen::Matrix4f ToMatrix(const corpus::RigidTransform& t) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.topLeftCorner<3, 3>() = t.rotation.cast<float>();
  m.topRightCorner<3, 1>() = t.translation.cast<float>();
  return m;
}

std::string Quoted(std::string_view text, std::size_t limit = 40) {
  std::string s(text.substr(0, limit));
  if (text.size() > limit) s += "…";
  return "'" + s + "'";
}

// Whether a chunk holds anything a front end could read aloud: an ASCII letter or digit, or any
// non-ASCII character (kana, accented letters; the front end judges those). A chunk of
// punctuation and spaces only is dropped rather than refused, so "Wait... — no!" still speaks.
bool HasSpeakableCharacter(std::string_view text) {
  for (unsigned char c : text)
    if (c >= 0x80 || std::isalnum(c)) return true;
  return false;
}

// The via points of every chunk, concatenated on the movie's clock, in small form: the one
// via-point sequence of the whole movie. Each chunk is sampled from the spline through its own
// points plus kViaMargin points of each neighbour, so the movie follows the spline through the
// whole sequence (a minimum-jerk spline's response to a distant via point decays geometrically,
// by about a factor 4 per via point) and the .vpt side file, which holds that sequence, decodes
// to the movie's motion; a chunk's face need not stop dead at its last via point either.
constexpr int kViaMargin = 8;

class ViaSequence {
 public:
  explicit ViaSequence(bool keep_all) : keep_all_(keep_all) {}

  /// Appends a chunk's points. A chunk ends and the next begins at rest, at nearly the same
  /// instant (within half a frame, where the chunk's frame count rounded its duration): the
  /// earlier chunk's points closer than `min_gap_s` to the next chunk's first are dropped, since
  /// two rest values a few ms apart would make the spline through both swing.
  void Append(const codex::ViaPointArrays& via, double min_gap_s) {
    channels_ = via.channel_count();
    for (int i = 0; i < via.via_point_count(); ++i) {
      while (!times_.empty() && (i == 0 ? via.times[0] < times_.back() + min_gap_s : via.times[i] <= times_.back())) {
        times_.pop_back();
        values_.resize(values_.size() - channels_);
      }
      times_.push_back(via.times[i]);
      for (int c = 0; c < channels_; ++c) values_.push_back(via.positions(i, c));
    }
  }

  /// The points from kViaMargin before the first at or after t0 to kViaMargin after the last
  /// at or before t1. Forgets what lies before that window unless every point is kept.
  codex::ViaPointArrays Window(double t0, double t1) {
    const auto lo = std::lower_bound(times_.begin(), times_.end(), t0 - 1e-9) - times_.begin();
    const auto hi = std::upper_bound(times_.begin(), times_.end(), t1 + 1e-9) - times_.begin();
    const long first = std::max<long>(0, lo - kViaMargin);
    const long last = std::min<long>(static_cast<long>(times_.size()), hi + kViaMargin);
    codex::ViaPointArrays via;
    via.times.assign(times_.begin() + first, times_.begin() + last);
    via.positions.resize(last - first, channels_);
    for (long i = first; i < last; ++i)
      for (int c = 0; c < channels_; ++c) via.positions(i - first, c) = values_[i * channels_ + c];
    if (!keep_all_ && first > 0) {
      times_.erase(times_.begin(), times_.begin() + first);
      values_.erase(values_.begin(), values_.begin() + first * channels_);
    }
    return via;
  }

  const std::vector<double>& times() const { return times_; }
  const std::vector<double>& values() const { return values_; }  // row-major, channels() per time
  int channels() const { return channels_; }

 private:
  bool keep_all_;
  std::vector<double> times_, values_;
  int channels_ = 0;
};

// The .vpt stream of the concatenated via points. Its header names the codex's channels (the
// codex's face model or marker set, not a retargeted face), so `viaface animate --viapoints`
// renders it with the face it belongs to. Ticks: 4 × the frame rate (a via point moves by at
// most 2 ms at 60 fps; at 1 × the frame rate, rounding the times cost 0.31 mm RMS against the
// movie's markers on the test sentence, at 4 × 0.12 mm, for 2 more bits per array), doubled until
// no two via points share a tick, up to 64 ×; beyond that the later of two on one tick is dropped.
std::string EncodeSayViaPoints(const ViaSequence& log, const codex::Codex& codex, double fps, double duration_s) {
  const codex::CodexChannels& ch = codex.channels();
  codex::ViaPointStreamHeader header;
  header.basis = ch.basis;
  header.model_name = ch.model_name;
  header.model_fingerprint = ch.model_fingerprint;
  header.channel_names = ch.channel_names;
  header.start_time_s = 0.0;
  header.duration_s = duration_s;
  codex::ExtractionOptions extraction;
  extraction.error_bound = ch.error_bound_mm > 0 ? ch.error_bound_mm : 0.5;
  extraction.error.output_map = ch.output_map;
  header.quantiser_steps = codex::DefaultQuantiserSteps(extraction, codex.channel_count());

  std::vector<double> times;
  std::vector<int> rows;
  for (int octave = 2; octave <= 6; ++octave) {
    header.tick_rate_hz = fps * (1 << octave);
    times.clear();
    rows.clear();
    std::int64_t last_tick = -1;
    bool collided = false;
    for (std::size_t i = 0; i < log.times().size(); ++i) {
      const double t = std::clamp(log.times()[i], 0.0, duration_s);
      const auto tick = static_cast<std::int64_t>(std::llround(t * header.tick_rate_hz));
      if (tick <= last_tick) {
        collided = true;
        continue;
      }
      last_tick = tick;
      times.push_back(t);
      rows.push_back(static_cast<int>(i));
    }
    if (!collided) break;
  }
  codex::ViaPointArrays via;
  via.times = times;
  via.positions.resize(static_cast<Eigen::Index>(rows.size()), log.channels());
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (int c = 0; c < log.channels(); ++c) via.positions(r, c) = log.values()[rows[r] * log.channels() + c];
  const codex::ViaPointStream stream = codex::Quantise(via, header);
  const std::vector<std::uint8_t> bytes = codex::EncodeViaPointStream(stream);
  return std::string(bytes.begin(), bytes.end());
}

// Codex channel rows (F × C) → codex face markers (F × 3M).
Eigen::MatrixXd CodexMarkersOfChannels(const codex::CodexChannels& ch, const Eigen::MatrixXd& channels) {
  if (ch.output_map.size() == 0) return channels;
  Eigen::MatrixXd markers = channels * ch.output_map.transpose();
  if (ch.output_offset.size() > 0) markers.rowwise() += ch.output_offset.transpose();
  return markers;
}

Eigen::MatrixXd ApplyRetarget(const MarkerRetarget& retarget, const Eigen::MatrixXd& codex_markers) {
  const int frames = static_cast<int>(codex_markers.rows());
  Eigen::MatrixXd out(frames, 3 * static_cast<Eigen::Index>(retarget.source.size()));
  for (std::size_t j = 0; j < retarget.source.size(); ++j) {
    const auto col = static_cast<Eigen::Index>(3 * j);
    if (retarget.source[j] < 0) {
      out.middleCols(col, 3).setConstant(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    out.middleCols(col, 3) = codex_markers.middleCols(3 * retarget.source[j], 3);
    out.middleCols(col, 3).rowwise() += retarget.offset.segment<3>(col).transpose();
  }
  return out;
}

// The lip gap LIP_UPPER − LIP_LOWER (mm) as an affine map of the channels: gap = d0 + J c.
struct LipGap {
  bool valid = false;
  Eigen::Vector3d d0 = Eigen::Vector3d::Zero();
  Eigen::MatrixXd J;  // 3 × C
};
LipGap LipGapOf(const codex::CodexChannels& ch, int channels) {
  LipGap g;
  const auto& names = ch.marker_names;
  const auto u = std::find(names.begin(), names.end(), "LIP_UPPER") - names.begin();
  const auto l = std::find(names.begin(), names.end(), "LIP_LOWER") - names.begin();
  if (u == static_cast<long>(names.size()) || l == static_cast<long>(names.size())) return g;
  if (ch.output_map.size() == 0) {
    if (channels < 3 * static_cast<int>(names.size())) return g;
    g.J = Eigen::MatrixXd::Zero(3, channels);
    g.J.middleCols(3 * u, 3) += Eigen::Matrix3d::Identity();
    g.J.middleCols(3 * l, 3) -= Eigen::Matrix3d::Identity();
  } else {
    g.J = ch.output_map.middleRows(3 * u, 3) - ch.output_map.middleRows(3 * l, 3);
    if (ch.output_offset.size() > 0) g.d0 = ch.output_offset.segment<3>(3 * u) - ch.output_offset.segment<3>(3 * l);
  }
  g.valid = true;
  return g;
}

}  // namespace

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

HeadMotionLoop::HeadMotionLoop(const codex::CodexHeadMotion& motion, const HeadMode& mode, double fps) {
  if (mode.kind == HeadMode::Kind::kFixed || motion.pose.rows() == 0 || motion.pose.cols() != 6 ||
      !(motion.rate_hz > 0))
    return;
  const double k = mode.kind == HeadMode::Kind::kScaled ? mode.scale : 1.0;
  const auto in = static_cast<int>(motion.pose.rows());
  const int out = std::max(1, static_cast<int>(std::lround(in / motion.rate_hz * fps)));
  poses_.reserve(out);
  for (int f = 0; f < out; ++f) {
    // Linear in the rotation vector: the head turns a few degrees about its mean pose, where
    // that and slerp differ by far less than a pixel.
    const double u = std::clamp(f * motion.rate_hz / fps, 0.0, in - 1.0);
    const int i = std::min(static_cast<int>(u), in - 1);
    const int j = std::min(i + 1, in - 1);
    const double s = u - i;
    const Eigen::Matrix<double, 6, 1> p =
        (1.0 - s) * motion.pose.row(i).transpose() + s * motion.pose.row(j).transpose();
    const auto pose = corpus::RigidTransform::FromRotationVector(p.head<3>(), p.tail<3>());
    poses_.push_back(ToMatrix(corpus::ScaleHeadPose(pose, k)));
  }
}

int HeadMotionLoop::period_frames() const {
  return poses_.size() > 1 ? 2 * (static_cast<int>(poses_.size()) - 1) : 0;
}

Eigen::Matrix4f HeadMotionLoop::Pose(long frame) const {
  if (poses_.empty()) return Eigen::Matrix4f::Identity();
  const long period = period_frames();
  if (period == 0) return poses_.front();
  const long k = frame % period;
  return poses_[k < static_cast<long>(poses_.size()) ? k : period - k];
}

double CodexClosedLipAperture(const codex::Codex& codex) {
  const LipGap gap = LipGapOf(codex.channels(), codex.channel_count());
  if (!gap.valid) return std::numeric_limits<double>::quiet_NaN();
  const std::string& language = codex.contents().provenance.language;
  std::vector<double> minima;
  for (const auto& u : codex.utterances()) {
    std::size_t v = 0;
    for (const auto& p : u.phones) {
      if (codex::VisemeClass(codex.phones()[p.phone], language) != "bilabial") continue;
      while (v < u.via.times.size() && u.via.times[v] < p.start_s) ++v;
      double lowest = std::numeric_limits<double>::infinity();
      for (std::size_t i = v; i < u.via.times.size() && u.via.times[i] < p.end_s; ++i)
        lowest = std::min(lowest, (gap.d0 + gap.J * u.via.positions.row(static_cast<Eigen::Index>(i)).transpose()).norm());
      if (std::isfinite(lowest)) minima.push_back(lowest);
    }
  }
  if (minima.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto k = static_cast<std::ptrdiff_t>(0.1 * static_cast<double>(minima.size() - 1));
  std::nth_element(minima.begin(), minima.begin() + k, minima.end());
  return minima[k];
}

ClosureSummary EnforceBilabialClosure(const codex::Codex& codex, const std::vector<codex::TargetPhone>& phones,
                                      codex::ViaPointArrays& via, double frame_rate_hz, double frame_start_s,
                                      double closed_aperture_mm) {
  ClosureSummary summary;
  const std::string& language = codex.contents().provenance.language;
  for (const auto& p : phones) summary.bilabials += codex::VisemeClass(p.phone, language) == "bilabial";
  const LipGap gap = LipGapOf(codex.channels(), codex.channel_count());
  const double closed = closed_aperture_mm >= 0 ? closed_aperture_mm : CodexClosedLipAperture(codex);
  summary.closed_aperture_mm = closed;
  if (summary.bilabials == 0 || !gap.valid || !std::isfinite(closed) || via.via_point_count() < 2) return summary;

  // The smallest channel change, measured in the face markers it moves, with J Δc = r.
  const codex::CodexChannels& ch = codex.channels();
  const int channels = via.channel_count();
  Eigen::MatrixXd metric = ch.output_map.size() == 0 ? Eigen::MatrixXd::Identity(channels, channels)
                                                     : Eigen::MatrixXd(ch.output_map.transpose() * ch.output_map);
  metric.diagonal().array() += 1e-9 * metric.trace() / channels;
  const Eigen::LDLT<Eigen::MatrixXd> metric_solver(metric);
  const Eigen::MatrixXd m_inv_jt = metric_solver.solve(gap.J.transpose());  // C × 3
  const Eigen::Matrix3d jmj = gap.J * m_inv_jt;
  const Eigen::LDLT<Eigen::Matrix3d> jmj_solver(jmj);

  // The closure is put on the frames: two frames inside the phone, 1/60 s (or one frame) apart
  // around its instant of smallest aperture (one frame when the phone holds a single one; the
  // instant itself when it holds none), get closed via points, so the movie shows the lips
  // together and a .vpt at the frame rate's ticks holds those times exactly. Via points within
  // 1/60 s of them are replaced (points that close together would make the spline swing). One
  // phone at a time, each judged on the spline as the closures before it left it.
  std::vector<double> times = via.times;
  std::vector<Eigen::VectorXd> rows;
  for (int i = 0; i < via.via_point_count(); ++i) rows.push_back(via.positions.row(i).transpose());
  auto current_via = [&] {
    codex::ViaPointArrays out;
    out.times = times;
    out.positions.resize(static_cast<Eigen::Index>(rows.size()), channels);
    for (std::size_t r = 0; r < rows.size(); ++r) out.positions.row(static_cast<Eigen::Index>(r)) = rows[r].transpose();
    return out;
  };
  std::optional<codex::MinJerkSpline> spline;
  constexpr double kStep = 1.0 / 240.0;  // aperture search step (s)
  constexpr double kHoldS = 1.0 / 60.0;  // closure held at least this long; nothing else this near
  for (const auto& p : phones) {
    if (codex::VisemeClass(p.phone, language) != "bilabial" || !(p.end_s > p.start_s)) continue;
    if (!spline) spline.emplace(current_via());
    double best = std::numeric_limits<double>::infinity(), best_t = p.start_s;
    const int steps = std::max(2, static_cast<int>(std::ceil((p.end_s - p.start_s) / kStep)));
    for (int i = 0; i <= steps; ++i) {
      const double t = p.start_s + (p.end_s - p.start_s) * i / steps;
      const double a = (gap.d0 + gap.J * spline->Evaluate(t)).norm();
      if (a < best) best = a, best_t = t;
    }
    if (best <= closed + 0.05) continue;
    // Frames first..last lie inside the phone; the pair is `span` frames apart (1/60 s or one
    // frame, whichever is longer), centred on the smallest aperture.
    const auto first = static_cast<long>(std::ceil((p.start_s - frame_start_s) * frame_rate_hz - 1e-9));
    const auto last = static_cast<long>(std::ceil((p.end_s - frame_start_s) * frame_rate_hz - 1e-9)) - 1;
    const long span = std::max(1L, std::lround(frame_rate_hz * kHoldS));
    std::vector<double> closure;
    if (last < first) {
      closure = {best_t};
    } else if (last == first) {
      closure = {frame_start_s + first / frame_rate_hz};
    } else {
      const long width = std::min(span, last - first);
      const long f = std::clamp(std::lround((best_t - frame_start_s) * frame_rate_hz - 0.5 * width), first, last - width);
      closure = {frame_start_s + f / frame_rate_hz, frame_start_s + (f + width) / frame_rate_hz};
    }
    std::vector<Eigen::VectorXd> values;
    for (const double t : closure) {
      Eigen::VectorXd value = spline->Evaluate(t);
      const Eigen::Vector3d gap_now = gap.d0 + gap.J * value;
      const double aperture = gap_now.norm();
      if (aperture > closed) value += m_inv_jt * jmj_solver.solve(gap_now * (closed / aperture) - gap_now);
      values.push_back(std::move(value));
    }
    // Replace the interior via points near the closure (never the first or the last).
    const double guard = std::max(0.5 / frame_rate_hz, kHoldS);
    std::vector<double> new_times;
    std::vector<Eigen::VectorXd> new_rows;
    bool placed = false;
    for (std::size_t i = 0; i < times.size(); ++i) {
      const bool interior = i > 0 && i + 1 < times.size();
      if (interior && times[i] > closure.front() - guard && times[i] < closure.back() + guard) continue;
      if (!placed && times[i] > closure.front()) {
        for (std::size_t c = 0; c < closure.size(); ++c) {
          new_times.push_back(closure[c]);
          new_rows.push_back(values[c]);
        }
        placed = true;
      }
      new_times.push_back(times[i]);
      new_rows.push_back(std::move(rows[i]));
    }
    if (!placed) continue;  // at or past the last via point: nothing to hold
    times = std::move(new_times);
    rows = std::move(new_rows);
    spline.reset();
    ++summary.enforced;
  }
  if (summary.enforced > 0) via = current_via();
  return summary;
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
  const Eigen::MatrixXd codex_markers = CodexMarkersOfChannels(ch, result.channels);
  corpus::MarkerTrack& track = result.markers;
  track.rate_hz = fps;
  track.start_time_s = start;
  if (retarget_to == nullptr) {
    for (const auto& name : ch.marker_names) track.markers.push_back({name, corpus::MarkerRole::kFace});
    track.positions = codex_markers;
  } else {
    const MarkerRetarget retarget = RetargetToModel(codex, *retarget_to);
    for (const auto& name : retarget.names) track.markers.push_back({name, corpus::MarkerRole::kFace});
    track.positions = ApplyRetarget(retarget, codex_markers);
  }
  return result;
}

SaySummary SayToMovie(const face::FaceModel& model, const codex::Codex& codex, const std::string& codex_name,
                      const std::string& text, const std::filesystem::path& output, const SayOptions& options) {
  if (options.audio == SayAudio::kFace && options.acoustic_model == nullptr)
    throw UsageError("--audio face needs a face-to-acoustics model");
  if (options.audio == SayAudio::kFace && !(options.face_audio_rate_hz >= 8000))
    throw UsageError("the face audio rate must be at least 8000 Hz");
  if (!options.also.wav.empty() && options.audio == SayAudio::kNone)
    throw UsageError("--also wav needs speech to write: use --audio tts or face");
  if (!(options.fps > 0)) throw UsageError("--fps must be positive");
  SaySummary summary;

  // 1. The whole text through the front end, phones only: bad input fails before any frame,
  //    and the frame total for the progress bar is known.
  std::vector<std::string> chunks;
  std::vector<long> chunk_frames;  // estimated
  {
    frontend::FrontEndOptions quick = options.front_end;
    quick.waveform = false;
    const std::vector<std::string> pieces = frontend::SplitIntoChunks(text, options.chunk_words);
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      if (!HasSpeakableCharacter(pieces[k])) {
        ++summary.skipped_chunks;
        summary.notes.push_back("skipped chunk " + std::to_string(k + 1) + " (punctuation only): " + Quoted(pieces[k]));
        continue;
      }
      const frontend::SpokenChunk spoken = frontend::SpeakChunk(pieces[k], options.language, quick);
      chunks.push_back(pieces[k]);
      chunk_frames.push_back(spoken.phones.empty() ? 0 : std::lround(spoken.phones.back().end_s * options.fps));
    }
  }
  if (chunks.empty())
    throw InputError("text", "", "nothing to say: the text has no words (" + Quoted(text) + ")");

  // 2. Everything about the codex that can be refused, before any output exists.
  const PhoneMapping mapping = CheckPhoneMapping(codex, codex_name, options.language, options.phone_mapping_file);
  summary.fallbacks = mapping.fallbacks;
  const MarkerRetarget retarget = RetargetToModel(codex, model, codex_name);
  if (!retarget.identity)
    summary.notes.push_back("markers retargeted onto face '" + model.name() + "' (rest: " + retarget.rest + ")");
  const HeadMotionLoop head(codex.contents().head_motion, options.head, options.fps);
  const double closed_aperture = options.close_bilabials ? CodexClosedLipAperture(codex) : 0.0;
  if (options.head.kind != HeadMode::Kind::kFixed && !head.moving())
    summary.notes.push_back("head fixed: the codex has no natural head motion");

  // --audio face speaks from the codex's own markers (the frame of the face it was built for,
  // as the acoustic model of that face was trained), before any retargeting: the sound follows
  // the motion, whichever face shows it. The model must read those markers: a one-frame track
  // of the codex's neutral markers through the model's own input path says what its inputs are.
  const bool face_audio = options.audio == SayAudio::kFace;
  FaceAcousticCorpusOptions face_audio_options;
  ExcitationOptions excitation_options;
  const std::string language_code(ToString(options.language));
  auto codex_marker_track = [&](const Eigen::MatrixXd& markers) {
    corpus::MarkerTrack track;
    track.rate_hz = options.fps;
    for (const auto& name : codex.channels().marker_names) track.markers.push_back({name, corpus::MarkerRole::kFace});
    track.positions = markers;
    return track;
  };
  if (face_audio) {
    face_audio_options = CorpusOptionsOfModel(*options.acoustic_model, retarget.identity ? &model : nullptr);
    const Eigen::VectorXd& neutral = codex.channels().neutral_markers;
    if (neutral.size() != static_cast<Eigen::Index>(3 * codex.channels().marker_names.size()))
      throw InputError(codex_name, "channels", "the codex has no neutral markers for --audio face");
    FaceInputs probe;
    try {
      probe = FaceInputsFromTrack(codex_marker_track(neutral.transpose()), "codex", face_audio_options.inputs,
                                  face_audio_options.frame_rate_hz);
    } catch (const InputError& e) {  // e.g. a model of another marker set, whose markers the codex lacks
      throw InputError(options.acoustic_model_name, "inputs",
                       "the model cannot read the markers of the codex " + codex_name + ": " + e.cause());
    }
    CheckModelInputs(*options.acoustic_model, probe.names, options.acoustic_model_name, probe.face_fingerprint);
    excitation_options.contour = ContourOptionsOfModel(*options.acoustic_model);
  }

  // 3. The first chunk's speech gives the audio rate the writer needs.
  frontend::FrontEndOptions speak = options.front_end;
  speak.waveform = options.audio == SayAudio::kTts;
  std::optional<frontend::SpokenChunk> next = frontend::SpeakChunk(chunks[0], options.language, speak);
  int audio_rate = face_audio ? options.face_audio_rate_hz : 0;
  if (speak.waveform) {
    if (!next->audio || next->audio->rate_hz <= 0)
      throw InputError("text", "chunk 1", "the speech synthesiser gave no audio for " + Quoted(chunks[0]));
    audio_rate = next->audio->rate_hz;
  }
  summary.audio_rate_hz = audio_rate;

  render::MovieOptions movie;
  movie.width = options.render.width;
  movie.height = options.render.height;
  std::tie(movie.fps_num, movie.fps_den) = FrameRateAsRational(options.fps);
  movie.x264_preset = options.x264_preset;
  movie.crf = options.crf;
  movie.audio_rate_hz = audio_rate;
  render::MovieWriter writer(output, movie);
  std::unique_ptr<corpus::AudioWriter> wav;
  std::unique_ptr<corpus::MarkerCsvWriter> csv;
  if (!options.also.wav.empty()) wav = std::make_unique<corpus::AudioWriter>(options.also.wav, audio_rate);
  if (!options.also.csv.empty()) {
    std::vector<corpus::MarkerInfo> markers;
    for (const auto& name : retarget.names) markers.push_back({name, corpus::MarkerRole::kFace});
    csv = std::make_unique<corpus::MarkerCsvWriter>(
        options.also.csv, markers, options.fps,
        std::vector<std::string>{"made by viaface say: face markers in the face model's frame, head fixed"});
  }

  FaceFrameRenderer renderer(model, options.render);
  corpus::LabelTier phone_tier{"phones", {}}, word_tier{"words", {}};
  ViaSequence via_sequence(!options.also.vpt.empty());
  const int total_chunks = static_cast<int>(chunks.size());
  std::vector<long> frames_after(total_chunks + 1, 0);  // estimated frames of the chunks after chunk k
  for (int k = total_chunks - 1; k > 0; --k) frames_after[k - 1] = frames_after[k] + chunk_frames[k];
  SayProgress progress{0, total_chunks, 0, frames_after[0] + chunk_frames[0]};

  // A chunk spoken and selected, on the movie's clock: it starts on a frame boundary (the frame
  // count so far / fps) and lasts round(duration · fps) frames.
  struct Planned {
    int index = 0;
    frontend::SpokenChunk spoken;
    std::vector<codex::TargetPhone> targets;
    codex::Selection selection;
    long first_frame = 0;
    int frames = 0;
  };
  auto plan = [&](int k, frontend::SpokenChunk spoken, long first_frame) {
    Planned p;
    p.index = k;
    p.first_frame = first_frame;
    const double offset = first_frame / options.fps;
    p.targets.reserve(spoken.phones.size());
    for (const auto& ph : spoken.phones) p.targets.push_back({mapping.Map(ph.phone), ph.start_s + offset, ph.end_s + offset});
    try {
      p.selection = codex::SelectUnits(codex, p.targets, options.selection);
    } catch (const InputError& e) {
      throw InputError(e.file(), e.place(), e.cause() + " (in chunk " + std::to_string(k + 1) + ": " + Quoted(chunks[k]) + ")");
    }
    if (options.close_bilabials) {
      const ClosureSummary closures =
          EnforceBilabialClosure(codex, p.targets, p.selection.via, options.fps, offset, closed_aperture);
      summary.bilabials += closures.bilabials;
      summary.closures_enforced += closures.enforced;
    }
    p.frames = std::max(1, static_cast<int>(std::lround((p.targets.back().end_s - p.targets.front().start_s) * options.fps)));
    p.spoken = std::move(spoken);
    via_sequence.Append(p.selection.via, options.selection.join_guard_s);
    return p;
  };
  // Chunks without phones (the front end's choice) are passed over.
  auto speak_from = [&](int k) -> std::optional<std::pair<int, frontend::SpokenChunk>> {
    for (; k < total_chunks; ++k) {
      frontend::SpokenChunk spoken = k == 0 ? std::move(*next) : frontend::SpeakChunk(chunks[k], options.language, speak);
      if (!spoken.phones.empty()) return std::make_pair(k, std::move(spoken));
    }
    return std::nullopt;
  };

  long frames_done = 0;          // the movie's clock: frames_done / fps
  std::size_t samples_done = 0;  // audio written: always round(frames_done · rate / fps) samples
  std::optional<Planned> current;
  if (auto first = speak_from(0)) current = plan(first->first, std::move(first->second), 0);
  // Speech of the chunk after `following`, made on a second thread while `current` renders: the
  // speech synthesiser is the slowest part after rendering, and only that thread uses it then.
  using SpokenAhead = std::optional<std::pair<int, frontend::SpokenChunk>>;
  std::future<SpokenAhead> ahead;
  if (current) ahead = std::async(std::launch::async, speak_from, current->index + 1);
  while (current) {
    // One chunk ahead, so this chunk's spline sees the next chunk's first via points.
    std::optional<Planned> following;
    if (auto spoken = ahead.get())
      following = plan(spoken->first, std::move(spoken->second), current->first_frame + current->frames);
    if (following) ahead = std::async(std::launch::async, speak_from, following->index + 1);
    Planned& c = *current;
    const int frames = c.frames;
    const double t0 = c.first_frame / options.fps;
    const codex::MinJerkSpline spline(via_sequence.Window(t0, (c.first_frame + frames - 1) / options.fps));
    const Eigen::MatrixXd codex_markers = CodexMarkersOfChannels(codex.channels(), spline.Sample(options.fps, t0, frames));
    const Eigen::MatrixXd markers = ApplyRetarget(retarget, codex_markers);
    progress.chunk = c.index + 1;
    progress.frames_total = frames_done + frames + frames_after[c.index];

    // Labels on the movie's clock (kept only for the TextGrid); the chunk's last pause is
    // stretched or cut to the frame boundary where the next chunk starts, so the phone tier
    // tiles the movie.
    const double chunk_end = (frames_done + frames) / options.fps;
    for (std::size_t i = 0; i < c.spoken.phones.size() && !options.also.textgrid.empty(); ++i) {
      const auto& p = c.spoken.phones[i];
      const double end = i + 1 == c.spoken.phones.size() ? chunk_end : std::min(p.end_s + t0, chunk_end);
      phone_tier.labels.push_back({std::min(p.start_s + t0, end), end, p.phone});
    }
    for (std::size_t i = 0; i < c.spoken.words.size() && !options.also.textgrid.empty(); ++i) {
      const auto& w = c.spoken.words[i];
      word_tier.labels.push_back({std::min(w.start_s + t0, chunk_end), std::min(w.end_s + t0, chunk_end), w.phone});
    }
    for (const auto& unit : c.selection.units) ++summary.backoff_counts[static_cast<int>(unit.level)];
    if (options.explain) summary.explanation += codex::ExplainSelection(codex, c.targets, c.selection);
    summary.phones += static_cast<int>(c.targets.size());

    // The chunk's audio, padded with silence or trimmed so the running total stays in sync.
    std::vector<float> audio;
    if (face_audio) {
      const std::string name = "chunk " + std::to_string(c.index + 1);
      const FaceInputs inputs =
          FaceInputsFromTrack(codex_marker_track(codex_markers), name, face_audio_options.inputs,
                              face_audio_options.frame_rate_hz);
      const acoustics::ExcitationTrack excitation =
          ExcitationFromPhones(c.spoken.phones, language_code, c.spoken.words, static_cast<int>(inputs.inputs.rows()),
                               inputs.frame_rate_hz, excitation_options);
      audio = SpeechFromFaceMarkers(*options.acoustic_model, inputs.inputs, inputs.frame_rate_hz, excitation, audio_rate)
                  .samples;
      const auto until = static_cast<std::size_t>(std::llround((frames_done + frames) * audio_rate / options.fps));
      audio.resize(until - samples_done, 0.0f);
    } else if (audio_rate > 0) {
      if (!c.spoken.audio || c.spoken.audio->rate_hz != audio_rate)
        throw InputError("text", "chunk " + std::to_string(c.index + 1),
                         "the speech synthesiser changed its sample rate or gave no audio");
      audio = std::move(c.spoken.audio->samples);
      const auto until = static_cast<std::size_t>(std::llround((frames_done + frames) * audio_rate / options.fps));
      audio.resize(until - samples_done, 0.0f);
    }
    std::size_t audio_pushed = 0;
    for (int f = 0; f < frames; ++f) {
      const Eigen::VectorXd row = markers.row(f).transpose();
      writer.AddFrame(renderer.Render(row, head.Pose(frames_done + f)));
      if (csv) csv->Add((frames_done + f) / options.fps, row);
      if (audio_rate > 0) {  // this frame's span of audio, so the muxer never waits long
        const auto until = std::min(
            audio.size(),
            static_cast<std::size_t>(std::llround((frames_done + f + 1) * audio_rate / options.fps)) - samples_done);
        if (until > audio_pushed) {
          writer.AddAudio(audio.data() + audio_pushed, until - audio_pushed);
          if (wav) wav->Add(audio.data() + audio_pushed, until - audio_pushed);
        }
        audio_pushed = std::max(audio_pushed, until);
      }
      if (options.progress) {
        progress.frames_done = frames_done + f + 1;
        options.progress(progress);
      }
    }
    if (audio_pushed < audio.size()) {
      writer.AddAudio(audio.data() + audio_pushed, audio.size() - audio_pushed);
      if (wav) wav->Add(audio.data() + audio_pushed, audio.size() - audio_pushed);
    }
    frames_done += frames;
    samples_done += audio.size();
    ++summary.chunks;
    current = std::move(following);
  }
  if (frames_done == 0) throw InputError("text", "", "nothing to say: the text gave no phones");
  summary.frames = static_cast<int>(frames_done);
  summary.duration_s = frames_done / options.fps;
  summary.audio_duration_s = audio_rate > 0 ? static_cast<double>(samples_done) / audio_rate : 0.0;

  // 4. Side files made in full as temporaries, then the movie, then every rename.
  std::optional<base::PendingFile> textgrid, vpt;
  if (!options.also.textgrid.empty()) {
    corpus::Labels labels;
    labels.start_s = 0;
    labels.end_s = summary.duration_s;
    labels.tiers = {std::move(phone_tier), std::move(word_tier)};
    textgrid.emplace(options.also.textgrid, corpus::FormatTextGrid(labels));
  }
  if (!options.also.vpt.empty())
    vpt.emplace(options.also.vpt, EncodeSayViaPoints(via_sequence, codex, options.fps, summary.duration_s));
  if (wav) wav->Close();
  if (csv) csv->Close();
  writer.Finish();
  if (wav) wav->Commit();
  if (csv) csv->Commit();
  if (textgrid) textgrid->Commit();
  if (vpt) vpt->Commit();
  return summary;
}

}  // namespace viaface::synth
