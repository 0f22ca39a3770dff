// viaface demo: a first movie with nothing but the built-in defaults. flite speaks the text and
// the face is posed through one key posture per phone (vowels to the vowel postures, bilabials
// closed). This is a key-frame demo of the face, renderer and muxer, not the codex synthesis
// of `say`, which picks measured via-point arrays instead.
#include <cstdio>
#include <map>
#include <memory>

#include "commands.h"
#include "progress.h"
#include "viaface/base/error.h"
#include "viaface/face/face_catalog.h"
#include "viaface/face/posture_sequence.h"
#include "viaface/frontend/flite_speech.h"
#include "viaface/synth/animate.h"

namespace viaface::tools {
// Named, not anonymous: the CLI is a unity build (tools/CMakeLists.txt), and there the helpers of
// several command files share one translation unit.
namespace demo_command {

// flite phone → the nearest of the eight canonical postures.
std::string PostureForPhone(const std::string& phone) {
  static const std::map<std::string, std::string> table = {
      {"aa", "a"}, {"ah", "a"},  {"ao", "o"}, {"aw", "a"}, {"ay", "a"}, {"ae", "e"}, {"eh", "e"},
      {"ey", "e"}, {"er", "e"},  {"ih", "i"}, {"iy", "i"}, {"y", "i"},  {"uw", "u"}, {"uh", "u"},
      {"w", "u"},  {"ow", "o"},  {"oy", "o"}, {"p", "clenched"}, {"b", "clenched"}, {"m", "clenched"},
  };
  const auto it = table.find(phone);
  return it == table.end() ? "relaxed" : it->second;
}

struct DemoArgs {
  std::string text = "Hello. I am a talking face, made of eight postures and eighteen markers.";
  std::string face = "auto", output = "demo.mp4", size = "640x480";
  double rate = 1.0;
};

void RunDemo(const DemoArgs& args, const GlobalOptions& global) {
  const face::FaceModel model = face::FaceModel::Load(face::ResolveFaceModel(args.face, {}));
  const frontend::Speech speech = frontend::SpeakWithFlite(args.text, args.rate);
  std::vector<face::PostureHold> holds;
  for (const auto& phone : speech.phones)
    if (phone.end_s > phone.start_s) holds.push_back({PostureForPhone(phone.phone), phone.end_s - phone.start_s});
  face::PostureSequenceOptions pose;
  pose.transition_s = 0.08;
  pose.head_sway_deg = 2.0;
  pose.head_sway_mm = 2.0;
  const corpus::MarkerTrack track = face::PoseThroughPostures(model, holds, pose);

  synth::AnimateOptions options;
  ParseSize(args.size, options.render.width, options.render.height);
  const synth::FaceDrive drive = synth::PrepareFaceDrive(track, model, options, "demo");
  Progress progress("demo", global.quiet);
  options.progress = [&](int done, int total) { progress.Update(done, total); };
  const auto summary = synth::AnimateToMovie(model, drive, speech.audio, "flite speech", args.output, options);
  progress.Done();
  if (!global.quiet)
    std::fprintf(stderr, "viaface: wrote %s: %.2f s, %d frames, face '%s'\n", args.output.c_str(), summary.duration_s,
                 summary.frames, model.name().c_str());
}

}  // namespace demo_command

void AddDemoCommand(CLI::App& app, const GlobalOptions& global) {
  using namespace demo_command;
  auto args = std::make_shared<DemoArgs>();
  auto* cmd = app.add_subcommand("demo",
                                 "A first movie from the built-in defaults: flite speech, the face posed per phone.\n"
                                 "Example: viaface demo -o demo.mp4\n"
                                 "         viaface demo --text \"Good morning\" --face builtin -o morning.mp4");
  cmd->add_option("--text", args->text, "English text to speak")->capture_default_str();
  cmd->add_option("--face", args->face, "Face: auto, builtin, person, ict, makehuman, or a .vfm file")->capture_default_str();
  cmd->add_option("--rate", args->rate, "Speaking-rate factor")->capture_default_str()->check(CLI::Range(0.25, 4.0));
  cmd->add_option("--size", args->size, "Frame size WxH")->capture_default_str();
  cmd->add_option("-o,--output", args->output, "Movie to write (.mp4 or .mkv)")->capture_default_str();
  cmd->callback([args, &global] { RunDemo(*args, global); });
}

}  // namespace viaface::tools
