// Via-point extraction: greedy insertion where the error is largest, positions by linear least
// squares (the minimum-jerk spline is linear in them), times refined by Ceres with the positions
// re-solved inside (variable projection, Golub & Pereyra 1973), then pruning.
#include "viaface/codex/via_point_extraction.h"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include "viaface/codex/min_jerk_spline.h"

namespace viaface::codex {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The error spec made concrete for C channels: which outputs form points and which channels
/// each point needs, so that presence and distances are computed without re-deriving them.
struct ErrorLayout {
  int channels = 0;
  int outputs = 0;  // O
  int per_point = 1;
  int points = 0;
  bool identity = true;
  Eigen::MatrixXd map;                              // O × C when !identity
  std::vector<std::vector<int>> point_channels;     // channels each point depends on

  ErrorLayout(const ErrorSpec& spec, int channel_count) : channels(channel_count) {
    identity = spec.output_map.size() == 0;
    if (!identity && spec.output_map.cols() != channel_count)
      throw std::invalid_argument("ErrorSpec: output map has " + std::to_string(spec.output_map.cols()) +
                                  " columns for " + std::to_string(channel_count) + " channels");
    outputs = identity ? channel_count : static_cast<int>(spec.output_map.rows());
    per_point = spec.channels_per_point;
    if (per_point < 1 || outputs % per_point != 0)
      throw std::invalid_argument("ErrorSpec: " + std::to_string(outputs) + " outputs are not points of " +
                                  std::to_string(per_point));
    if (!identity) map = spec.output_map;
    points = outputs / per_point;
    point_channels.resize(points);
    for (int p = 0; p < points; ++p) {
      for (int c = 0; c < channel_count; ++c) {
        bool needed = false;
        for (int o = p * per_point; o < (p + 1) * per_point; ++o)
          needed = needed || (identity ? o == c : map(o, c) != 0.0);
        if (needed) point_channels[p].push_back(c);
      }
    }
  }

  /// T × P: point p is measurable at frame f (all the channels it needs are present).
  Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic> Presence(const Eigen::MatrixXd& samples) const {
    Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic> present(samples.rows(), points);
    for (Eigen::Index f = 0; f < samples.rows(); ++f)
      for (int p = 0; p < points; ++p) {
        bool all = true;
        for (int c : point_channels[p]) all = all && std::isfinite(samples(f, c));
        present(f, p) = all;
      }
    return present;
  }

  /// T × O output differences W · (fit − samples), zero where a point is not present.
  Eigen::MatrixXd OutputDifference(const Eigen::MatrixXd& fit, const Eigen::MatrixXd& samples,
                                   const Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>& present) const {
    // Missing samples count as no difference; a non-finite fit where a sample is present stays
    // NaN and becomes an infinite distance below.
    Eigen::MatrixXd diff = fit - samples;
    for (Eigen::Index f = 0; f < diff.rows(); ++f)
      for (Eigen::Index c = 0; c < diff.cols(); ++c)
        if (!std::isfinite(samples(f, c))) diff(f, c) = 0.0;
    Eigen::MatrixXd out = identity ? diff : Eigen::MatrixXd(diff * map.transpose());
    for (Eigen::Index f = 0; f < out.rows(); ++f)
      for (int p = 0; p < points; ++p)
        if (!present(f, p)) out.block(f, p * per_point, 1, per_point).setZero();
    return out;
  }

