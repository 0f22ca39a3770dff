// --also arkit, visemes, glb, web and their options, shared by say and animate.
#include <cstdio>

#include "commands.h"
#include "viaface/base/error.h"
#include "viaface/face/face_assets.h"

namespace viaface::tools {

void AddExportOptions(CLI::App& command, MotionExportArgs& args) {
  command
      .add_option("--arkit-rig", args.arkit_rig,
                  "The ARKit rig that --also arkit solves for: makehuman (the MakeHuman mesh with the TalkingHead "
                  "ARKit targets, all 52) or ict (ICT-FaceKit's 31 ARKit-named shapes)")
      ->capture_default_str();
  command
      .add_option("--morphs", args.morphs,
                  "Morph targets of --also glb and web: pca (the face's principal components, the paper's 7 weights a "
                  "frame, signed), pca-split (each component as pcK+ and pcK-, every weight in [0, 1]: for Blender, "
                  "whose glTF importer clamps negative weights) or arkit (the ARKit rig's 52 shapes with the solved "
                  "weights)")
      ->capture_default_str();
  AddTextureSizeOption(command, args.texture_size);
}

void AddTextureSizeOption(CLI::App& command, int& texture_size) {
  command
      .add_option("--texture-size", texture_size,
                  "Largest side in texels of a texture embedded in the glb (and the web page), larger ones scaled "
                  "down (e.g. 1024 for a smaller file; 0: as the face has them, the person face's skin 2048). Textures that need no "
                  "alpha are JPEG, the others PNG")
      ->capture_default_str()
      ->check(CLI::Range(0, 16384));
}

synth::FaceGlbOptions::Morphs ParseMorphs(const std::string& text) {
  if (text == "pca") return synth::FaceGlbOptions::Morphs::kPca;
  if (text == "pca-split") return synth::FaceGlbOptions::Morphs::kPcaSplit;
  if (text == "arkit") return synth::FaceGlbOptions::Morphs::kArkit;
  throw UsageError("--morphs '" + text + "': expected pca, pca-split or arkit");
}

synth::MotionExports ParseExports(const std::vector<std::string>& kinds, const std::filesystem::path& output,
                                  const MotionExportArgs& args, const std::string& assets) {
  synth::MotionExports exports;
  for (const auto& kind : kinds) synth::AddMotionExport(exports, kind);
  exports.stem = std::filesystem::path(output).replace_extension();
  if (args.arkit_rig != "makehuman" && args.arkit_rig != "ict")
    throw UsageError("--arkit-rig '" + args.arkit_rig + "': expected makehuman or ict");
  exports.arkit_rig = args.arkit_rig;
  exports.morphs = ParseMorphs(args.morphs);
  exports.max_texture_size = args.texture_size;
  if (exports.any()) exports.assets = face::FindAssetsDir(assets);
  return exports;
}

void WarnAboutExports(const std::vector<std::string>& problems, const GlobalOptions& global) {
  for (const auto& p : problems)
    std::fprintf(stderr, "viaface: warning: %s (the movie and the other files are made without it)\n", p.c_str());
  (void)global;
}

void ReportExports(const synth::ExportOutcome& outcome, const GlobalOptions& global) {
  if (!global.quiet) {
    if (!outcome.arkit_fit.empty()) std::fprintf(stderr, "viaface: %s\n", outcome.arkit_fit.c_str());
    for (const auto& path : outcome.written) std::fprintf(stderr, "viaface: wrote %s\n", path.c_str());
  }
  for (const auto& e : outcome.errors) std::fprintf(stderr, "viaface: error: %s\n", e.c_str());
  if (!outcome.errors.empty()) global.exit_code = 1;
}

}  // namespace viaface::tools
