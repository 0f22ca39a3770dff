// viaface bench render: frames per second for rendering alone and for render + encode.
#include <sys/utsname.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>

#include "commands.h"
#include "progress.h"
#include "viaface/corpus/error.h"
#include "viaface/corpus/corpus_import.h"
#include "viaface/render/renderer.h"
#include "viaface/synth/corpus_simulation.h"
#include "viaface/synth/animate.h"
#include "viaface/synth/face_catalog.h"
#include "viaface/synth/posture_sequence.h"

namespace viaface::tools {
namespace {

std::string MachineDescription() {
  std::string cpu = "unknown CPU";
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  char text[512];
  std::snprintf(text, sizeof text, "%s, %u cores, %.0f GiB", cpu.c_str(), std::thread::hardware_concurrency(),
                static_cast<double>(pages) * page / (1024.0 * 1024 * 1024));
  return text;
}

struct BenchArgs {
  std::vector<std::string> faces{"builtin", "ict"};
  int frames = 600;
  std::string size = "640x480";
  int samples = 1;
  std::string preset = "veryfast";
};

void RunBenchRender(const BenchArgs& args, const GlobalOptions& global) {
  synth::AnimateOptions options;
  ParseSize(args.size, options.render.width, options.render.height);
  options.render.samples = args.samples;
  options.x264_preset = args.preset;
  std::printf("machine: %s\n", MachineDescription().c_str());
  bool printed_gl = false;
  std::printf("size %dx%d, %d fps, MSAA %d, x264 %s, %d frames per run\n", options.render.width,
              options.render.height, 60, args.samples, args.preset.c_str(), args.frames);
  std::printf("%-10s %9s %10s %14s %16s\n", "face", "vertices", "triangles", "render fps", "render+enc fps");
  for (const auto& face : args.faces) {
    std::filesystem::path model_path;
    try {
      model_path = synth::ResolveFaceModel(face, {});
    } catch (const std::exception& e) {
      std::printf("%-10s skipped: %s\n", face.c_str(), e.what());
      continue;
    }
    const synth::FaceModel model = synth::FaceModel::Load(model_path);
    // Motion through every posture, long enough for the requested frame count.
    std::vector<synth::PostureHold> holds;
    for (double t = 0; t * 60.0 < args.frames;)
      for (const auto& name : model.posture_names()) {
        holds.push_back({name, 0.25});
        t += 0.25;
      }
    corpus::MarkerTrack track = synth::PoseThroughPostures(model, holds, {});
    track.positions.conservativeResize(args.frames, Eigen::NoChange);
    const synth::FaceDrive drive = synth::PrepareFaceDrive(track, model, options, face);

    std::vector<Eigen::Matrix3Xf> positions;
    for (int f = 0; f < 60; ++f)
      positions.push_back(model.RenderPositions(
          model.ShapeFromFaceMarkers(drive.face_markers.row(f * args.frames / 60).transpose())));
    long triangles = 0;
    for (const auto& part : model.topology().parts) triangles += static_cast<long>(part.triangles.size() / 3);

    render::Renderer renderer(model.topology(), options.render);
    renderer.FrameCamera(model.RenderPositions(model.mean()));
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

}  // namespace

void AddBenchCommands(CLI::App& app, const GlobalOptions& global) {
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
  r->callback([args, &global] { RunBenchRender(*args, global); });

  auto corpus_dir = std::make_shared<std::string>();
  auto* c = bench->add_subcommand("corpus",
                                  "Corpus import + head-motion removal throughput (minutes of 60 Hz data per second).\n"
                                  "Example: viaface bench corpus            (the built-in English corpus)");
  c->add_option("--corpus", *corpus_dir, "Corpus or folder of recordings (default: the built-in English corpus)");
  c->callback([corpus_dir] {
    std::filesystem::path dir = *corpus_dir;
    if (dir.empty())
      dir = synth::EnsureDefaultCorpus(synth::FaceModel::Load(synth::ResolveFaceModel("builtin", {}))).en;
    std::printf("machine: %s\n", MachineDescription().c_str());
    const auto result = corpus::BenchmarkCorpusImport(dir);
    std::printf("%s: %d utterances, %.2f min of marker data, import + head-motion removal in %.2f s: %.1f min/s\n",
                dir.c_str(), result.utterances, result.data_minutes, result.wall_s, result.minutes_per_s);
  });
}

}  // namespace viaface::tools
