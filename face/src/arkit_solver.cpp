#include "viaface/face/arkit_solver.h"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "viaface/base/error.h"

namespace viaface::face {

namespace {

/// A weight at most this is inactive: an opposed pair is co-active when both weights exceed it.
constexpr double kCoactive = 1e-9;
/// Turns of the scaled lasso at most (it stops when γ = κσ moves by < 0.1 %: 2–4 turns on `say`).
constexpr int kMaxScaleRounds = 20;

/// The shapes the markers can move: on the rig, not an eye or tongue shape, some marker (of the
/// given rows) moving by at least min_marker_delta_mm.
std::vector<int> SolvableShapes(const ArkitRig& rig, const Eigen::MatrixXd& rows, double min_marker_delta_mm) {
  std::vector<int> shapes;
  for (int s = 0; s < kArkitShapeCount; ++s) {
    if (!rig.has_shape[s] || IsArkitEyeOrTongueShape(ArkitShapeNames()[s])) continue;
    double largest = 0.0;
    for (Eigen::Index m = 0; m + 2 < rows.rows(); m += 3) largest = std::max(largest, rows.col(s).segment<3>(m).norm());
    if (largest >= min_marker_delta_mm) shapes.push_back(s);
  }
  return shapes;
}

Eigen::MatrixXd Columns(const Eigen::MatrixXd& m, const std::vector<int>& columns) {
  Eigen::MatrixXd out(m.rows(), static_cast<Eigen::Index>(columns.size()));
  for (std::size_t j = 0; j < columns.size(); ++j) out.col(Eigen::Index(j)) = m.col(columns[j]);
  return out;
}

}  // namespace

const std::vector<std::pair<std::string, std::string>>& ArkitOpposedShapePairs() {
  static const std::vector<std::pair<std::string, std::string>> pairs = {
      {"jawLeft", "jawRight"},          {"mouthLeft", "mouthRight"},
      {"mouthSmileLeft", "mouthFrownLeft"}, {"mouthSmileRight", "mouthFrownRight"},
      {"mouthPucker", "mouthStretchLeft"},  {"mouthPucker", "mouthStretchRight"},
      {"browDownLeft", "browOuterUpLeft"},  {"browDownRight", "browOuterUpRight"},
      {"eyeSquintLeft", "eyeWideLeft"},     {"eyeSquintRight", "eyeWideRight"}};
  return pairs;
}

std::vector<ArkitShapeIdentifiability> ArkitIdentifiability(const ArkitRig& rig, const ArkitSolveOptions& options) {
  const std::vector<int> shapes = SolvableShapes(rig, rig.marker_deltas, options.min_marker_delta_mm);
  const Eigen::MatrixXd d = Columns(rig.marker_deltas, shapes);
  std::vector<ArkitShapeIdentifiability> out;
  for (std::size_t j = 0; j < shapes.size(); ++j) {
    std::vector<int> others;
    for (std::size_t k = 0; k < shapes.size(); ++k)
      if (k != j) others.push_back(static_cast<int>(k));
    const Eigen::MatrixXd rest = Columns(d, others);
    const Eigen::VectorXd column = d.col(Eigen::Index(j));
    const Eigen::VectorXd fit = rest * rest.colPivHouseholderQr().solve(column);
    out.push_back({ArkitShapeNames()[shapes[j]], column.norm(), (column - fit).norm()});
  }
  return out;
}

ArkitSolver::ArkitSolver(const ArkitRig& rig, const std::vector<std::string>& source_marker_names,
                         const Eigen::VectorXd& source_rest_markers, const ArkitSolveOptions& options)
    : options_(options) {
  const std::string place = "ARKit rig '" + rig.name + "'";
  if (source_rest_markers.size() != 3 * static_cast<Eigen::Index>(source_marker_names.size()))
    throw InputError("", place, "the source rest has " + std::to_string(source_rest_markers.size()) +
                                    " coordinates for " + std::to_string(source_marker_names.size()) + " markers");
  if (!source_rest_markers.allFinite()) throw InputError("", place, "the source rest markers are not finite");
  std::map<std::string, int> source_of;
  for (std::size_t i = 0; i < source_marker_names.size(); ++i) source_of[source_marker_names[i]] = static_cast<int>(i);
  std::vector<Eigen::Index> rig_rows;
  for (std::size_t m = 0; m < rig.marker_names.size(); ++m) {
    const auto it = source_of.find(rig.marker_names[m]);
    if (it == source_of.end()) continue;
    source_index_.push_back(it->second);
    fitted_names_.push_back(rig.marker_names[m]);
    for (int k = 0; k < 3; ++k) rig_rows.push_back(3 * Eigen::Index(m) + k);
  }
  if (source_index_.size() < 3)
    throw InputError("", place, "shares " + std::to_string(source_index_.size()) +
                                    " face markers with the driving face by name; at least 3 are needed");
  const Eigen::MatrixXd rows = rig.marker_deltas(rig_rows, Eigen::all);
  solved_ = SolvableShapes(rig, rows, options.min_marker_delta_mm);
  d_ = Columns(rows, solved_);
  source_rest_.resize(3 * static_cast<Eigen::Index>(source_index_.size()));
  for (std::size_t i = 0; i < source_index_.size(); ++i)
    source_rest_.segment<3>(3 * Eigen::Index(i)) = source_rest_markers.segment<3>(3 * Eigen::Index(source_index_[i]));
  const Eigen::Index n = d_.cols();
  h_first_ = d_.transpose() * d_ + options.ridge * Eigen::MatrixXd::Identity(n, n);
  h_smooth_ = h_first_ + options.smoothness * Eigen::MatrixXd::Identity(n, n);
  for (const auto& [a, b] : ArkitOpposedShapePairs()) {
    const auto ja = std::find(solved_.begin(), solved_.end(), ArkitShapeIndex(a));
    const auto jb = std::find(solved_.begin(), solved_.end(), ArkitShapeIndex(b));
    if (ja != solved_.end() && jb != solved_.end())
      opposed_.push_back({Eigen::Index(ja - solved_.begin()), Eigen::Index(jb - solved_.begin())});
  }
  Reset();
}

void ArkitSolver::Reset() {
  previous_ = Eigen::VectorXd::Zero(d_.cols());
  bound_.assign(static_cast<std::size_t>(d_.cols()), -1);
  has_previous_ = false;
}

std::vector<std::string> ArkitSolver::SolvedShapes() const {
  std::vector<std::string> names;
  for (int s : solved_) names.push_back(ArkitShapeNames()[s]);
  return names;
}

std::vector<std::string> ArkitSolver::FittedMarkers() const { return fitted_names_; }

Eigen::VectorXd ArkitSolver::Solve(const Eigen::VectorXd& source_markers, double* rms_mm, double* max_mm) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Index k = static_cast<Eigen::Index>(source_index_.size());
  Eigen::VectorXd d(3 * k);
  std::vector<bool> present(static_cast<std::size_t>(k));
  int present_count = 0;
  for (Eigen::Index i = 0; i < k; ++i) {
    const Eigen::Index from = 3 * Eigen::Index(source_index_[i]);
    present[i] = from + 2 < source_markers.size() && source_markers.segment<3>(from).allFinite();
    d.segment<3>(3 * i) = present[i] ? Eigen::Vector3d(source_markers.segment<3>(from) - source_rest_.segment<3>(3 * i))
                                     : Eigen::Vector3d::Zero();
    present_count += present[i];
  }
  Eigen::VectorXd weights = Eigen::VectorXd::Zero(kArkitShapeCount);
  if (present_count < 3) {
    for (std::size_t j = 0; j < solved_.size(); ++j) weights(solved_[j]) = previous_(Eigen::Index(j));
    if (rms_mm) *rms_mm = nan;
    if (max_mm) *max_mm = nan;
    last_iterations_ = last_nodes_ = last_rounds_ = 0;
    return weights;
  }
  const double lambda = has_previous_ ? options_.smoothness : 0.0;
  Eigen::MatrixXd dp = d_;  // the deltas of the present markers (rows of missing ones zero)
  const bool gaps = present_count < k;
  for (Eigen::Index i = 0; i < k && gaps; ++i)
    if (!present[i]) dp.middleRows<3>(3 * i).setZero();
  Eigen::MatrixXd h_gaps;
  if (gaps) h_gaps = dp.transpose() * dp + (options_.ridge + lambda) * Eigen::MatrixXd::Identity(d_.cols(), d_.cols());
  const Eigen::MatrixXd& h = gaps ? h_gaps : (has_previous_ ? h_smooth_ : h_first_);
  // Scaled lasso: minimise F(w)/σ + nσ + κ Σw over w and σ > 0 (n fitted coordinates, F the
  // quadratic terms plus the opposition), by turns: for σ fixed, w minimises F + κσ Σw (γ = κσ is
  // linear on w ≥ 0, in ½wᵀHw − gᵀw it lowers g by γ/2); for w fixed, σ = √(F/n).
  const Eigen::VectorXd g = dp.transpose() * d + lambda * previous_;
  const double n = 3.0 * present_count;
  last_iterations_ = 0;
  last_nodes_ = 0;
  Best best;
  best.x = previous_;
  best.bound = bound_;
  double gamma = 0.0;  // the first turn without the L1 term gives σ's starting value
  for (last_rounds_ = 1;; ++last_rounds_) {
    const Eigen::VectorXd start = best.x;
    const std::vector<signed char> bound = best.bound;
    best = Best{};
    Branch(h, g.array() - 0.5 * gamma, std::vector<signed char>(opposed_.size(), -1), start, bound, best);
    const double misfit = (dp * best.x - d).squaredNorm() + lambda * (best.x - previous_).squaredNorm() +
                          options_.ridge * best.x.squaredNorm() + options_.opposition * Coactivation(best.x);
    const double next = options_.sparsity * std::sqrt(std::max(misfit, 0.0) / n);
    if (std::abs(next - gamma) <= 1e-3 * next + 1e-12 || last_rounds_ == kMaxScaleRounds) break;
    gamma = next;
  }
  const Eigen::VectorXd w = best.x;
  bound_ = best.bound;
  previous_ = w;
  has_previous_ = true;
  for (std::size_t j = 0; j < solved_.size(); ++j) weights(solved_[j]) = w(Eigen::Index(j));
  const Eigen::VectorXd residual = dp * w - d;
  double sum = 0.0, largest = 0.0;
  for (Eigen::Index i = 0; i < k; ++i)
    if (present[i]) {
      const double e = residual.segment<3>(3 * i).norm();
      sum += e * e;
      largest = std::max(largest, e);
    }
  if (rms_mm) *rms_mm = std::sqrt(sum / present_count);
  if (max_mm) *max_mm = largest;
  return weights;
}

