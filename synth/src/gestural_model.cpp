#include "viaface/synth/gestural_model.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

#include "gesture_targets_table.h"
#include "viaface/base/error.h"

namespace viaface::synth {
namespace {

const char* const kCanonicalPostures[] = {"a", "i", "u", "e", "o", "open", "relaxed", "clenched"};

GestureTable ParseGestureTable(std::istream& in, const std::string& file) {
  GestureTable table;
  table.fallback.posture_weights = {{"relaxed", 1.0}};
  table.fallback.dominance = 0.5;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const std::string place = "line " + std::to_string(line_number);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    std::string phone, bilabial;
    ArticulatoryTarget target;
    if (!(fields >> phone >> target.dominance >> bilabial))
      throw InputError(file, place, "expected 'phone dominance bilabial posture=weight …'");
    if (!(target.dominance > 0.0)) throw InputError(file, place, "dominance must be > 0");
    if (bilabial != "0" && bilabial != "1") throw InputError(file, place, "bilabial must be 0 or 1");
    target.bilabial = bilabial == "1";
    double sum = 0.0;
    std::string item;
    while (fields >> item) {
      const size_t eq = item.find('=');
      if (eq == std::string::npos) throw InputError(file, place, "'" + item + "' is not posture=weight");
      const std::string posture = item.substr(0, eq);
      if (std::find(std::begin(kCanonicalPostures), std::end(kCanonicalPostures), posture) == std::end(kCanonicalPostures))
        throw InputError(file, place, "unknown posture '" + posture + "'");
      double weight = 0.0;
      try {
        size_t used = 0;
        weight = std::stod(item.substr(eq + 1), &used);
        if (used != item.size() - eq - 1) throw std::invalid_argument("trailing");
      } catch (const std::exception&) {
        throw InputError(file, place, "bad weight in '" + item + "'");
      }
      if (!std::isfinite(weight) || weight < 0.0) throw InputError(file, place, "bad weight in '" + item + "'");
      target.posture_weights[posture] += weight;
      sum += weight;
    }
    if (!(sum > 0.0)) throw InputError(file, place, "the weights of '" + phone + "' sum to zero");
    if (!table.targets.emplace(phone, std::move(target)).second)
      throw InputError(file, place, "phone '" + phone + "' listed twice");
  }
  return table;
}

// A target as K weights over the model's postures, summing to 1.
Eigen::VectorXd TargetWeights(const ArticulatoryTarget& target, const std::vector<std::string>& posture_names) {
  Eigen::VectorXd w = Eigen::VectorXd::Zero(static_cast<int>(posture_names.size()));
  for (const auto& [name, weight] : target.posture_weights) {
    const auto it = std::find(posture_names.begin(), posture_names.end(), name);
    if (it == posture_names.end())
      throw InputError("face model", "posture " + name, "the gesture table needs this posture and the model lacks it");
    w[static_cast<int>(it - posture_names.begin())] += weight;
  }
  return w / w.sum();
}

// Activation of a gesture: raised-cosine rise over [start − overlap, start], 1 over the phone,
// raised-cosine decay over [end, end + overlap] (Öhman-style overlapping gestures).
double Activation(double t, double start_s, double end_s, double overlap_s) {
  if (t >= start_s && t <= end_s) return 1.0;
  const double distance = t < start_s ? start_s - t : t - end_s;
  if (distance >= overlap_s) return 0.0;
  return 0.5 * (1.0 + std::cos(std::numbers::pi * distance / overlap_s));
}

}  // namespace

const ArticulatoryTarget& GestureTable::Find(const std::string& phone) const {
  const auto it = targets.find(phone);
  return it == targets.end() ? fallback : it->second;
}

GestureTable ReadGestureTable(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "", "cannot open the gesture table");
  return ParseGestureTable(in, path.string());
}

GestureTable DefaultGestureTable() {
  static const GestureTable table = [] {
    std::istringstream in(kGestureTargetsText);
    return ParseGestureTable(in, "built-in gesture table");
  }();
  return table;
}

