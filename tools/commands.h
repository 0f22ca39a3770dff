// Subcommand registration for the viaface CLI; each file adds one command group.
#pragma once

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "viaface/face/face_catalog.h"
#include "viaface/synth/eye_motion.h"
#include "viaface/synth/framing.h"
#include "viaface/synth/motion_exports.h"

namespace viaface::tools {

/// Options every subcommand shares.
struct GlobalOptions {
  bool quiet = false;
  /// Set by a command whose outcome is a verdict rather than an error (corpus check: 1 when a
  /// problem is fatal); main returns it.
  mutable int exit_code = 0;
};

void AddAnimateCommand(CLI::App& app, const GlobalOptions& global);
void AddFaceCommands(CLI::App& app, const GlobalOptions& global);
void AddAssetsCommands(CLI::App& app, const GlobalOptions& global);
void AddBenchCommands(CLI::App& app, const GlobalOptions& global);
void AddDemoCommand(CLI::App& app, const GlobalOptions& global);
void AddCorpusCommands(CLI::App& app, const GlobalOptions& global);
void AddViaPointCommands(CLI::App& app, const GlobalOptions& global);
void AddCodexCommands(CLI::App& app, const GlobalOptions& global);   // command_codex.cpp
void AddAcousticsCommands(CLI::App& app, const GlobalOptions& global);  // command_acoustics.cpp
void AddSayCommand(CLI::App& app, const GlobalOptions& global);      // command_say.cpp
void AddExportCommand(CLI::App& app, const GlobalOptions& global);   // command_export.cpp
void AddBatchCommand(CLI::App& app, const GlobalOptions& global);    // command_batch.cpp
/// `viaface bench say` and `viaface bench codex`, added to the bench group by AddBenchCommands.
void AddBenchSayCommand(CLI::App& bench, const GlobalOptions& global);    // command_say.cpp
void AddBenchCodexCommand(CLI::App& bench, const GlobalOptions& global);  // command_bench_codex.cpp

/// Parses "#RRGGBB" (sRGB) into linear RGB; throws UsageError.
Eigen::Vector3f ParseColour(const std::string& text);
/// The face catalogue's options with --assets DIR (empty: $VIAFACE_ASSETS, then the user data dir).
/// skin and hair choose the person face's look (empty: its defaults).
inline face::FaceCatalogOptions CatalogOptions(const std::string& assets_dir, const std::string& skin = "",
                                               const std::string& hair = "") {
  face::FaceCatalogOptions options;
  options.assets_dir = assets_dir;
  options.skin = skin;
  options.hair = hair;
  return options;
}
/// --skin and --hair (the person face's skin texture and hair), for say, animate and face sheet.
void AddPersonOptions(CLI::App& command, std::string& skin, std::string& hair);
/// Parses "640x480"; throws UsageError.
void ParseSize(const std::string& text, int& width, int& height);
/// --size, else --aspect (16:9 → 1280x720, 4:3 → 640x480), else 640x480; both given, or an
/// aspect other than those: UsageError.
void ParseSizeOrAspect(const std::string& size, const std::string& aspect, int& width, int& height);

/// How a talking face looks on screen, shared by say and animate: --framing, --blink, --gaze,
/// --seed (command_animate.cpp).
struct LookArgs {
  std::string framing = "head", blink = "on", gaze = "on";
  std::uint64_t seed = synth::kDefaultSeed;
};
/// Adds the four options to a subcommand.
void AddLookOptions(CLI::App& command, LookArgs& args);
/// The parsed look: UsageError for a value that is not one of the choices.
struct Look {
  synth::Framing framing = synth::Framing::kHead;
  synth::EyeMotionOptions eyes;
  std::uint64_t seed = synth::kDefaultSeed;
};
Look ParseLook(const LookArgs& args);

/// The camera's angle and the background, shared by say and animate: --view, --background.
struct ViewArgs {
  std::string view = "0,0", background = "#7a808a";
};
void AddViewOptions(CLI::App& command, ViewArgs& args);
/// Sets render.yaw_deg, pitch_deg and background (linear RGB); UsageError for a bad value.
void ApplyView(const ViewArgs& args, render::RenderOptions& render);

/// The options of the motion exports (--also arkit, visemes, glb, web), shared by say and animate
/// (export_options.cpp).
struct MotionExportArgs {
  std::string arkit_rig = "makehuman", morphs = "pca";
  int texture_size = 0;  // --texture-size: largest side of a glb texture, 0 = as the face has it
};
void AddExportOptions(CLI::App& command, MotionExportArgs& args);
/// --texture-size (say, animate and export).
void AddTextureSizeOption(CLI::App& command, int& texture_size);
/// --morphs: "pca" | "pca-split" | "arkit"; UsageError otherwise.
synth::FaceGlbOptions::Morphs ParseMorphs(const std::string& text);
/// The exports of `kinds` (names AddMotionExport does not know are left for the caller) beside
/// `output`, with the rig's data from --assets (FindAssetsDir). UsageError for a bad --arkit-rig
/// or --morphs.
synth::MotionExports ParseExports(const std::vector<std::string>& kinds, const std::filesystem::path& output,
                                  const MotionExportArgs& args, const std::string& assets);
/// Before the run: one line on stderr for each export that will fail (the movie is made anyway).
void WarnAboutExports(const std::vector<std::string>& problems, const GlobalOptions& global);
/// After the run: the files written, and each failed export as an error line, which makes the
/// exit code 1 (the movie and the other files stay).
void ReportExports(const synth::ExportOutcome& outcome, const GlobalOptions& global);

}  // namespace viaface::tools
