// Unit selection and concatenation over the codex (issue 5): back-off candidates per target
// phone, target and join costs, Viterbi over the lattice (Hunt & Black 1996, "Unit selection in
// a concatenative speech synthesis system using a large speech database", ICASSP), each unit
// warped onto the target phone boundaries and joined inside the phones two units share.
//
// Every unit is a triphone-sized token: its via points in normalised time u (left phone
// [−1, 0), centre [0, 1), right [1, 2]) are mapped piecewise linearly onto the target phones
// i−1, i, i+1, and the minimum-jerk spline through them is the unit's trajectory in target time
// (its end velocity and acceleration taken from the source utterance, rescaled by the warp).
// Units i and i+1 both cover phones i and i+1, so they can be cut anywhere between the two phone
// centres; the join cost compares their positions and velocities there, through the codex's
// output map, so costs are in mm² of marker motion whatever the channel basis.
//
// Cost per target phone: one pass over the tokens of its centre phone (context and duration),
// then for the kept candidates (≤ max_candidates) one warp and one small spline each, and the
// N² × cut_candidates join comparisons on precomputed feature vectors.
#include "viaface/codex/unit_selection.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "viaface/base/error.h"
#include "viaface/codex/min_jerk_spline.h"
#include "viaface/codex/phone_classes.h"

namespace viaface::codex {
namespace {

constexpr const char* kWho = "unit selection";
// Points of one trajectory closer than this are merged (the spline's system gets stiff as the
// gap goes to zero, and no face moves meaningfully in a millisecond).
constexpr double kMinGapS = 1e-3;

[[noreturn]] void Fail(int phone, const std::string& cause) {
  throw InputError(kWho, "phone " + std::to_string(phone), cause);
}

struct Candidate {
  int token = -1;
  double target_cost = 0;
};

/// One candidate warped onto the target: its via points in target time and their spline, and
/// the features at the cut times of its joins (values and velocities, already mapped so that
/// the squared distance of two feature vectors is the weighted join cost).
struct Unit {
  ViaPointArrays via;
  std::optional<MinJerkSpline> spline;
  std::vector<Eigen::VectorXd> left_features, right_features;  // per cut of join i−1 / join i
};

struct PhoneLattice {
  int centre = -1, left = -1, right = -1;  // codex phone indices (−1: edge)
  BackoffLevel level = BackoffLevel::kMonophone;
  std::vector<Candidate> candidates;
  std::vector<Unit> units;
};

/// Mismatch of a context: 0 exact, 0.5 same viseme class, 1 otherwise (see SelectionOptions).
double Mismatch(int wanted, int have, const std::vector<std::string>& classes) {
  if (wanted == have) return 0.0;
  const auto& a = wanted < 0 ? classes.back() : classes[wanted];
  const auto& b = have < 0 ? classes.back() : classes[have];
  return a == b ? 0.5 : 1.0;
}

/// The candidates of one target phone: the best back-off level with any token, ranked by target
/// cost (ties by token index), at most max_candidates.
void FindCandidates(const Codex& codex, const std::vector<std::string>& classes, double target_duration_s,
                    const SelectionOptions& options, PhoneLattice& phone) {
  const auto& of_phone = codex.TokensOfPhone(phone.centre);
  // Each level's set: triphone ⊂ viseme; diphone and monophone as in BackoffLevel.
  std::vector<Candidate> sets[4];
  for (int index : of_phone) {
    const CodexToken& token = codex.tokens()[index];
    const TriphoneKey key = codex.KeyOf(token);
    const double left = Mismatch(phone.left, key.left, classes);
    const double right = Mismatch(phone.right, key.right, classes);
    const double centre_s = codex.TokenPhoneDurations(token)[1];
    const double log_ratio = std::log(std::max(centre_s, 1e-4) / target_duration_s);
    Candidate candidate{index, options.duration_weight * log_ratio * log_ratio + options.context_weight * (left + right)};
    if (left == 0 && right == 0) sets[0].push_back(candidate);
    if (left < 1 && right < 1) sets[1].push_back(candidate);
    if (left == 0 || right == 0) sets[2].push_back(candidate);
    sets[3].push_back(candidate);
  }
  for (int level = 0; level < 4; ++level) {
    auto& set = sets[level];
    if (set.empty()) continue;
    phone.level = static_cast<BackoffLevel>(level);
    const auto by_cost = [](const Candidate& a, const Candidate& b) {
      return a.target_cost != b.target_cost ? a.target_cost < b.target_cost : a.token < b.token;
    };
    const size_t keep = std::min(set.size(), static_cast<size_t>(std::max(1, options.max_candidates)));
    std::partial_sort(set.begin(), set.begin() + static_cast<std::ptrdiff_t>(keep), set.end(), by_cost);
    set.resize(keep);
    phone.candidates = std::move(set);
    return;
  }
}

/// Appends (t, row) unless it is within kMinGapS of the previous point (then the later is dropped,
/// except that `last` points always stay and push out their predecessor).
void AppendPoint(std::vector<double>& times, std::vector<Eigen::RowVectorXd>& rows, double t,
                 Eigen::RowVectorXd row, bool last) {
  if (!times.empty() && t - times.back() < kMinGapS) {
    if (!last || times.size() == 1) return;
    times.pop_back();
    rows.pop_back();
  }
  times.push_back(t);
  rows.push_back(std::move(row));
}

ViaPointArrays ToArrays(const std::vector<double>& times, const std::vector<Eigen::RowVectorXd>& rows, int channels) {
  ViaPointArrays via;
  via.times = times;
  via.positions.resize(static_cast<Eigen::Index>(rows.size()), channels);
  for (size_t k = 0; k < rows.size(); ++k) via.positions.row(static_cast<Eigen::Index>(k)) = rows[k];
  return via;
}

/// The source utterances' splines, built when first needed (a selection touches a few hundred
/// of them; building one costs microseconds).
class SourceSplines {
 public:
  explicit SourceSplines(const Codex& codex) : codex_(codex), splines_(codex.utterances().size()) {}
  const MinJerkSpline& Of(int utterance) {
    auto& spline = splines_.at(utterance);
    if (!spline) spline.emplace(codex_.utterances()[utterance].via);
    return *spline;
  }

