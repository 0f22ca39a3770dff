// `say`'s bilabial closures (say.h EnforceBilabialClosure): the lips made to meet in every /p b m/
// by closed via points on the output frames.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>
#include <Eigen/Dense>

#include "viaface/codex/min_jerk_spline.h"
#include "viaface/codex/phone_classes.h"
#include "viaface/synth/say.h"

namespace viaface::synth {
namespace {

constexpr double kHoldS = 1.0 / 60.0;  // closure held at least this long; nothing else this near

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

/// The smallest channel change, measured in the face markers it moves (min ‖W Δc‖², M = WᵀW,
/// ridge 1e-9 of its mean diagonal), that gives the lip gap the change r: Δc = M⁻¹Jᵀ(J M⁻¹Jᵀ)⁻¹ r.
class LipCloser {
 public:
  LipCloser(const codex::CodexChannels& ch, const LipGap& gap, int channels) : gap_(gap) {
    Eigen::MatrixXd metric = ch.output_map.size() == 0 ? Eigen::MatrixXd::Identity(channels, channels)
                                                       : Eigen::MatrixXd(ch.output_map.transpose() * ch.output_map);
    metric.diagonal().array() += 1e-9 * metric.trace() / channels;
    const Eigen::LDLT<Eigen::MatrixXd> metric_solver(metric);
    m_inv_jt_ = metric_solver.solve(gap.J.transpose());  // C × 3
    const Eigen::Matrix3d jmj = gap.J * m_inv_jt_;
    jmj_solver_.compute(jmj);
  }

  /// `value` (C channels) with its lip gap shrunk along its own direction to closed_mm (as it is
  /// when already that small).
  Eigen::VectorXd Closed(Eigen::VectorXd value, double closed_mm) const {
    const Eigen::Vector3d gap_now = gap_.d0 + gap_.J * value;
    const double aperture = gap_now.norm();
    if (aperture > closed_mm) value += m_inv_jt_ * jmj_solver_.solve(gap_now * (closed_mm / aperture) - gap_now);
    return value;
  }

 private:
  const LipGap& gap_;
  Eigen::MatrixXd m_inv_jt_;
  Eigen::LDLT<Eigen::Matrix3d> jmj_solver_;
};

/// Via points as rows that closures can be put between.
class EditableVia {
 public:
  explicit EditableVia(const codex::ViaPointArrays& via) : channels_(via.channel_count()), times_(via.times) {
    for (int i = 0; i < via.via_point_count(); ++i) rows_.push_back(via.positions.row(i).transpose());
  }

  codex::ViaPointArrays Arrays() const {
    codex::ViaPointArrays out;
    out.times = times_;
    out.positions.resize(static_cast<Eigen::Index>(rows_.size()), channels_);
    for (std::size_t r = 0; r < rows_.size(); ++r) out.positions.row(static_cast<Eigen::Index>(r)) = rows_[r].transpose();
    return out;
  }

  /// Puts the closure's points (times and values) in, in time order, and takes out the interior
  /// via points (never the first or the last) within guard_s of them. False, and nothing changed,
  /// when the closure lies at or past the last via point kept (nothing to hold).
  bool InsertClosure(const std::vector<double>& closure, std::vector<Eigen::VectorXd> values, double guard_s) {
    const auto dropped = [&](std::size_t i) {
      const bool interior = i > 0 && i + 1 < times_.size();
      return interior && times_[i] > closure.front() - guard_s && times_[i] < closure.back() + guard_s;
    };
    bool placeable = false;
    for (std::size_t i = 0; i < times_.size(); ++i) placeable = placeable || (!dropped(i) && times_[i] > closure.front());
    if (!placeable) return false;
    std::vector<double> new_times;
    std::vector<Eigen::VectorXd> new_rows;
    bool placed = false;
    for (std::size_t i = 0; i < times_.size(); ++i) {
      if (dropped(i)) continue;
      if (!placed && times_[i] > closure.front()) {
        new_times.insert(new_times.end(), closure.begin(), closure.end());
        for (Eigen::VectorXd& value : values) new_rows.push_back(std::move(value));
        placed = true;
      }
      new_times.push_back(times_[i]);
      new_rows.push_back(std::move(rows_[i]));
    }
    times_ = std::move(new_times);
    rows_ = std::move(new_rows);
    return true;
  }