  /// T × P distances (NaN where not present).
  Eigen::MatrixXd Distances(const Eigen::MatrixXd& out_diff,
                            const Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic>& present) const {
    Eigen::MatrixXd d(out_diff.rows(), points);
    for (Eigen::Index f = 0; f < out_diff.rows(); ++f)
      for (int p = 0; p < points; ++p)
        if (!present(f, p)) {
          d(f, p) = kNaN;
        } else {
          const double norm = out_diff.block(f, p * per_point, 1, per_point).norm();
          d(f, p) = std::isnan(norm) ? std::numeric_limits<double>::infinity() : norm;
        }
    return d;
  }
};

TrackError Summarise(const Eigen::MatrixXd& distances, ErrorMeasure measure, int frames_used) {
  TrackError e;
  const Eigen::Index points = distances.cols();
  e.per_point_rms = Eigen::VectorXd::Zero(points);
  e.per_point_max = Eigen::VectorXd::Zero(points);
  double total = 0.0;
  long count = 0;
  for (Eigen::Index p = 0; p < points; ++p) {
    double sum = 0.0, worst = 0.0;
    long n = 0;
    for (Eigen::Index f = 0; f < distances.rows(); ++f) {
      const double d = distances(f, p);
      if (std::isnan(d)) continue;
      sum += d * d;
      worst = std::max(worst, d);
      ++n;
    }
    e.per_point_rms[p] = n > 0 ? std::sqrt(sum / n) : 0.0;
    e.per_point_max[p] = worst;
    total += sum;
    count += n;
  }
  e.rms = count > 0 ? std::sqrt(total / count) : 0.0;
  e.max = points > 0 ? e.per_point_max.maxCoeff() : 0.0;
  e.worst = measure == ErrorMeasure::kRms ? (points > 0 ? e.per_point_rms.maxCoeff() : 0.0) : e.max;
  e.frames_used = frames_used;
  return e;
}

/// A trajectory reduced to its frames with at least one sample, with everything that does not
/// change while the via-point times do: the error layout, presence, and the grouping of the
/// least-squares problem by missing-sample pattern.
class FitProblem {
 public:
  FitProblem(const Eigen::MatrixXd& samples, double rate_hz, double start_time_s, const ErrorSpec& spec)
      : layout_(spec, static_cast<int>(samples.cols())), measure_(spec.measure) {
    if (!(rate_hz > 0)) throw std::invalid_argument("via points: rate must be positive");
    std::vector<int> kept;
    for (Eigen::Index f = 0; f < samples.rows(); ++f)
      if (samples.row(f).unaryExpr([](double x) { return std::isfinite(x) ? 1.0 : 0.0; }).sum() > 0)
        kept.push_back(static_cast<int>(f));
    times_.resize(static_cast<Eigen::Index>(kept.size()));
    samples_.resize(static_cast<Eigen::Index>(kept.size()), samples.cols());
    for (size_t r = 0; r < kept.size(); ++r) {
      times_[static_cast<Eigen::Index>(r)] = start_time_s + kept[r] / rate_hz;
      samples_.row(static_cast<Eigen::Index>(r)) = samples.row(kept[r]);
    }
    Prepare();
  }

  /// Samples (T × C, no frame wholly missing) at the given times, identity output map.
  FitProblem(Eigen::VectorXd times, Eigen::MatrixXd samples)
      : layout_(ErrorSpec{ErrorMeasure::kRms, 1, {}}, static_cast<int>(samples.cols())),
        measure_(ErrorMeasure::kRms),
        times_(std::move(times)),
        samples_(std::move(samples)) {
    Prepare();
  }

  /// For the time refinement, whose objective is the total squared output error: when no
  /// sample is missing in a present frame, that objective is invariant under an orthogonal
  /// change of output coordinates and blind to constants (the spline reproduces them), so it
  /// can be computed on the leading principal components of the centred outputs. Components
  /// left out hold at most `allowed_energy` of squared error. Markers move together, so a
  /// few components carry nearly everything and the Jacobian shrinks with them. Returns
  /// nullptr when samples are missing (then the full problem is used).
  std::unique_ptr<FitProblem> Compressed(double allowed_energy) const {
    if (groups_.size() != 1 || static_cast<int>(groups_.front().rows.size()) != frame_count()) return nullptr;
    Eigen::MatrixXd outputs = layout_.identity ? samples_ : Eigen::MatrixXd(samples_ * layout_.map.transpose());
    outputs.rowwise() -= outputs.colwise().mean();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(outputs, Eigen::ComputeThinV);
    const Eigen::VectorXd& sigma = svd.singularValues();
    int keep = static_cast<int>(sigma.size());
    double dropped = 0.0;
    while (keep > 1 && dropped + sigma[keep - 1] * sigma[keep - 1] <= allowed_energy) {
      dropped += sigma[keep - 1] * sigma[keep - 1];
      --keep;
    }
    if (keep >= outputs.cols()) return nullptr;
    return std::make_unique<FitProblem>(times_, Eigen::MatrixXd(outputs * svd.matrixV().leftCols(keep)));
  }

