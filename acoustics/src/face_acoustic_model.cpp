// The linear face-to-acoustics model: training by ridge regression with cross-validated λ,
// prediction, evaluation, and the .acm file.
//
// Training works on sufficient statistics rather than on the stacked data matrix: for each
// cross-validation fold it accumulates Σ x xᵀ, Σ x yᵀ, Σ y yᵀ of the augmented stacked inputs
// x = [x_{t−k} … x_{t+k}, 1] and the outputs y (both shifted by their global means first, so the
// sums do not lose precision to the ~100 mm offsets of the markers). Standardisation, PCA, the
// ridge solution and the held-out squared error are all functions of those moments, so an hour
// of 60 Hz frames with 5 × 54 stacked inputs costs a few (D(2k+1))² matrices instead of a copy of
// the stacked data per fold.
#include "viaface/acoustics/face_acoustic_model.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "viaface/base/binary_container.h"
#include "viaface/base/error.h"

namespace viaface::acoustics {
namespace {

using nlohmann::json;

/// Standardised inputs beyond this many standard deviations are clamped in Predict: far outside
/// any real motion, but it keeps every product finite whatever the input.
constexpr double kMaxZScore = 1000.0;

/// Sums over frames of the augmented stacked inputs (last entry 1) and the outputs, in
/// coordinates shifted by the global means. xx: (S+1) × (S+1), xy: (S+1) × P, yy: P × P;
/// xx(S, S) is the frame count.
struct Moments {
  Eigen::MatrixXd xx, xy, yy;

  Moments(Eigen::Index stacked, Eigen::Index outputs)
      : xx(Eigen::MatrixXd::Zero(stacked + 1, stacked + 1)),
        xy(Eigen::MatrixXd::Zero(stacked + 1, outputs)),
        yy(Eigen::MatrixXd::Zero(outputs, outputs)) {}
  double frames() const { return xx(xx.rows() - 1, xx.cols() - 1); }
  void Add(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
    xx.selfadjointView<Eigen::Lower>().rankUpdate(x.transpose());
    xy.noalias() += x.transpose() * y;
    yy.selfadjointView<Eigen::Lower>().rankUpdate(y.transpose());
  }
  /// rankUpdate fills the lower triangle only.
  void Symmetrise() {
    xx = xx.selfadjointView<Eigen::Lower>();
    yy = yy.selfadjointView<Eigen::Lower>();
  }
  Moments& operator+=(const Moments& o) {
    xx += o.xx, xy += o.xy, yy += o.yy;
    return *this;
  }
  Moments& operator-=(const Moments& o) {
    xx -= o.xx, xy -= o.xy, yy -= o.yy;
    return *this;
  }
};

/// A model fitted on one set of moments, for every λ of a grid: the standardisation and PCA
/// (shared) and the ridge solution through the eigendecomposition of the feature scatter, so
/// each λ costs one K × K product.
struct MomentFit {
  int inputs = 0, context = 0;
  Eigen::VectorXd input_mean, input_scale;    // D, shifted coordinates
  Eigen::VectorXd output_mean, output_scale;  // P, shifted coordinates
  Eigen::VectorXd stacked_inv_scale;          // S: 1 / input_scale tiled
  Eigen::MatrixXd projection;                 // S × K
  Eigen::VectorXd feature_mean;               // K: mean of the standardised features
  Eigen::MatrixXd eigvec;                     // K × K, eigenvectors of the feature scatter
  Eigen::VectorXd eigval;                     // K, its eigenvalues (≥ 0)
  Eigen::MatrixXd feature_output;             // K × P: centred cross scatter, standardised
  double trace_per_feature = 1;
  double variance_kept = 1;

  /// Ridge weights (K × P) and bias (P), standardised outputs, for λ relative to trace/K
  /// (Hoerl & Kennard 1970: W = (ZᵀZ + λI)⁻¹ ZᵀY on centred Z, Y; the bias is not penalised).
  void Solve(double lambda_relative, Eigen::MatrixXd* weights, Eigen::VectorXd* bias) const {
    const double lambda = lambda_relative * trace_per_feature;
    const Eigen::VectorXd inverse = (eigval.array() + lambda).inverse();
    *weights = eigvec * inverse.asDiagonal() * (eigvec.transpose() * feature_output);
    *bias = -weights->transpose() * feature_mean;
  }

