// The linear face-to-acoustics model (Yehia, Rubin & Vatikiotis-Bateson 1998): face-marker
// positions (head motion removed) with a few frames of context → [LSP, log RMS] per frame, by
// ridge regression on standardised, optionally PCA-reduced inputs, λ chosen by cross-validation.
// docs/acoustics.md describes the estimator and the .acm file byte by byte.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace viaface::acoustics {

/// The .acm format this build writes and reads (the binary container, kind "ACOUSTIC"); part of
/// the default acoustic model's cache key, so a new format rebuilds the cached one.
inline constexpr std::uint32_t kFaceAcousticModelFileVersion = 2;

/// One training or evaluation utterance: inputs F × D (face markers, mm; NaN gaps) and outputs
/// F × P (speech parameters), frame-aligned.
struct FaceAcousticUtterance {
  std::string id;
  Eigen::MatrixXd inputs;
  Eigen::MatrixXd outputs;
};

struct FaceAcousticOptions {
  int context_frames = 2;    // frames of context either side (inputs stacked over 2k+1 frames), ≥ 0
  int input_components = 0;  // PCA components of the standardised stacked inputs (0 = keep all)
  std::vector<double> ridge_grid{1e-4, 1e-3, 1e-2, 1e-1, 1, 10, 100, 1000};  // λ relative to trace/D, > 0
  int folds = 5;  // cross-validation folds over utterances (≥ 2 unless the grid has one λ)
};

/// What Train did, kept in the model and its file.
struct FaceAcousticTrainingSummary {
  int utterances = 0;
  int frames_used = 0, frames_dropped = 0;  // dropped: NaN in the context window or the outputs
  int stacked_inputs = 0;                   // D · (2 · context_frames + 1)
  int components = 0;                       // regression features (PCA components, or stacked_inputs)
  double input_variance_kept = 1;           // fraction of the standardised stacked input variance they keep
  int folds = 0;                            // 0: no cross-validation (a one-value grid)
  bool folds_by_utterance = true;           // false: fewer utterances than folds, contiguous frame blocks
  /// Per ridge_grid entry: the cross-validated mean squared error per frame and output, in units
  /// of each output's variance (so 1 − cv_error is the variance explained on held-out frames).
  std::vector<double> cv_error;
};

/// The fitted model. Invariant: sizes agree (input names D, output names P, maps).
class FaceAcousticModel {
 public:
  /// Frames with any NaN in their context window, or in their outputs, are dropped (counted in
  /// *dropped_frames and in the summary). Throws InputError(name, …) for no utterances,
  /// mismatched sizes, bad options, fewer than 2 usable frames. More regression parameters than
  /// frames is allowed: every λ is > 0, so the ridge solution is unique.
  static FaceAcousticModel Train(const std::vector<FaceAcousticUtterance>& utterances,
                                 const std::vector<std::string>& input_names,
                                 const std::vector<std::string>& output_names, const FaceAcousticOptions& options = {},
                                 int* dropped_frames = nullptr);

  /// outputs F × P for inputs F × D (context at the edges: the edge frame repeated; NaN or
  /// infinite inputs are replaced by the training mean, and standardised inputs are clamped to
  /// ±1000, so the output is always finite). Throws InputError when D is not the model's.
  Eigen::MatrixXd Predict(const Eigen::MatrixXd& inputs) const;

  const std::vector<std::string>& input_names() const { return input_names_; }
  const std::vector<std::string>& output_names() const { return output_names_; }
  const FaceAcousticOptions& options() const { return options_; }
  double ridge_lambda() const { return lambda_; }  // the chosen λ, relative (an entry of ridge_grid)
  const FaceAcousticTrainingSummary& training_summary() const { return summary_; }
  /// Provenance recorded by the trainer's caller (corpus, split seed, held-out ids, marker set).
  std::string metadata_json;

  /// .acm file (format 2): the binary container (base/binary_container.h), kind "ACOUSTIC"; JSON
  /// header (names, options, λ, summary, metadata), float64 arrays, CRC-32. Written atomically.
  /// Load refuses another version (format 1, magic "VIAFACM1", with how to retrain it), a bad
  /// checksum, inconsistent sizes or non-finite arrays, naming the file and the byte or field.
  void Save(const std::filesystem::path& path) const;
  static FaceAcousticModel Load(const std::filesystem::path& path);

 private:
  friend class FaceAcousticModelFile;
  void UpdateCombinedMap();

  std::vector<std::string> input_names_, output_names_;
  FaceAcousticOptions options_;
  FaceAcousticTrainingSummary summary_;
  double lambda_ = 0;
  Eigen::VectorXd input_mean_, input_scale_;    // D: per input column (raw units)
  Eigen::VectorXd output_mean_, output_scale_;  // P
  Eigen::MatrixXd projection_;  // stacked standardised inputs → features: D(2k+1) × K (identity without PCA)
  Eigen::MatrixXd weights_;     // (K + 1) × P, last row the bias; standardised outputs
  // Derived (not stored): outputs = output_mean_ + combined_ · z + combined_bias_, z the stacked
  // standardised inputs; P × D(2k+1) and P.
  Eigen::MatrixXd combined_;
  Eigen::VectorXd combined_bias_;
};

/// Percent variance explained, 100 · (1 − residual variance / variance), per output over the
/// pooled frames of all utterances, and Pearson correlation per output. Frames with a
/// non-finite value in `actual` or `predicted` are skipped. An output that is constant over the
/// frames has percent and correlation NaN and is left out of the overall figures.
struct VarianceExplained {
  std::vector<std::string> names;
  Eigen::VectorXd percent, correlation;
  /// The mean of `percent` over the outputs — the same as pooling the residuals of the outputs
  /// each in units of its own variance. The paper reports per-parameter figures; this is their
  /// average, so a high-variance parameter does not dominate.
  double overall_percent = 0;
  /// 100 · (1 − Σ residual / Σ variance) in raw units, pooled over the outputs (dominated by
  /// the outputs with the largest variance, e.g. log RMS against LSPs in radians).
  double pooled_raw_percent = 0;
  double mean_correlation = 0;
  int frames = 0;
};
VarianceExplained EvaluatePrediction(const std::vector<Eigen::MatrixXd>& predicted,
                                     const std::vector<Eigen::MatrixXd>& actual, const std::vector<std::string>& names);

}  // namespace viaface::acoustics
