// viaface animate: measured marker trajectories (+ the recording's audio) → movie or still.
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>

#include "commands.h"
#include "progress.h"
#include "viaface/base/error.h"
#include "viaface/codex/viapoint_stream.h"
#include "viaface/corpus/marker_file.h"
#include "viaface/face/face_catalog.h"
#include "viaface/synth/animate.h"
#include "viaface/synth/face_acoustics.h"
#include "viaface/synth/viapoint_coding.h"

namespace viaface::tools {

void ParseSize(const std::string& text, int& width, int& height) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w < 16 ||
      h < 16 || w > 7680 || h > 4320 || w % 2 || h % 2)
    throw UsageError("--size '" + text + "': expected WxH with even sizes from 16x16 to 7680x4320, e.g. 640x480");
  width = w;
  height = h;
}

void ParseSizeOrAspect(const std::string& size, const std::string& aspect, int& width, int& height) {
  if (!size.empty() && !aspect.empty()) throw UsageError("--aspect is a shorthand for --size: give one of them");
  if (!size.empty()) return ParseSize(size, width, height);
  if (aspect.empty() || aspect == "4:3") width = 640, height = 480;
  else if (aspect == "16:9") width = 1280, height = 720;
  else throw UsageError("--aspect '" + aspect + "': expected 16:9 or 4:3 (or give --size WxH)");
}

namespace {

bool ParseOnOff(const std::string& option, const std::string& value) {
  if (value == "on") return true;
  if (value == "off") return false;
  throw UsageError(option + " '" + value + "': expected on or off");
}

}  // namespace

void AddPersonOptions(CLI::App& command, std::string& skin, std::string& hair) {
  command.add_option("--skin", skin, "Skin of the person face: light-female (default), light-male or dark-male");
  command.add_option("--hair", hair, "Hair of the person face: short02 (default) or none");
}

void AddLookOptions(CLI::App& command, LookArgs& args) {
  command
      .add_option("--framing", args.framing,
                  "Camera: head (crown to chin fill 85 % of the height, eyes level), shoulders (the head 55 %, "
                  "the neck below), mouth (nose tip to chin: lip-reading stimuli)")
      ->capture_default_str();
  command
      .add_option("--blink", args.blink,
                  "Spontaneous blinks, on or off: about 23 a minute (speaking; 17 at rest), 0.27 s each, from the "
                  "face's blink shape (a face without one does not blink)")
      ->capture_default_str();
  command
      .add_option("--gaze", args.gaze,
                  "Eyes on the camera with small saccades (1-3 degrees every 1-4 s), on or off (off: eyes fixed in the "
                  "head)")
      ->capture_default_str();
  command.add_option("--seed", args.seed, "Seed of the blinks, gaze and head drift (same seed, same movie)")
      ->capture_default_str();
}

Look ParseLook(const LookArgs& args) {
  Look look;
  look.framing = synth::ParseFraming(args.framing);
  look.eyes.blink.enabled = ParseOnOff("--blink", args.blink);
  look.eyes.gaze.enabled = ParseOnOff("--gaze", args.gaze);
  look.seed = args.seed;
  return look;
}

Eigen::Vector3f ParseColour(const std::string& text) {
  unsigned rgb = 0;
  char extra = 0;
  if (text.size() != 7 || std::sscanf(text.c_str(), "#%6x%c", &rgb, &extra) != 1)
    throw UsageError("--background '" + text + "': expected #RRGGBB, e.g. #7a808a");
  Eigen::Vector3f linear;
  for (int c = 0; c < 3; ++c) {  // sRGB → linear (IEC 61966-2-1), since the renderer shades in linear RGB
    const float v = ((rgb >> (16 - 8 * c)) & 0xff) / 255.0f;
    linear[c] = v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
  }
  return linear;
}

void AddViewOptions(CLI::App& command, ViewArgs& args) {
  command.add_option("--view", args.view, "View angle YAW,PITCH in degrees (turns the camera about the framed face)")
      ->capture_default_str();
  command.add_option("--background", args.background, "Background colour, #RRGGBB (sRGB)")->capture_default_str();
}

void ApplyView(const ViewArgs& args, render::RenderOptions& render) {
  if (std::sscanf(args.view.c_str(), "%f,%f", &render.yaw_deg, &render.pitch_deg) != 2)
    throw UsageError("--view '" + args.view + "': expected YAW,PITCH in degrees, e.g. 30,0");
  render.background = ParseColour(args.background);
}