 private:
  void Prepare() {
    present_ = layout_.Presence(samples_);
    const int channels = static_cast<int>(samples_.cols());
    channel_mean_ = Eigen::VectorXd::Zero(channels);
    std::map<std::vector<bool>, std::vector<int>> by_mask;  // ordered: deterministic
    for (int c = 0; c < channels; ++c) {
      std::vector<bool> mask(static_cast<size_t>(frame_count()));
      double sum = 0.0;
      int n = 0;
      for (int f = 0; f < frame_count(); ++f) {
        mask[static_cast<size_t>(f)] = std::isfinite(samples_(f, c));
        if (mask[static_cast<size_t>(f)]) sum += samples_(f, c), ++n;
      }
      channel_mean_[c] = n > 0 ? sum / n : 0.0;
      by_mask[mask].push_back(c);
    }
    for (auto& [mask, chans] : by_mask) {
      Group g;
      for (int f = 0; f < frame_count(); ++f)
        if (mask[static_cast<size_t>(f)]) g.rows.push_back(f);
      g.channels = chans;
      g.samples.resize(static_cast<Eigen::Index>(g.rows.size()), static_cast<Eigen::Index>(chans.size()));
      for (size_t r = 0; r < g.rows.size(); ++r)
        for (size_t c = 0; c < chans.size(); ++c)
          g.samples(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = samples_(g.rows[r], chans[c]);
      groups_.push_back(std::move(g));
    }
    // With an output map and channels missing in different frames, the weighted problem
    // couples the channels: solve it vectorised while that stays small (nC unknowns), else
    // per channel (exact when W has full column rank and no frame is partly missing).
    coupled_ = !layout_.identity && groups_.size() > 1;
  }

 public:

  int frame_count() const { return static_cast<int>(times_.size()); }
  const Eigen::VectorXd& times() const { return times_; }
  int output_count() const { return layout_.outputs; }

  /// What a fit leaves behind for projecting changes onto what the positions cannot absorb.
  struct Factors {
    Eigen::MatrixXd basis;                                        // T × n
    std::vector<Eigen::MatrixXd> group_basis;                     // per group: its rows of basis
    std::vector<Eigen::LLT<Eigen::MatrixXd, Eigen::Lower>> llt;   // per group: of its normal matrix
    bool per_channel = false;  // false: the coupled solve was used (no projection)
  };

  /// Best positions (n × C) for the via-point times, and the fit at the frames (T × C).
  Eigen::MatrixXd FitPositions(const std::vector<double>& via_times, Eigen::MatrixXd* fit = nullptr,
                               Factors* factors = nullptr) const {
    const Eigen::MatrixXd basis = MinJerkBasis(via_times, times_);  // T × n
    const int n = static_cast<int>(via_times.size());
    const int channels = static_cast<int>(samples_.cols());
    Eigen::MatrixXd positions(n, channels);
    if (factors) *factors = Factors{};
    if (coupled_ && static_cast<long>(n) * channels <= kMaxCoupledUnknowns) {
      positions = SolveCoupled(basis);
    } else {
      if (factors) factors->per_channel = true;
      for (const Group& g : groups_) {
        const auto cols = static_cast<Eigen::Index>(g.channels.size());
        if (g.rows.empty()) {  // a channel never sampled: hold it at zero
          for (int c : g.channels) positions.col(c).setZero();
          continue;
        }
        Eigen::MatrixXd b(static_cast<Eigen::Index>(g.rows.size()), n);
        for (size_t r = 0; r < g.rows.size(); ++r) b.row(static_cast<Eigen::Index>(r)) = basis.row(g.rows[r]);
        Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(n, n);
        normal.selfadjointView<Eigen::Lower>().rankUpdate(b.transpose());
        Eigen::MatrixXd rhs = b.transpose() * g.samples;
        // A tiny ridge towards the channel mean keeps a via point with no samples near it (in
        // a gap) well defined without moving the others measurably.
        const double ridge = kRidge * (normal.diagonal().sum() / n + 1e-300);
        normal.diagonal().array() += ridge;
        for (Eigen::Index c = 0; c < cols; ++c) rhs.col(c).array() += ridge * channel_mean_[g.channels[c]];
        Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> llt(normal);
        const Eigen::MatrixXd solved = llt.solve(rhs);
        for (Eigen::Index c = 0; c < cols; ++c) positions.col(g.channels[c]) = solved.col(c);
        if (factors) {
          factors->group_basis.push_back(std::move(b));
          factors->llt.push_back(std::move(llt));
        }
      }
    }
    if (fit) *fit = basis * positions;
    if (factors) factors->basis = basis;
    return positions;
  }

  /// Derivative of the best fit (T × C) when the basis changes by d_basis (T × n) — positions
  /// re-solved (Golub & Pereyra 1973): with r = B P − S and N = BᵀB per channel group,
  ///   d(B P) = dB P − B N⁻¹ (Bᵀ dB P + dBᵀ r).
  /// After a coupled solve it is dB P alone, whose gradient is still exact (∂‖r‖²/∂P = 0).
  Eigen::MatrixXd FitDerivative(const Factors& factors, const Eigen::MatrixXd& positions, const Eigen::MatrixXd& fit,
                                const Eigen::MatrixXd& d_basis) const {
    Eigen::MatrixXd change = d_basis * positions;
    if (!factors.per_channel) return change;
    size_t index = 0;
    for (const Group& g : groups_) {
      if (g.rows.empty()) continue;
      const Eigen::MatrixXd& b = factors.group_basis[index];
      const auto& llt = factors.llt[index];
      ++index;
      const auto rows = static_cast<Eigen::Index>(g.rows.size());
      const auto cols = static_cast<Eigen::Index>(g.channels.size());
      Eigen::MatrixXd db(rows, d_basis.cols()), dbp(rows, cols), r(rows, cols);
      for (Eigen::Index i = 0; i < rows; ++i) {
        const int f = g.rows[static_cast<size_t>(i)];
        db.row(i) = d_basis.row(f);
        for (Eigen::Index c = 0; c < cols; ++c) {
          dbp(i, c) = change(f, g.channels[static_cast<size_t>(c)]);
          r(i, c) = fit(f, g.channels[static_cast<size_t>(c)]) - g.samples(i, c);
        }
      }
      const Eigen::MatrixXd absorbed = b * llt.solve(b.transpose() * dbp + db.transpose() * r);
      for (Eigen::Index i = 0; i < rows; ++i)
        for (Eigen::Index c = 0; c < cols; ++c)
          change(g.rows[static_cast<size_t>(i)], g.channels[static_cast<size_t>(c)]) -= absorbed(i, c);
    }
    return change;
  }

  /// Output differences (T × O, zero where not measurable) of a fit.
  Eigen::MatrixXd OutputDifference(const Eigen::MatrixXd& fit) const {
    return layout_.OutputDifference(fit, samples_, present_);
  }
  /// Outputs (T × O) of a change of the fit (T × C), zero where not measurable.
  Eigen::MatrixXd OutputDerivative(const Eigen::MatrixXd& change) const {
    Eigen::MatrixXd out = layout_.identity ? change : Eigen::MatrixXd(change * layout_.map.transpose());
    for (int f = 0; f < frame_count(); ++f)
      for (int p = 0; p < layout_.points; ++p)
        if (!present_(f, p)) out.block(f, p * layout_.per_point, 1, layout_.per_point).setZero();
    return out;
  }
  Eigen::MatrixXd Distances(const Eigen::MatrixXd& fit) const {
    return layout_.Distances(OutputDifference(fit), present_);
  }
  TrackError Error(const Eigen::MatrixXd& fit) const {
    return Summarise(Distances(fit), measure_, frame_count());
  }

 private:
  static constexpr double kRidge = 1e-10;
  static constexpr long kMaxCoupledUnknowns = 600;

  struct Group {
    std::vector<int> rows;      // frames where these channels are present
    std::vector<int> channels;  // channels sharing that pattern
    Eigen::MatrixXd samples;    // rows × channels
  };

  /// min Σ_f ‖W_f (Pᵀ b_f − s_f)‖² over vec(P), W_f = the rows of W measurable at frame f:
  /// normal matrix Σ_f (W_fᵀ W_f) ⊗ b_f b_fᵀ, frames grouped by their measurable outputs.
  Eigen::MatrixXd SolveCoupled(const Eigen::MatrixXd& basis) const {
    const int n = static_cast<int>(basis.cols());
    const int channels = static_cast<int>(samples_.cols());
    const int per_point = layout_.per_point;
    Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(n * channels, n * channels);
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, channels);  // vec() is the right-hand side
    std::map<std::vector<bool>, std::pair<Eigen::MatrixXd, Eigen::MatrixXd>> by_pattern;  // M_f, Σ b bᵀ
    for (int f = 0; f < frame_count(); ++f) {
      std::vector<bool> pattern(static_cast<size_t>(layout_.points));
      bool any = false;
      for (int p = 0; p < layout_.points; ++p) {
        pattern[static_cast<size_t>(p)] = present_(f, p);
        any = any || present_(f, p);
      }
      if (!any) continue;
      auto [it, inserted] = by_pattern.try_emplace(pattern);
      if (inserted) {
        Eigen::MatrixXd w = layout_.map;
        for (int p = 0; p < layout_.points; ++p)
          if (!pattern[static_cast<size_t>(p)]) w.middleRows(p * per_point, per_point).setZero();
        it->second.first = w.transpose() * w;
        it->second.second = Eigen::MatrixXd::Zero(n, n);
      }
      const Eigen::VectorXd b = basis.row(f).transpose();
      it->second.second += b * b.transpose();
      const Eigen::VectorXd s = samples_.row(f).transpose().unaryExpr([](double x) { return std::isfinite(x) ? x : 0.0; });
      rhs += b * (it->second.first * s).transpose();
    }
    for (const auto& [pattern, mg] : by_pattern) {
      const auto& [m, g] = mg;
      for (int c = 0; c < channels; ++c)
        for (int d = 0; d < channels; ++d)
          if (m(c, d) != 0.0) normal.block(c * n, d * n, n, n) += m(c, d) * g;
    }
    const double ridge = kRidge * (normal.diagonal().sum() / (n * channels) + 1e-300);
    normal.diagonal().array() += ridge;
    for (int c = 0; c < channels; ++c) rhs.col(c).array() += ridge * channel_mean_[c];
    Eigen::VectorXd x = normal.llt().solve(Eigen::Map<const Eigen::VectorXd>(rhs.data(), rhs.size()));
    return Eigen::Map<const Eigen::MatrixXd>(x.data(), n, channels);
  }

