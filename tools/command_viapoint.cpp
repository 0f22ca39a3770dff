// viaface viapoint encode | decode | info | sweep: face motion as via points in .vpt streams,
// and rate–distortion experiments against the baselines.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include "commands.h"
#include "progress.h"
#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"
#include "viaface/codex/rate_distortion.h"
#include "viaface/codex/viapoint_encoder.h"
#include "viaface/codex/viapoint_stream.h"
#include "viaface/corpus/corpus_manifest.h"
#include "viaface/corpus/marker_file.h"
#include "viaface/corpus/track_resampling.h"
#include "viaface/face/face_catalog.h"
#include "viaface/render/svg_plot.h"
#include "viaface/synth/viapoint_coding.h"

namespace viaface::tools {
// Named, not anonymous: the CLI is a unity build (tools/CMakeLists.txt), and there the helpers of
// several command files share one translation unit.
namespace viapoint_command {

codex::ErrorMeasure ParseErrorMeasure(const std::string& text) {
  if (text == "rms") return codex::ErrorMeasure::kRms;
  if (text == "max") return codex::ErrorMeasure::kMax;
  throw UsageError("--measure '" + text + "': expected rms or max");
}

std::optional<face::FaceModel> LoadFaceOption(const std::string& spec) {
  if (spec.empty() || spec == "none") return std::nullopt;
  return face::FaceModel::Load(face::ResolveFaceModel(spec, {}));
}

// What the input options share between encode and sweep.
struct TrackArgs {
  std::string face = "auto";
  std::vector<std::string> head_markers, markers;
  double resample_hz = 0;
  double tick_rate_hz = 60.0;
};

void AddTrackOptions(CLI::App* cmd, TrackArgs& args) {
  cmd->add_option("--face", args.face,
                  "Face model: auto, builtin, person, ict, makehuman, a .vfm file, or none. The coefficient basis needs "
                  "one; the marker basis uses it (head registration, marker order) when the track has its markers")
      ->capture_default_str();
  cmd->add_option("--head-markers", args.head_markers, "Names of head markers (if the file does not say)")
      ->delimiter(',');
  cmd->add_option("--markers", args.markers,
                  "Marker basis: the face markers to code, comma-separated (default: every face marker), "
                  "e.g. UL,LL,LI for MOCHA-TIMIT's lip and jaw coils")
      ->delimiter(',');
  cmd->add_option("--resample", args.resample_hz, "Resample the track to this rate first (Hz; 0 = keep)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 2000.0));
  cmd->add_option("--tick-rate", args.tick_rate_hz, "Time quantum of the via points (Hz)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 10000.0));
}

corpus::MarkerTrack Resampled(corpus::MarkerTrack track, double rate_hz) {
  if (rate_hz > 0 && std::abs(track.rate_hz - rate_hz) > 1e-9) track = corpus::ResampleTrack(track, rate_hz);
  return track;
}

synth::ViaPointChannels Channels(const corpus::MarkerTrack& track, const std::string& name, codex::ChannelBasis basis,
                                 const TrackArgs& args, const face::FaceModel* model) {
  if (basis == codex::ChannelBasis::kFaceCoefficients && !args.markers.empty())
    throw UsageError("--markers selects markers of the marker basis; the coefficient basis uses the face model's");
  synth::ViaPointChannelOptions options;
  options.basis = basis;
  options.model = model;
  options.markers = args.markers;
  options.tick_rate_hz = args.tick_rate_hz;
  return synth::ChannelsFromTrack(Resampled(track, args.resample_hz), name, options);
}

const face::FaceModel* NeededModel(const std::optional<face::FaceModel>& model, codex::ChannelBasis basis) {
  if (basis == codex::ChannelBasis::kFaceCoefficients && !model)
    throw UsageError("the coefficient basis needs a face model: --face builtin|ict|makehuman|auto|M.vfm");
  return model ? &*model : nullptr;
}

// ---------------------------------------------------------------------------------------------
struct EncodeArgs {
  std::string input, output, measure = "rms", basis = "markers";
  double error_mm = 1.0;
  TrackArgs track;
};

void RunEncode(const EncodeArgs& args, const GlobalOptions& global) {
  const codex::ErrorMeasure measure = ParseErrorMeasure(args.measure);
  const codex::ChannelBasis basis = codex::ChannelBasisFromString(args.basis);
  if (args.output.empty()) throw UsageError("encode needs -o OUT.vpt");
  corpus::MarkerFileOptions read;
  read.head_markers = args.track.head_markers;
  const corpus::MarkerTrack track = corpus::ReadMarkerFile(args.input, read);
  const auto model = LoadFaceOption(args.track.face);
  const auto channels = Channels(track, args.input, basis, args.track, NeededModel(model, basis));

  codex::EncoderOptions options = synth::ViaPointEncoderOptions(channels, args.error_mm, measure);
  Progress progress("encode", global.quiet);
  options.extraction.progress = [&](int via_points, double) {
    progress.Update(std::min<long>(via_points, channels.frame_count()), channels.frame_count());
  };
  const auto result = codex::EncodeTrajectory(channels.channels, channels.rate_hz, channels.start_time_s, options);
  progress.Done();
  if (!result.within_bound) {
    char text[200];
    std::snprintf(text, sizeof text, "no coding within the %.3g mm bound was found (best %.3f mm after %d attempts)",
                  args.error_mm, result.decoded_error.worst, result.attempts);
    throw InputError(args.input, "", text);
  }
  codex::StreamSize size;
  codex::EncodeViaPointStream(result.stream, &size);
  codex::WriteViaPointFile(args.output, result.stream);

  // The error a user sees: decoded markers against the measured ones (for coefficients this
  // includes what the face model cannot represent, which the bound does not cover).
  const auto decoded = synth::DecodeViaPointMarkers(result.stream, channels.rate_hz,
                                                    model && basis == codex::ChannelBasis::kFaceCoefficients ? &*model
                                                                                                             : nullptr,
                                                    args.output);
  codex::ErrorSpec spec;
  spec.measure = measure;
  const auto measured = codex::MeasureTrackError(decoded.positions, channels.reference_markers, spec);
  const double seconds = channels.duration_s();
  std::printf("%s: %s basis, %d channels, %d arrays, %lld bits (+ %lld header), %.3f s, %.1f bits/s, "
              "error %.3f mm %s (bound %.3g), RMS %.3f mm, max %.3f mm",
              args.output.c_str(), std::string(codex::ToString(basis)).c_str(), channels.channel_count(),
              result.stream.array_count(), static_cast<long long>(size.payload_bits),
              static_cast<long long>(size.header_bits), seconds, size.payload_bits / seconds,
              result.decoded_error.worst, args.measure.c_str(), args.error_mm, result.decoded_error.rms,
              result.decoded_error.max);
  if (basis == codex::ChannelBasis::kFaceCoefficients)
    std::printf("; against the measured markers RMS %.3f mm, max %.3f mm", measured.rms, measured.max);
  std::printf("\n");
}

// ---------------------------------------------------------------------------------------------
struct DecodeArgs {
  std::string input, output, face;
  double rate_hz = 60.0;
};

// The face a stream needs: --face when given, else (coefficient basis) the stream's own model name.
std::optional<face::FaceModel> FaceForStream(const codex::ViaPointStream& stream, const std::string& face,
                                              const std::string& stream_name) {
  if (!face.empty()) return LoadFaceOption(face);
  if (stream.header.basis == codex::ChannelBasis::kMarkers) return std::nullopt;
  try {
    return face::FaceModel::Load(face::ResolveFaceModel(stream.header.model_name, {}));
  } catch (const InputError& e) {
    throw InputError(stream_name, "header",
                     "the stream holds coefficients of face model '" + stream.header.model_name +
                         "', which cannot be found (" + e.what() + "); give it with --face");
  }
}

void RunDecode(const DecodeArgs& args, const GlobalOptions& global) {
  const auto stream = codex::ReadViaPointFile(args.input);
  const auto model = FaceForStream(stream, args.face, args.input);
  const auto track = synth::DecodeViaPointMarkers(stream, args.rate_hz, model ? &*model : nullptr, args.input);
  corpus::WriteMarkerFile(args.output, track);
  if (!global.quiet)
    std::fprintf(stderr, "viaface: wrote %s: %d markers, %d frames at %g Hz (%.3f s)\n", args.output.c_str(),
                 track.marker_count(), track.frame_count(), track.rate_hz, track.duration_s());
}

// ---------------------------------------------------------------------------------------------
struct InfoArgs {
  std::string input;
  bool json = false;
};

void RunInfo(const InfoArgs& args) {
  codex::StreamSize size;
  const auto stream = codex::ReadViaPointFile(args.input, &size);
  const auto& h = stream.header;
  const double seconds = h.duration_s;
  const double bps = seconds > 0 ? size.payload_bits / seconds : 0.0;
  const double aps = seconds > 0 ? stream.array_count() / seconds : 0.0;
  if (args.json) {
    nlohmann::ordered_json j;
    j["file"] = args.input;
    j["basis"] = std::string(codex::ToString(h.basis));
    j["model"] = h.model_name;
    j["fingerprint"] = h.model_fingerprint;
    j["channels"] = h.channel_names.size();
    j["channel_names"] = h.channel_names;
    j["arrays"] = stream.array_count();
    j["tick_rate_hz"] = h.tick_rate_hz;
    j["start_s"] = h.start_time_s;
    j["duration_s"] = seconds;
    j["header_bits"] = size.header_bits;
    j["payload_bits"] = size.payload_bits;
    j["total_bits"] = size.total_bits();
    j["bits_per_second"] = bps;
    j["arrays_per_second"] = aps;
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("file:            %s\n", args.input.c_str());
  std::printf("basis:           %s\n", std::string(codex::ToString(h.basis)).c_str());
  std::printf("model:           %s (fingerprint %s)\n", h.model_name.c_str(), h.model_fingerprint.c_str());
  std::printf("channels:        %zu\n", h.channel_names.size());
  std::printf("arrays:          %d\n", stream.array_count());
  std::printf("tick rate:       %g Hz\n", h.tick_rate_hz);
  std::printf("duration:        %.3f s (from %.3f s)\n", seconds, h.start_time_s);
  std::printf("header bits:     %lld\n", static_cast<long long>(size.header_bits));
  std::printf("payload bits:    %lld\n", static_cast<long long>(size.payload_bits));
  std::printf("bits per second: %.1f (payload)\n", bps);
  std::printf("arrays per second: %.2f\n", aps);
}

// ---------------------------------------------------------------------------------------------
struct SweepArgs {
  std::vector<std::string> inputs;
  std::string csv, plot, measure = "rms";
  std::vector<std::string> bases{"markers", "coefficients"};
  std::vector<double> bounds{0.25, 0.5, 1.0, 2.0};
  int utterances = 0;
  bool no_refine = false;
  TrackArgs track;
};

struct NamedTrack {
  std::string name;
  corpus::MarkerTrack track;
};

// Files as they are; a corpus folder as its utterances (the last N with --utterances: a held-out
// set, since corpora list utterances in recording order and training would take the first ones).
std::vector<NamedTrack> LoadSweepTracks(const SweepArgs& args, const GlobalOptions& global) {
  std::vector<NamedTrack> tracks;
  corpus::MarkerFileOptions read;
  read.head_markers = args.track.head_markers;
  for (const auto& input : args.inputs) {
    if (!std::filesystem::is_directory(input)) {
      tracks.push_back({input, corpus::ReadMarkerFile(input, read)});
      continue;
    }
    const corpus::Corpus corpus = corpus::LoadCorpus(input);
    const int n = corpus.utterance_count();
    const int first = args.utterances > 0 ? std::max(0, n - args.utterances) : 0;
    corpus::UtteranceLoadOptions load;
    load.audio = load.labels = false;
    Progress progress("load " + input, global.quiet);
    for (int i = first; i < n; ++i) {
      auto utterance = corpus.LoadUtterance(i, load);
      if (!utterance.markers) continue;
      tracks.push_back({utterance.id, std::move(*utterance.markers)});
      progress.Update(i - first + 1, n - first);
    }
    progress.Done();
    if (!global.quiet && n > 0)
      std::fprintf(stderr, "viaface: %s: utterances %d–%d of %d (%s … %s)%s\n", input.c_str(), first + 1, n, n,
                   corpus.entry(first).id.c_str(), corpus.entry(n - 1).id.c_str(),
                   first > 0 ? ", the held-out end of the corpus" : "");
  }
  if (tracks.empty()) throw InputError("", "", "no marker tracks to sweep");
  return tracks;
}

std::string SeriesLabel(const codex::RateDistortionPoint& p) {
  static const std::map<std::string, std::string> names = {
      {"viapoints", "via points"}, {"raw-float", "raw 32-bit floats"},
      {"decimation", "uniform decimation"}, {"fap", "FAP-style prediction"}};
  const auto it = names.find(p.method);
  return (it == names.end() ? p.method : it->second) + " (" + p.basis + ")";
}

void RunSweep(const SweepArgs& args, const GlobalOptions& global) {
  codex::SweepOptions options;
  options.measure = ParseErrorMeasure(args.measure);
  options.error_bounds = args.bounds;
  options.refine_times = !args.no_refine;
  std::vector<codex::ChannelBasis> bases;
  for (const auto& b : args.bases) bases.push_back(codex::ChannelBasisFromString(b));
  if (bases.empty()) throw UsageError("--basis: give markers, coefficients or both");
  for (double b : args.bounds)
    if (!(b > 0)) throw UsageError("--bounds: every bound must be positive");
  if (args.csv.empty() && args.plot.empty()) throw UsageError("sweep needs --csv FILE, --plot FILE or both");

  const auto tracks = LoadSweepTracks(args, global);
  const auto model = LoadFaceOption(args.track.face);
  std::vector<codex::RateDistortionPoint> points;
  for (const auto basis : bases) {
    std::vector<codex::RateDistortionInput> inputs;
    double seconds = 0;
    for (const auto& t : tracks) {
      const auto channels = Channels(t.track, t.name, basis, args.track, NeededModel(model, basis));
      seconds += channels.duration_s();
      inputs.push_back(synth::ToRateDistortionInput(channels, t.name));
    }
    if (!global.quiet)
      std::fprintf(stderr, "viaface: sweep, %s basis: %zu recordings, %.1f s, %d channels\n",
                   std::string(codex::ToString(basis)).c_str(), inputs.size(), seconds,
                   static_cast<int>(inputs.front().channels.cols()));
    Progress progress(std::string("sweep ") + std::string(codex::ToString(basis)), global.quiet);
    const long total = static_cast<long>(args.bounds.size() * 2 + options.fap_steps.size() + 1);
    long done = 0;
    options.progress = [&](const codex::RateDistortionPoint&) { progress.Update(++done, total); };
    const auto part = codex::SweepRateDistortion(inputs, options);
    progress.Done();
    points.insert(points.end(), part.begin(), part.end());
  }

  // Build everything before writing anything, so a failure leaves no half set of outputs.
  std::vector<render::PlotSeries> series;
  std::map<std::string, std::size_t> index;
  for (const auto& p : points) {
    const std::string label = SeriesLabel(p);
    if (!index.count(label)) {
      index[label] = series.size();
      series.push_back({label, {}, {}, "", p.method != "raw-float", true});
    }
    auto& s = series[index[label]];
    if (p.bits_per_second > 0) {
      s.x.push_back(p.bits_per_second);
      s.y.push_back(p.rms_error_mm);
    }
  }
  for (auto& s : series) {  // lines run left to right
    std::vector<std::size_t> order(s.x.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return s.x[a] < s.x[b]; });
    std::vector<double> x, y;
    for (auto i : order) x.push_back(s.x[i]), y.push_back(s.y[i]);
    s.x = x, s.y = y;
  }
  std::string svg;
  if (!args.plot.empty()) {
    render::PlotOptions plot;
    plot.title = "Face motion: bit rate against error";
    plot.x_label = "bit rate (bits per second, payload)";
    plot.y_label = "RMS marker error (mm)";
    plot.log_x = true;
    plot.x_guides.push_back({100.0, "100 bps (the paper's claim)"});
    svg = render::RenderSvgPlot(series, plot);
  }
  if (!args.csv.empty()) codex::WriteRateDistortionCsv(args.csv, points);
  if (!args.plot.empty()) base::WriteFileAtomically(args.plot, svg);

  std::printf("%-11s %-13s %10s %12s %9s %9s %10s\n", "method", "basis", "parameter", "bits/s", "rms mm", "max mm",
              "arrays/s");
  for (const auto& p : points)
    std::printf("%-11s %-13s %10.3g %12.1f %9.3f %9.3f %10.2f\n", p.method.c_str(), p.basis.c_str(), p.parameter,
                p.bits_per_second, p.rms_error_mm, p.max_error_mm, p.arrays_per_second);
  std::printf("\nbits per second at a given RMS error (interpolated on log bit rate; '-' = not reached):\n");
  std::printf("%-11s %-13s %12s %12s\n", "method", "basis", "at 1 mm", "at 0.5 mm");
  std::vector<std::pair<std::string, std::string>> seen;
  for (const auto& p : points) {
    const auto key = std::make_pair(p.method, p.basis);
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) continue;
    seen.push_back(key);
    auto cell = [&](double error) {
      const double bps = codex::BitRateAtError(points, p.method, p.basis, error);
      char text[32];
      if (std::isfinite(bps)) std::snprintf(text, sizeof text, "%.0f", bps);
      else std::snprintf(text, sizeof text, "-");
      return std::string(text);
    };
    std::printf("%-11s %-13s %12s %12s\n", p.method.c_str(), p.basis.c_str(), cell(1.0).c_str(), cell(0.5).c_str());
  }
}

}  // namespace viapoint_command

void AddViaPointCommands(CLI::App& app, const GlobalOptions& global) {
  using namespace viapoint_command;
  auto* vp = app.add_subcommand("viapoint", "Face motion as via-point arrays: .vpt streams and rate-distortion sweeps")
                 ->require_subcommand(1);

  auto encode = std::make_shared<EncodeArgs>();
  auto* e = vp->add_subcommand("encode",
                               "Extract via points within an error bound and write a .vpt stream.\n"
                               "Example: viaface viapoint encode take1.c3d -o take1.vpt --error 1.0 --basis coefficients "
                               "--face builtin");
  e->add_option("input", encode->input, "Marker file: viaface CSV/TSV, C3D, Qualisys TSV, MOCHA .ema")->required();
  e->add_option("-o,--output", encode->output, "The .vpt stream to write")->required();
  e->add_option("--error", encode->error_mm, "Error bound on every face marker (mm)")
      ->capture_default_str()
      ->check(CLI::Range(1e-3, 100.0));
  e->add_option("--measure", encode->measure, "rms (per marker over time) or max (any frame)")->capture_default_str();
  e->add_option("--basis", encode->basis, "Channels: markers (3 per face marker) or coefficients (the face model's)")
      ->capture_default_str();
  AddTrackOptions(e, encode->track);
  e->callback([encode, &global] { RunEncode(*encode, global); });

  auto decode = std::make_shared<DecodeArgs>();
  auto* d = vp->add_subcommand("decode",
                               "Decode a .vpt stream to face-marker trajectories (the minimum-jerk spline).\n"
                               "Example: viaface viapoint decode take1.vpt -o take1-decoded.csv --rate 60");
  d->add_option("input", decode->input, "The .vpt stream")->required();
  d->add_option("-o,--output", decode->output, "Marker file to write: .csv, .tsv or .c3d")->required();
  d->add_option("--rate", decode->rate_hz, "Sample rate of the output (Hz)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 2000.0));
  d->add_option("--face", decode->face,
                "Face model for a coefficient stream (default: the model named in the stream); with a marker "
                "stream, checked against the stream's markers");
  d->callback([decode, &global] { RunDecode(*decode, global); });

  auto info = std::make_shared<InfoArgs>();
  auto* i = vp->add_subcommand("info",
                               "What a .vpt stream holds and costs: basis, arrays, bits, bits per second.\n"
                               "Example: viaface viapoint info take1.vpt --json");
  i->add_option("input", info->input, "The .vpt stream")->required();
  i->add_flag("--json", info->json, "Machine-readable output");
  i->callback([info] { RunInfo(*info); });

  auto sweep = std::make_shared<SweepArgs>();
  auto* s = vp->add_subcommand(
      "sweep",
      "Bits per second against RMS marker error for via points and the baselines (raw floats, uniform\n"
      "decimation at the same budget, MPEG-4-FAP-style prediction), over marker files or corpus folders.\n"
      "Example: viaface viapoint sweep $(viaface corpus default | head -1) --utterances 20 --face builtin \\\n"
      "           --csv rd.csv --plot rd.svg");
  s->add_option("inputs", sweep->inputs, "Marker files and/or corpus folders")->required();
  s->add_option("--csv", sweep->csv, "CSV with every point");
  s->add_option("--plot", sweep->plot, "SVG plot (log bit rate against RMS error)");
  s->add_option("--basis", sweep->bases, "Channel bases, comma-separated")->delimiter(',')->capture_default_str();
  s->add_option("--bounds", sweep->bounds, "Via-point error bounds (mm), comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  s->add_option("--measure", sweep->measure, "Bound measure: rms or max")->capture_default_str();
  s->add_option("--utterances", sweep->utterances,
                "From a corpus folder take only the last N utterances (a held-out set; 0 = all)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  s->add_flag("--no-refine", sweep->no_refine, "Skip the Ceres refinement of via-point times (faster)");
  AddTrackOptions(s, sweep->track);
  s->callback([sweep, &global] { RunSweep(*sweep, global); });
}

}  // namespace viaface::tools
