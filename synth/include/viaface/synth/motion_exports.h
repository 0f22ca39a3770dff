// What `--also arkit,visemes,glb,web` makes from a movie's whole motion once it is rendered:
// ARKit weights, viseme tracks, glTF and the browser viewer, each written atomically beside the
// movie. An export that cannot be made is reported, not thrown: the movie and the other files stay.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "viaface/face/face_model.h"
#include "viaface/synth/face_gltf.h"
#include "viaface/synth/face_motion.h"

namespace viaface::synth {

struct MotionExports {
  bool arkit = false, visemes = false, glb = false, web = false;
  std::filesystem::path stem;               // OUT.mp4 → OUT; the files are OUT.arkit.csv, OUT.glb, …
  std::string arkit_rig = "makehuman";      // face::LoadArkitRig: "makehuman" | "ict"
  std::filesystem::path assets;             // the rig's data folder (VIAFACE_ASSETS, ../shared/data)
  FaceGlbOptions::Morphs morphs = FaceGlbOptions::Morphs::kPca;
  int max_texture_size = 0;                 // FaceGlbOptions::max_texture_size of the glb and the page
  /// The glb's audio beside it when the run already writes one (say --also wav); empty: the
  /// exports write OUT.wav themselves when the movie has sound.
  std::filesystem::path audio_beside;

  bool any() const { return arkit || visemes || glb || web; }
  std::filesystem::path File(std::string_view suffix) const;  // stem + suffix, e.g. ".arkit.csv"
  /// Every file these exports would write, in the order they are written.
  std::vector<std::filesystem::path> Files(bool has_audio) const;
};

/// The export names `--also` takes beyond the streamed side files.
constexpr const char* kMotionExportNames = "arkit, visemes, glb, web";
/// Sets the export `kind` names ("arkit" | "visemes" | "glb" | "web") and returns true; false for
/// any other name (the caller's own side files, or a usage error).
bool AddMotionExport(MotionExports& exports, std::string_view kind);

struct ExportOutcome {
  std::vector<std::filesystem::path> written;
  std::vector<std::string> errors;   // one line each, e.g. "--also web: the web viewer is not installed …"
  std::string arkit_fit;             // e.g. "ARKit fit on rig 'makehuman': 0.41 mm RMS, worst frame 1.20 mm"
};

/// What would make an export fail, found before anything is rendered (the rig's data missing,
/// the viewer not installed, visemes without phones): one line per export, as in ExportOutcome.
std::vector<std::string> CheckMotionExports(const MotionExports& exports, bool has_phones);

/// The .glb of `motion` with options.morphs: the model's components (pca, pca-split:
/// FaceMotionGlb), or the ARKit rig's own mesh and shapes with the weights solved from the motion
/// (arkit: LoadArkitRig(arkit_rig, assets), SolveArkitTrack, ArkitMeshMorphsOfRig).
std::vector<std::uint8_t> MotionGlb(const face::FaceModel& model, const FaceMotion& motion, const FaceGlbOptions& options,
                                    const std::string& arkit_rig, const std::filesystem::path& assets);

/// Writes every requested export of `motion`, each atomically.
ExportOutcome WriteMotionExports(const MotionExports& exports, const face::FaceModel& model, const FaceMotion& motion);

}  // namespace viaface::synth