  /// The prediction as an affine map of the shifted stacked inputs: ŷ = [G h] [x; 1] (P × (S+1)).
  Eigen::MatrixXd AffineMap(double lambda_relative) const {
    Eigen::MatrixXd w;
    Eigen::VectorXd b;
    Solve(lambda_relative, &w, &b);
    const Eigen::Index s = projection.rows();
    Eigen::MatrixXd map(output_mean.size(), s + 1);
    // G = diag(σ_y) Wᵀ Vᵀ diag(1/σ_x); h = μ_y + σ_y ⊙ (b − G' μ_x), μ_x the input mean tiled.
    Eigen::MatrixXd g = output_scale.asDiagonal() * (w.transpose() * projection.transpose());
    g = g * stacked_inv_scale.asDiagonal();
    Eigen::VectorXd tiled_mean(s);
    for (Eigen::Index j = 0; j < s; ++j) tiled_mean(j) = input_mean(j % inputs);
    map.leftCols(s) = g;
    map.col(s) = output_mean + output_scale.cwiseProduct(b) - g * tiled_mean;
    return map;
  }
};

/// Sign convention for eigenvectors: the entry of largest magnitude is positive (the first such
/// entry on ties), so the same data always give the same components.
void FixSigns(Eigen::MatrixXd& vectors) {
  for (Eigen::Index c = 0; c < vectors.cols(); ++c) {
    Eigen::Index best = 0;
    for (Eigen::Index r = 1; r < vectors.rows(); ++r) {
      if (std::abs(vectors(r, c)) > std::abs(vectors(best, c))) best = r;
    }
    if (vectors(best, c) < 0) vectors.col(c) = -vectors.col(c);
  }
}

/// Standard deviation, or 1 for a column that is constant (to rounding) so it stays at 0 after
/// standardisation instead of dividing by zero.
double ScaleOf(double variance, double reference_magnitude) {
  const double sd = std::sqrt(std::max(variance, 0.0));
  return sd > 1e-12 * std::max(1.0, reference_magnitude) ? sd : 1.0;
}

MomentFit FitMoments(const Moments& m, int inputs, int context, int components, const Eigen::VectorXd& shift_in,
                     const Eigen::VectorXd& shift_out) {
  MomentFit fit;
  fit.inputs = inputs;
  fit.context = context;
  const Eigen::Index s = m.xx.rows() - 1, p = m.xy.cols();
  const double n = m.frames();
  const Eigen::VectorXd stacked_mean = m.xx.col(s).head(s) / n;
  const Eigen::MatrixXd sxx = m.xx.topLeftCorner(s, s) - n * stacked_mean * stacked_mean.transpose();
  // Each input column is standardised by its own statistics over the centre frames; the lagged
  // copies share them (they differ only by the repeated edge frames).
  const Eigen::Index centre = static_cast<Eigen::Index>(context) * inputs;
  fit.input_mean = stacked_mean.segment(centre, inputs);
  fit.input_scale.resize(inputs);
  for (int d = 0; d < inputs; ++d) {
    fit.input_scale(d) = ScaleOf(sxx(centre + d, centre + d) / n, std::abs(shift_in(d)) + std::abs(fit.input_mean(d)));
  }
  fit.stacked_inv_scale.resize(s);
  Eigen::VectorXd standard_mean(s);
  for (Eigen::Index j = 0; j < s; ++j) {
    fit.stacked_inv_scale(j) = 1.0 / fit.input_scale(j % inputs);
    standard_mean(j) = (stacked_mean(j) - fit.input_mean(j % inputs)) * fit.stacked_inv_scale(j);
  }
  const Eigen::MatrixXd czz = fit.stacked_inv_scale.asDiagonal() * sxx * fit.stacked_inv_scale.asDiagonal();

  fit.output_mean = m.xy.row(s).transpose() / n;
  const Eigen::MatrixXd syy = m.yy - n * fit.output_mean * fit.output_mean.transpose();
  fit.output_scale.resize(p);
  for (Eigen::Index j = 0; j < p; ++j) {
    fit.output_scale(j) = ScaleOf(syy(j, j) / n, std::abs(shift_out(j)) + std::abs(fit.output_mean(j)));
  }
  const Eigen::MatrixXd sxy = m.xy.topRows(s) - n * stacked_mean * fit.output_mean.transpose();
  const Eigen::MatrixXd czy = fit.stacked_inv_scale.asDiagonal() * sxy * fit.output_scale.cwiseInverse().asDiagonal();

  Eigen::MatrixXd feature_scatter;
  if (components > 0 && components < s) {
    // PCA of the standardised stacked inputs (their covariance, eigenvalues descending).
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(czz);
    fit.projection = eig.eigenvectors().rightCols(components).rowwise().reverse();
    FixSigns(fit.projection);
    const double total = czz.trace();
    fit.variance_kept = total > 0 ? eig.eigenvalues().tail(components).sum() / total : 1.0;
    feature_scatter = fit.projection.transpose() * czz * fit.projection;
    fit.feature_output = fit.projection.transpose() * czy;
    fit.feature_mean = fit.projection.transpose() * standard_mean;
  } else {
    fit.projection = Eigen::MatrixXd::Identity(s, s);
    feature_scatter = czz;
    fit.feature_output = czy;
    fit.feature_mean = standard_mean;
  }
  const Eigen::Index k = feature_scatter.rows();
  const double trace = feature_scatter.trace();
  fit.trace_per_feature = trace > 0 ? trace / static_cast<double>(k) : 1.0;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(feature_scatter);
  fit.eigvec = eig.eigenvectors();
  fit.eigval = eig.eigenvalues().cwiseMax(0.0);  // rounding can leave −1e-15
  return fit;
}

/// Σ_p RSS_p / var_p of the affine map on the frames summed in `v` (shifted coordinates).
double HeldOutError(const Eigen::MatrixXd& map, const Moments& v, const Eigen::VectorXd& output_variance) {
  const Eigen::MatrixXd cross = map * v.xy;                   // P × P
  const Eigen::MatrixXd quad = map * v.xx * map.transpose();  // P × P
  double error = 0;
  for (Eigen::Index p = 0; p < map.rows(); ++p) {
    const double rss = std::max(0.0, v.yy(p, p) - 2 * cross(p, p) + quad(p, p));
    error += rss / output_variance(p);
  }
  return error;
}

void CheckOptions(const FaceAcousticOptions& o) {
  const auto fail = [](const std::string& cause) { throw InputError("", "face-acoustic model options", cause); };
  if (o.context_frames < 0 || o.context_frames > 1000) fail("context_frames must be in [0, 1000]");
  if (o.input_components < 0) fail("input_components must be ≥ 0 (0 keeps all)");
  if (o.ridge_grid.empty()) fail("ridge_grid is empty");
  for (double l : o.ridge_grid) {
    if (!(l > 0) || !std::isfinite(l)) fail("every ridge_grid value must be finite and > 0");
  }
  if (o.ridge_grid.size() > 1 && o.folds < 2) fail("cross-validation over the ridge grid needs folds ≥ 2");
}

/// Fills the stacked, shifted rows of the usable frames of one utterance (x: n × (S+1) with the
/// trailing 1, y: n × P).
void StackRows(const FaceAcousticUtterance& u, const std::vector<int>& rows, int context,
               const Eigen::VectorXd& shift_in, const Eigen::VectorXd& shift_out, Eigen::MatrixXd* x,
               Eigen::MatrixXd* y) {
  const Eigen::Index d = u.inputs.cols(), f = u.inputs.rows(), s = d * (2 * context + 1);
  x->resize(static_cast<Eigen::Index>(rows.size()), s + 1);
  y->resize(static_cast<Eigen::Index>(rows.size()), u.outputs.cols());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Eigen::Index r = static_cast<Eigen::Index>(i);
    for (int o = -context; o <= context; ++o) {
      const Eigen::Index t = std::clamp<Eigen::Index>(rows[i] + o, 0, f - 1);
      x->block(r, (o + context) * d, 1, d) = u.inputs.row(t) - shift_in.transpose();
    }
    (*x)(r, s) = 1.0;
    y->row(r) = u.outputs.row(rows[i]) - shift_out.transpose();
  }
}

}  // namespace