 private:
  const Codex& codex_;
  std::vector<std::optional<MinJerkSpline>> splines_;
};

/// See WarpUnit (unit_selection.h). u in [k, k+1) goes to start(i+k) + (u − k)·dur(i+k) in the
/// target and to the same place in the token's own phones in the source, so the source spline
/// gives the values where the span is cut short and the end velocities and accelerations.
WarpedUnit WarpToken(const Codex& codex, const CodexToken& token, const std::vector<TargetPhone>& targets, int i,
                     const MinJerkSpline& source) {
  const ViaPointArrays normalised = codex.NormalisedTokenViaPoints(token);
  const std::vector<CodexPhone>& source_phones = codex.utterances()[token.utterance].phones;
  const int n = static_cast<int>(targets.size());
  const int p = token.phone;
  const bool has_left = i > 0, has_right = i + 1 < n;
  const int channels = normalised.channel_count();
  const double u_first = has_left ? -1.0 : 0.0, u_last = has_right ? 2.0 : 1.0;
  const auto target_duration = [&](int k) { return targets[i + k].end_s - targets[i + k].start_s; };
  const auto source_duration = [&](int k) { return source_phones[p + k].end_s - source_phones[p + k].start_s; };
  const auto warp = [&](double u) {
    const int k = std::clamp(static_cast<int>(std::floor(u)), has_left ? -1 : 0, has_right ? 1 : 0);
    return targets[i + k].start_s + (u - k) * target_duration(k);
  };
  constexpr double kEps = 1e-9;
  std::vector<double> times;
  std::vector<Eigen::RowVectorXd> rows;
  const auto& u = normalised.times;
  // Token points beyond the target's phones go; the span then ends on the phone boundary
  // (integer u), where the source spline has the value.
  const bool cut_left = u.front() < u_first - kEps;
  const bool cut_right = u.back() > u_last + kEps;
  if (cut_left) {
    const double t = source_phones[p].start_s;  // u = 0
    AppendPoint(times, rows, warp(u_first), source.Evaluate(t).transpose(), false);
  }
  for (int k = 0; k < normalised.via_point_count(); ++k) {
    if (u[k] < u_first - kEps || u[k] > u_last + kEps) continue;
    if (cut_left && u[k] < u_first + kEps) continue;  // the edge point is already there
    if (cut_right && u[k] > u_last - kEps) continue;
    const bool last = !cut_right && k + 1 == normalised.via_point_count();
    AppendPoint(times, rows, warp(std::clamp(u[k], u_first, u_last)), normalised.positions.row(k), last);
  }
  if (cut_right) {
    const double t = source_phones[p].end_s;  // u = 1
    AppendPoint(times, rows, warp(u_last), source.Evaluate(t).transpose(), true);
  }
  WarpedUnit unit;
  unit.via = ToArrays(times, rows, channels);
  // The source motion does not stop at the span's ends: its velocity and acceleration there,
  // rescaled by the warp (dt_source / dt_target for the edge phone), keep the unit's spline
  // from flattening out near its ends, which lie inside the phones where the cuts are made.
  const int k0 = static_cast<int>(std::lround(cut_left ? u_first : u.front()));     // −1 or 0
  const int k1 = static_cast<int>(std::lround(cut_right ? u_last : u.back())) - 1;  // 0 or 1
  const double t0 = source_phones[p + k0].start_s, t1 = source_phones[p + k1].end_s;
  const double s0 = source_duration(k0) / target_duration(k0), s1 = source_duration(k1) / target_duration(k1);
  unit.ends.start_velocity = source.Evaluate(t0, 1) * s0;
  unit.ends.start_acceleration = source.Evaluate(t0, 2) * (s0 * s0);
  unit.ends.end_velocity = source.Evaluate(t1, 1) * s1;
  unit.ends.end_acceleration = source.Evaluate(t1, 2) * (s1 * s1);
  return unit;
}

/// Q with ‖Q d‖² = 3/R · ‖W d‖² for the output map W (R × C; identity when empty): the mean over
/// markers (R/3 of them) of the squared marker displacement.
Eigen::MatrixXd JoinMetric(const CodexChannels& channels, int channel_count) {
  if (channels.output_map.size() == 0)
    return std::sqrt(3.0 / std::max(1, channel_count)) * Eigen::MatrixXd::Identity(channel_count, channel_count);
  const Eigen::MatrixXd& w = channels.output_map;
  const Eigen::MatrixXd gram = w.transpose() * w * (3.0 / static_cast<double>(w.rows()));
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(gram);
  return eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * eigen.eigenvectors().transpose();
}

Eigen::VectorXd Features(const MinJerkSpline& spline, double t, const Eigen::MatrixXd& metric,
                         const SelectionOptions& options) {
  const int c = spline.channel_count();
  Eigen::VectorXd feature(2 * c);
  feature.head(c) = std::sqrt(std::max(0.0, options.join_weight)) * (metric * spline.Evaluate(t, 0));
  feature.tail(c) = std::sqrt(std::max(0.0, options.join_velocity_weight)) * (metric * spline.Evaluate(t, 1));
  return feature;
}

}  // namespace

std::string_view ToString(BackoffLevel level) {
  switch (level) {
    case BackoffLevel::kTriphone: return "triphone";
    case BackoffLevel::kViseme: return "viseme";
    case BackoffLevel::kDiphone: return "diphone";
    case BackoffLevel::kMonophone: return "monophone";
  }
  return "?";
}

WarpedUnit WarpUnit(const Codex& codex, int token, const std::vector<TargetPhone>& targets, int phone) {
  if (token < 0 || token >= static_cast<int>(codex.tokens().size()))
    throw std::out_of_range("WarpUnit: no token " + std::to_string(token));
  if (phone < 0 || phone >= static_cast<int>(targets.size()))
    throw std::out_of_range("WarpUnit: no target phone " + std::to_string(phone));
  const CodexToken& t = codex.tokens()[token];
  return WarpToken(codex, t, targets, phone, MinJerkSpline(codex.utterances()[t.utterance].via));
}

Selection SelectUnits(const Codex& codex, const std::vector<TargetPhone>& targets, const SelectionOptions& options) {
  const int n = static_cast<int>(targets.size());
  if (n == 0) throw InputError(kWho, "", "no target phones");
  for (int i = 0; i < n; ++i) {
    const auto& p = targets[i];
    if (!std::isfinite(p.start_s) || !std::isfinite(p.end_s) || !(p.end_s > p.start_s))
      Fail(i, "'" + p.phone + "' ends at " + std::to_string(p.end_s) + " s, not after its start " +
                  std::to_string(p.start_s) + " s");
    if (i > 0 && p.start_s < targets[i - 1].end_s - 1e-9)
      Fail(i, "'" + p.phone + "' starts at " + std::to_string(p.start_s) + " s, before the previous phone ends (" +
                  std::to_string(targets[i - 1].end_s) + " s)");
  }
  const int channels = codex.channel_count();
  // Viseme class of every codex phone, the edge last.
  std::vector<std::string> classes;
  classes.reserve(codex.phones().size() + 1);
  const std::string& language = codex.contents().provenance.language;
  for (const auto& phone : codex.phones()) classes.push_back(VisemeClass(phone, language));
  classes.push_back(VisemeClass(kEdgePhone, language));

  std::vector<PhoneLattice> lattice(n);
  for (int i = 0; i < n; ++i) {
    const int centre = codex.PhoneIndex(targets[i].phone);
    if (centre < 0 || codex.TokensOfPhone(centre).empty())
      Fail(i, "the codex has no phone '" + targets[i].phone + "'");
    lattice[i].centre = centre;
  }
  for (int i = 0; i < n; ++i) {
    auto& phone = lattice[i];
    phone.left = i > 0 ? lattice[i - 1].centre : -1;
    phone.right = i + 1 < n ? lattice[i + 1].centre : -1;
    FindCandidates(codex, classes, targets[i].end_s - targets[i].start_s, options, phone);
  }

  // Cut times of join j (between phones j and j+1): evenly inside the span between the centres.
  const int cut_count = std::max(1, options.cut_candidates);
  std::vector<std::vector<double>> cuts(std::max(0, n - 1));
  for (int j = 0; j + 1 < n; ++j) {
    const double a = 0.5 * (targets[j].start_s + targets[j].end_s);
    const double b = 0.5 * (targets[j + 1].start_s + targets[j + 1].end_s);
    for (int k = 0; k < cut_count; ++k) cuts[j].push_back(a + (k + 1.0) / (cut_count + 1.0) * (b - a));
  }

  const Eigen::MatrixXd metric = JoinMetric(codex.channels(), channels);
  SourceSplines sources(codex);
  for (int i = 0; i < n; ++i) {
    auto& phone = lattice[i];
    phone.units.reserve(phone.candidates.size());
    for (const auto& candidate : phone.candidates) {
      Unit unit;
      const CodexToken& token = codex.tokens()[candidate.token];
      WarpedUnit warped = WarpToken(codex, token, targets, i, sources.Of(token.utterance));
      unit.spline.emplace(warped.via, warped.ends);
      unit.via = std::move(warped.via);
      if (i > 0)
        for (double t : cuts[i - 1]) unit.left_features.push_back(Features(*unit.spline, t, metric, options));
      if (i + 1 < n)
        for (double t : cuts[i]) unit.right_features.push_back(Features(*unit.spline, t, metric, options));
      phone.units.push_back(std::move(unit));
    }
  }

  // Viterbi: best[i][b] = target(b) + min_a best[i−1][a] + join(a, b); ties to the lower rank.
  std::vector<std::vector<double>> best(n), join_of(n);
  std::vector<std::vector<int>> from(n), cut_of(n);
  for (size_t b = 0; b < lattice[0].candidates.size(); ++b) {
    best[0].push_back(lattice[0].candidates[b].target_cost);
    from[0].push_back(-1);
    cut_of[0].push_back(-1);
    join_of[0].push_back(0.0);
  }
  for (int i = 1; i < n; ++i) {
    const auto& previous = lattice[i - 1];
    const auto& current = lattice[i];
    const size_t na = previous.units.size(), nb = current.units.size();
    best[i].assign(nb, 0.0);
    from[i].assign(nb, 0);
    cut_of[i].assign(nb, 0);
    join_of[i].assign(nb, 0.0);
    for (size_t b = 0; b < nb; ++b) {
      double best_total = std::numeric_limits<double>::infinity();
      for (size_t a = 0; a < na; ++a) {
        double join = std::numeric_limits<double>::infinity();
        int cut = 0;
        for (int k = 0; k < cut_count; ++k) {
          const double cost = (previous.units[a].right_features[k] - current.units[b].left_features[k]).squaredNorm();
          if (cost < join) {
            join = cost;
            cut = k;
          }
        }
        const double total = best[i - 1][a] + join;
        if (total < best_total) {
          best_total = total;
          from[i][b] = static_cast<int>(a);
          cut_of[i][b] = cut;
          join_of[i][b] = join;
        }
      }
      best[i][b] = best_total + current.candidates[b].target_cost;
    }
  }
  std::vector<int> chosen(n);
  chosen[n - 1] = static_cast<int>(std::min_element(best[n - 1].begin(), best[n - 1].end()) - best[n - 1].begin());
  for (int i = n - 1; i > 0; --i) chosen[i - 1] = from[i][chosen[i]];

  Selection selection;
  selection.total_cost = best[n - 1][chosen[n - 1]];
  selection.units.resize(n);
  for (int i = 0; i < n; ++i) {
    auto& unit = selection.units[i];
    unit.token = lattice[i].candidates[chosen[i]].token;
    unit.level = lattice[i].level;
    unit.target_cost = lattice[i].candidates[chosen[i]].target_cost;
    unit.join_cost = i > 0 ? join_of[i][chosen[i]] : 0.0;
    unit.cut_s = i + 1 < n ? cuts[i][cut_of[i + 1][chosen[i + 1]]] : targets[n - 1].end_s;
  }

  // Concatenation: one point sequence through which a single spline runs, so position,
  // velocity and acceleration are continuous at every cut; each unit keeps its own interior via
  // points (its extreme postures) away from the cuts, and the cut itself is the mean of both.
  const double guard = std::max(0.0, options.join_guard_s);
  std::vector<double> times;
  std::vector<Eigen::RowVectorXd> rows;
  const auto& first = lattice[0].units[chosen[0]];
  AppendPoint(times, rows, targets[0].start_s, first.spline->Evaluate(targets[0].start_s).transpose(), false);
  for (int i = 0; i < n; ++i) {
    const Unit& unit = lattice[i].units[chosen[i]];
    const double lo = (i > 0 ? selection.units[i - 1].cut_s : targets[0].start_s) + guard;
    const double hi = selection.units[i].cut_s - guard;
    for (int k = 0; k < unit.via.via_point_count(); ++k) {
      const double t = unit.via.times[k];
      if (t > lo && t < hi) AppendPoint(times, rows, t, unit.via.positions.row(k), false);
    }
    if (i + 1 < n) {
      const double cut = selection.units[i].cut_s;
      const Unit& next = lattice[i + 1].units[chosen[i + 1]];
      const Eigen::RowVectorXd join = 0.5 * (unit.spline->Evaluate(cut) + next.spline->Evaluate(cut)).transpose();
      // A join point is never the one dropped: it replaces an interior point too close before it.
      AppendPoint(times, rows, cut, join, true);
    }
  }
  const double end = targets[n - 1].end_s;
  AppendPoint(times, rows, end, lattice[n - 1].units[chosen[n - 1]].spline->Evaluate(end).transpose(), true);
  selection.via = ToArrays(times, rows, channels);
  return selection;
}

std::string ExplainSelection(const Codex& codex, const std::vector<TargetPhone>& targets, const Selection& selection) {
  std::string out;
  const int n = static_cast<int>(std::min(targets.size(), selection.units.size()));
  char line[512];
  for (int i = 0; i < n; ++i) {
    const auto& unit = selection.units[i];
    const std::string left = i > 0 ? targets[i - 1].phone : kEdgePhone;
    const std::string right = i + 1 < n ? targets[i + 1].phone : kEdgePhone;
    std::string source = "?";
    double source_s = 0;
    if (unit.token >= 0 && unit.token < static_cast<int>(codex.tokens().size())) {
      const CodexToken& token = codex.tokens()[unit.token];
      const CodexUtterance& utterance = codex.utterances()[token.utterance];
      source = utterance.id;
      source_s = utterance.phones[token.phone].start_s;
    }
    std::snprintf(line, sizeof line, "t=%.3f\u2013%.3f  %s  (%s-%s+%s)  %s  from %s @%.3f s  target %.2f join %.2f\n",
                  targets[i].start_s, targets[i].end_s, targets[i].phone.c_str(), left.c_str(),
                  targets[i].phone.c_str(), right.c_str(), std::string(ToString(unit.level)).c_str(), source.c_str(),
                  source_s, unit.target_cost, unit.join_cost);
    out += line;
  }
  return out;
}

}  // namespace viaface::codex