  ErrorLayout layout_;
  ErrorMeasure measure_;
  Eigen::VectorXd times_;    // T
  Eigen::MatrixXd samples_;  // T × C
  Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic> present_;  // T × P
  Eigen::VectorXd channel_mean_;
  std::vector<Group> groups_;
  bool coupled_ = false;
};

/// The refinement's cost over the interior times t_1…t_{n−2} (the ends stay): residuals are the
/// output differences of the best fit for those times (positions re-solved inside: variable
/// projection). The Jacobian is the variable-projection one (FitProblem::FitDerivative) with
/// the basis differentiated by central differences: one basis and a few products per time
/// rather than a full refit per perturbation.
class TimeCost : public ceres::CostFunction {
 public:
  TimeCost(const FitProblem& problem, std::vector<double> times) : problem_(problem), times_(std::move(times)) {
    set_num_residuals(problem.frame_count() * problem.output_count());
    mutable_parameter_block_sizes()->push_back(static_cast<int>(times_.size()) - 2);
  }

  std::vector<double> Times(const double* interior) const {
    std::vector<double> t = times_;
    std::copy(interior, interior + t.size() - 2, t.begin() + 1);
    return t;
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const std::vector<double> times = Times(parameters[0]);
    for (size_t i = 1; i < times.size(); ++i)
      if (!(times[i] > times[i - 1])) return false;  // cannot happen within the bounds
    Eigen::MatrixXd fit;
    FitProblem::Factors factors;
    const Eigen::MatrixXd positions = problem_.FitPositions(times, &fit, &factors);
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const int rows = num_residuals();
    const Eigen::MatrixXd diff = problem_.OutputDifference(fit);
    Eigen::Map<RowMajor>(residuals, diff.rows(), diff.cols()) = diff;
    if (jacobians == nullptr || jacobians[0] == nullptr) return true;
    const int m = static_cast<int>(times.size()) - 2;
    Eigen::Map<RowMajor> jacobian(jacobians[0], rows, m);
    for (int k = 0; k < m; ++k) {
      const size_t i = static_cast<size_t>(k + 1);
      const double step = 1e-4 * std::min(times[i] - times[i - 1], times[i + 1] - times[i]);
      std::vector<double> plus = times, minus = times;
      plus[i] += step;
      minus[i] -= step;
      const Eigen::MatrixXd d_basis =
          (MinJerkBasis(plus, problem_.times()) - MinJerkBasis(minus, problem_.times())) / (2 * step);
      const RowMajor out = problem_.OutputDerivative(problem_.FitDerivative(factors, positions, fit, d_basis));
      jacobian.col(k) = Eigen::Map<const Eigen::VectorXd>(out.data(), rows);
    }
    return true;
  }

