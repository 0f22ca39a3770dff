// From a corpus on disk to a codex: training utterances, the head-motion stretch, provenance,
// and the cached default codexes.
#include "viaface/synth/codex_training.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>

#include "viaface/base/cached_artefact.h"
#include "viaface/base/error.h"
#include "viaface/codex/codex_file.h"
#include "viaface/corpus/absolute_orientation.h"
#include "viaface/corpus/corpus_stats.h"
#include "viaface/corpus/head_motion.h"
#include "viaface/synth/corpus_simulation.h"
#include "viaface/synth/viapoint_coding.h"

namespace viaface::synth {
namespace {

// Seconds over which two head-motion stretches are cross-faded where they meet.
constexpr double kHeadCrossFadeS = 0.5;
// The head pose measured from markers carries their noise as jitter (0.1 mm on markers a few cm
// apart is about 0.2 degrees from frame to frame). A Gaussian of this σ (half power at 2.6 Hz)
// removes it and keeps the head's own motion in speech, which is slow.
constexpr double kHeadSmoothingSigmaS = 0.05;

std::string UtterancePlace(const corpus::Corpus& corpus, int index) { return "utterance " + corpus.entry(index).id; }

// The phone tier of an utterance's labels as training phones, or a cause why there is none.
std::vector<codex::TrainingPhone> PhonesOf(const corpus::Labels& labels) {
  std::vector<codex::TrainingPhone> phones;
  if (const corpus::LabelTier* tier = corpus::FindPhoneTier(labels))
    for (const auto& label : tier->labels) phones.push_back({label.text, label.start_s, label.end_s});
  return phones;
}

struct LoadedUtterance {
  codex::TrainingUtterance training;
  ViaPointChannels channels;
};

LoadedUtterance LoadUtterance(const corpus::Corpus& corpus, int index, const CodexTrainingOptions& options) {
  corpus::UtteranceLoadOptions load;
  load.audio = false;
  corpus::Utterance utterance = corpus.LoadUtterance(index, load);
  const std::string file = corpus.dir().string(), place = UtterancePlace(corpus, index);
  if (!utterance.markers) throw InputError(file, place, "the utterance has no marker track");
  if (!utterance.labels) throw InputError(file, place, "the utterance has no labels (a phone tier is needed)");
  LoadedUtterance out;
  out.training.phones = PhonesOf(*utterance.labels);
  if (out.training.phones.empty())
    throw InputError(file, place, "its labels have no phone tier ('" + std::string(corpus::kPhoneTierName) + "')");
  ViaPointChannelOptions channel_options;
  channel_options.basis = options.basis;
  channel_options.model = options.model;
  out.channels = ChannelsFromTrack(*utterance.markers, file + ": " + place, channel_options);
  out.training.id = utterance.id;
  out.training.text = utterance.text;
  out.training.channels = out.channels.channels;
  out.training.rate_hz = out.channels.rate_hz;
  out.training.start_time_s = out.channels.start_time_s;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Head motion.

// The mean pose of a sequence: arithmetic mean translation, quaternion average rotation
// (Markley et al. 2007: the principal eigenvector of Σ q qᵀ, indifferent to the sign of q).
corpus::RigidTransform MeanPose(const std::vector<corpus::RigidTransform>& poses) {
  Eigen::Matrix4d scatter = Eigen::Matrix4d::Zero();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  for (const auto& pose : poses) {
    const Eigen::Quaterniond q(pose.rotation);
    const Eigen::Vector4d v = q.coeffs();
    scatter += v * v.transpose();
    translation += pose.translation;
  }
  corpus::RigidTransform mean;
  if (poses.empty()) return mean;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(scatter);
  const Eigen::Vector4d v = solver.eigenvectors().col(3);  // eigenvalues ascending
  mean.rotation = Eigen::Quaterniond(v(3), v(0), v(1), v(2)).normalized().toRotationMatrix();
  mean.translation = translation / static_cast<double>(poses.size());
  return mean;
}

// Every pose seen from the mean head frame: M⁻¹ ∘ P.
std::vector<corpus::RigidTransform> RelativeToMean(const std::vector<corpus::RigidTransform>& poses) {
  const corpus::RigidTransform inverse = MeanPose(poses).Inverse();
  std::vector<corpus::RigidTransform> out;
  out.reserve(poses.size());
  for (const auto& pose : poses) out.push_back(inverse.Compose(pose));
  return out;
}

Eigen::Matrix<double, 6, 1> PoseVector(const corpus::RigidTransform& pose) {
  Eigen::Matrix<double, 6, 1> v;
  v << pose.RotationVector(), pose.translation;
  return v;
}

// The head poses of one utterance (in the model's frame when the model has the track's head
// markers), relative to their mean; empty when the track has fewer than 3 head markers.
std::vector<corpus::RigidTransform> HeadPosesOf(const corpus::MarkerTrack& track, const face::FaceModel* model) {
  const auto head = track.IndicesWithRole(corpus::MarkerRole::kHead);
  if (head.size() < 3) return {};
  const corpus::HeadMotion motion = corpus::EstimateHeadMotion(track);
  std::vector<corpus::RigidTransform> poses = motion.pose;
  if (model != nullptr) {
    // Register the recording's head frame onto the model's head markers, as animate does, so the
    // motion is about the model's own axes: P_model = G ∘ P ∘ G⁻¹.
    std::map<std::string, int> model_index;
    for (int i : model->HeadMarkerIndices()) model_index[model->markers()[i].name] = i;
    const Eigen::VectorXd rest = model->MarkersOfShape(model->mean());
    std::vector<Eigen::Vector3d> from, to;
    for (std::size_t h = 0; h < head.size(); ++h) {
      const auto it = model_index.find(track.markers[head[h]].name);
      if (it == model_index.end() || !motion.reference_head_markers.col(h).allFinite()) continue;
      from.push_back(motion.reference_head_markers.col(h));
      to.push_back(rest.segment<3>(3 * it->second));
    }
    if (from.size() >= 3) {
      Eigen::Matrix3Xd a(3, from.size()), b(3, from.size());
      for (std::size_t i = 0; i < from.size(); ++i) a.col(i) = from[i], b.col(i) = to[i];
      const corpus::RigidTransform g = corpus::AbsoluteOrientation(a, b);
      const corpus::RigidTransform back = g.Inverse();
      for (auto& pose : poses) pose = g.Compose(pose.Compose(back));
    }
  }
  return RelativeToMean(poses);
}

// Appends `next` to `sequence`, cross-fading the last and first `fade` frames (a linear blend
// of rotation vectors and translations: the poses are within a few degrees of the identity).
void AppendCrossFaded(std::vector<Eigen::Matrix<double, 6, 1>>& sequence,
                      const std::vector<Eigen::Matrix<double, 6, 1>>& next, int fade) {
  fade = std::min({fade, static_cast<int>(sequence.size()) / 2, static_cast<int>(next.size()) / 2});
  const std::size_t overlap_start = sequence.size() - static_cast<std::size_t>(fade);
  for (int i = 0; i < fade; ++i) {
    const double w = (i + 0.5) / fade;
    sequence[overlap_start + i] = (1 - w) * sequence[overlap_start + i] + w * next[i];
  }
  sequence.insert(sequence.end(), next.begin() + fade, next.end());
}

// Gaussian smoothing of each of the 6 pose components (σ in frames), the kernel truncated at 3σ
// and renormalised at the ends of the stretch.
std::vector<Eigen::Matrix<double, 6, 1>> Smoothed(const std::vector<Eigen::Matrix<double, 6, 1>>& poses, double sigma) {
  const int n = static_cast<int>(poses.size()), half = static_cast<int>(std::ceil(3 * sigma));
  if (!(sigma > 0) || n < 2) return poses;
  std::vector<double> kernel(2 * half + 1);
  for (int k = -half; k <= half; ++k) kernel[k + half] = std::exp(-0.5 * k * k / (sigma * sigma));
  std::vector<Eigen::Matrix<double, 6, 1>> out(poses.size());
  for (int f = 0; f < n; ++f) {
    Eigen::Matrix<double, 6, 1> sum = Eigen::Matrix<double, 6, 1>::Zero();
    double weight = 0;
    for (int k = std::max(-half, -f); k <= std::min(half, n - 1 - f); ++k) {
      sum += kernel[k + half] * poses[f + k];
      weight += kernel[k + half];
    }
    out[f] = sum / weight;
  }
  return out;
}

codex::CodexHeadMotion CollectHeadMotion(const corpus::Corpus& corpus, const std::vector<int>& kept,
                                         const std::vector<double>& durations_s, const CodexTrainingOptions& options) {
  codex::CodexHeadMotion result;
  result.rate_hz = corpus.manifest().marker_rate_hz;
  if (!(options.head_motion_s > 0) || kept.empty()) return result;
  std::vector<int> order(kept.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return durations_s[a] > durations_s[b]; });

  std::vector<Eigen::Matrix<double, 6, 1>> sequence;
  corpus::UtteranceLoadOptions load;
  load.audio = load.labels = false;
  long wanted = -1;
  for (int k : order) {
    const corpus::Utterance utterance = corpus.LoadUtterance(kept[k], load);
    if (!utterance.markers) continue;
    const auto poses = HeadPosesOf(*utterance.markers, options.model);
    if (poses.empty()) continue;
    if (wanted < 0) {
      result.rate_hz = utterance.markers->rate_hz;
      wanted = std::max(1L, std::lround(options.head_motion_s * result.rate_hz));
    }
    std::vector<Eigen::Matrix<double, 6, 1>> vectors;
    for (const auto& pose : poses) vectors.push_back(PoseVector(pose));
    vectors = Smoothed(vectors, kHeadSmoothingSigmaS * result.rate_hz);
    AppendCrossFaded(sequence, vectors, static_cast<int>(std::lround(kHeadCrossFadeS * result.rate_hz)));
    if (static_cast<long>(sequence.size()) >= wanted) break;
  }
  if (sequence.empty()) return result;
  if (static_cast<long>(sequence.size()) > wanted) sequence.resize(wanted);

  // Centre the whole stretch once more (joins and the cut move its mean slightly).
  std::vector<corpus::RigidTransform> poses;
  for (const auto& v : sequence)
    poses.push_back(corpus::RigidTransform::FromRotationVector(v.head<3>(), v.tail<3>()));
  poses = RelativeToMean(poses);
  result.pose.resize(static_cast<Eigen::Index>(poses.size()), 6);
  for (std::size_t f = 0; f < poses.size(); ++f)
    result.pose.row(static_cast<Eigen::Index>(f)) = PoseVector(poses[f]).transpose();
  return result;
}

// ---------------------------------------------------------------------------------------------


std::string FolderName(const std::filesystem::path& dir) {
  std::error_code error;
  std::filesystem::path p = std::filesystem::weakly_canonical(dir, error);
  if (error) p = dir;
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

}  // namespace

codex::TrainingUtterance LoadTrainingUtterance(const corpus::Corpus& corpus, int index,
                                               const CodexTrainingOptions& options) {
  return LoadUtterance(corpus, index, options).training;
}

CodexTrainingOptions DefaultCodexTrainingOptions(const face::FaceModel& model) {
  CodexTrainingOptions options;
  options.basis = codex::ChannelBasis::kFaceCoefficients;
  options.model = &model;
  options.build.error_bound_mm = kDefaultCodexErrorBoundMm;
  options.build.refine_times = false;
  options.build.threads = 2;
  options.head_motion_s = 30.0;
  return options;
}

std::string DescribeCodexTrainingOptions(const CodexTrainingOptions& options) {
  char text[400];
  std::snprintf(text, sizeof text,
                "basis %s; error bound %.4g mm (worst-marker RMS); time refinement %s; smallest via-point "
                "interval %.4g s; phone names %s; head motion %.4g s",
                std::string(codex::ToString(options.basis)).c_str(), options.build.error_bound_mm,
                options.build.refine_times ? "on" : "off", options.build.min_interval_s,
                options.build.normalise_phone_names ? "normalised" : "as labelled", options.head_motion_s);
  std::string out = text;
  if (!options.exclude.empty()) {
    out += "; excluded " + std::to_string(options.exclude.size()) + ":";
    for (const auto& id : options.exclude) out += " " + id;
  }
  return out;
}

codex::Codex BuildCodexFromCorpus(const corpus::Corpus& corpus, const CodexTrainingOptions& options,
                                  codex::CodexBuildSummary* summary) {
  const std::string file = corpus.dir().string();
  const int n = corpus.utterance_count();
  std::set<int> excluded;
  for (const auto& id : options.exclude) {
    const int index = corpus.IndexOf(id);
    if (index < 0) throw InputError(file, "exclude", "the corpus has no utterance '" + id + "'");
    excluded.insert(index);
  }

  // A cheap first pass over the labels: which utterances can train, and how long each is.
  std::vector<int> kept;
  std::vector<double> durations_s;
  std::vector<std::string> notes;
  for (int i = 0; i < n; ++i) {
    if (excluded.count(i)) continue;
    const std::string& id = corpus.entry(i).id;
    if (!corpus.MarkersPath(i)) {
      notes.push_back(id + ": no marker track");
      continue;
    }
    const auto labels_path = corpus.LabelsPath(i);
    if (!labels_path) {
      notes.push_back(id + ": no labels");
      continue;
    }
    const auto phones = PhonesOf(corpus::ReadLabels(*labels_path));
    if (phones.empty()) {
      notes.push_back(id + ": no phone tier");
      continue;
    }
    kept.push_back(i);
    durations_s.push_back(phones.back().end_s - phones.front().start_s);
  }
  if (kept.empty())
    throw InputError(file, "", "no utterance has both markers and a phone tier" +
                                   std::string(excluded.empty() ? "" : " (after the exclusions)"));

  // What the channels are, from the first usable utterance (every utterance gives the same).
  const LoadedUtterance first = LoadUtterance(corpus, kept.front(), options);
  codex::CodexChannels channels;
  channels.basis = first.channels.header.basis;
  channels.model_name = first.channels.header.model_name;
  channels.model_fingerprint = first.channels.header.model_fingerprint;
  channels.channel_names = first.channels.header.channel_names;
  channels.marker_names = first.channels.marker_names;
  channels.output_map = first.channels.output_map;
  channels.output_offset = first.channels.output_offset;
  channels.rate_hz = first.channels.rate_hz;

  codex::CodexHeadMotion head_motion = CollectHeadMotion(corpus, kept, durations_s, options);

  const auto& manifest = corpus.manifest();
  codex::CodexProvenance provenance;
  provenance.corpus_kind = std::string(corpus::ToString(manifest.provenance.kind));
  provenance.corpus_generator = manifest.provenance.generator;
  provenance.corpus_version = manifest.provenance.version;
  provenance.corpus_seed = manifest.provenance.seed;
  provenance.corpus_source = FolderName(corpus.dir());
  if (!manifest.provenance.source.empty()) provenance.corpus_source += ": " + manifest.provenance.source;
  provenance.speaker = manifest.speaker;
  provenance.language = manifest.language;
  provenance.builder = std::string("viaface codex build ") + kCodexBuilderVersion;
  provenance.build_options = DescribeCodexTrainingOptions(options);

  // The builder asks for each utterance (from its worker threads) when it extracts it; the first
  // is already loaded.
  const int first_index = kept.front();
  const codex::TrainingSource source = [&](int k) {
    if (kept[k] == first_index) return first.training;
    return LoadTrainingUtterance(corpus, kept[k], options);
  };
  codex::CodexBuildSummary build_summary;
  codex::Codex result = codex::BuildCodex(static_cast<int>(kept.size()), source, std::move(channels),
                                          std::move(head_motion), std::move(provenance), options.build, &build_summary);
  if (summary != nullptr) {
    *summary = build_summary;
    summary->skipped += static_cast<int>(notes.size());
    summary->notes.insert(summary->notes.begin(), notes.begin(), notes.end());
  }
  return result;
}

std::filesystem::path CodexCacheDir() { return base::CacheDir("codex"); }

DefaultCodex EnsureDefaultCodex(const face::FaceModel& model, const std::string& language,
                                const std::function<void(const std::string& stage, int done, int total)>& progress) {
  if (language != "en" && language != "ja")
    throw UsageError("default codex: language '" + language + "': expected en or ja");
  DefaultCodex result;
  const DefaultCorpus corpora = EnsureDefaultCorpusWithProgress(model, progress);
  result.corpus_generated = corpora.generated;
  const std::filesystem::path corpus_dir = language == "en" ? corpora.en : corpora.ja;

  CodexTrainingOptions options = DefaultCodexTrainingOptions(model);
  const std::string key = std::string("viaface default codex\n") + corpora.root.filename().string() + "\n" +
                          language + "\n" + kCodexBuilderVersion + "\n" + std::to_string(codex::kCodexFileVersion) +
                          "\n" + FaceModelFingerprint(model) + "\n" + DescribeCodexTrainingOptions(options) + "\n";
  const std::filesystem::path path =
      CodexCacheDir() / ("default-" + language + "-" + base::KeyDigest(key) + ".codex");
  const base::CachedArtefact made = base::EnsureCachedArtefact(
      path,
      [&](const std::filesystem::path& temp) {
        if (progress) options.build.progress = [&progress](int done, int total) { progress("codex", done, total); };
        codex::WriteCodexFile(temp, BuildCodexFromCorpus(corpus::LoadCorpus(corpus_dir), options));
      },
      WaitReportedTo(progress));
  result.path = made.path;
  result.generated = made.built;
  return result;
}

}  // namespace viaface::synth
