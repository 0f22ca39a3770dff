// The linear face-to-acoustics model (Yehia, Rubin & Vatikiotis-Bateson 1998): face-marker
// positions (head motion removed) with a few frames of context → [LSP, log RMS] per frame, by
// ridge regression on standardised, optionally PCA-reduced inputs, λ chosen by cross-validation.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace viaface::acoustics {

/// One training or evaluation utterance: inputs F × D (face markers, mm; NaN gaps) and outputs
/// F × P (speech parameters), frame-aligned.
struct FaceAcousticUtterance {
  std::string id;
  Eigen::MatrixXd inputs;
  Eigen::MatrixXd outputs;
};

struct FaceAcousticOptions {
  int context_frames = 2;          // frames of context either side (inputs stacked over 2k+1 frames)
  int input_components = 0;        // PCA components of the standardised stacked inputs (0 = keep all)
  std::vector<double> ridge_grid{1e-4, 1e-3, 1e-2, 1e-1, 1, 10, 100, 1000};  // λ relative to trace/D
  int folds = 5;                   // cross-validation folds over utterances
};

/// The fitted model. Invariant: sizes agree (input names D, output names P, maps).
class FaceAcousticModel {
 public:
  /// Frames with any NaN in their context window are dropped (counted in *dropped_frames).
  /// Throws InputError(name, …) for no utterances, mismatched sizes, fewer usable frames than
  /// parameters.
  static FaceAcousticModel Train(const std::vector<FaceAcousticUtterance>& utterances,
                                 const std::vector<std::string>& input_names,
                                 const std::vector<std::string>& output_names,
                                 const FaceAcousticOptions& options = {}, int* dropped_frames = nullptr);

  /// outputs F × P for inputs F × D (context at the edges: the edge frame repeated; NaN inputs
  /// are replaced by the training mean, so the output is always finite).
  Eigen::MatrixXd Predict(const Eigen::MatrixXd& inputs) const;

  const std::vector<std::string>& input_names() const { return input_names_; }
  const std::vector<std::string>& output_names() const { return output_names_; }
  const FaceAcousticOptions& options() const { return options_; }
  double ridge_lambda() const { return lambda_; }
  /// Provenance recorded by the trainer's caller (corpus, split seed, held-out ids, marker set).
  std::string metadata_json;

  /// .acm file: magic "VIAFACM1", u32 version, JSON header (names, options, λ, metadata), float64
  /// matrices, CRC-32. Load refuses another version or a bad CRC naming the file and byte.
  void Save(const std::filesystem::path& path) const;
  static FaceAcousticModel Load(const std::filesystem::path& path);

 private:
  std::vector<std::string> input_names_, output_names_;
  FaceAcousticOptions options_;
  double lambda_ = 0;
  Eigen::VectorXd input_mean_, input_scale_, output_mean_, output_scale_;
  Eigen::MatrixXd projection_;  // stacked standardised inputs → components (or identity)
  Eigen::MatrixXd weights_;     // (components + 1) × P, last row the bias
};

/// Percent variance explained, 100 · (1 − residual variance / variance), per output and overall
/// (over the pooled frames), and Pearson correlation per output.
struct VarianceExplained {
  std::vector<std::string> names;
  Eigen::VectorXd percent, correlation;
  double overall_percent = 0;
  int frames = 0;
};
VarianceExplained EvaluatePrediction(const std::vector<Eigen::MatrixXd>& predicted,
                                     const std::vector<Eigen::MatrixXd>& actual,
                                     const std::vector<std::string>& names);

}  // namespace viaface::acoustics