FaceAcousticModel FaceAcousticModel::Train(const std::vector<FaceAcousticUtterance>& utterances,
                                           const std::vector<std::string>& input_names,
                                           const std::vector<std::string>& output_names,
                                           const FaceAcousticOptions& options, int* dropped_frames) {
  CheckOptions(options);
  if (utterances.empty()) throw InputError("", "training data", "no utterances");
  const int d = static_cast<int>(input_names.size()), p = static_cast<int>(output_names.size());
  if (d == 0 || p == 0) throw InputError("", "training data", "the model needs at least one input and one output");
  const int k = options.context_frames;
  const Eigen::Index s = static_cast<Eigen::Index>(d) * (2 * k + 1);
  if (options.input_components > s) {
    throw InputError("", "face-acoustic model options",
                     "input_components " + std::to_string(options.input_components) +
                         " exceeds the stacked input dimension " + std::to_string(s));
  }

  // Usable frames: every input of the context window and every output finite.
  std::vector<std::vector<int>> usable(utterances.size());
  int dropped = 0, total = 0;
  for (std::size_t i = 0; i < utterances.size(); ++i) {
    const FaceAcousticUtterance& u = utterances[i];
    const std::string place = "utterance '" + u.id + "'";
    if (u.inputs.cols() != d) {
      throw InputError(
          "", place, "has " + std::to_string(u.inputs.cols()) + " input columns, the names give " + std::to_string(d));
    }
    if (u.outputs.cols() != p) {
      throw InputError(
          "", place,
          "has " + std::to_string(u.outputs.cols()) + " output columns, the names give " + std::to_string(p));
    }
    if (u.inputs.rows() != u.outputs.rows()) {
      throw InputError(
          "", place,
          std::to_string(u.inputs.rows()) + " input frames but " + std::to_string(u.outputs.rows()) + " output frames");
    }
    const int f = static_cast<int>(u.inputs.rows());
    std::vector<char> finite(f);
    for (int t = 0; t < f; ++t) finite[t] = u.inputs.row(t).allFinite();
    for (int t = 0; t < f; ++t) {
      bool ok = u.outputs.row(t).allFinite();
      for (int o = -k; o <= k && ok; ++o) ok = finite[std::clamp(t + o, 0, f - 1)];
      if (ok)
        usable[i].push_back(t);
      else
        ++dropped;
    }
    total += static_cast<int>(usable[i].size());
  }
  if (dropped_frames) *dropped_frames = dropped;
  const Eigen::Index features = options.input_components > 0 ? options.input_components : s;
  // Every λ of the grid is > 0, so the ridge solution is unique even with more regression
  // parameters than frames (a small corpus with a wide context window); cross-validation then
  // picks a λ large enough for the data there is. Two frames are the least that have a variance.
  if (total < 2) {
    throw InputError("", "training data",
                     std::to_string(total) + " usable frames (" + std::to_string(dropped) +
                         " dropped for NaN in the context window or the outputs); at least 2 are needed");
  }

  // Global means, so the moments are sums of small numbers.
  Eigen::VectorXd shift_in = Eigen::VectorXd::Zero(d), shift_out = Eigen::VectorXd::Zero(p);
  for (std::size_t i = 0; i < utterances.size(); ++i) {
    for (int t : usable[i]) {
      shift_in += utterances[i].inputs.row(t).transpose();
      shift_out += utterances[i].outputs.row(t).transpose();
    }
  }
  shift_in /= total;
  shift_out /= total;

  // Folds: utterance i → fold i mod k over the utterances that have usable frames, so that a
  // held-out utterance is never seen in training. With fewer such utterances than folds (one
  // long recording, say) that is impossible; the frames are then split into k contiguous
  // blocks instead, which keeps most neighbouring (correlated) frames on the same side.
  const bool cross_validate = options.ridge_grid.size() > 1;
  const int folds = cross_validate ? options.folds : 1;
  int speaking = 0;
  for (const auto& rows : usable) speaking += rows.empty() ? 0 : 1;
  const bool by_utterance = speaking >= folds;
  std::vector<Moments> fold_moments(folds, Moments(s, p));
  {
    int fold_of_utterance = 0;
    long long row_index = 0;
    Eigen::MatrixXd x, y;
    for (std::size_t i = 0; i < utterances.size(); ++i) {
      if (usable[i].empty()) continue;
      StackRows(utterances[i], usable[i], k, shift_in, shift_out, &x, &y);
      if (by_utterance) {
        fold_moments[fold_of_utterance++ % folds].Add(x, y);
      } else {
        Eigen::Index start = 0;
        const Eigen::Index n = x.rows();
        while (start < n) {
          const int fold = static_cast<int>((row_index + start) * folds / total);
          // Rows stay in this fold while (row · folds / total) is unchanged.
          const long long fold_end = ((static_cast<long long>(fold) + 1) * total + folds - 1) / folds;
          const Eigen::Index end = std::min<Eigen::Index>(n, static_cast<Eigen::Index>(fold_end - row_index));
          fold_moments[fold].Add(x.middleRows(start, end - start), y.middleRows(start, end - start));
          start = end;
        }
      }
      row_index += x.rows();
    }
  }
  Moments all(s, p);
  for (Moments& m : fold_moments) {
    m.Symmetrise();
    all += m;
  }

  FaceAcousticTrainingSummary summary;
  summary.utterances = static_cast<int>(utterances.size());
  summary.frames_used = total;
  summary.frames_dropped = dropped;
  summary.stacked_inputs = static_cast<int>(s);
  summary.components = static_cast<int>(features);
  summary.folds = cross_validate ? folds : 0;
  summary.folds_by_utterance = !cross_validate || by_utterance;

  std::size_t chosen = 0;
  if (cross_validate) {
    // The held-out error of each output in units of its variance over all frames.
    const MomentFit global = FitMoments(all, d, k, 0 /* scales only */, shift_in, shift_out);
    const Eigen::VectorXd output_variance = global.output_scale.array().square();
    std::vector<double> error(options.ridge_grid.size(), 0.0);
    double held_out_frames = 0;
    for (int f = 0; f < folds; ++f) {
      Moments train = all;
      train -= fold_moments[f];
      if (train.frames() < 1 || fold_moments[f].frames() < 1) continue;
      const MomentFit fit = FitMoments(train, d, k, options.input_components, shift_in, shift_out);
      for (std::size_t l = 0; l < options.ridge_grid.size(); ++l) {
        error[l] += HeldOutError(fit.AffineMap(options.ridge_grid[l]), fold_moments[f], output_variance);
      }
      held_out_frames += fold_moments[f].frames();
    }
    for (std::size_t l = 0; l < error.size(); ++l) {
      error[l] /= held_out_frames * p;
      if (error[l] < error[chosen]) chosen = l;
    }
    summary.cv_error = error;
  }

  FaceAcousticModel model;
  model.input_names_ = input_names;
  model.output_names_ = output_names;
  model.options_ = options;
  model.lambda_ = options.ridge_grid[chosen];
  const MomentFit fit = FitMoments(all, d, k, options.input_components, shift_in, shift_out);
  summary.input_variance_kept = fit.variance_kept;
  model.summary_ = summary;
  Eigen::MatrixXd w;
  Eigen::VectorXd b;
  fit.Solve(model.lambda_, &w, &b);
  model.input_mean_ = shift_in + fit.input_mean;
  model.input_scale_ = fit.input_scale;
  model.output_mean_ = shift_out + fit.output_mean;
  model.output_scale_ = fit.output_scale;
  model.projection_ = fit.projection;
  model.weights_.resize(w.rows() + 1, p);
  model.weights_.topRows(w.rows()) = w;
  model.weights_.row(w.rows()) = b.transpose();
  model.UpdateCombinedMap();
  return model;
}

