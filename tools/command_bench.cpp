// viaface bench render | corpus | viapoint | arkit: rendering frames per second, corpus import
// throughput, via-point extraction speed, ARKit weight solving speed.
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <thread>

#include "bench_machine.h"
#include "commands.h"
#include "progress.h"
#include "viaface/base/error.h"
#include "viaface/codex/viapoint_encoder.h"
#include "viaface/corpus/corpus_import.h"
#include "viaface/corpus/corpus_manifest.h"
#include "viaface/face/arkit_rig.h"
#include "viaface/face/face_assets.h"
#include "viaface/face/face_catalog.h"
#include "viaface/face/posture_sequence.h"
#include "viaface/render/renderer.h"
#include "viaface/synth/animate.h"
#include "viaface/synth/arkit_export.h"
#include "viaface/synth/corpus_simulation.h"
#include "viaface/synth/viapoint_coding.h"

namespace viaface::tools {
// Named, not anonymous: the CLI is a unity build (tools/CMakeLists.txt), and there the helpers of
// several command files share one translation unit.
namespace bench_command {

struct BenchArgs {
  std::vector<std::string> faces{"builtin", "ict"};
  int frames = 600;
  std::string size = "640x480";
  int samples = 1;
  std::string preset = "veryfast", framing = "head";
};

void RunBenchRender(const BenchArgs& args, const GlobalOptions& global) {
  synth::AnimateOptions options;
  ParseSize(args.size, options.render.width, options.render.height);
  options.render.samples = args.samples;
  options.framing = synth::ParseFraming(args.framing);
  options.x264_preset = args.preset;
  std::printf("machine: %s\n", MachineDescription().c_str());
  bool printed_gl = false;
  std::printf("size %dx%d, %d fps, MSAA %d, x264 %s, %d frames per run\n", options.render.width,
              options.render.height, 60, args.samples, args.preset.c_str(), args.frames);
  std::printf("%-10s %9s %10s %14s %16s\n", "face", "vertices", "triangles", "render fps", "render+enc fps");
  for (const auto& face : args.faces) {
    std::filesystem::path model_path;
    try {
      model_path = face::ResolveFaceModel(face, {});
    } catch (const std::exception& e) {
      std::printf("%-10s skipped: %s\n", face.c_str(), e.what());
      continue;
    }
    const face::FaceModel model = face::FaceModel::Load(model_path);
    // Motion through every posture, long enough for the requested frame count.
    std::vector<face::PostureHold> holds;
    for (double t = 0; t * 60.0 < args.frames;)
      for (const auto& name : model.posture_names()) {
        holds.push_back({name, 0.25});
        t += 0.25;
      }
    corpus::MarkerTrack track = face::PoseThroughPostures(model, holds, {});
    track.positions.conservativeResize(args.frames, Eigen::NoChange);
    const synth::FaceDrive drive = synth::PrepareFaceDrive(track, model, options, face);

    std::vector<Eigen::Matrix3Xf> positions;
    for (int f = 0; f < 60; ++f)
      positions.push_back(model.RenderPositions(
          model.ShapeFromFaceMarkers(drive.face_markers.row(f * args.frames / 60).transpose())));
    long triangles = 0;
    for (const auto& part : model.topology().parts) triangles += static_cast<long>(part.triangles.size() / 3);

    const synth::FramedCamera framed = synth::FrameFace(model, options.framing, options.render);
    render::Renderer renderer(model.topology(), synth::FaceRenderOptions(framed.options));
    renderer.FrameCamera(framed.box);
    if (!printed_gl) std::printf("OpenGL: %s\n", renderer.GlDescription().c_str());
    printed_gl = true;
    renderer.Render(positions[0]);  // warm up: shader compilation, first allocation
    const auto start = std::chrono::steady_clock::now();
    for (int f = 0; f < args.frames; ++f) renderer.Render(positions[f % positions.size()]);
    const double render_fps =
        args.frames / std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    const auto movie = std::filesystem::temp_directory_path() / ("viaface-bench-" + std::to_string(::getpid()) + ".mp4");
    Progress progress("bench " + face, global.quiet);
    options.progress = [&](int done, int total) { progress.Update(done, total); };
    const auto encode_start = std::chrono::steady_clock::now();
    synth::AnimateToMovie(model, drive, std::nullopt, movie, options);
    const double total_fps =
        args.frames / std::chrono::duration<double>(std::chrono::steady_clock::now() - encode_start).count();
    progress.Done();
    std::filesystem::remove(movie);
    std::printf("%-10s %9d %10ld %14.1f %16.1f\n", face.c_str(), model.vertex_count() + model.derived().count(),
                triangles, render_fps, total_fps);
    std::fflush(stdout);
  }
}

struct BenchViaPointArgs {
  std::string corpus;
  int utterances = 20;
  double error_mm = 1.0;
  std::string basis = "markers";
  std::string face = "builtin";
};

// Extraction speed on the held-out end of a corpus (the default simulated one: 18 face markers at
// 60 Hz): extraction alone (greedy insertion, least squares, Ceres time refinement, pruning), then
// the whole encoder (extraction, quantisation, the check of the decoded stream).
void RunBenchViaPoint(const BenchViaPointArgs& args, const GlobalOptions& global) {
  const face::FaceModel model = face::FaceModel::Load(face::ResolveFaceModel(args.face, {}));
  std::filesystem::path dir = args.corpus;
  if (dir.empty()) dir = synth::EnsureDefaultCorpus(model).en;
  const corpus::Corpus corpus = corpus::LoadCorpus(dir);
  const codex::ChannelBasis basis = codex::ChannelBasisFromString(args.basis);
  const int n = corpus.utterance_count();
  const int first = std::max(0, n - args.utterances);
  corpus::UtteranceLoadOptions load;
  load.audio = load.labels = false;
  std::vector<synth::ViaPointChannels> recordings;
  double seconds = 0;
  int markers = 0;
  double rate = 0;
  for (int i = first; i < n; ++i) {
    auto utterance = corpus.LoadUtterance(i, load);
    if (!utterance.markers) continue;
    synth::ViaPointChannelOptions options;
    options.basis = basis;
    options.model = &model;
    recordings.push_back(synth::ChannelsFromTrack(*utterance.markers, utterance.id, options));
    seconds += recordings.back().duration_s();
    markers = static_cast<int>(recordings.back().marker_names.size());
    rate = recordings.back().rate_hz;
  }
  if (recordings.empty()) throw InputError(dir.string(), "", "no utterance with markers to benchmark on");
  std::printf("machine: %s\n", MachineDescription().c_str());
  std::printf("%s: utterances %d-%d of %d, %.1f s of data, %d face markers at %g Hz, %s basis, %.3g mm RMS bound\n",
              dir.c_str(), first + 1, n, n, seconds, markers, rate, args.basis.c_str(), args.error_mm);
  std::fflush(stdout);

  double extraction_s = 0, encode_s = 0;
  long arrays = 0, bits = 0;
  Progress progress("bench viapoint", global.quiet);
  for (std::size_t r = 0; r < recordings.size(); ++r) {
    const auto& c = recordings[r];
    const codex::EncoderOptions options = synth::ViaPointEncoderOptions(c, args.error_mm, codex::ErrorMeasure::kRms);
    auto start = std::chrono::steady_clock::now();
    const auto extraction = codex::ExtractViaPoints(c.channels, c.rate_hz, c.start_time_s, options.extraction);
    extraction_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    start = std::chrono::steady_clock::now();
    const auto encoded = codex::EncodeTrajectory(c.channels, c.rate_hz, c.start_time_s, options);
    encode_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    codex::StreamSize size;
    codex::EncodeViaPointStream(encoded.stream, &size);
    arrays += encoded.stream.array_count();
    bits += size.payload_bits;
    (void)extraction;
    progress.Update(static_cast<long>(r + 1), static_cast<long>(recordings.size()));
  }
  progress.Done();
  std::printf("extraction:             %.2f s wall, %.1f s of data per s\n", extraction_s, seconds / extraction_s);
  std::printf("encode (+ quantise, check): %.2f s wall, %.1f s of data per s\n", encode_s, seconds / encode_s);
  std::printf("coded: %.2f arrays/s, %.1f bits/s\n", arrays / seconds, bits / seconds);
}

struct BenchArkitArgs {
  std::string rig = "makehuman", face = "makehuman";
  int frames = 6000;
  double noise_mm = 0.1;
};

// A say-like drive without the speech: the face's own postures, 12 frames from one to the next in
// a fixed cycle, with Gaussian marker noise (so warm starts do not meet identical frames).
void RunBenchArkit(const BenchArkitArgs& args) {
  const face::FaceModel model = face::FaceModel::Load(face::ResolveFaceModel(args.face, {}));
  auto start = std::chrono::steady_clock::now();
  const face::ArkitRig rig = face::LoadArkitRig(args.rig, face::FindAssetsDir(""));
  const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  synth::FaceMotion motion;
  for (int i : model.FaceMarkerIndices()) motion.marker_names.push_back(model.markers()[i].name);
  motion.face_markers.resize(args.frames, 3 * static_cast<Eigen::Index>(motion.marker_names.size()));
  std::mt19937 random(1);
  std::normal_distribution<double> noise(0.0, args.noise_mm);
  const Eigen::MatrixXd postures = model.marker_basis() * model.posture_coefficients();  // 3Mf × K, about the mean
  const int k = model.posture_count();
  for (int f = 0; f < args.frames; ++f) {
    const int from = (f / 12) % k, to = (from + 3) % k;
    const double t = (f % 12) / 12.0;
    Eigen::VectorXd m = model.face_marker_mean() + (1 - t) * postures.col(from) + t * postures.col(to);
    for (Eigen::Index i = 0; i < m.size(); ++i) m(i) += noise(random);
    motion.face_markers.row(f) = m.transpose();
  }
  motion.head_pose.assign(args.frames, Eigen::Matrix4f::Identity());
  motion.extras.assign(args.frames, {});
  start = std::chrono::steady_clock::now();
  const synth::ArkitTrack track = synth::SolveArkitTrack(rig, model, motion);
  const double solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  start = std::chrono::steady_clock::now();
  const std::size_t csv_bytes = synth::FormatLiveLinkCsv(track).size(), json_bytes = synth::FormatArkitJson(track).size();
  const double format_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("machine: %s\n", MachineDescription().c_str());
  std::printf("rig %s (%d shapes, %zu solved, loaded in %.3f s), face %s, %d frames, %.2g mm marker noise\n",
              rig.name.c_str(), rig.shape_count(), track.solved.size(), load_s, model.name().c_str(), args.frames,
              args.noise_mm);
  std::printf("solve: %.3f s, %.0f frames/s (%.1f us a frame), fit rms mean %.3f mm, max %.3f mm\n", solve_s,
              args.frames / solve_s, 1e6 * solve_s / args.frames, track.fit_rms_mm.mean(), track.fit_max_mm.maxCoeff());
  std::printf("format: CSV %zu bytes + JSON %zu bytes in %.3f s (%.1f s of 60 fps movie per s)\n", csv_bytes,
              json_bytes, format_s, args.frames / 60.0 / format_s);
}

}  // namespace bench_command

void AddBenchCommands(CLI::App& app, const GlobalOptions& global) {
  using namespace bench_command;
  auto* bench = app.add_subcommand("bench", "Benchmarks that print figures and the machine")->require_subcommand(1);
  auto args = std::make_shared<BenchArgs>();
  auto* r = bench->add_subcommand("render",
                                  "Frames per second for rendering alone and for render + H.264 encode.\n"
                                  "Example: viaface bench render --faces builtin,ict --frames 600");
  r->add_option("--faces", args->faces, "Faces to measure (skipped with a note when unavailable)")
      ->delimiter(',')
      ->capture_default_str();
  r->add_option("--frames", args->frames, "Frames per measurement")->capture_default_str()->check(CLI::Range(10, 100000));
  r->add_option("--size", args->size, "Frame size WxH")->capture_default_str();
  r->add_option("--samples", args->samples, "MSAA samples")->capture_default_str()->check(CLI::Range(1, 16));
  r->add_option("--preset", args->preset, "x264 preset")->capture_default_str();
  r->add_option("--framing", args->framing, "Camera: head, shoulders or mouth (as for animate)")->capture_default_str();
  r->callback([args, &global] { RunBenchRender(*args, global); });

  auto corpus_dir = std::make_shared<std::string>();
  auto* c = bench->add_subcommand("corpus",
                                  "Corpus import + head-motion removal throughput (minutes of 60 Hz data per second).\n"
                                  "Example: viaface bench corpus            (the built-in English corpus)");
  c->add_option("--corpus", *corpus_dir, "Corpus or folder of recordings (default: the built-in English corpus)");
  c->callback([corpus_dir] {
    std::filesystem::path dir = *corpus_dir;
    if (dir.empty())
      dir = synth::EnsureDefaultCorpus(face::FaceModel::Load(face::ResolveFaceModel("builtin", {}))).en;
    std::printf("machine: %s\n", MachineDescription().c_str());
    const auto result = corpus::BenchmarkCorpusImport(dir);
    std::printf("%s: %d utterances, %.2f min of marker data, import + head-motion removal in %.2f s: %.1f min/s\n",
                dir.c_str(), result.utterances, result.data_minutes, result.wall_s, result.minutes_per_s);
  });

  auto vp = std::make_shared<BenchViaPointArgs>();
  auto* v = bench->add_subcommand("viapoint",
                                  "Via-point extraction speed (seconds of 60 Hz, 18-marker data per second of wall time).\n"
                                  "Example: viaface bench viapoint --utterances 20      (the built-in English corpus)");
  v->add_option("--corpus", vp->corpus, "Corpus folder (default: the built-in English corpus)");
  v->add_option("--utterances", vp->utterances, "The last N utterances")->capture_default_str()->check(CLI::Range(1, 100000));
  v->add_option("--error", vp->error_mm, "RMS error bound (mm)")->capture_default_str()->check(CLI::Range(1e-3, 100.0));
  v->add_option("--basis", vp->basis, "markers or coefficients")->capture_default_str();
  v->add_option("--face", vp->face, "Face model (head registration; the coefficients)")->capture_default_str();
  v->callback([vp, &global] { RunBenchViaPoint(*vp, global); });

  auto ak = std::make_shared<BenchArkitArgs>();
  auto* a = bench->add_subcommand("arkit",
                                  "ARKit weight solving speed on a drive through a face's postures (frames per second).\n"
                                  "Example: viaface bench arkit --rig makehuman --face makehuman --frames 6000");
  a->add_option("--rig", ak->rig, "ARKit rig: makehuman or ict")->capture_default_str();
  a->add_option("--face", ak->face, "Face model whose postures drive the markers")->capture_default_str();
  a->add_option("--frames", ak->frames, "Frames to solve")->capture_default_str()->check(CLI::Range(10, 10000000));
  a->add_option("--noise", ak->noise_mm, "Gaussian marker noise (mm)")->capture_default_str()->check(CLI::Range(0.0, 10.0));
  a->callback([ak] { RunBenchArkit(*ak); });

  AddBenchSayCommand(*bench, global);
  AddBenchCodexCommand(*bench, global);
}

}  // namespace viaface::tools