 private:
  const FitProblem& problem_;
  std::vector<double> times_;
};

/// Ceres refinement of the interior times, positions re-solved inside. Each time is bounded to
/// the middle of its gaps less half the minimum interval, so that any point in the box keeps
/// the order and every gap ≥ min_interval; a few rounds re-centre the boxes so that a time can
/// travel further than half a gap.
std::vector<double> RefineTimes(const FitProblem& full, std::vector<double> times, double min_interval,
                                double current_squared_error) {
  const int n = static_cast<int>(times.size());
  if (n < 3) return times;
  const std::unique_ptr<FitProblem> compressed = full.Compressed(0.01 * current_squared_error);
  const FitProblem& problem = compressed ? *compressed : full;
  constexpr int kRounds = 1;
  double previous_cost = std::numeric_limits<double>::infinity();
  for (int round = 0; round < kRounds; ++round) {
    std::vector<double> interior(times.begin() + 1, times.end() - 1);
    auto* cost = new TimeCost(problem, times);
    ceres::Problem ceres_problem;
    ceres_problem.AddResidualBlock(cost, nullptr, interior.data());
    std::vector<int> held;  // times with no room (both gaps at the minimum) stay where they are
    for (int k = 0; k < n - 2; ++k) {
      const size_t i = static_cast<size_t>(k + 1);
      const double low = std::min(0.5 * (times[i - 1] + times[i] + min_interval), times[i]);
      const double high = std::max(0.5 * (times[i] + times[i + 1] - min_interval), times[i]);
      if (!(high - low > 1e-9 * min_interval)) {
        held.push_back(k);
        continue;
      }
      ceres_problem.SetParameterLowerBound(interior.data(), k, low);
      ceres_problem.SetParameterUpperBound(interior.data(), k, high);
    }
    if (static_cast<int>(held.size()) == n - 2) break;
    if (!held.empty()) ceres_problem.SetManifold(interior.data(), new ceres::SubsetManifold(n - 2, held));
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    options.num_threads = 1;
    options.max_num_iterations = 5;
    options.function_tolerance = 1e-5;
    options.parameter_tolerance = 1e-6;
    options.logging_type = ceres::SILENT;
    options.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &ceres_problem, &summary);
    times = cost->Times(interior.data());
    // Another round only while the boxes were what stopped it and it still pays.
    const bool moved_far = summary.final_cost < previous_cost * (1 - 1e-3);
    previous_cost = summary.final_cost;
    if (!moved_far || summary.iterations.size() <= 2) break;
  }
  return times;
}