void FaceAcousticModel::UpdateCombinedMap() {
  const Eigen::Index k = weights_.rows() - 1;
  combined_ = output_scale_.asDiagonal() * (weights_.topRows(k).transpose() * projection_.transpose());
  combined_bias_ = output_scale_.cwiseProduct(weights_.row(k).transpose());
}

Eigen::MatrixXd FaceAcousticModel::Predict(const Eigen::MatrixXd& inputs) const {
  const Eigen::Index d = input_mean_.size(), p = output_mean_.size();
  if (inputs.cols() != d) {
    throw InputError("", "face-acoustic prediction",
                     "the model takes " + std::to_string(d) + " inputs, got " + std::to_string(inputs.cols()));
  }
  const Eigen::Index f = inputs.rows();
  Eigen::MatrixXd z(f, d);
  for (Eigen::Index t = 0; t < f; ++t) {
    for (Eigen::Index j = 0; j < d; ++j) {
      const double v = inputs(t, j);
      z(t, j) = std::isfinite(v) ? std::clamp((v - input_mean_(j)) / input_scale_(j), -kMaxZScore, kMaxZScore) : 0.0;
    }
  }
  Eigen::MatrixXd out(f, p);
  out.rowwise() = (output_mean_ + combined_bias_).transpose();
  if (f == 0) return out;
  const int k = options_.context_frames;
  Eigen::MatrixXd shifted(f, d);
  for (int o = -k; o <= k; ++o) {
    for (Eigen::Index t = 0; t < f; ++t) shifted.row(t) = z.row(std::clamp<Eigen::Index>(t + o, 0, f - 1));
    out.noalias() += shifted * combined_.middleCols((o + k) * d, d).transpose();
  }
  return out;
}

