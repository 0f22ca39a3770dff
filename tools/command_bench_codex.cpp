// viaface bench codex: the accuracy evaluation of issue 5. Held-out utterances of a corpus are
// synthesised from their own phone timing through a codex built from the rest, and compared with
// the recorded face markers, against the two coarticulation baselines.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>

#include "bench_machine.h"
#include "commands.h"
#include "progress.h"
#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"
#include "viaface/codex/coarticulation_baselines.h"
#include "viaface/codex/codex.h"
#include "viaface/codex/codex_building.h"
#include "viaface/codex/unit_selection.h"
#include "viaface/corpus/corpus_manifest.h"
#include "viaface/corpus/corpus_stats.h"
#include "viaface/face/face_catalog.h"
#include "viaface/synth/codex_training.h"
#include "viaface/synth/corpus_simulation.h"
#include "viaface/synth/say.h"
#include "viaface/synth/viapoint_coding.h"

namespace viaface::tools {
// Named, not anonymous: the CLI is a unity build (tools/CMakeLists.txt), and there the helpers of
// several command files share one translation unit.
namespace bench_codex_command {

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

struct BenchCodexArgs {
  std::string corpus, face = "builtin", basis = "coefficients", csv;
  int holdout = 40;
  double error_mm = synth::kDefaultCodexErrorBoundMm;
  bool refine = false;
  int threads = 2;
};

// The lip markers: every marker whose name has LIP in it, and the mouth corners (the ends of
// the lip contour; the built-in set has LIP_UPPER, LIP_LOWER, LIP_UPPER_L/_R, LIP_LOWER_L/_R,
// MOUTH_CORNER_L/_R).
bool IsLipMarker(const std::string& name) {
  return name.find("LIP") != std::string::npos || name.find("MOUTH_CORNER") != std::string::npos;
}

// Held-out phones as synthesis targets: normalised names, gaps between labels filled with "pau",
// so the sequence is contiguous as the codex's selection wants it.
std::vector<codex::TargetPhone> TargetsOf(const std::vector<codex::TrainingPhone>& phones) {
  std::vector<codex::TargetPhone> targets;
  for (const auto& p : phones) {
    if (!(p.end_s > p.start_s)) continue;
    if (!targets.empty() && p.start_s > targets.back().end_s + 1e-6)
      targets.push_back({"pau", targets.back().end_s, p.start_s});
    const double start = targets.empty() ? p.start_s : targets.back().end_s;
    targets.push_back({codex::NormalisePhoneName(p.phone), start, p.end_s});
  }
  return targets;
}

// The lips in the bilabials: per /p b m/ phone of the held-out labels, the smallest distance
// between LIP_UPPER and LIP_LOWER over the frames inside it, per method and in the recording.
struct ClosureStats {
  std::vector<double> minima[4];  // codex, cohen-massaro, keyframe, recorded (mm)
};

// Adds the bilabials of one utterance. markers[k] holds method k's frames, its row g at recorded
// frame g + first[k]; recorded rows are frames of the recording (rate, start as given).
void AddClosures(ClosureStats& stats, const std::vector<codex::TargetPhone>& phones,
                 const Eigen::MatrixXd* const markers[4], const long first[4], int upper, int lower, double rate_hz,
                 double start_s) {
  for (const auto& p : phones) {
    if (p.phone != "p" && p.phone != "b" && p.phone != "m") continue;
    const long f0 = std::lround(std::ceil((p.start_s - start_s) * rate_hz - 1e-9));
    const long f1 = std::lround(std::ceil((p.end_s - start_s) * rate_hz - 1e-9));
    double smallest[4];
    bool complete = true;
    for (int k = 0; k < 4 && complete; ++k) {
      smallest[k] = std::numeric_limits<double>::infinity();
      for (long f = f0; f < f1; ++f) {
        const long g = f - first[k];
        if (g < 0 || g >= markers[k]->rows()) continue;
        const double d = (markers[k]->row(g).segment<3>(3 * upper) - markers[k]->row(g).segment<3>(3 * lower)).norm();
        if (std::isfinite(d)) smallest[k] = std::min(smallest[k], d);
      }
      complete = std::isfinite(smallest[k]);
    }
    if (!complete) continue;  // a phone outside some method's frames, or a gap in the recording
    for (int k = 0; k < 4; ++k) stats.minima[k].push_back(smallest[k]);
  }
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Per method and marker: the synthesised and recorded coordinates of every compared frame.
struct MarkerSeries {
  std::vector<double> synth[3], recorded[3];
  double squared_distance = 0;
  long frames = 0;
};

double Pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = a.size();
  if (n < 2) return std::nan("");
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < n; ++i) ma += a[i], mb += b[i];
  ma /= n, mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  if (!(saa > 0) || !(sbb > 0)) return std::nan("");
  return sab / std::sqrt(saa * sbb);
}

struct MarkerScore {
  double rms_mm = 0, r = 0;
  double r_axis[3] = {0, 0, 0};
  long frames = 0;
};

MarkerScore Score(const MarkerSeries& s) {
  MarkerScore out;
  out.frames = s.frames;
  out.rms_mm = s.frames > 0 ? std::sqrt(s.squared_distance / s.frames) : std::nan("");
  double sum = 0;
  int n = 0;
  for (int a = 0; a < 3; ++a) {
    out.r_axis[a] = Pearson(s.synth[a], s.recorded[a]);
    if (std::isfinite(out.r_axis[a])) sum += out.r_axis[a], ++n;
  }
  out.r = n > 0 ? sum / n : std::nan("");
  return out;
}

// A group's summary: RMS pooled over its markers' frames, r the mean of its markers' r.
MarkerScore Summary(const std::vector<MarkerSeries>& series, const std::vector<int>& markers) {
  MarkerScore out;
  double squared = 0, r = 0, axis[3] = {0, 0, 0};
  int with_r = 0;
  for (int m : markers) {
    const MarkerScore s = Score(series[m]);
    squared += series[m].squared_distance;
    out.frames += series[m].frames;
    if (std::isfinite(s.r)) {
      r += s.r, ++with_r;
      for (int a = 0; a < 3; ++a) axis[a] += std::isfinite(s.r_axis[a]) ? s.r_axis[a] : 0;
    }
  }
  out.rms_mm = out.frames > 0 ? std::sqrt(squared / out.frames) : std::nan("");
  out.r = with_r > 0 ? r / with_r : std::nan("");
  for (int a = 0; a < 3; ++a) out.r_axis[a] = with_r > 0 ? axis[a] / with_r : std::nan("");
  return out;
}

// Adds the frames of one utterance: synth (G × 3M, frame g at the same time as recorded row
// g + offset), recorded (F × 3M, NaN gaps).
void Accumulate(std::vector<MarkerSeries>& series, const Eigen::MatrixXd& synth, const Eigen::MatrixXd& recorded,
                long offset) {
  for (Eigen::Index g = 0; g < synth.rows(); ++g) {
    const Eigen::Index f = g + offset;
    if (f < 0 || f >= recorded.rows()) continue;
    for (std::size_t m = 0; m < series.size(); ++m) {
      const Eigen::Vector3d r = recorded.row(f).segment<3>(3 * m).transpose();
      const Eigen::Vector3d s = synth.row(g).segment<3>(3 * m).transpose();
      if (!r.allFinite() || !s.allFinite()) continue;
      series[m].squared_distance += (s - r).squaredNorm();
      ++series[m].frames;
      for (int a = 0; a < 3; ++a) series[m].synth[a].push_back(s[a]), series[m].recorded[a].push_back(r[a]);
    }
  }
}

std::string Cell(double v, const char* format) {
  if (!std::isfinite(v)) return "-";
  char text[32];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

void RunBenchCodex(const BenchCodexArgs& args, const GlobalOptions& global) {
  const auto bench_start = Clock::now();
  const auto model = face::FaceModel::Load(face::ResolveFaceModel(args.face, {}));
  std::filesystem::path dir = args.corpus;
  if (dir.empty()) dir = synth::EnsureDefaultCorpus(model).en;
  const corpus::Corpus corpus = corpus::LoadCorpus(dir);
  const int n = corpus.utterance_count();
  if (args.holdout >= n)
    throw UsageError("--holdout " + std::to_string(args.holdout) + ": the corpus has only " + std::to_string(n) +
                     " utterances; some must be left to train on");

  synth::CodexTrainingOptions options = synth::DefaultCodexTrainingOptions(model);
  options.basis = codex::ChannelBasisFromString(args.basis);
  options.build.error_bound_mm = args.error_mm;
  options.build.refine_times = args.refine;
  options.build.threads = args.threads;
  std::vector<int> held_out;
  for (int i = n - args.holdout; i < n; ++i) {
    held_out.push_back(i);
    options.exclude.push_back(corpus.entry(i).id);
  }

  std::printf("machine: %s\n", MachineDescription().c_str());
  std::printf("corpus: %s (%d utterances, %s); held out the last %d (%s ... %s)\n", dir.c_str(), n,
              std::string(corpus::ToString(corpus.manifest().provenance.kind)).c_str(), args.holdout,
              corpus.entry(held_out.front()).id.c_str(), corpus.entry(held_out.back()).id.c_str());

  // 1. The codex of the rest.
  auto start = Clock::now();
  codex::CodexBuildSummary build;
  std::optional<codex::Codex> built;
  {
    Progress progress("codex build", global.quiet);
    auto lock = std::make_shared<std::mutex>();
    options.build.progress = [&progress, lock](int done, int total) {
      std::lock_guard<std::mutex> guard(*lock);
      progress.Update(done, total);
    };
    built = synth::BuildCodexFromCorpus(corpus, options, &build);
    options.build.progress = nullptr;
  }
  const codex::Codex& cx = *built;
  const double build_s = SecondsSince(start);
  std::printf("codex: %s basis, bound %.3g mm, refinement %s, %d threads: %d utterances (%d skipped), %.1f s of "
              "speech, %d via points, %zu phones, %d triphones, %zu tokens; built in %.1f s\n",
              args.basis.c_str(), args.error_mm, args.refine ? "on" : "off", args.threads, build.utterances,
              build.skipped, build.seconds_of_speech, build.via_points, cx.phones().size(), cx.triphone_count(),
              cx.tokens().size(), build_s);

  // 2. The baselines' per-phone targets, from the same training utterances.
  start = Clock::now();
  std::vector<codex::TrainingUtterance> training;
  {
    Progress progress("baseline targets", global.quiet);
    const std::set<int> skip(held_out.begin(), held_out.end());
    for (int i = 0; i < n; ++i) {
      progress.Update(i + 1, n);
      if (skip.count(i) || !corpus.MarkersPath(i) || !corpus.LabelsPath(i)) continue;
      try {
        training.push_back(synth::LoadTrainingUtterance(corpus, i, options));
      } catch (const InputError&) {
        // Skipped by the codex build too (no phone tier); the build's notes say why.
      }
    }
  }
  const codex::PhoneTargets targets = codex::LearnPhoneTargets(training);
  training.clear();
  std::printf("baselines: per-phone targets of %zu phones (mean over the middle third of each phone) in %.1f s\n",
              targets.phones.size(), SecondsSince(start));

  // 3. Each held-out utterance: codex, Cohen-Massaro, key frames against the recording.
  const char* methods[3] = {"codex", "cohen-massaro", "keyframe"};
  std::vector<std::string> marker_names;
  std::vector<std::vector<MarkerSeries>> series(3);
  double speech_s = 0, synth_wall_s = 0;
  int evaluated = 0;
  long backoff[4] = {0, 0, 0, 0};
  std::vector<std::string> notes;
  ClosureStats closures;
  int upper = -1, lower = -1;
  Progress progress("held-out synthesis", global.quiet);
  for (std::size_t h = 0; h < held_out.size(); ++h) {
    progress.Update(static_cast<long>(h + 1), static_cast<long>(held_out.size()));
    const int index = held_out[h];
    const std::string& id = corpus.entry(index).id;
    corpus::UtteranceLoadOptions load;
    load.audio = false;
    const corpus::Utterance utterance = corpus.LoadUtterance(index, load);
    const corpus::LabelTier* tier = utterance.labels ? corpus::FindPhoneTier(*utterance.labels) : nullptr;
    if (!utterance.markers || tier == nullptr || tier->labels.empty()) {
      notes.push_back(id + ": no markers or no phone tier");
      continue;
    }
    synth::ViaPointChannelOptions channel_options;
    channel_options.basis = options.basis;
    channel_options.model = &model;
    const synth::ViaPointChannels recorded = synth::ChannelsFromTrack(*utterance.markers, id, channel_options);
    if (marker_names.empty()) {
      marker_names = recorded.marker_names;
      if (marker_names != cx.channels().marker_names)
        throw InputError(dir.string(), "utterance " + id, "its face markers are not the codex's, in the same order");
      for (auto& s : series) s.resize(marker_names.size());
      for (std::size_t m = 0; m < marker_names.size(); ++m) {
        if (marker_names[m] == "LIP_UPPER") upper = static_cast<int>(m);
        if (marker_names[m] == "LIP_LOWER") lower = static_cast<int>(m);
      }
    }
    std::vector<codex::TrainingPhone> labelled;
    for (const auto& l : tier->labels) labelled.push_back({l.text, l.start_s, l.end_s});
    const auto phones = TargetsOf(labelled);
    std::vector<std::string> unknown;
    for (const auto& p : phones)
      if (cx.PhoneIndex(p.phone) < 0) unknown.push_back(p.phone);
    if (!unknown.empty()) {
      notes.push_back(id + ": the codex lacks phone '" + unknown.front() + "'");
      continue;
    }

    const auto t0 = Clock::now();
    const synth::PhoneTrajectory trajectory = synth::SynthesiseTrajectory(cx, phones, recorded.rate_hz);
    synth_wall_s += SecondsSince(t0);
    speech_s += phones.back().end_s - phones.front().start_s;
    for (const auto& unit : trajectory.selection.units) ++backoff[static_cast<int>(unit.level)];
    const long offset = std::lround((phones.front().start_s - recorded.start_time_s) * recorded.rate_hz);
    Accumulate(series[0], trajectory.markers.positions, recorded.reference_markers, offset);

    // The baselines on the same frames as the codex: the recording's frames its trajectory covers.
    const long first = std::max(0L, offset);
    const long count = std::min<long>(recorded.frame_count(), offset + trajectory.markers.frame_count()) - first;
    if (count > 0) {
      const double t0_s = recorded.start_time_s + first / recorded.rate_hz;
      const Eigen::MatrixXd dominance =
          codex::CohenMassaroTrajectory(targets, phones, recorded.rate_hz, t0_s, static_cast<int>(count));
      const Eigen::MatrixXd keyframes =
          codex::KeyframeTrajectory(targets, phones, recorded.rate_hz, t0_s, static_cast<int>(count));
      const Eigen::MatrixXd dominance_markers = recorded.MarkersOfChannels(dominance);
      const Eigen::MatrixXd keyframe_markers = recorded.MarkersOfChannels(keyframes);
      Accumulate(series[1], dominance_markers, recorded.reference_markers, first);
      Accumulate(series[2], keyframe_markers, recorded.reference_markers, first);
      if (upper >= 0 && lower >= 0) {
        const Eigen::MatrixXd* methods_markers[4] = {&trajectory.markers.positions, &dominance_markers,
                                                     &keyframe_markers, &recorded.reference_markers};
        const long firsts[4] = {offset, first, first, 0};
        AddClosures(closures, phones, methods_markers, firsts, upper, lower, recorded.rate_hz, recorded.start_time_s);
      }
    }
    ++evaluated;
  }
  progress.Done();
  if (evaluated == 0) throw InputError(dir.string(), "", "no held-out utterance could be evaluated");
  const long units = backoff[0] + backoff[1] + backoff[2] + backoff[3];
  std::printf("synthesis: %d held-out utterances, %.1f s of speech, codex selection + spline in %.2f s (%.0fx real "
              "time); back-off: triphone %.1f %%, viseme %.1f %%, diphone %.1f %%, monophone %.1f %%\n",
              evaluated, speech_s, synth_wall_s, synth_wall_s > 0 ? speech_s / synth_wall_s : 0.0,
              100.0 * backoff[0] / units, 100.0 * backoff[1] / units, 100.0 * backoff[2] / units,
              100.0 * backoff[3] / units);
  for (const auto& note : notes) std::printf("  skipped %s\n", note.c_str());
  std::printf("\nRMS error: sqrt of the mean squared 3D distance (mm) between synthesised and recorded marker over all\n"
              "compared frames (head motion removed, registered to the model); r: Pearson correlation of each\n"
              "coordinate (x, y, z) over all held-out frames pooled, averaged over the marker's three coordinates\n"
              "(a coordinate that does not vary is left out). Summary rows: RMS pooled, r the mean over markers.\n\n");

  std::printf("%-16s", "marker");
  for (const char* m : methods) std::printf("  %13s rms    r", m);
  std::printf("\n");
  std::ostringstream csv;
  csv << "method,marker,frames,rms_mm,r,r_x,r_y,r_z\n";
  auto csv_row = [&](const char* method, const std::string& marker, const MarkerScore& s) {
    csv << method << ',' << marker << ',' << s.frames << ',' << Cell(s.rms_mm, "%.4f") << ',' << Cell(s.r, "%.4f")
        << ',' << Cell(s.r_axis[0], "%.4f") << ',' << Cell(s.r_axis[1], "%.4f") << ',' << Cell(s.r_axis[2], "%.4f")
        << '\n';
  };
  for (std::size_t m = 0; m < marker_names.size(); ++m) {
    std::printf("%-16s", marker_names[m].c_str());
    for (int k = 0; k < 3; ++k) {
      const MarkerScore s = Score(series[k][m]);
      std::printf("  %17s %5s", Cell(s.rms_mm, "%.3f").c_str(), Cell(s.r, "%.3f").c_str());
      csv_row(methods[k], marker_names[m], s);
    }
    std::printf("\n");
  }
  std::vector<int> all, lips;
  for (std::size_t m = 0; m < marker_names.size(); ++m) {
    all.push_back(static_cast<int>(m));
    if (IsLipMarker(marker_names[m])) lips.push_back(static_cast<int>(m));
  }
  for (const auto& [label, group] : {std::pair<std::string, std::vector<int>>{"all", all}, {"lips", lips}}) {
    const std::string row = label + " (" + std::to_string(group.size()) + ")";
    std::printf("%-16s", row.c_str());
    for (int k = 0; k < 3; ++k) {
      const MarkerScore s = Summary(series[k], group);
      std::printf("  %17s %5s", Cell(s.rms_mm, "%.3f").c_str(), Cell(s.r, "%.3f").c_str());
      csv_row(methods[k], label, s);
    }
    std::printf("\n");
  }
  std::printf("lips: markers named *LIP* and the mouth corners\n");
  if (!closures.minima[0].empty()) {
    std::printf("\nbilabial closure: over the %zu /p b m/ phones, the smallest LIP_UPPER-LIP_LOWER distance inside "
                "each (mm)\n",
                closures.minima[0].size());
    std::printf("%-16s %10s %10s %14s\n", "method", "median", "mean", "share <= 1 mm");
    const char* closure_methods[4] = {"codex", "cohen-massaro", "keyframe", "recorded"};
    for (int k = 0; k < 4; ++k) {
      const auto& v = closures.minima[k];
      double sum = 0;
      int closed = 0;
      for (double d : v) sum += d, closed += d <= 1.0;
      std::printf("%-16s %10.2f %10.2f %13.1f%%\n", closure_methods[k], Median(v), sum / v.size(),
                  100.0 * closed / v.size());
    }
  }
  std::printf("total: %.1f s\n", SecondsSince(bench_start));
  std::fflush(stdout);
  if (!args.csv.empty()) {
    base::WriteFileAtomically(args.csv, csv.str());
    if (!global.quiet) std::fprintf(stderr, "viaface: wrote %s\n", args.csv.c_str());
  }
}

}  // namespace bench_codex_command

void AddBenchCodexCommand(CLI::App& bench, const GlobalOptions& global) {
  using namespace bench_codex_command;
  auto args = std::make_shared<BenchCodexArgs>();
  auto* c = bench.add_subcommand(
      "codex",
      "Accuracy of the codex on held-out utterances: the last N utterances of a corpus are left out, a codex\n"
      "is built from the rest, and each held-out utterance is synthesised from its own phone timing (unit\n"
      "selection + minimum-jerk spline, no retargeting) and compared with its recorded face markers (head\n"
      "motion removed, registered to the model), against Cohen-Massaro dominance-function coarticulation and\n"
      "linear interpolation between per-phone key frames (targets learnt from the same training utterances).\n"
      "RMS error in mm and Pearson r per marker (per coordinate over all held-out frames, averaged over x y z),\n"
      "overall and for the lip markers (*LIP* and the mouth corners).\n"
      "Example: viaface bench codex --holdout 40 --csv codex_accuracy.csv      (the built-in English corpus)");
  c->add_option("--corpus", args->corpus, "Corpus folder (default: the built-in English corpus)");
  c->add_option("--holdout", args->holdout, "Held-out utterances: the last N of the corpus")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  c->add_option("--face", args->face, "Face model of the corpus (coefficients, registration)")->capture_default_str();
  c->add_option("--basis", args->basis, "Codex channels: coefficients or markers")->capture_default_str();
  c->add_option("--error", args->error_mm, "Via-point error bound of the codex (mm)")
      ->capture_default_str()
      ->check(CLI::Range(1e-3, 100.0));
  c->add_flag("--refine", args->refine, "Ceres refinement of via-point times");
  c->add_option("--threads", args->threads, "Threads for the codex build")->capture_default_str()->check(CLI::Range(1, 64));
  c->add_option("--csv", args->csv, "CSV with every row of the table (method, marker, frames, rms_mm, r, r_x, r_y, r_z)");
  c->callback([args, &global] { RunBenchCodex(*args, global); });
}

}  // namespace viaface::tools