struct Fit {
  std::vector<double> times;
  Eigen::MatrixXd positions;
  Eigen::MatrixXd fit;
  TrackError error;
};

Fit FitAt(const FitProblem& problem, std::vector<double> times) {
  Fit f;
  f.positions = problem.FitPositions(times, &f.fit);
  f.times = std::move(times);
  f.error = problem.Error(f.fit);
  return f;
}

}  // namespace

TrackError MeasureTrackError(const Eigen::MatrixXd& fit, const Eigen::MatrixXd& samples, const ErrorSpec& spec) {
  if (fit.rows() != samples.rows() || fit.cols() != samples.cols())
    throw std::invalid_argument("MeasureTrackError: fit is " + std::to_string(fit.rows()) + "×" +
                                std::to_string(fit.cols()) + ", samples " + std::to_string(samples.rows()) + "×" +
                                std::to_string(samples.cols()));
  const ErrorLayout layout(spec, static_cast<int>(samples.cols()));
  const auto present = layout.Presence(samples);
  int frames_used = 0;
  for (Eigen::Index f = 0; f < samples.rows(); ++f)
    if (samples.row(f).unaryExpr([](double x) { return std::isfinite(x) ? 1.0 : 0.0; }).sum() > 0) ++frames_used;
  return Summarise(layout.Distances(layout.OutputDifference(fit, samples, present), present), spec.measure,
                   frames_used);
}