double ArkitSolver::Coactivation(const Eigen::VectorXd& x) const {
  double sum = 0.0;
  for (const auto& [a, b] : opposed_) sum += std::min(x(a), x(b));
  return sum;
}

/// min F(x) = ½xᵀHx − gᵀx + ρ/2 Σ_pairs min(x_a, x_b) over the box. min(x_a, x_b) is the least of
/// x_a and x_b, so min F = min over the choice s (a or b) per pair of the convex QPs with ρ/2 added
/// to the linear cost of x_s: branch and bound over those choices (Land & Doig 1960). A node fixes
/// the choice of some pairs; leaving the others' penalty out gives a lower bound for its subtree,
/// and its solution is also a feasible point (value F). A node whose unfixed pairs are not both
/// active has F ≤ its bound, so it is optimal in its subtree; else it branches on the pair whose
/// smaller weight is largest, penalising that smaller side first. Children warm-start from it.
void ArkitSolver::Branch(const Eigen::MatrixXd& h, const Eigen::VectorXd& g, std::vector<signed char> side,
                         const Eigen::VectorXd& start, std::vector<signed char> bound, Best& best) {
  ++last_nodes_;
  Eigen::VectorXd gn = g;
  for (std::size_t p = 0; p < opposed_.size(); ++p)
    if (side[p] >= 0) gn(side[p] == 0 ? opposed_[p].first : opposed_[p].second) -= 0.5 * options_.opposition;
  const Eigen::VectorXd x = SolveBox(h, gn, start, bound);
  const double lower = 0.5 * x.dot(h * x) - gn.dot(x);
  if (lower >= best.value) return;  // prune (the root never is: best.value starts at +∞)
  const double value = 0.5 * x.dot(h * x) - g.dot(x) + 0.5 * options_.opposition * Coactivation(x);
  int conflict = -1;
  double worst = kCoactive;
  for (std::size_t p = 0; p < opposed_.size(); ++p) {
    const double common = std::min(x(opposed_[p].first), x(opposed_[p].second));
    if (side[p] < 0 && common > worst) worst = common, conflict = static_cast<int>(p);
  }
  if (value < best.value) best = {x, bound, value};
  if (conflict < 0 || options_.opposition <= 0.0) return;
  const bool a_smaller = x(opposed_[conflict].first) <= x(opposed_[conflict].second);
  for (int choice : {a_smaller ? 0 : 1, a_smaller ? 1 : 0}) {
    side[conflict] = static_cast<signed char>(choice);
    Branch(h, g, side, x, bound, best);
  }
}

