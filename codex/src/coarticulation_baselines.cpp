// The two baselines the codex is measured against (issue 5): per-phone targets learnt from the
// training utterances, blended by Cohen–Massaro dominance functions or interpolated linearly
// between key frames at the phone centres.
#include "viaface/codex/coarticulation_baselines.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "viaface/base/error.h"
#include "viaface/codex/phone_classes.h"

namespace viaface::codex {
namespace {

struct Accumulator {
  Eigen::VectorXd sum;
  Eigen::VectorXi count;
};

/// Targets of the phones in order, fallback for unknown ones.
std::vector<Eigen::VectorXd> TargetsOf(const PhoneTargets& targets, const std::vector<TargetPhone>& phones) {
  std::vector<Eigen::VectorXd> out;
  out.reserve(phones.size());
  for (const auto& phone : phones) out.push_back(targets.Target(phone.phone));
  return out;
}

double Centre(const TargetPhone& phone) { return 0.5 * (phone.start_s + phone.end_s); }

}  // namespace

Eigen::VectorXd PhoneTargets::Target(const std::string& phone) const {
  // phones is sorted (LearnPhoneTargets); try the name as given, then as codexes keep it.
  for (const std::string& name : {phone, NormalisePhoneName(phone)}) {
    const auto it = std::lower_bound(phones.begin(), phones.end(), name);
    if (it != phones.end() && *it == name) return targets.row(it - phones.begin()).transpose();
  }
  return fallback;
}

PhoneTargets LearnPhoneTargets(const std::vector<TrainingUtterance>& utterances) {
  std::map<std::string, Accumulator> by_phone;  // sorted: the output order
  Eigen::Index channels = -1;
  for (const auto& utterance : utterances) {
    const Eigen::MatrixXd& x = utterance.channels;
    if (x.rows() == 0) continue;
    if (channels < 0) channels = x.cols();
    if (x.cols() != channels)
      throw InputError(utterance.id, "", "has " + std::to_string(x.cols()) + " channels, the utterances before it " +
                                             std::to_string(channels));
    if (!(utterance.rate_hz > 0)) throw InputError(utterance.id, "", "the frame rate is not positive");
    const auto frame_at = [&](double t) { return (t - utterance.start_time_s) * utterance.rate_hz; };
    for (const auto& label : utterance.phones) {
      const double duration = label.end_s - label.start_s;
      if (!(duration > 0)) continue;
      // The middle third of the phone: its steady part, away from the transitions.
      constexpr double kEps = 1e-9;
      auto first = static_cast<Eigen::Index>(std::ceil(frame_at(label.start_s + duration / 3) - kEps));
      auto last = static_cast<Eigen::Index>(std::floor(frame_at(label.end_s - duration / 3) + kEps));
      first = std::max<Eigen::Index>(first, 0);
      last = std::min<Eigen::Index>(last, x.rows() - 1);
      if (first > last) {  // shorter than a frame: the frame nearest the centre, if it is inside
        const double centre = frame_at(label.start_s + duration / 2);
        if (centre < -0.5 || centre > static_cast<double>(x.rows()) - 0.5) continue;
        first = last = std::clamp<Eigen::Index>(std::llround(centre), 0, x.rows() - 1);
      }
      auto& acc = by_phone[NormalisePhoneName(label.phone)];
      if (acc.sum.size() == 0) {
        acc.sum = Eigen::VectorXd::Zero(channels);
        acc.count = Eigen::VectorXi::Zero(channels);
      }
      for (Eigen::Index f = first; f <= last; ++f)
        for (Eigen::Index c = 0; c < channels; ++c)
          if (!std::isnan(x(f, c))) {
            acc.sum[c] += x(f, c);
            ++acc.count[c];
          }
    }
  }
  if (by_phone.empty()) throw InputError("phone targets", "", "no phone-labelled frames in the training utterances");

  PhoneTargets out;
  const auto p = static_cast<Eigen::Index>(by_phone.size());
  out.targets = Eigen::MatrixXd::Constant(p, channels, std::numeric_limits<double>::quiet_NaN());
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(channels);
  Eigen::VectorXi count = Eigen::VectorXi::Zero(channels);
  Eigen::Index row = 0;
  for (const auto& [phone, acc] : by_phone) {
    out.phones.push_back(phone);
    for (Eigen::Index c = 0; c < channels; ++c)
      if (acc.count[c] > 0) {
        out.targets(row, c) = acc.sum[c] / acc.count[c];
        sum[c] += out.targets(row, c);
        ++count[c];
      }
    ++row;
  }
  // The fallback is the mean of the targets (each phone once, whatever its frequency); a channel
  // a phone never showed (always a gap) takes the fallback's value too.
  out.fallback = Eigen::VectorXd::Zero(channels);
  for (Eigen::Index c = 0; c < channels; ++c)
    if (count[c] > 0) out.fallback[c] = sum[c] / count[c];
  for (Eigen::Index r = 0; r < p; ++r)
    for (Eigen::Index c = 0; c < channels; ++c)
      if (std::isnan(out.targets(r, c))) out.targets(r, c) = out.fallback[c];
  return out;
}

// Cohen, M. M. & Massaro, D. W. (1993), "Modeling coarticulation in synthetic visual speech",
// in Thalmann & Thalmann (eds.), Models and Techniques in Computer Animation, 139–156:
//   D_s(t) = α_s exp(−θ_s |τ|^c),  τ = t − c_s,  θ_s = θ_before for τ < 0, θ_after otherwise,
//   F(t)   = Σ_s D_s(t) T_s / Σ_s D_s(t).
// The sums are formed relative to the largest log-dominance (D_s / D_max), which is the same
// ratio without losing the small terms to underflow. When even the largest D_s underflows
// (Σ D → 0 in the formula, far from every phone), the nearest phone's target is used.
Eigen::MatrixXd CohenMassaroTrajectory(const PhoneTargets& targets, const std::vector<TargetPhone>& phones,
                                       double rate_hz, double start_time_s, int frame_count,
                                       const DominanceOptions& options) {
  const Eigen::Index channels = targets.fallback.size();
  Eigen::MatrixXd out(std::max(0, frame_count), channels);
  if (frame_count <= 0) return out;
  if (phones.empty()) {
    out.rowwise() = targets.fallback.transpose();
    return out;
  }
  const std::vector<Eigen::VectorXd> values = TargetsOf(targets, phones);
  const size_t n = phones.size();
  std::vector<double> centre(n), log_alpha(n), log_dominance(n);
  for (size_t s = 0; s < n; ++s) {
    centre[s] = Centre(phones[s]);
    const double alpha = IsSilencePhone(phones[s].phone)              ? options.alpha_silence
                         : VisemeClass(phones[s].phone) == "bilabial" ? options.alpha_bilabial
                                                                      : options.alpha;
    log_alpha[s] = std::log(std::max(alpha, DBL_MIN));
  }
  const double log_smallest = std::log(DBL_MIN);
  for (int f = 0; f < frame_count; ++f) {
    const double t = start_time_s + f / rate_hz;
    double largest = -std::numeric_limits<double>::infinity();
    size_t nearest = 0;
    for (size_t s = 0; s < n; ++s) {
      const double tau = t - centre[s];
      const double theta = tau < 0 ? options.theta_before : options.theta_after;
      log_dominance[s] = log_alpha[s] - theta * std::pow(std::abs(tau), options.exponent);
      largest = std::max(largest, log_dominance[s]);
      if (std::abs(tau) < std::abs(t - centre[nearest])) nearest = s;
    }
    if (!(largest >= log_smallest)) {
      out.row(f) = values[nearest].transpose();
      continue;
    }
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(channels);
    double weight = 0;
    for (size_t s = 0; s < n; ++s) {
      const double d = std::exp(log_dominance[s] - largest);  // D_s / D_max
      sum += d * values[s];
      weight += d;
    }
    out.row(f) = (sum / weight).transpose();
  }
  return out;
}

Eigen::MatrixXd KeyframeTrajectory(const PhoneTargets& targets, const std::vector<TargetPhone>& phones,
                                   double rate_hz, double start_time_s, int frame_count) {
  const Eigen::Index channels = targets.fallback.size();
  Eigen::MatrixXd out(std::max(0, frame_count), channels);
  if (frame_count <= 0) return out;
  if (phones.empty()) {
    out.rowwise() = targets.fallback.transpose();
    return out;
  }
  const std::vector<Eigen::VectorXd> values = TargetsOf(targets, phones);
  const size_t n = phones.size();
  size_t k = 0;  // the key frame at or before t (times increase, so it only moves forward)
  for (int f = 0; f < frame_count; ++f) {
    const double t = start_time_s + f / rate_hz;
    if (t <= Centre(phones.front())) {
      out.row(f) = values.front().transpose();
      continue;
    }
    if (t >= Centre(phones.back())) {
      out.row(f) = values.back().transpose();
      continue;
    }
    while (k + 1 < n && Centre(phones[k + 1]) <= t) ++k;
    const double a = Centre(phones[k]), b = Centre(phones[k + 1]);
    const double w = b > a ? (t - a) / (b - a) : 1.0;
    out.row(f) = ((1 - w) * values[k] + w * values[k + 1]).transpose();
  }
  return out;
}

}  // namespace viaface::codex