VarianceExplained EvaluatePrediction(const std::vector<Eigen::MatrixXd>& predicted,
                                     const std::vector<Eigen::MatrixXd>& actual,
                                     const std::vector<std::string>& names) {
  const Eigen::Index p = static_cast<Eigen::Index>(names.size());
  if (predicted.size() != actual.size()) {
    throw InputError("", "evaluation",
                     std::to_string(predicted.size()) + " predicted utterances for " + std::to_string(actual.size()) +
                         " actual ones");
  }
  for (std::size_t u = 0; u < actual.size(); ++u) {
    if (actual[u].cols() != p || predicted[u].cols() != p || actual[u].rows() != predicted[u].rows()) {
      throw InputError("", "evaluation, utterance " + std::to_string(u),
                       "predicted " + std::to_string(predicted[u].rows()) + " × " +
                           std::to_string(predicted[u].cols()) + " and actual " + std::to_string(actual[u].rows()) +
                           " × " + std::to_string(actual[u].cols()) + " for " + std::to_string(p) + " names");
    }
  }
  const auto valid = [&](std::size_t u, Eigen::Index t) {
    return actual[u].row(t).allFinite() && predicted[u].row(t).allFinite();
  };
  // Two passes: means, then centred sums (no cancellation in Σy² − nȳ²).
  Eigen::VectorXd mean_a = Eigen::VectorXd::Zero(p), mean_p = Eigen::VectorXd::Zero(p);
  long long n = 0;
  for (std::size_t u = 0; u < actual.size(); ++u) {
    for (Eigen::Index t = 0; t < actual[u].rows(); ++t) {
      if (!valid(u, t)) continue;
      mean_a += actual[u].row(t).transpose();
      mean_p += predicted[u].row(t).transpose();
      ++n;
    }
  }
  VarianceExplained r;
  r.names = names;
  r.frames = static_cast<int>(n);
  r.percent = Eigen::VectorXd::Constant(p, std::numeric_limits<double>::quiet_NaN());
  r.correlation = r.percent;
  r.overall_percent = r.pooled_raw_percent = r.mean_correlation = std::numeric_limits<double>::quiet_NaN();
  if (n == 0) return r;
  mean_a /= static_cast<double>(n);
  mean_p /= static_cast<double>(n);
  Eigen::VectorXd ss_a = Eigen::VectorXd::Zero(p), ss_p = ss_a, cross = ss_a, rss = ss_a;
  for (std::size_t u = 0; u < actual.size(); ++u) {
    for (Eigen::Index t = 0; t < actual[u].rows(); ++t) {
      if (!valid(u, t)) continue;
      const Eigen::ArrayXd a = actual[u].row(t).transpose() - mean_a;
      const Eigen::ArrayXd q = predicted[u].row(t).transpose() - mean_p;
      const Eigen::ArrayXd e = actual[u].row(t).transpose() - predicted[u].row(t).transpose();
      ss_a.array() += a.square();
      ss_p.array() += q.square();
      cross.array() += a * q;
      rss.array() += e.square();
    }
  }
  double sum_percent = 0, sum_corr = 0, sum_rss = 0, sum_ss = 0;
  int counted = 0;
  for (Eigen::Index j = 0; j < p; ++j) {
    if (!(ss_a(j) > 0)) continue;
    r.percent(j) = 100.0 * (1.0 - rss(j) / ss_a(j));
    r.correlation(j) = ss_p(j) > 0 ? cross(j) / std::sqrt(ss_a(j) * ss_p(j)) : 0.0;
    sum_percent += r.percent(j);
    sum_corr += r.correlation(j);
    sum_rss += rss(j);
    sum_ss += ss_a(j);
    ++counted;
  }
  if (counted > 0) {
    r.overall_percent = sum_percent / counted;
    r.mean_correlation = sum_corr / counted;
    r.pooled_raw_percent = 100.0 * (1.0 - sum_rss / sum_ss);
  }
  return r;
}

