// The exports of a movie's whole motion (motion_exports.h).
#include "viaface/synth/motion_exports.h"

#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>
#include <optional>
#include <random>

#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"
#include "viaface/corpus/audio.h"
#include "viaface/face/arkit_rig.h"
#include "viaface/render/web_viewer.h"
#include "viaface/synth/arkit_export.h"
#include "viaface/synth/viseme_tracks.h"

namespace viaface::synth {
namespace {

// The viseme tracks' files, in VisemeFiles order.
constexpr const char* kVisemeSuffixes[] = {".oculus.csv", ".azure.json", ".polly.jsonl", ".rhubarb.tsv",
                                           ".rhubarb.json"};

std::string Bytes(const std::vector<std::uint8_t>& bytes) { return {bytes.begin(), bytes.end()}; }

// 16-bit WAV bytes of the movie's audio, through the one WAV writer (libsndfile) and a temporary file.
std::vector<std::uint8_t> WavBytes(const corpus::Audio& audio) {
  const std::filesystem::path temp =
      std::filesystem::temp_directory_path() / ("viaface-audio-" + std::to_string(std::random_device{}()) + ".wav");
  corpus::WriteWav(temp, audio);
  std::ifstream in(temp, std::ios::binary);
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
  std::error_code ignored;
  std::filesystem::remove(temp, ignored);
  return bytes;
}

std::string Message(const std::exception& e) { return e.what(); }

std::vector<std::uint8_t> ArkitGlb(const face::ArkitRig& rig, const ArkitTrack& track, const FaceMotion& motion,
                                   const FaceGlbOptions& options, const std::filesystem::path& assets) {
  const ArkitMeshMorphs morphs = ArkitMeshMorphsOfRig(rig, assets);
  return FaceMotionGlbArkit(morphs, ArkitTargetWeights(morphs, track.weights), motion, options);
}

}  // namespace

std::vector<std::uint8_t> MotionGlb(const face::FaceModel& model, const FaceMotion& motion, const FaceGlbOptions& options,
                                    const std::string& arkit_rig, const std::filesystem::path& assets) {
  if (options.morphs != FaceGlbOptions::Morphs::kArkit) return FaceMotionGlb(model, motion, options);
  const face::ArkitRig rig = face::LoadArkitRig(arkit_rig, assets);
  return ArkitGlb(rig, SolveArkitTrack(rig, model, motion), motion, options, assets);
}

std::filesystem::path MotionExports::File(std::string_view suffix) const {
  return std::filesystem::path(stem.string() + std::string(suffix));
}

std::vector<std::filesystem::path> MotionExports::Files(bool has_audio) const {
  std::vector<std::filesystem::path> files;
  if (arkit) files = {File(".arkit.csv"), File(".arkit.json")};
  if (visemes)
    for (const char* suffix : kVisemeSuffixes) files.push_back(File(suffix));
  if (glb) {
    files.push_back(File(".glb"));
    if (has_audio && audio_beside.empty()) files.push_back(File(".wav"));
  }
  if (web) files.push_back(File(".html"));
  return files;
}

bool AddMotionExport(MotionExports& exports, std::string_view kind) {
  if (kind == "arkit") exports.arkit = true;
  else if (kind == "visemes") exports.visemes = true;
  else if (kind == "glb") exports.glb = true;
  else if (kind == "web") exports.web = true;
  else return false;
  return true;
}

std::vector<std::string> CheckMotionExports(const MotionExports& exports, bool has_phones) {
  std::vector<std::string> problems;
  const bool needs_rig = exports.arkit || ((exports.glb || exports.web) && exports.morphs == FaceGlbOptions::Morphs::kArkit);
  if (needs_rig) {
    try {
      face::LoadArkitRig(exports.arkit_rig, exports.assets);
    } catch (const InputError& e) {
      problems.push_back("--also arkit: " + Message(e));
    }
  }
  if (exports.visemes && !has_phones)
    problems.push_back("--also visemes: no phones to make visemes of (animate: give the recording's phone labels "
                       "with --labels FILE)");
  if (exports.web) {
    try {
      render::WebViewerBundle();
    } catch (const InputError& e) {
      problems.push_back("--also web: " + Message(e));
    }
  }
  return problems;
}

ExportOutcome WriteMotionExports(const MotionExports& exports, const face::FaceModel& model, const FaceMotion& motion) {
  ExportOutcome outcome;
  // Each export on its own: one that fails is reported and the others are still written.
  auto attempt = [&](const char* name, const std::function<void()>& write) {
    try {
      write();
    } catch (const std::exception& e) {
      outcome.errors.push_back(std::string("--also ") + name + ": " + Message(e));
    }
  };
  auto commit = [&](const std::filesystem::path& path, std::string_view bytes) {
    base::PendingFile file(path, bytes);
    file.Commit();
    outcome.written.push_back(path);
  };

  std::optional<face::ArkitRig> rig;
  std::optional<ArkitTrack> arkit;
  const bool arkit_morphs = exports.morphs == FaceGlbOptions::Morphs::kArkit && (exports.glb || exports.web);
  if (exports.arkit || arkit_morphs)
    attempt("arkit", [&] {
      rig.emplace(face::LoadArkitRig(exports.arkit_rig, exports.assets));
      arkit.emplace(SolveArkitTrack(*rig, model, motion));
      double rms = 0, worst = 0;
      for (Eigen::Index f = 0; f < arkit->fit_rms_mm.size(); ++f) {
        rms += arkit->fit_rms_mm[f] * arkit->fit_rms_mm[f];
        worst = std::max(worst, arkit->fit_max_mm[f]);
      }
      rms = arkit->fit_rms_mm.size() ? std::sqrt(rms / arkit->fit_rms_mm.size()) : 0.0;
      char text[160];
      std::snprintf(text, sizeof text, "ARKit fit on rig '%s': %.2f mm RMS over markers and frames, worst marker %.2f mm",
                    rig->name.c_str(), rms, worst);
      outcome.arkit_fit = text;
      if (!exports.arkit) return;
      commit(exports.File(".arkit.csv"), FormatLiveLinkCsv(*arkit));
      commit(exports.File(".arkit.json"), FormatArkitJson(*arkit));
    });

  const bool has_audio = motion.audio.rate_hz > 0 && !motion.audio.samples.empty();
  const std::filesystem::path audio_file =
      !has_audio ? std::filesystem::path() : !exports.audio_beside.empty() ? exports.audio_beside : exports.File(".wav");
  if (exports.visemes)
    attempt("visemes", [&] {
      if (motion.phones.empty()) throw InputError("no phones to make visemes of (animate: give --labels FILE)");
      const VisemeFiles files = FormatVisemeTracks(motion, audio_file.filename().string());
      const std::string* texts[] = {&files.oculus_csv, &files.azure_json, &files.polly_jsonl, &files.rhubarb_tsv,
                                    &files.rhubarb_json};
      for (int i = 0; i < 5; ++i) commit(exports.File(kVisemeSuffixes[i]), *texts[i]);
    });

  if (exports.glb || exports.web) {
    std::vector<std::uint8_t> glb, wav;
    attempt(exports.glb ? "glb" : "web", [&] {
      if (arkit_morphs && !arkit) throw InputError("--morphs arkit needs the ARKit weights, which failed (above)");
      FaceGlbOptions options;
      options.morphs = exports.morphs;
      options.max_texture_size = exports.max_texture_size;
      options.audio_file = audio_file.filename().string();
      glb = arkit_morphs ? ArkitGlb(*rig, *arkit, motion, options, exports.assets) : FaceMotionGlb(model, motion, options);
      if (has_audio) wav = WavBytes(motion.audio);
      if (!exports.glb) return;
      commit(exports.File(".glb"), Bytes(glb));
      if (has_audio && exports.audio_beside.empty()) commit(audio_file, Bytes(wav));
    });
    if (exports.web && !glb.empty())
      attempt("web", [&] {
        const std::filesystem::path bundle = render::WebViewerBundle();
        std::ifstream in(bundle, std::ios::binary);
        const std::string js((std::istreambuf_iterator<char>(in)), {});
        if (!in.good() && !in.eof()) throw InputError(bundle.string(), "", "cannot read the web viewer's bundle");
        commit(exports.File(".html"),
               render::FormatViewerHtml(glb, wav, exports.stem.filename().string() + " (viaface)", js));
      });
  }
  return outcome;
}

}  // namespace viaface::synth