Eigen::MatrixXd GesturePostureWeights(const std::vector<std::string>& posture_names, const GestureTable& table,
                                      const std::vector<frontend::PhoneSegment>& phones, const GesturalModelOptions& options,
                                      const GestureVariation& variation) {
  assert(!phones.empty() && options.rate_hz > 0 && options.time_constant_s > 0 && options.integration_step_s > 0);
  const int k = static_cast<int>(posture_names.size());
  const int n = static_cast<int>(phones.size());
  std::vector<Eigen::VectorXd> targets(n);
  std::vector<double> dominance(n);
  for (int i = 0; i < n; ++i) {
    const ArticulatoryTarget& target = table.Find(phones[i].phone);
    targets[i] = TargetWeights(target, posture_names);
    const auto offset = variation.target_offsets.find(phones[i].phone);
    if (offset != variation.target_offsets.end()) {
      assert(offset->second.size() == k);
      targets[i] += offset->second;
      targets[i] /= targets[i].sum();
    }
    dominance[i] = target.dominance;
  }
  const double end_s = phones.back().end_s + options.lead_silence_s;
  const int frames = std::max(1, static_cast<int>(std::ceil(end_s * options.rate_hz - 1e-9)));
  Eigen::MatrixXd weights(frames, k);

  // Blended target g(t) = Σ aᵢ dᵢ Tᵢ / Σ aᵢ dᵢ over the active gestures.
  int first_active = 0;
  const auto blended = [&](double t) {
    while (first_active < n && phones[first_active].end_s + options.overlap_s < t) ++first_active;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(k);
    double total = 0.0;
    for (int i = first_active; i < n && phones[i].start_s - options.overlap_s <= t; ++i) {
      const double a = Activation(t, phones[i].start_s, phones[i].end_s, options.overlap_s) * dominance[i];
      g += a * targets[i];
      total += a;
    }
    if (total <= 0.0) return (t < phones.front().start_s ? targets.front() : targets.back()).eval();
    return (g / total).eval();
  };

  // Critically damped second-order dynamics x'' = ω²(g − x) − 2ω x', ω = 1/τ, integrated with
  // the exact step response of a constant target over each step (stable for any step). The sum
  // of the weights obeys the same linear equation, so rows keep summing to 1.
  const double omega = 1.0 / options.time_constant_s;
  const double dt = options.integration_step_s;
  const double decay = std::exp(-omega * dt);
  Eigen::VectorXd x = blended(0.0 - options.lead_silence_s);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(k);
  double t = -options.lead_silence_s;
  for (int f = 0; f < frames; ++f) {
    const double frame_t = f / options.rate_hz - options.lead_silence_s;
    while (t + 0.5 * dt < frame_t) {
      const Eigen::VectorXd g = blended(t + 0.5 * dt);
      // e = x − g: e(t) = (e0 + (v0 + ω e0) t) e^{−ωt}, v(t) = (v0 − ω (v0 + ω e0) t) e^{−ωt}.
      const Eigen::VectorXd e0 = x - g;
      const Eigen::VectorXd c = v + omega * e0;
      x = g + (e0 + c * dt) * decay;
      v = (v - omega * c * dt) * decay;
      t += dt;
    }
    weights.row(f) = x.transpose();
  }
  return weights;
}

Eigen::VectorXd LipAperture(const corpus::MarkerTrack& track) {
  const int upper = track.IndexOf("LIP_UPPER"), lower = track.IndexOf("LIP_LOWER");
  assert(upper >= 0 && lower >= 0);
  Eigen::VectorXd aperture(track.frame_count());
  for (int f = 0; f < track.frame_count(); ++f)
    aperture[f] = (track.Position(f, upper) - track.Position(f, lower)).norm();  // NaN propagates
  return aperture;
}