// ------------------------------------------------------------------------------------------
// The .acm file (docs/acoustics.md has the layout): the binary container, kind "ACOUSTIC".

namespace {

constexpr std::array<base::LegacyMagic, 1> kLegacyFormats{{{"VIAFACM1", 1}}};
constexpr base::ContainerKind kAcousticModelKind{
    .tag = "ACOUSTIC",
    .what = "face-acoustic model",
    .version = kFaceAcousticModelFileVersion,
    .oldest_version = kFaceAcousticModelFileVersion,
    .rebuild_hint = "retrain it with `viaface acoustics train CORPUS -o FILE`; the default acoustic model rebuilds itself",
    .legacy = kLegacyFormats};
constexpr const char* kFormatName = "viaface face-acoustic model";

}  // namespace

/// Reads and writes FaceAcousticModel's private state.
class FaceAcousticModelFile {
 public:
  static void Save(const FaceAcousticModel& m, const std::filesystem::path& path);
  static FaceAcousticModel Load(const std::filesystem::path& path);

 private:
  static void ReadOptions(const base::HeaderFields& h, FaceAcousticOptions& o);
  static void ReadSummary(const base::HeaderFields& h, FaceAcousticTrainingSummary& s);
};

void FaceAcousticModelFile::Save(const FaceAcousticModel& m, const std::filesystem::path& path) {
  base::ContainerWriter arrays;
  arrays.AddVector("input_mean", m.input_mean_);
  arrays.AddVector("input_scale", m.input_scale_);
  arrays.AddVector("output_mean", m.output_mean_);
  arrays.AddVector("output_scale", m.output_scale_);
  arrays.AddMatrix("projection", m.projection_);
  arrays.AddMatrix("weights", m.weights_);
  const FaceAcousticTrainingSummary& s = m.summary_;
  json header = {
      {"format", kFormatName},
      {"input_names", m.input_names_},
      {"output_names", m.output_names_},
      {"options",
       {{"context_frames", m.options_.context_frames},
        {"input_components", m.options_.input_components},
        {"ridge_grid", m.options_.ridge_grid},
        {"folds", m.options_.folds}}},
      {"ridge_lambda", m.lambda_},
      {"summary",
       {{"utterances", s.utterances},
        {"frames_used", s.frames_used},
        {"frames_dropped", s.frames_dropped},
        {"stacked_inputs", s.stacked_inputs},
        {"components", s.components},
        {"input_variance_kept", s.input_variance_kept},
        {"folds", s.folds},
        {"folds_by_utterance", s.folds_by_utterance},
        {"cv_error", s.cv_error}}},
      {"metadata", m.metadata_json},
  };
  arrays.Write(path, kAcousticModelKind, std::move(header));
}

