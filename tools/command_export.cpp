// viaface export: measured marker trajectories → a glTF 2.0 binary (.glb) of the face's motion,
// without rendering (the motion `animate` would render), with the audio copied beside it.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>

#include "commands.h"
#include "progress.h"
#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"
#include "viaface/corpus/marker_file.h"
#include "viaface/face/face_catalog.h"
#include "viaface/render/gltf_writer.h"
#include "viaface/synth/animate.h"
#include "viaface/synth/face_gltf.h"
#include "viaface/synth/face_motion.h"
#include "viaface/synth/motion_exports.h"

namespace viaface::tools {

// Named, not anonymous: the CLI is a unity build (see command_animate.cpp).
namespace export_command {

struct ExportArgs {
  std::string markers, audio, face = "auto", head = "natural", morphs = "pca", output, assets, skin, hair;
  std::string arkit_rig = "makehuman";
  std::vector<std::string> head_markers, ignore_markers;
  double fps = 60.0;
  bool no_textures = false;
  int texture_size = 0;
  LookArgs look;
};

std::string FileBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "cannot open the audio file");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path.string(), "", "cannot read the audio file");
  return bytes;
}

void RunExport(const ExportArgs& args, const GlobalOptions& global) {
  const auto start = std::chrono::steady_clock::now();
  const std::filesystem::path output = args.output;
  if (output.extension() != ".glb")
    throw UsageError("-o '" + args.output + "': export writes glTF binaries, so the output must end in .glb");
  synth::FaceGlbOptions glb;
  glb.morphs = ParseMorphs(args.morphs);
  if (args.arkit_rig != "makehuman" && args.arkit_rig != "ict")
    throw UsageError("--arkit-rig '" + args.arkit_rig + "': expected makehuman or ict");
  glb.textures = !args.no_textures;
  glb.max_texture_size = args.texture_size;

  synth::AnimateOptions options;
  options.fps = args.fps;
  const Look look = ParseLook(args.look);
  options.framing = look.framing;
  options.eyes = look.eyes;
  options.seed = look.seed;
  options.head = synth::ParseHeadMode(args.head);
  options.ignore_markers = args.ignore_markers;

  // The audio is read (and its copy staged) before anything else is written.
  std::optional<base::PendingFile> audio_copy;
  std::string audio_bytes;
  if (!args.audio.empty()) {
    audio_bytes = FileBytes(args.audio);
    const std::filesystem::path beside = std::filesystem::path(output).replace_extension(
        std::filesystem::path(args.audio).extension().empty() ? ".wav" : std::filesystem::path(args.audio).extension());
    glb.audio_file = beside.filename().string();
    audio_copy.emplace(beside, audio_bytes);
  }

  corpus::MarkerFileOptions read;
  read.head_markers = args.head_markers;
  const corpus::MarkerTrack track = corpus::ReadMarkerFile(args.markers, read);
  const face::FaceModel model =
      face::FaceModel::Load(face::ResolveFaceModel(args.face, CatalogOptions(args.assets, args.skin, args.hair)));
  const synth::FaceDrive drive = synth::PrepareFaceDrive(track, model, options, args.markers);
  Progress progress("export", global.quiet);
  options.progress = [&](int done, int total) { progress.Update(done, total); };
  const synth::FaceMotion motion = synth::FaceMotionOfDrive(model, drive, options);
  progress.Done();
  const std::vector<std::uint8_t> bytes =
      synth::MotionGlb(model, motion, glb, args.arkit_rig, face::FindAssetsDir(args.assets));
  base::WriteFileAtomically(output, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  if (audio_copy) audio_copy->Commit();

  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const int targets = render::ReadGlbSummary(output).target_count;
  if (!global.quiet) {
    std::fprintf(stderr, "viaface: wrote %s: %d frames, %.3f s at %g fps, face '%s', %d morph targets, %zu bytes%s%s, %.2f s\n",
                 args.output.c_str(), motion.frames(), motion.duration_s(), motion.fps, model.name().c_str(), targets,
                 bytes.size(), glb.audio_file.empty() ? "" : ", audio ", glb.audio_file.c_str(), seconds);
  }
}

}  // namespace export_command

void AddExportCommand(CLI::App& app, const GlobalOptions& global) {
  using namespace export_command;
  auto args = std::make_shared<ExportArgs>();
  auto* cmd = app.add_subcommand(
      "export",
      "Export the face's motion from measured marker trajectories as glTF 2.0 (.glb), without rendering: the face\n"
      "mesh with its materials and textures, its principal components (and blink) as morph targets with their\n"
      "weights per frame, the head motion as the node's rotation and translation; metres, +y up, +z the face's front.\n"
      "Example: viaface export --face builtin --markers take1.csv --audio take1.wav -o take1.glb\n"
      "         (writes take1.glb and take1.wav beside it; the glb's scene extras name the audio)");
  cmd->add_option("--markers", args->markers,
                  "Marker file: viaface CSV/TSV (time_s, then NAME.x,NAME.y,NAME.z in mm), C3D, Qualisys TSV")
      ->required();
  cmd->add_option("--audio", args->audio, "The recording's audio, copied beside the .glb (same name, its extension)");
  cmd->add_option("--face", args->face, "Face: auto, builtin, person, ict, makehuman, or a .vfm model file")
      ->capture_default_str();
  cmd->add_option("--assets", args->assets,
                  "Third-party data folder of ict and makehuman (default: $VIAFACE_ASSETS, then the user data dir)");
  cmd->add_option("--arkit-rig", args->arkit_rig, "With --morphs arkit: the rig, makehuman or ict")
      ->capture_default_str();
  cmd->add_option("--morphs", args->morphs,
                  "Morph targets: pca (the face's components, 7 signed weights a frame, plus blink), pca-split (each "
                  "component as pcK+ and pcK-, weights in [0, 1], for Blender) or arkit (the ARKit rig's 52 shapes, "
                  "weights solved from the markers)")
      ->capture_default_str();
  cmd->add_flag("--no-textures", args->no_textures, "Leave the textures out (materials get their mean colour)");
  AddTextureSizeOption(*cmd, args->texture_size);
  cmd->add_option("--head", args->head, "Head motion: natural, fixed, or scaled:K")->capture_default_str();
  cmd->add_option("--head-markers", args->head_markers, "Names of head markers (if the CSV header does not say)")
      ->delimiter(',');
  cmd->add_option("--ignore-markers", args->ignore_markers, "Track markers to drop (comma-separated)")->delimiter(',');
  cmd->add_option("--fps", args->fps, "Frame rate of the animation; the trajectories are resampled if it differs")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 240.0));
  AddLookOptions(*cmd, args->look);
  AddPersonOptions(*cmd, args->skin, args->hair);
  cmd->add_option("-o,--output", args->output, "Output .glb")->required();
  cmd->callback([args, &global] { RunExport(*args, global); });
}

}  // namespace viaface::tools