// Named, not anonymous: the CLI is a unity build (tools/CMakeLists.txt), and there the helpers of
// several command files share one translation unit.
namespace animate_command {

struct AnimateArgs {
  std::string markers, viapoints, audio, face = "auto", head = "natural", size, aspect, output;
  std::string assets, skin, hair;
  ViewArgs view;
  std::string acoustic_model, labels;  // --audio face: the face-to-acoustics model, optional phone labels
  std::vector<std::string> head_markers, ignore_markers, also;
  MotionExportArgs exports;
  double fps = 60.0, audio_tolerance_s = 0.5, still_s = -1.0;
  int samples = 0, crf = 20;  // samples 0: 4 for a still, 1 for a movie
  std::string preset = "veryfast";
  bool no_audio = false;
  bool face_given = false;  // --face on the command line (else a coefficient stream picks its own)
  LookArgs look;
};

void RunAnimate(const AnimateArgs& args, const GlobalOptions& global) {
  synth::AnimateOptions options;
  options.fps = args.fps;
  ParseSizeOrAspect(args.size, args.aspect, options.render.width, options.render.height);
  const Look look = ParseLook(args.look);
  options.framing = look.framing;
  options.eyes = look.eyes;
  options.seed = look.seed;
  ApplyView(args.view, options.render);
  // MSAA costs about 4x per frame on llvmpipe: movies default to 1 sample, stills to 4.
  options.render.samples = args.samples > 0 ? args.samples : (args.still_s >= 0.0 ? 4 : 1);
  options.head = synth::ParseHeadMode(args.head);
  options.audio_tolerance_s = args.audio_tolerance_s;
  options.ignore_markers = args.ignore_markers;
  options.x264_preset = args.preset;
  options.crf = args.crf;
  if (args.markers.empty() == args.viapoints.empty())
    throw UsageError("animate needs exactly one of --markers FILE and --viapoints FILE.vpt");
  const bool from_viapoints = !args.viapoints.empty();
  // A via-point stream carries no audio of its own, so a silent movie needs no --no-audio.
  if (args.audio.empty() && !args.no_audio && !from_viapoints)
    throw UsageError("animate needs --audio FILE (or --no-audio for a silent movie)");
  // `--audio face`: speech synthesised from the markers alone (a file named face: ./face).
  const bool face_audio = args.audio == "face" && !args.no_audio;
  if (face_audio && from_viapoints)
    throw UsageError("--audio face needs --markers: the face-to-acoustics model reads marker tracks, not via-point "
                     "streams (decode one with `viaface viapoint decode F.vpt -o F.csv` and animate that)");
  if (!face_audio && !args.acoustic_model.empty()) throw UsageError("--acoustic-model goes with --audio face");
  options.exports = ParseExports(args.also, args.output, args.exports, args.assets);
  for (const auto& kind : args.also)
    if (!synth::AddMotionExport(options.exports, kind))
      throw UsageError("--also '" + kind + "': expected a comma-separated list of " + synth::kMotionExportNames);
  if (options.exports.any() && args.still_s >= 0.0) throw UsageError("--also makes exports of a movie, not of a --still");
  if (!face_audio && !options.exports.visemes && !args.labels.empty())
    throw UsageError("--labels goes with --audio face or --also visemes");

  std::optional<face::FaceModel> loaded;
  std::optional<synth::FaceDrive> prepared;
  std::optional<corpus::MarkerTrack> track;
  if (from_viapoints) {
    // Decoded motion: head fixed (the stream codes the face only). A coefficient stream is
    // rendered with its own face model unless --face names one (checked by fingerprint).
    const codex::ViaPointStream stream = codex::ReadViaPointFile(args.viapoints);
    std::string face = args.face;
    if (!args.face_given && stream.header.basis == codex::ChannelBasis::kFaceCoefficients)
      face = stream.header.model_name;
    loaded = face::FaceModel::Load(face::ResolveFaceModel(face, CatalogOptions(args.assets, args.skin, args.hair)));
    prepared = synth::FaceDriveFromViaPoints(stream, *loaded, options.fps, args.viapoints);
  } else {
    corpus::MarkerFileOptions read;
    read.head_markers = args.head_markers;
    track = corpus::ReadMarkerFile(args.markers, read);
    loaded = face::FaceModel::Load(face::ResolveFaceModel(args.face, CatalogOptions(args.assets, args.skin, args.hair)));
    prepared = synth::PrepareFaceDrive(*track, *loaded, options, args.markers);
  }
  const face::FaceModel& model = *loaded;
  const synth::FaceDrive& drive = *prepared;

  if (args.still_s >= 0.0) {
    synth::AnimateStill(model, drive, args.still_s, args.output, options);
    if (!global.quiet) std::fprintf(stderr, "viaface: wrote %s (frame at %.3f s)\n", args.output.c_str(), args.still_s);
    return;
  }
  // Face-driven speech is made before any frame, so a bad model fails before rendering starts.
  std::optional<synth::TrackSpeech> speech;
  std::string acoustic_model_name;
  if (face_audio) {
    std::filesystem::path model_path = args.acoustic_model;
    if (model_path.empty()) {
      // The default English model of this very face (trained and cached on first use).
      FirstUseProgress progress("en acoustic model of this face", global.quiet);
      const synth::DefaultAcousticModel made = synth::EnsureDefaultAcousticModel(model, "en", std::ref(progress));
      progress.Report(made.corpus_generated, made.generated);
      model_path = made.path;
    }
    acoustic_model_name = model_path.string();
    const acoustics::FaceAcousticModel acoustic_model = acoustics::FaceAcousticModel::Load(model_path);
    synth::LabelSegments labels;
    if (!args.labels.empty()) labels = synth::ReadLabelSegments(args.labels);
    speech = synth::SpeechFromTrack(acoustic_model, acoustic_model_name, *track, args.markers, &model, labels.phones,
                                    labels.words);
  }

  if (!args.labels.empty() && options.exports.visemes) {
    synth::LabelSegments labels = synth::ReadLabelSegments(args.labels);
    // Labels are on the recording's clock; the movie starts at the track's first frame.
    const double start = track ? track->start_time_s : 0.0;
    for (auto* tier : {&labels.phones, &labels.words})
      for (auto& segment : *tier) segment.start_s -= start, segment.end_s -= start;
    options.phones = std::move(labels.phones);
    options.words = std::move(labels.words);
  }
  WarnAboutExports(synth::CheckMotionExports(options.exports, !options.phones.empty()), global);
  Progress progress("animate", global.quiet);
  options.progress = [&](int done, int total) { progress.Update(done, total); };
  synth::AnimateSummary summary;
  if (speech) {
    summary = synth::AnimateToMovie(model, drive, speech->audio, "speech from " + args.markers, args.output, options);
  } else {
    std::optional<std::filesystem::path> audio;
    if (!args.no_audio && !args.audio.empty()) audio = args.audio;
    summary = synth::AnimateToMovie(model, drive, audio, args.output, options);
  }
  progress.Done();
  if (!global.quiet) {
    std::fprintf(stderr, "viaface: wrote %s: %d frames, %.3f s at %g fps, face '%s'", args.output.c_str(),
                 summary.frames, summary.duration_s, args.fps, model.name().c_str());
    if (summary.audio_adjust_s > 0) std::fprintf(stderr, ", audio padded by %.3f s", summary.audio_adjust_s);
    if (summary.audio_adjust_s < 0) std::fprintf(stderr, ", audio trimmed by %.3f s", -summary.audio_adjust_s);
    if (summary.frames_without_markers)
      std::fprintf(stderr, ", %d frames without any face marker held the previous shape", summary.frames_without_markers);
    if (speech)
      std::fprintf(stderr, ", speech from the face (%s; %s)", acoustic_model_name.c_str(),
                   speech->voicing_from_labels ? "voicing and F0 from the labels"
                                               : "voiced where the predicted log RMS is within 20 dB of its 95th percentile");
    std::fprintf(stderr, "\n");
  }
  ReportExports(summary.exports, global);
}

}  // namespace animate_command