void FaceAcousticModelFile::ReadOptions(const base::HeaderFields& h, FaceAcousticOptions& o) {
  o.context_frames = h.Get<int>("context_frames");
  o.input_components = h.Get<int>("input_components");
  o.ridge_grid = h.Get<std::vector<double>>("ridge_grid");
  o.folds = h.Get<int>("folds");
}

void FaceAcousticModelFile::ReadSummary(const base::HeaderFields& h, FaceAcousticTrainingSummary& s) {
  s.utterances = h.Get<int>("utterances");
  s.frames_used = h.Get<int>("frames_used");
  s.frames_dropped = h.Get<int>("frames_dropped");
  s.stacked_inputs = h.Get<int>("stacked_inputs");
  s.components = h.Get<int>("components");
  s.input_variance_kept = h.Get<double>("input_variance_kept");
  s.folds = h.Get<int>("folds");
  s.folds_by_utterance = h.Get<bool>("folds_by_utterance");
  s.cv_error = h.Get<std::vector<double>>("cv_error");
}

FaceAcousticModel FaceAcousticModelFile::Load(const std::filesystem::path& path) {
  base::ContainerReader r(path, kAcousticModelKind);
  const base::HeaderFields h = r.Header();
  if (h.Get<std::string>("format") != kFormatName) h.Fail("format", std::string("is not '") + kFormatName + "'");
  FaceAcousticModel m;
  m.input_names_ = h.Get<std::vector<std::string>>("input_names");
  m.output_names_ = h.Get<std::vector<std::string>>("output_names");
  ReadOptions(h.Object("options"), m.options_);
  m.lambda_ = h.Get<double>("ridge_lambda");
  ReadSummary(h.Object("summary"), m.summary_);
  m.metadata_json = h.Get<std::string>("metadata");

  const Eigen::Index d = static_cast<Eigen::Index>(m.input_names_.size());
  const Eigen::Index p = static_cast<Eigen::Index>(m.output_names_.size());
  const int k = m.options_.context_frames;
  if (d == 0 || p == 0) h.Fail("input_names", "the model needs at least one input and one output");
  if (k < 0 || k > 1000) h.Fail("options.context_frames", "must be in [0, 1000]");
  const Eigen::Index stacked = d * (2 * k + 1);
  const Eigen::Index features = m.options_.input_components > 0 ? m.options_.input_components : stacked;
  if (m.options_.input_components < 0 || features > stacked) {
    h.Fail("options.input_components", "does not fit " + std::to_string(stacked) + " stacked inputs");
  }
  if (!(m.lambda_ > 0)) h.Fail("ridge_lambda", "must be > 0");

  const auto finite = [&r](const char* name, auto values) {
    if (!values.allFinite()) r.Fail(std::string("array '") + name + "'", "holds a NaN or infinite value");
    return values;
  };
  m.input_mean_ = finite("input_mean", r.ReadVector("input_mean", d));
  m.input_scale_ = finite("input_scale", r.ReadVector("input_scale", d));
  m.output_mean_ = finite("output_mean", r.ReadVector("output_mean", p));
  m.output_scale_ = finite("output_scale", r.ReadVector("output_scale", p));
  m.projection_ = finite("projection", r.ReadMatrix("projection", stacked, features));
  m.weights_ = finite("weights", r.ReadMatrix("weights", features + 1, p));
  if ((m.input_scale_.array() <= 0).any()) r.Fail("array 'input_scale'", "has a scale ≤ 0");
  if ((m.output_scale_.array() <= 0).any()) r.Fail("array 'output_scale'", "has a scale ≤ 0");
  r.Finish();
  m.UpdateCombinedMap();
  return m;
}

void FaceAcousticModel::Save(const std::filesystem::path& path) const { FaceAcousticModelFile::Save(*this, path); }

FaceAcousticModel FaceAcousticModel::Load(const std::filesystem::path& path) {
  return FaceAcousticModelFile::Load(path);
}

}  // namespace viaface::acoustics