 private:
  int channels_;
  std::vector<double> times_;
  std::vector<Eigen::VectorXd> rows_;
};

/// The phone's instant of smallest lip aperture on the spline (searched in steps of 1/240 s)
/// and that aperture (mm).
std::pair<double, double> NarrowestLipGap(const codex::MinJerkSpline& spline, const LipGap& gap,
                                          const codex::TargetPhone& p) {
  constexpr double kStep = 1.0 / 240.0;
  double best = std::numeric_limits<double>::infinity(), best_t = p.start_s;
  const int steps = std::max(2, static_cast<int>(std::ceil((p.end_s - p.start_s) / kStep)));
  for (int i = 0; i <= steps; ++i) {
    const double t = p.start_s + (p.end_s - p.start_s) * i / steps;
    const double a = (gap.d0 + gap.J * spline.Evaluate(t)).norm();
    if (a < best) best = a, best_t = t;
  }
  return {best_t, best};
}

/// When the phone's lips close: two frames inside the phone (frame f at frame_start_s +
/// f / frame_rate_hz), 1/60 s or one frame apart (whichever is longer), centred on its instant
/// of smallest aperture best_t; one frame when the phone holds a single one; best_t itself when
/// it holds none.
std::vector<double> ClosureTimes(const codex::TargetPhone& p, double best_t, double frame_rate_hz,
                                 double frame_start_s) {
  const auto first = static_cast<long>(std::ceil((p.start_s - frame_start_s) * frame_rate_hz - 1e-9));
  const auto last = static_cast<long>(std::ceil((p.end_s - frame_start_s) * frame_rate_hz - 1e-9)) - 1;
  const long span = std::max(1L, std::lround(frame_rate_hz * kHoldS));
  if (last < first) return {best_t};
  if (last == first) return {frame_start_s + first / frame_rate_hz};
  const long width = std::min(span, last - first);
  const long f = std::clamp(std::lround((best_t - frame_start_s) * frame_rate_hz - 0.5 * width), first, last - width);
  return {frame_start_s + f / frame_rate_hz, frame_start_s + (f + width) / frame_rate_hz};
}

}  // namespace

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

  // The closure is put on the frames, so the movie shows the lips together and a .vpt at the
  // frame rate's ticks holds those times exactly; via points within 1/60 s of them are replaced
  // (points that close together would make the spline swing). One phone at a time, each judged
  // on the spline as the closures before it left it.
  const LipCloser closer(codex.channels(), gap, via.channel_count());
  EditableVia points(via);
  std::optional<codex::MinJerkSpline> spline;
  for (const auto& p : phones) {
    if (codex::VisemeClass(p.phone, language) != "bilabial" || !(p.end_s > p.start_s)) continue;
    if (!spline) spline.emplace(points.Arrays());
    const auto [best_t, best] = NarrowestLipGap(*spline, gap, p);
    if (best <= closed + 0.05) continue;
    const std::vector<double> closure = ClosureTimes(p, best_t, frame_rate_hz, frame_start_s);
    std::vector<Eigen::VectorXd> values;
    for (const double t : closure) values.push_back(closer.Closed(spline->Evaluate(t), closed));
    if (!points.InsertClosure(closure, std::move(values), std::max(0.5 / frame_rate_hz, kHoldS))) continue;
    spline.reset();
    ++summary.enforced;
  }
  if (summary.enforced > 0) via = points.Arrays();
  return summary;
}

}  // namespace viaface::synth
