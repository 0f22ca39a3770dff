// viaface face build | info | pose | sheet: make face-model files, describe them, pose them,
// look at them.
#include <cstdio>
#include <memory>

#include "commands.h"
#include "viaface/base/error.h"
#include "viaface/corpus/marker_file.h"
#include "viaface/face/builtin_head.h"
#include "viaface/face/face_catalog.h"
#include "viaface/face/face_model.h"
#include "viaface/face/posture_sequence.h"
#include "viaface/face/posture_set_import.h"
#include "viaface/render/png_io.h"
#include "viaface/synth/face_sheet.h"

namespace viaface::tools {
// Named, not anonymous: the CLI is a unity build (tools/CMakeLists.txt), and there the helpers of
// several command files share one translation unit.
namespace face_command {

struct BuildArgs {
  bool builtin = false;
  std::string recipe, postures, assets, output, estimator = "ridge";
  int components = -1;
  double ridge = -1.0;
};

void RunBuild(const BuildArgs& args, const GlobalOptions& global) {
  const int sources = int(args.builtin) + int(!args.recipe.empty()) + int(!args.postures.empty());
  if (sources != 1) throw UsageError("face build needs exactly one of --builtin, --recipe, --postures");
  face::FaceModelBuildOptions options;
  options.components = args.components;
  if (args.estimator == "ridge") options.estimator = face::EstimatorKind::kRidge;
  else if (args.estimator == "pinv") options.estimator = face::EstimatorKind::kPseudoInverse;
  else throw UsageError("--estimator '" + args.estimator + "': expected ridge or pinv");
  if (args.ridge >= 0.0) options.ridge_relative = args.ridge;

  face::FaceModelSource source;
  if (args.builtin) source = face::MakeBuiltinHeadSource();
  else if (!args.recipe.empty()) source = face::LoadRigFace(args.recipe, face::FindAssetsDir(args.assets));
  else source = face::ImportPostureSet(args.postures);
  const face::FaceModel model = face::FaceModel::Build(std::move(source), options);
  model.Save(args.output);
  if (!global.quiet) {
    const Eigen::VectorXd share = model.VarianceExplained();
    std::fprintf(stderr, "viaface: wrote %s: face '%s', %d vertices, %d postures, %d components (first %d: %.3f %% of variance)\n",
                 args.output.c_str(), model.name().c_str(), model.vertex_count(), model.posture_count(),
                 model.component_count(), std::min(5, model.component_count()),
                 100.0 * share.head(std::min<Eigen::Index>(5, share.size())).sum());
  }
}

struct PoseArgs {
  std::string face = "auto", sequence = "relaxed:0.3,a:0.4,relaxed:0.3,open:0.5,u:0.4,i:0.4,relaxed:0.3", output;
  face::PostureSequenceOptions options;
};

void RunPose(const PoseArgs& args, const GlobalOptions& global) {
  const auto holds = face::ParsePostureSequence(args.sequence);
  const face::FaceModel model = face::FaceModel::Load(face::ResolveFaceModel(args.face, {}));
  const corpus::MarkerTrack track = face::PoseThroughPostures(model, holds, args.options);
  corpus::WriteMarkerFile(args.output, track);
  if (!global.quiet)
    std::fprintf(stderr, "viaface: wrote %s: %d frames at %g Hz, %d markers of face '%s'\n", args.output.c_str(),
                 track.frame_count(), track.rate_hz, track.marker_count(), model.name().c_str());
}

struct SheetArgs {
  std::string face, output, size = "320x240", framing = "head", background = "#7a808a", assets, skin, hair;
  int samples = 4;
};

void RunSheet(const SheetArgs& args, const GlobalOptions& global) {
  synth::FaceSheetOptions options;
  ParseSize(args.size, options.cell.width, options.cell.height);
  options.framing = synth::ParseFraming(args.framing);
  options.cell.background = ParseColour(args.background);
  options.cell.samples = args.samples;
  const face::FaceModel model = face::FaceModel::Load(face::ResolveFaceModel(args.face, CatalogOptions(args.assets, args.skin, args.hair)));
  const synth::FaceSheet sheet = synth::MakeFaceSheet(model, options);
  render::WritePng(args.output, sheet.image);
  for (std::size_t k = 0; k < sheet.cells.size(); ++k) {
    const int row = static_cast<int>(k) / options.columns + 1, column = static_cast<int>(k) % options.columns + 1;
    std::string what = sheet.cells[k];
    if (what == "blink") what = sheet.blink_closed ? "blink (relaxed, lids closed)" : "blink (no blink shape: relaxed, eyes open)";
    std::printf("cell %zu (row %d, column %d): %s\n", k + 1, row, column, what.c_str());
  }
  std::fflush(stdout);
  if (!global.quiet) {
    if (!sheet.blink_closed)
      std::fprintf(stderr, "viaface: note: face '%s' has no blink shape: cell %zu shows the relaxed face with open eyes\n",
                   model.name().c_str(), sheet.cells.size());
    std::fprintf(stderr, "viaface: wrote %s: %dx%d, %zu cells of %dx%d, face '%s'\n", args.output.c_str(),
                 sheet.image.width, sheet.image.height, sheet.cells.size(), options.cell.width, options.cell.height,
                 model.name().c_str());
  }
}

}  // namespace face_command

void AddFaceCommands(CLI::App& app, const GlobalOptions& global) {
  using namespace face_command;
  auto* face = app.add_subcommand("face", "Face models: build, describe, pose, look at")->require_subcommand(1);

  auto build = std::make_shared<BuildArgs>();
  auto* b = face->add_subcommand(
      "build",
      "Build a face-model file (mean + principal components of 8 key postures, markers, estimator).\n"
      "Example: viaface face build --builtin -o builtin.vfm\n"
      "         viaface face build --recipe ict --assets ../shared/data -o ict.vfm\n"
      "         viaface face build --postures my-scans/ -o mine.vfm   (postures.json + OBJs + markers.json)");
  b->add_flag("--builtin", build->builtin, "The generated built-in head");
  b->add_option("--recipe", build->recipe, "A blendshape rig recipe: ict, makehuman, or a recipe JSON file");
  b->add_option("--postures", build->postures, "A folder of posture OBJs with postures.json and markers.json");
  b->add_option("--assets", build->assets, "Third-party data folder (default: $VIAFACE_ASSETS, then the user data dir)");
  b->add_option("--components", build->components, "Principal components to keep (-1: all non-zero)")
      ->capture_default_str();
  b->add_option("--estimator", build->estimator, "Marker estimator: ridge or pinv")->capture_default_str();
  b->add_option("--ridge", build->ridge, "Ridge strength relative to the largest eigenvalue of P0 P0^T");
  b->add_option("-o,--output", build->output, "Face-model file to write (.vfm)")->required();
  b->callback([build, &global] { RunBuild(*build, global); });

  auto info_model = std::make_shared<std::string>();
  auto* i = face->add_subcommand("info",
                                 "Print a face model's components, variance explained and markers.\n"
                                 "Example: viaface face info builtin    (or a .vfm file)");
  i->add_option("MODEL", *info_model, "Face: auto, builtin, person, ict, makehuman, or a .vfm file")->required();
  i->callback([info_model] {
    const auto model = face::FaceModel::Load(face::ResolveFaceModel(*info_model, {}));
    std::fputs(face::DescribeFaceModel(model).c_str(), stdout);
  });

  auto pose = std::make_shared<PoseArgs>();
  auto* p = face->add_subcommand(
      "pose",
      "Write a marker track (CSV) of the face moving through its postures: fixtures and demos.\n"
      "Example: viaface face pose --face builtin --sequence relaxed:0.3,a:0.4,open:0.5 --head-sway 2 -o poses.csv");
  p->add_option("--face", pose->face, "Face: auto, builtin, person, ict, makehuman, or a .vfm file")->capture_default_str();
  p->add_option("--sequence", pose->sequence, "POSTURE:SECONDS,... (postures: a i u e o open relaxed clenched)")
      ->capture_default_str();
  p->add_option("--rate", pose->options.rate_hz, "Sampling rate (Hz)")->capture_default_str()->check(CLI::Range(1.0, 1000.0));
  p->add_option("--transition", pose->options.transition_s, "Minimum-jerk transition between postures (s)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  p->add_option("--head-sway", pose->options.head_sway_deg, "Rigid head motion amplitude (degrees)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 45.0));
  p->add_option("--head-sway-mm", pose->options.head_sway_mm, "Rigid head translation amplitude (mm)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 500.0));
  p->add_option("--noise", pose->options.noise_mm, "Gaussian measurement noise (mm)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  p->add_option("--seed", pose->options.seed, "Noise seed")->capture_default_str();
  p->add_option("-o,--output", pose->output, "Marker file to write: .csv, .tsv or .c3d")->required();
  p->callback([pose, &global] { RunPose(*pose, global); });

  auto sheet = std::make_shared<SheetArgs>();
  auto* s = face->add_subcommand(
      "sheet",
      "A contact sheet PNG of a face: its key postures (3 x 3 for the 8 canonical ones, in the model's order) and a\n"
      "blink in the last cell; the cell order is printed on stdout.\n"
      "Example: viaface face sheet builtin -o builtin-sheet.png\n"
      "         viaface face sheet makehuman --framing mouth --size 480x360 -o makehuman-mouths.png");
  s->add_option("FACE", sheet->face, "Face: auto, builtin, person, ict, makehuman, or a .vfm file")->required();
  s->add_option("-o,--output", sheet->output, "PNG to write (atomically)")->required();
  s->add_option("--assets", sheet->assets, "Third-party data folder (default: $VIAFACE_ASSETS, then the user data dir)");
  AddPersonOptions(*s, sheet->skin, sheet->hair);
  s->add_option("--size", sheet->size, "Size of one cell WxH")->capture_default_str();
  s->add_option("--framing", sheet->framing, "Camera: head, shoulders or mouth (as for say)")->capture_default_str();
  s->add_option("--background", sheet->background, "Background colour, #RRGGBB (sRGB)")->capture_default_str();
  s->add_option("--samples", sheet->samples, "MSAA samples per pixel")->capture_default_str()->check(CLI::Range(1, 16));
  s->callback([sheet, &global] { RunSheet(*sheet, global); });
}

}  // namespace viaface::tools