Eigen::MatrixXd FitViaPointPositions(const Eigen::MatrixXd& samples, double rate_hz, double start_time_s,
                                     const std::vector<double>& times, const ErrorSpec& spec) {
  if (times.empty()) throw std::invalid_argument("FitViaPointPositions: no via-point times");
  const FitProblem problem(samples, rate_hz, start_time_s, spec);
  if (problem.frame_count() == 0) throw std::invalid_argument("FitViaPointPositions: no samples");
  return problem.FitPositions(times);
}

ExtractionResult ExtractViaPoints(const Eigen::MatrixXd& samples, double rate_hz, double start_time_s,
                                  const ExtractionOptions& options) {
  if (samples.rows() < 2) throw std::invalid_argument("ExtractViaPoints: fewer than 2 frames");
  if (!(rate_hz > 0)) throw std::invalid_argument("ExtractViaPoints: rate must be positive");
  if (!(options.error_bound > 0)) throw std::invalid_argument("ExtractViaPoints: error bound must be positive");
  const FitProblem problem(samples, rate_hz, start_time_s, options.error);
  const int frames = problem.frame_count();
  if (frames == 0) throw std::invalid_argument("ExtractViaPoints: no samples");
  const double bound = options.error_bound;
  const double min_interval = options.min_interval_s > 0 ? options.min_interval_s : 1.0 / rate_hz;
  const double tolerance = 1e-9 / rate_hz;
  const Eigen::VectorXd& t = problem.times();
  auto report = [&](const Fit& f) {
    if (options.progress) options.progress(static_cast<int>(f.times.size()), f.error.worst);
  };

  ExtractionResult result;
  std::vector<double> initial = {t[0]};
  if (frames > 1 && t[frames - 1] - t[0] >= min_interval - tolerance) initial.push_back(t[frames - 1]);
  Fit best = FitAt(problem, initial);
  report(best);

  // Greedy insertion at the frame where the error is largest (for RMS: where the worst
  // point's error is largest), among frames at least min_interval from every via point.
  while (best.error.worst > bound &&
         (options.max_via_points <= 0 || static_cast<int>(best.times.size()) < options.max_via_points)) {
    const Eigen::MatrixXd d = problem.Distances(best.fit);
    Eigen::Index worst_point = 0;
    if (options.error.measure == ErrorMeasure::kRms) best.error.per_point_rms.maxCoeff(&worst_point);
    int chosen = -1;
    double chosen_error = -1.0;
    for (int f = 0; f < frames; ++f) {
      double e = options.error.measure == ErrorMeasure::kRms ? d(f, worst_point) : kNaN;
      if (options.error.measure == ErrorMeasure::kMax)
        for (Eigen::Index p = 0; p < d.cols(); ++p)
          if (!std::isnan(d(f, p)) && !(e >= d(f, p))) e = d(f, p);
      if (std::isnan(e) || !(e > chosen_error)) continue;
      const auto next = std::lower_bound(best.times.begin(), best.times.end(), t[f]);
      const bool clear = (next == best.times.end() || *next - t[f] >= min_interval - tolerance) &&
                         (next == best.times.begin() || t[f] - *(next - 1) >= min_interval - tolerance);
      if (clear) chosen = f, chosen_error = e;
    }
    if (chosen < 0) break;  // no frame left to insert at
    std::vector<double> times = best.times;
    times.insert(std::lower_bound(times.begin(), times.end(), t[chosen]), t[chosen]);
    best = FitAt(problem, std::move(times));
    ++result.inserted;
    report(best);
  }

  // Refinement is accepted when it keeps the bound, or lowers the error when it was not met.
  auto refined = [&](const Fit& from) -> Fit {
    if (!options.refine_times || from.times.size() < 3) return from;
    const double squared = problem.OutputDifference(from.fit).squaredNorm();
    Fit f = FitAt(problem, RefineTimes(problem, from.times, min_interval, squared));
    const bool ok = f.error.worst <= bound || f.error.worst < from.error.worst;
    return ok ? f : from;
  };
  best = refined(best);

  // Pruning: remove the via point whose removal costs least while the bound still holds;
  // when the plain refit fails, give the cheapest candidate one refinement of its times.
  int refinements_left = 1;  // refinement costs far more than a refit: bound how often
  while (options.prune && best.error.worst <= bound && best.times.size() > 2) {
    Fit cheapest;
    bool have = false;
    for (size_t i = 1; i + 1 < best.times.size(); ++i) {
      std::vector<double> times = best.times;
      times.erase(times.begin() + static_cast<std::ptrdiff_t>(i));
      Fit candidate = FitAt(problem, std::move(times));
      if (!have || candidate.error.worst < cheapest.error.worst) cheapest = std::move(candidate), have = true;
    }
    if (!have) break;
    if (cheapest.error.worst > bound && refinements_left > 0) {
      --refinements_left;
      cheapest = refined(cheapest);
    }
    if (cheapest.error.worst > bound) break;
    best = std::move(cheapest);
    ++result.removed;
    report(best);
  }
  if (result.removed > 0) best = refined(best);

  result.via.times = best.times;
  result.via.positions = best.positions;
  result.error = best.error;
  result.within_bound = best.error.worst <= bound;
  return result;
}

}  // namespace viaface::codex