/// min ½ xᵀHx − gᵀx over 0 ≤ x ≤ 1 by a primal active set: solve for the free variables with the
/// bound ones fixed; step to the first bound the step crosses and fix it there; at the face's
/// minimum release the bound variable whose multiplier has the wrong sign; stop when none has.
/// H is positive definite (μ > 0), so each face's minimum is unique and the method terminates.
Eigen::VectorXd ArkitSolver::SolveBox(const Eigen::MatrixXd& h, const Eigen::VectorXd& g, const Eigen::VectorXd& start,
                                      std::vector<signed char>& bound) {
  const Eigen::Index n = h.rows();
  Eigen::VectorXd x = start.cwiseMax(0.0).cwiseMin(1.0);
  for (Eigen::Index i = 0; i < n; ++i) x(i) = bound[i] < 0 ? 0.0 : bound[i] > 0 ? 1.0 : x(i);
  const double tolerance = 1e-10 * (1.0 + g.cwiseAbs().maxCoeff() + h.diagonal().maxCoeff());
  const int max_iterations = 10 * static_cast<int>(n) + 20;
  std::vector<Eigen::Index> free, fixed;
  int iteration = 0;
  for (; iteration < max_iterations; ++iteration) {
    free.clear();
    fixed.clear();
    for (Eigen::Index i = 0; i < n; ++i) (bound[i] == 0 ? free : fixed).push_back(i);
    bool blocked = false;
    if (!free.empty()) {
      const Eigen::VectorXd rhs = g(free) - h(free, fixed) * x(fixed);
      const Eigen::VectorXd y = h(free, free).llt().solve(rhs);
      double alpha = 1.0;
      Eigen::Index blocking = -1;
      for (std::size_t j = 0; j < free.size(); ++j) {
        const double from = x(free[j]), to = y(Eigen::Index(j));
        if (to < 0.0 && from - to > 0.0 && from / (from - to) < alpha) alpha = from / (from - to), blocking = Eigen::Index(j);
        if (to > 1.0 && to - from > 0.0 && (1.0 - from) / (to - from) < alpha)
          alpha = (1.0 - from) / (to - from), blocking = Eigen::Index(j);
      }
      for (std::size_t j = 0; j < free.size(); ++j)
        x(free[j]) = std::clamp(x(free[j]) + alpha * (y(Eigen::Index(j)) - x(free[j])), 0.0, 1.0);
      if (blocking >= 0) {
        const Eigen::Index i = free[blocking];
        bound[i] = y(blocking) < 0.0 ? -1 : 1;
        x(i) = bound[i] < 0 ? 0.0 : 1.0;
        blocked = true;
      }
    }
    if (blocked) continue;
    // At the minimum of this face: a bound variable may leave when the gradient points inwards.
    const Eigen::VectorXd gradient = h * x - g;
    Eigen::Index release = -1;
    double worst = tolerance;
    for (Eigen::Index i : fixed) {
      const double pull = bound[i] < 0 ? -gradient(i) : gradient(i);
      if (pull > worst) worst = pull, release = i;
    }
    if (release < 0) break;
    bound[release] = 0;
  }
  last_iterations_ += iteration + 1;
  return x;
}

}  // namespace viaface::face