void AddAnimateCommand(CLI::App& app, const GlobalOptions& global) {
  using namespace animate_command;
  auto args = std::make_shared<AnimateArgs>();
  auto* cmd = app.add_subcommand("animate",
                                 "Drive the face from measured marker trajectories and mux the recording's audio.\n"
                                 "Example: viaface animate --markers take1.csv --audio take1.wav -o take1.mp4\n"
                                 "         viaface animate --markers take1.csv --audio take1.wav --framing mouth --aspect 16:9 "
                                 "-o lips.mp4\n"
                                 "         viaface animate --markers take1.csv --no-audio --still 1.2 -o frame.png\n"
                                 "         viaface animate --viapoints take1.vpt --audio take1.wav -o decoded.mp4\n"
                                 "         viaface animate --markers take1.csv --audio take1.wav --labels take1.TextGrid "
                                 "--also arkit,visemes,glb,web -o take1.mp4\n"
                                 "Speech from the markers alone (the face-to-acoustics model; default: the cached English\n"
                                 "model of the face, trained on first use):\n"
                                 "         viaface animate --markers take1.csv --audio face -o take1-face.mp4\n"
                                 "         viaface animate --markers take1.csv --audio face --acoustic-model en.acm "
                                 "--labels take1.TextGrid -o take1-face.mp4");
  cmd->add_option("--markers", args->markers,
                  "Marker file: viaface CSV/TSV (time_s, then NAME.x,NAME.y,NAME.z in mm), C3D, Qualisys TSV");
  cmd->add_option("--viapoints", args->viapoints,
                  "Instead of --markers: a .vpt via-point stream, decoded and rendered with the head fixed "
                  "(audio optional)");
  cmd->add_option("--audio", args->audio,
                  "The recording's audio (WAV, FLAC, ...), or face: speech synthesised from the markers alone (with "
                  "--markers; a file named face: ./face)");
  cmd->add_option("--acoustic-model", args->acoustic_model,
                  "With --audio face: the face-to-acoustics model (.acm; default: the cached default English model "
                  "of the face)");
  cmd->add_option("--labels", args->labels,
                  "Phone (and word) labels on the markers' clock (TextGrid, .lab, .json): with --audio face for "
                  "voicing and F0 (without them, voiced where the predicted loudness is high); with --also visemes "
                  "the phones of the viseme tracks");
  cmd->add_flag("--no-audio", args->no_audio, "Make a silent movie");
  cmd->add_option("--also", args->also,
                  "Exports beside the movie, made from the motion it shows: arkit (OUT.arkit.csv as Live Link Face "
                  "writes it, OUT.arkit.json), visemes (needs --labels: OUT.oculus.csv, OUT.azure.json, OUT.polly.jsonl, "
                  "OUT.rhubarb.tsv, OUT.rhubarb.json), glb (OUT.glb, glTF 2.0, the audio beside as OUT.wav), web "
                  "(OUT.html, a self-contained three.js player)")
      ->delimiter(',');
  AddExportOptions(*cmd, args->exports);
  auto* face = cmd->add_option("--face", args->face,
                               "Face: auto, builtin, person, ict, makehuman, or a .vfm model file (with --viapoints and a "
                               "coefficient stream: the stream's own face by default)")
                   ->capture_default_str();
  cmd->add_option("--assets", args->assets,
                  "Third-party data folder of ict and makehuman (default: $VIAFACE_ASSETS, then the user data dir)");
  cmd->add_option("--head", args->head, "Head motion: natural, fixed, or scaled:K")->capture_default_str();
  cmd->add_option("--head-markers", args->head_markers, "Names of head markers (if the CSV header does not say)")
      ->delimiter(',');
  cmd->add_option("--ignore-markers", args->ignore_markers, "Track markers to drop (comma-separated)")->delimiter(',');
  cmd->add_option("--fps", args->fps, "Frame rate; the trajectories are resampled if it differs")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 240.0));
  cmd->add_option("--size", args->size, "Frame size WxH (default 640x480, or the --aspect's)");
  cmd->add_option("--aspect", args->aspect, "Instead of --size: 16:9 (1280x720) or 4:3 (640x480)");
  AddLookOptions(*cmd, args->look);
  AddPersonOptions(*cmd, args->skin, args->hair);
  AddViewOptions(*cmd, args->view);
  cmd->add_option("--samples", args->samples, "MSAA samples per pixel (1 = off; default 1 for movies, 4 for stills)")
      ->check(CLI::Range(1, 16));
  cmd->add_option("--audio-tolerance", args->audio_tolerance_s,
                  "Audio up to this many seconds longer or shorter than the markers is trimmed or padded with "
                  "silence; more is refused")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 3600.0));
  cmd->add_option("--preset", args->preset, "x264 preset")->capture_default_str();
  cmd->add_option("--crf", args->crf, "x264 constant rate factor (lower = better)")
      ->capture_default_str()
      ->check(CLI::Range(0, 51));
  cmd->add_option("--still", args->still_s, "Write the frame at this time (s) as a PNG instead of a movie");
  cmd->add_option("-o,--output", args->output, "Output: .mp4 (H.264 + AAC), .mkv (H.264 + PCM), or .png with --still")
      ->required();
  cmd->callback([args, face, &global] {
    args->face_given = face->count() > 0;
    RunAnimate(*args, global);
  });
}

}  // namespace viaface::tools
