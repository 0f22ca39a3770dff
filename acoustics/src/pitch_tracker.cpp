#include "viaface/acoustics/pitch_tracker.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace viaface::acoustics {
namespace {

/// One way a frame may be labelled: voiced at a lag (F0 = rate / lag) or unvoiced (lag 0).
struct Candidate {
  double lag = 0;     // samples, refined below the sample; 0: the unvoiced state
  double dip = 1;     // d′ at the lag
  double cost = 0;    // local cost, in units of the voicing threshold (PitchOptions)
};

/// The YIN analysis of one frame: its candidates (the unvoiced state first) and the best dip.
struct FrameAnalysis {
  std::vector<Candidate> candidates;
  double best_dip = 1;
};

/// YIN steps 2–5 (de Cheveigné & Kawahara 2002, §II): the difference function
/// d(τ) = Σ_{j<W} (x_j − x_{j+τ})² (eq. 6), its cumulative mean normalisation
/// d′(τ) = d(τ) / ((1/τ) Σ_{1≤k≤τ} d(k)), d′(0) = 1 (eq. 8), the absolute threshold (step 4:
/// the first dip under it, else the deepest) and parabolic interpolation of d at the dip
/// (step 5). The dips become Viterbi candidates rather than a single decision.
class YinFrame {
 public:
  YinFrame(int window, int min_lag, int max_lag) : window_(window), min_lag_(min_lag), max_lag_(max_lag) {
    d_.resize(max_lag + 2);
    dn_.resize(max_lag + 2);
  }

  /// x: window + max_lag + 1 samples.
  FrameAnalysis Analyse(const std::vector<double>& x, const PitchOptions& options) {
    const int top = max_lag_ + 1;
    for (int tau = 0; tau <= top; ++tau) {
      double s = 0;
      const double* a = x.data();
      const double* b = x.data() + tau;
      for (int j = 0; j < window_; ++j) {
        const double diff = a[j] - b[j];
        s += diff * diff;
      }
      d_[tau] = s;
    }
    dn_[0] = 1.0;
    double running = 0;
    for (int tau = 1; tau <= top; ++tau) {
      running += d_[tau];
      dn_[tau] = running > 0 ? d_[tau] * tau / running : 1.0;
    }

    FrameAnalysis out;
    out.candidates.push_back({});  // the unvoiced state; its cost is set by the caller
    // Dips: local minima of d′ over the allowed lags (≤ on the left, < on the right, so a
    // plateau gives one dip at its end).
    std::vector<int> dips;
    for (int tau = std::max(min_lag_, 2); tau <= max_lag_; ++tau) {
      if (dn_[tau] <= dn_[tau - 1] && dn_[tau] < dn_[tau + 1]) dips.push_back(tau);
    }
    if (dips.empty()) return out;
    // YIN's own pick: the first lag under the threshold, followed down to the bottom of its dip;
    // without one, the deepest dip.
    int pick = -1;
    for (int tau = min_lag_; tau <= max_lag_; ++tau) {
      if (dn_[tau] < options.yin_threshold) {
        while (tau < max_lag_ && dn_[tau + 1] < dn_[tau]) ++tau;
        pick = tau;
        break;
      }
    }
    std::vector<int> order = dips;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return dn_[a] < dn_[b]; });
    if (pick < 0 || std::find(dips.begin(), dips.end(), pick) == dips.end()) pick = order.front();
    out.best_dip = dn_[order.front()];
    std::vector<int> kept(order.begin(), order.begin() + std::min<size_t>(order.size(), std::max(options.candidates, 1)));
    if (std::find(kept.begin(), kept.end(), pick) == kept.end()) kept.push_back(pick);
    std::sort(kept.begin(), kept.end());  // by lag: a fixed order for deterministic ties
    const double pick_lag = Refine(pick);
    for (int tau : kept) {
      Candidate c;
      c.lag = Refine(tau);
      c.dip = std::clamp(dn_[tau], 0.0, 1.0);
      c.cost = dn_[tau] / options.voicing_threshold + options.candidate_cost * std::abs(std::log2(c.lag / pick_lag));
      out.candidates.push_back(c);
    }
    return out;
  }

 private:
  /// The abscissa of the parabola through d at τ − 1, τ, τ + 1 (YIN step 5 interpolates d, not
  /// d′, whose normalisation would bias it).
  double Refine(int tau) const {
    const double a = d_[tau - 1], b = d_[tau], c = d_[tau + 1];
    const double den = a - 2 * b + c;
    if (!(den > 0)) return tau;
    return tau + std::clamp(0.5 * (a - c) / den, -1.0, 1.0);
  }

  int window_, min_lag_, max_lag_;
  std::vector<double> d_, dn_;
};

}  // namespace

