#include "viaface/face/posture_sequence.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <random>

#include "viaface/base/error.h"

namespace viaface::face {
namespace {

// Minimum-jerk position profile between two rest states (Flash & Hogan 1985).
double MinimumJerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

std::string Trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t");
  return std::string(text.substr(first, last - first + 1));
}

}  // namespace

std::vector<PostureHold> ParsePostureSequence(const std::string& text) {
  std::vector<PostureHold> holds;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    const std::string item = Trim(std::string_view(text).substr(begin, end - begin));
    begin = end + 1;
    if (item.empty()) {
      if (end == text.size() && !holds.empty()) break;
      throw UsageError("posture sequence '" + text + "': empty item");
    }
    PostureHold hold;
    const auto colon = item.find(':');
    hold.posture = Trim(item.substr(0, colon));
    if (colon != std::string::npos) {
      const std::string number = Trim(item.substr(colon + 1));
      const char* last = number.data() + number.size();
      auto [ptr, ec] = std::from_chars(number.data(), last, hold.duration_s);
      if (ec != std::errc() || ptr != last || !(hold.duration_s > 0.0) || !std::isfinite(hold.duration_s))
        throw UsageError("posture sequence item '" + item + "': duration must be a positive number of seconds");
    }
    if (hold.posture.empty()) throw UsageError("posture sequence item '" + item + "': no posture name");
    holds.push_back(hold);
    if (end == text.size()) break;
  }
  if (holds.empty()) throw UsageError("posture sequence is empty");
  return holds;
}

corpus::MarkerTrack PoseThroughPostures(const FaceModel& model, const std::vector<PostureHold>& holds,
                                        const PostureSequenceOptions& options) {
  if (holds.empty()) throw UsageError("posture sequence is empty");
  if (!(options.rate_hz > 0.0)) throw UsageError("rate must be positive");
  const auto& names = model.posture_names();
  std::vector<Eigen::VectorXd> targets;
  std::vector<double> boundaries{0.0};  // start of each hold, then the end of the last
  for (const auto& hold : holds) {
    const auto it = std::find(names.begin(), names.end(), hold.posture);
    if (it == names.end()) {
      std::string known;
      for (const auto& n : names) known += (known.empty() ? "" : " ") + n;
      throw UsageError("face model '" + model.name() + "' has no posture '" + hold.posture + "' (it has: " + known + ")");
    }
    targets.push_back(model.posture_coefficients().col(it - names.begin()));
    boundaries.push_back(boundaries.back() + hold.duration_s);
  }

  corpus::MarkerTrack track;
  track.rate_hz = options.rate_hz;
  for (const auto& binding : model.markers()) track.markers.push_back({binding.name, binding.role});
  const int frames = std::max(1, static_cast<int>(std::lround(boundaries.back() * options.rate_hz)));
  const int marker_count = track.marker_count();
  track.positions.resize(frames, 3 * marker_count);

  // Pivot of the rigid head sway: the centroid of the head markers (or of all markers).
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
  {
    const Eigen::VectorXd rest = model.MarkersOfShape(model.mean());
    auto head = model.HeadMarkerIndices();
    if (head.empty())
      for (int m = 0; m < marker_count; ++m) head.push_back(m);
    for (int m : head) pivot += rest.segment<3>(3 * m);
    pivot /= static_cast<double>(head.size());
  }

  std::mt19937 rng(options.seed);
  std::normal_distribution<double> noise(0.0, options.noise_mm);
  const double half = 0.5 * options.transition_s;
  const double two_pi = 2.0 * std::numbers::pi;
  for (int f = 0; f < frames; ++f) {
    const double t = f / options.rate_hz;
    std::size_t k = std::upper_bound(boundaries.begin() + 1, boundaries.end() - 1, t) - boundaries.begin() - 1;
    Eigen::VectorXd coeffs = targets[k];
    // Blend across the nearest boundary when inside its transition window.
    if (k + 1 < targets.size() && half > 0.0 && t > boundaries[k + 1] - half)
      coeffs += MinimumJerk((t - (boundaries[k + 1] - half)) / options.transition_s) * (targets[k + 1] - targets[k]);
    else if (k > 0 && half > 0.0 && t < boundaries[k] + half)
      coeffs = targets[k - 1] + MinimumJerk((t - (boundaries[k] - half)) / options.transition_s) * (targets[k] - targets[k - 1]);
    Eigen::VectorXd markers = model.MarkersOfShape(model.ShapeFromCoefficients(coeffs));

    if (options.head_sway_deg > 0.0 || options.head_sway_mm > 0.0) {
      const double deg = std::numbers::pi / 180.0 * options.head_sway_deg;
      const Eigen::Matrix3d rotation =
          (Eigen::AngleAxisd(deg * std::sin(two_pi * 0.31 * t), Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(0.6 * deg * std::sin(two_pi * 0.23 * t + 1.0), Eigen::Vector3d::UnitX()) *
           Eigen::AngleAxisd(0.4 * deg * std::sin(two_pi * 0.17 * t + 2.0), Eigen::Vector3d::UnitZ()))
              .toRotationMatrix();
      const Eigen::Vector3d shift = options.head_sway_mm * Eigen::Vector3d(std::sin(two_pi * 0.19 * t),
                                                                           0.5 * std::sin(two_pi * 0.27 * t + 0.5),
                                                                           0.7 * std::sin(two_pi * 0.13 * t + 1.5));
      for (int m = 0; m < marker_count; ++m)
        markers.segment<3>(3 * m) = rotation * (markers.segment<3>(3 * m) - pivot) + pivot + shift;
    }
    if (options.noise_mm > 0.0)
      for (Eigen::Index i = 0; i < markers.size(); ++i) markers[i] += noise(rng);
    track.positions.row(f) = markers.transpose();
  }
  return track;
}

}  // namespace viaface::face