corpus::MarkerTrack AnimateGestures(const face::FaceModel& model, const GestureTable& table,
                                    const std::vector<frontend::PhoneSegment>& phones, const GesturalModelOptions& options,
                                    const GestureVariation& variation, GestureSummary* summary) {
  const std::vector<std::string>& names = model.posture_names();
  const int k = model.posture_count();
  const int m = static_cast<int>(model.markers().size());
  // Markers of each posture: 3M × K. Marker positions are linear in the shape, and a shape mixing
  // postures with weights summing to 1 is the same mix of their shapes.
  Eigen::MatrixXd posture_markers(3 * m, k);
  for (int j = 0; j < k; ++j)
    posture_markers.col(j) = model.MarkersOfShape(model.ShapeFromCoefficients(model.posture_coefficients().col(j)));
  int upper = -1, lower = -1;
  for (int i = 0; i < m; ++i) {
    if (model.markers()[i].name == "LIP_UPPER") upper = i;
    if (model.markers()[i].name == "LIP_LOWER") lower = i;
  }
  if (upper < 0 || lower < 0)
    throw InputError("face model " + model.name(), "markers", "LIP_UPPER and LIP_LOWER are needed for bilabial closure");
  const Eigen::MatrixXd lip_difference =
      posture_markers.middleRows(3 * upper, 3) - posture_markers.middleRows(3 * lower, 3);  // 3 × K
  const auto aperture = [&](const Eigen::VectorXd& w) { return (lip_difference * w).norm(); };

  Eigen::MatrixXd weights = GesturePostureWeights(names, table, phones, options, variation);
  const int frames = static_cast<int>(weights.rows());
  GestureSummary local;
  for (const frontend::PhoneSegment& phone : phones) {
    const ArticulatoryTarget& target = table.Find(phone.phone);
    if (!target.bilabial) continue;
    ++local.bilabial_phones;
    const Eigen::VectorXd closed = TargetWeights(target, names);
    const double goal_mm = aperture(closed) + options.closure_tolerance_mm;
    // Frames inside the phone (at least the one nearest its middle).
    int first = static_cast<int>(std::ceil(phone.start_s * options.rate_hz));
    int last = static_cast<int>(std::floor(phone.end_s * options.rate_hz - 1e-9));
    if (last < first) first = last = static_cast<int>(std::lround(0.5 * (phone.start_s + phone.end_s) * options.rate_hz));
    first = std::clamp(first, 0, frames - 1);
    last = std::clamp(last, first, frames - 1);
    int best = first;
    for (int f = first; f <= last; ++f)
      if (aperture(weights.row(f).transpose()) < aperture(weights.row(best).transpose())) best = f;
    const Eigen::VectorXd w = weights.row(best).transpose();
    if (aperture(w) <= goal_mm) continue;
    // Smallest pull λ toward the closed target that closes the lips (aperture is convex in λ and
    // ends below the goal at λ = 1): bisection.
    double lo = 0.0, hi = 1.0;
    for (int iteration = 0; iteration < 40; ++iteration) {
      const double mid = 0.5 * (lo + hi);
      (aperture((1.0 - mid) * w + mid * closed) <= goal_mm ? hi : lo) = mid;
    }
    // Pull the closure frame fully and ease its neighbours (half, quarter) so no step appears.
    for (int f = std::max(0, best - 2); f <= std::min(frames - 1, best + 2); ++f) {
      const int distance = std::abs(f - best);
      const double lambda = hi * (distance == 0 ? 1.0 : distance == 1 ? 0.5 : 0.25);
      weights.row(f) = ((1.0 - lambda) * weights.row(f).transpose() + lambda * closed).transpose();
    }
    ++local.closures_fixed;
  }

  corpus::MarkerTrack track;
  track.rate_hz = options.rate_hz;
  for (const face::MarkerBinding& binding : model.markers()) track.markers.push_back({binding.name, binding.role});
  track.positions = weights * posture_markers.transpose();  // F × 3M
  for (const frontend::PhoneSegment& phone : phones) {
    if (!table.Find(phone.phone).bilabial) continue;
    const double goal_mm = aperture(TargetWeights(table.Find(phone.phone), names));
    int first = static_cast<int>(std::ceil(phone.start_s * options.rate_hz));
    int last = static_cast<int>(std::floor(phone.end_s * options.rate_hz - 1e-9));
    if (last < first) first = last = static_cast<int>(std::lround(0.5 * (phone.start_s + phone.end_s) * options.rate_hz));
    first = std::clamp(first, 0, frames - 1);
    last = std::clamp(last, first, frames - 1);
    double smallest = std::numeric_limits<double>::infinity();
    for (int f = first; f <= last; ++f) smallest = std::min(smallest, aperture(weights.row(f).transpose()));
    local.max_closure_error_mm = std::max(local.max_closure_error_mm, smallest - goal_mm);
  }
  if (summary != nullptr) *summary = local;
  return track;
}

}  // namespace viaface::synth