PitchTrack TrackPitch(const corpus::Audio& audio, int frame_count, const PitchOptions& options) {
  assert(audio.rate_hz >= 8000 && "TrackPitch: sample rate below 8 kHz");
  assert(options.min_f0_hz > 0 && options.max_f0_hz > options.min_f0_hz && "TrackPitch: F0 range");
  assert(options.frame_rate_hz > 0 && options.window_s > 0 && options.yin_threshold > 0 &&
         options.voicing_threshold > 0 && options.candidates >= 1 && frame_count >= 0);
  const double fs = audio.rate_hz;
  const int window = std::max(2, static_cast<int>(std::lround(options.window_s * fs)));
  const int min_lag = std::max(2, static_cast<int>(std::floor(fs / options.max_f0_hz)));
  const int max_lag = std::max(min_lag + 1, static_cast<int>(std::ceil(fs / options.min_f0_hz)));
  const int span = window + max_lag + 2;
  const double silence_power = std::pow(10.0, options.silence_db / 10.0);
  const long long n = static_cast<long long>(audio.samples.size());

  YinFrame yin(window, min_lag, max_lag);
  std::vector<FrameAnalysis> frames(frame_count);
  std::vector<double> x(span);
  for (int f = 0; f < frame_count; ++f) {
    const double centre = (options.start_time_s + f / options.frame_rate_hz) * fs;
    // The compared stretches x[0, W) and x[τ, τ + W) together span W + τmax: centre that span.
    const long long first = std::llround(centre - 0.5 * (window + max_lag));
    for (int j = 0; j < span; ++j) {
      const long long i = first + j;
      x[j] = i >= 0 && i < n ? audio.samples[i] : 0.0;
    }
    double power = 0;
    const int mid = max_lag / 2;
    for (int j = mid; j < mid + window; ++j) power += x[j] * x[j];
    power /= window;
    if (power <= silence_power) {
      frames[f].candidates.push_back({});  // silent: unvoiced only
      frames[f].candidates[0].cost = 0;
      continue;
    }
    frames[f] = yin.Analyse(x, options);
    frames[f].candidates[0].cost = 1.0;  // the unvoiced state costs as much as a dip at the voicing threshold
  }

  // Viterbi over the candidates (state 0 of each frame is unvoiced).
  std::vector<std::vector<double>> total(frame_count);
  std::vector<std::vector<int>> from(frame_count);
  auto transition = [&](const Candidate& a, const Candidate& b) {
    const bool va = a.lag > 0, vb = b.lag > 0;
    if (va != vb) return options.voicing_flip_cost;
    if (!va) return 0.0;
    return options.octave_jump_cost * std::abs(std::log2(a.lag / b.lag));
  };
  for (int f = 0; f < frame_count; ++f) {
    const auto& cands = frames[f].candidates;
    total[f].assign(cands.size(), 0.0);
    from[f].assign(cands.size(), -1);
    for (size_t j = 0; j < cands.size(); ++j) {
      if (f == 0) {
        total[f][j] = cands[j].cost;
        continue;
      }
      const auto& prev = frames[f - 1].candidates;
      double best = std::numeric_limits<double>::infinity();
      int arg = 0;
      for (size_t i = 0; i < prev.size(); ++i) {
        const double c = total[f - 1][i] + transition(prev[i], cands[j]);
        if (c < best) {
          best = c;
          arg = static_cast<int>(i);
        }
      }
      total[f][j] = best + cands[j].cost;
      from[f][j] = arg;
    }
  }

  PitchTrack track;
  track.frame_rate_hz = options.frame_rate_hz;
  track.start_time_s = options.start_time_s;
  track.f0_hz.assign(frame_count, 0.0);
  track.voiced.assign(frame_count, false);
  track.periodicity.assign(frame_count, 0.0);
  if (frame_count == 0) return track;
  int state = static_cast<int>(std::min_element(total.back().begin(), total.back().end()) - total.back().begin());
  for (int f = frame_count - 1; f >= 0; --f) {
    const Candidate& c = frames[f].candidates[state];
    if (c.lag > 0) {
      track.voiced[f] = true;
      track.f0_hz[f] = fs / c.lag;
      track.periodicity[f] = 1.0 - c.dip;
    } else {
      track.periodicity[f] = std::clamp(1.0 - frames[f].best_dip, 0.0, 1.0);
    }
    state = from[f][state];
  }
  return track;
}

}  // namespace viaface::acoustics
