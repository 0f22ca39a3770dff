// viaface say: typed text → talking-face movie (codex synthesis); viaface bench say: its
// real-time factor and memory.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <iterator>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "bench_machine.h"
#include "commands.h"
#include "progress.h"
#include "viaface/acoustics/face_acoustic_model.h"
#include "viaface/base/error.h"
#include "viaface/codex/codex_file.h"
#include "viaface/face/face_catalog.h"
#include "viaface/frontend/language.h"
#include "viaface/synth/codex_training.h"
#include "viaface/synth/face_acoustics.h"
#include "viaface/synth/say.h"

namespace viaface::tools {
// Named, not anonymous: the CLI is a unity build (tools/CMakeLists.txt), and there the helpers of
// several command files share one translation unit.
namespace say_command {

struct SayArgs {
  std::string text, text_file, output = "say.mp4", audio = "tts", lang = "auto", face = "auto", codex;
  std::string head = "natural", size, aspect, phone_map, preset = "veryfast", acoustic_model = "default", assets, skin, hair;
  std::vector<std::string> also;
  MotionExportArgs exports;
  double rate = 1.0, fps = 60.0;
  int crf = 20, chunk_words = 40;
  bool explain = false;
  bool text_given = false;  // the TEXT argument was on the command line (perhaps empty)
  LookArgs look;
  ViewArgs view;
};

std::string ReadText(const std::string& path) {
  if (path == "-") return std::string(std::istreambuf_iterator<char>(std::cin), {});
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the text file");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// OUT.mp4 → OUT.wav, OUT.csv, OUT.TextGrid, OUT.vpt; the motion exports are left to ParseExports.
synth::SayAlso SideFiles(const std::vector<std::string>& also, const std::filesystem::path& output) {
  synth::SayAlso files;
  synth::MotionExports exports;
  for (const auto& kind : also) {
    std::filesystem::path p = output;
    if (kind == "wav") files.wav = p.replace_extension(".wav");
    else if (kind == "csv") files.csv = p.replace_extension(".csv");
    else if (kind == "textgrid") files.textgrid = p.replace_extension(".TextGrid");
    else if (kind == "vpt") files.vpt = p.replace_extension(".vpt");
    else if (!synth::AddMotionExport(exports, kind))
      throw UsageError("--also '" + kind + "': expected a comma-separated list of wav, csv, textgrid, vpt, " +
                       synth::kMotionExportNames);
  }
  return files;
}

// The codex to synthesise from: a file, or the default codex of the language. The default codex
// is the built-in face's (made once from the built-in corpus, ~1 min, then cached); other faces
// are driven by retargeting its markers, so no second corpus is simulated for them.
codex::Codex LoadCodex(const std::string& file, frontend::Language language, bool quiet, std::string* name) {
  if (!file.empty()) {
    *name = file;
    return codex::ReadCodexFile(file);
  }
  const std::string lang(frontend::ToString(language));
  const face::FaceModel builtin = face::FaceModel::Load(face::ResolveFaceModel("builtin", {}));
  FirstUseProgress progress(lang + " codex", quiet);
  const synth::DefaultCodex made = synth::EnsureDefaultCodex(builtin, lang, std::ref(progress));
  progress.Report(made.corpus_generated, made.generated);
  *name = made.path.string();
  return codex::ReadCodexFile(made.path);
}

// The face-to-acoustics model for --audio face: a file, or the default model of the language
// for the built-in face (the face the default codex was made for; trained once, then cached).
acoustics::FaceAcousticModel LoadAcousticModel(const std::string& file, frontend::Language language, bool quiet,
                                               std::string* name) {
  if (file != "default") {
    *name = file;
    return acoustics::FaceAcousticModel::Load(file);
  }
  const std::string lang(frontend::ToString(language));
  const face::FaceModel builtin = face::FaceModel::Load(face::ResolveFaceModel("builtin", {}));
  FirstUseProgress progress(lang + " acoustic model", quiet);
  const synth::DefaultAcousticModel made = synth::EnsureDefaultAcousticModel(builtin, lang, std::ref(progress));
  progress.Report(made.corpus_generated, made.generated);
  *name = made.path.string();
  return acoustics::FaceAcousticModel::Load(made.path);
}

std::string ChunkText(const synth::SayProgress& p) {
  return "chunk " + std::to_string(p.chunk) + "/" + std::to_string(p.total_chunks);
}

std::string BackoffText(const synth::SaySummary& s) {
  char text[160];
  std::snprintf(text, sizeof text, "triphone %d, viseme %d, diphone %d, monophone %d", s.backoff_counts[0],
                s.backoff_counts[1], s.backoff_counts[2], s.backoff_counts[3]);
  return text;
}

synth::SayOptions MakeOptions(const SayArgs& args, frontend::Language language) {
  synth::SayOptions options;
  options.language = language;
  options.front_end.rate = args.rate;
  options.audio = synth::SayAudioFromString(args.audio);
  options.head = synth::ParseHeadMode(args.head);
  options.fps = args.fps;
  ParseSizeOrAspect(args.size, args.aspect, options.render.width, options.render.height);
  ApplyView(args.view, options.render);
  const Look look = ParseLook(args.look);
  options.framing = look.framing;
  options.eyes = look.eyes;
  options.seed = look.seed;
  options.x264_preset = args.preset;
  options.crf = args.crf;
  options.phone_mapping_file = args.phone_map;
  options.chunk_words = args.chunk_words;
  options.explain = args.explain;
  return options;
}

void RunSay(const SayArgs& args, const GlobalOptions& global) {
  if (args.text_given == !args.text_file.empty())
    throw UsageError(args.text_given ? "say takes the text or --text-file, not both"
                                     : "say needs the text: viaface say \"Hello there.\" (or --text-file FILE)");
  const std::string text = args.text_file.empty() ? args.text : ReadText(args.text_file);
  const std::string text_name = args.text_file.empty() ? "text" : args.text_file;
  // Options first (usage errors before any work), then the language, which reads the text.
  const synth::SayAudio audio = synth::SayAudioFromString(args.audio);
  if (audio != synth::SayAudio::kFace && args.acoustic_model != "default")
    throw UsageError("--acoustic-model is for --audio face");
  const std::filesystem::path output = args.output;
  synth::SayAlso also = SideFiles(args.also, output);
  frontend::Language language;
  try {
    language = args.lang == "auto" ? frontend::DetectLanguage(text) : frontend::LanguageFromString(args.lang);
  } catch (const InputError& e) {
    throw InputError(text_name, e.place(), e.cause());
  }
  synth::SayOptions options = MakeOptions(args, language);
  options.also = also;
  options.exports = ParseExports(args.also, output, args.exports, args.assets);
  options.exports.audio_beside = also.wav;
  if (audio == synth::SayAudio::kNone) options.exports.audio_beside.clear();

  const face::FaceModel model = face::FaceModel::Load(face::ResolveFaceModel(args.face, CatalogOptions(args.assets, args.skin, args.hair)));
  std::string codex_name;
  const codex::Codex codex = LoadCodex(args.codex, language, global.quiet, &codex_name);
  std::optional<acoustics::FaceAcousticModel> acoustic_model;
  if (audio == synth::SayAudio::kFace) {
    acoustic_model.emplace(LoadAcousticModel(args.acoustic_model, language, global.quiet, &options.acoustic_model_name));
    options.acoustic_model = &*acoustic_model;
  }

  WarnAboutExports(synth::CheckMotionExports(options.exports, true), global);
  Progress progress("say", global.quiet);
  options.progress = [&](const synth::SayProgress& p) { progress.Update(p.frames_done, p.frames_total, ChunkText(p)); };
  synth::SaySummary summary;
  try {
    summary = synth::SayToMovie(model, codex, codex_name, text, output, options);
  } catch (const InputError& e) {
    if (e.file() != "text") throw;
    throw InputError(text_name, e.place(), e.cause());
  }
  progress.Done();
  if (args.explain) std::fputs(summary.explanation.c_str(), stdout);
  if (!global.quiet) {
    std::fprintf(stderr, "viaface: wrote %s: %d frames, %.3f s at %g fps (%s, %d chunk%s, %d phones), face '%s'",
                 output.c_str(), summary.frames, summary.duration_s, args.fps, std::string(frontend::ToString(language)).c_str(),
                 summary.chunks, summary.chunks == 1 ? "" : "s", summary.phones, model.name().c_str());
    if (summary.audio_duration_s > 0)
      std::fprintf(stderr, ", audio %.3f s (%s)", summary.audio_duration_s,
                   audio == synth::SayAudio::kFace ? "from the face" : "text-to-speech");
    std::fprintf(stderr, "; back-off: %s; lips closed by constraint in %d of %d bilabials\n", BackoffText(summary).c_str(),
                 summary.closures_enforced, summary.bilabials);
    for (const auto& f : summary.fallbacks) std::fprintf(stderr, "viaface: phone mapping: %s\n", f.c_str());
    for (const auto& n : summary.notes) std::fprintf(stderr, "viaface: note: %s\n", n.c_str());
    for (const auto* p : {&also.wav, &also.csv, &also.textgrid, &also.vpt})
      if (!p->empty()) std::fprintf(stderr, "viaface: wrote %s\n", p->c_str());
  }
  ReportExports(summary.exports, global);
}

// ---------------------------------------------------------------------------------------------
// bench say

// Harvard sentences, list 1 (IEEE 1969): phonetically balanced, 25 s of speech by flite.
constexpr const char* kBenchParagraph =
    "The birch canoe slid on the smooth planks. Glue the sheet to the dark blue background. "
    "It is easy to tell the depth of a well. These days a chicken leg is a rare dish. "
    "Rice is often served in round bowls. The juice of lemons makes fine punch. "
    "The box was thrown beside the parked truck. The hogs were fed chopped corn and garbage. "
    "Four hours of steady work faced us. A large size in stockings is hard to sell.";

// A text of about `words` words: the paragraph's sentences repeated, in blank-line paragraphs.
std::string RepeatedText(int words) {
  std::vector<std::string> sentences;
  {
    std::string s, all = kBenchParagraph;
    for (char c : all) {
      s += c;
      if (c == '.') {
        sentences.push_back(s.front() == ' ' ? s.substr(1) : s);
        s.clear();
      }
    }
  }
  std::string text;
  int count = 0;
  for (std::size_t i = 0; count < words; ++i) {
    const std::string& s = sentences[i % sentences.size()];
    text += s;
    text += (i + 1) % 5 == 0 ? "\n\n" : " ";
    count += static_cast<int>(std::count(s.begin(), s.end(), ' ')) + 1;
  }
  return text;
}

double PeakRssMiB() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // KiB on Linux
}

double CurrentRssMiB() {
  long pages = 0, resident = 0;
  std::ifstream statm("/proc/self/statm");
  statm >> pages >> resident;
  return static_cast<double>(resident) * ::sysconf(_SC_PAGE_SIZE) / (1024.0 * 1024.0);
}

struct BenchSayArgs {
  std::vector<std::string> faces{"builtin", "ict"};
  std::string size = "640x480", preset = "veryfast", codex, audio = "tts", framing = "head";
  std::vector<std::string> also;  // motion exports to make too (arkit, visemes, glb, web)
  double fps = 60.0;
  int words = 0;
};

struct BenchRun {
  synth::SaySummary summary;
  double wall_s = 0;
  double rss_early_mib = 0, rss_max_mib = 0;  // current RSS after the first tenth of the frames; its maximum
};

BenchRun TimeSay(const face::FaceModel& model, const codex::Codex& codex, const std::string& codex_name,
                 const std::string& text, synth::SayOptions options, const std::string& label, bool quiet) {
  const auto movie =
      std::filesystem::temp_directory_path() / ("viaface-bench-say-" + std::to_string(::getpid()) + ".mp4");
  BenchRun run;
  Progress progress(label, quiet);
  options.progress = [&](const synth::SayProgress& p) {
    progress.Update(p.frames_done, p.frames_total, ChunkText(p));
    if (p.frames_done % 60 == 0) {
      const double rss = CurrentRssMiB();
      run.rss_max_mib = std::max(run.rss_max_mib, rss);
      if (run.rss_early_mib == 0 && p.frames_done * 10 >= p.frames_total) run.rss_early_mib = rss;
    }
  };
  options.exports.stem = std::filesystem::path(movie).replace_extension();
  auto remove_outputs = [&] {
    std::filesystem::remove(movie);
    for (const auto& file : options.exports.Files(true)) std::filesystem::remove(file);
  };
  const auto start = std::chrono::steady_clock::now();
  try {
    run.summary = synth::SayToMovie(model, codex, codex_name, text, movie, options);
  } catch (...) {
    remove_outputs();
    throw;
  }
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  progress.Done();
  remove_outputs();
  if (!run.summary.exports.errors.empty()) throw InputError("bench say", "exports", run.summary.exports.errors.front());
  return run;
}

void RunBenchSay(const BenchSayArgs& args, const GlobalOptions& global) {
  SayArgs say;
  say.size = args.size;
  say.preset = args.preset;
  say.fps = args.fps;
  say.audio = args.audio;
  say.look.framing = args.framing;
  synth::SayOptions options = MakeOptions(say, frontend::Language::kEnglish);
  for (const auto& kind : args.also)
    if (!synth::AddMotionExport(options.exports, kind))
      throw UsageError("--also '" + kind + "': expected a comma-separated list of " + synth::kMotionExportNames);
  if (options.exports.any()) options.exports.assets = face::FindAssetsDir("");
  std::string codex_name;
  const codex::Codex codex = LoadCodex(args.codex, frontend::Language::kEnglish, global.quiet, &codex_name);
  std::optional<acoustics::FaceAcousticModel> acoustic_model;
  if (options.audio == synth::SayAudio::kFace) {
    acoustic_model.emplace(LoadAcousticModel("default", frontend::Language::kEnglish, global.quiet, &options.acoustic_model_name));
    options.acoustic_model = &*acoustic_model;
  }
  std::printf("machine: %s\n", MachineDescription().c_str());
  std::string exports;
  for (const auto& kind : args.also) exports += (exports.empty() ? "" : ",") + kind;
  std::printf("say: %dx%d, %g fps, x264 %s, audio %s, codex %s, exports %s\n", options.render.width,
              options.render.height, args.fps, args.preset.c_str(),
              options.audio == synth::SayAudio::kTts    ? "tts (flite)"
              : options.audio == synth::SayAudio::kFace ? "face (the default acoustic model)"
                                                        : "none",
              codex_name.c_str(), exports.empty() ? "none" : exports.c_str());
  std::printf("%-10s %10s %10s %10s %12s %14s\n", "face", "speech s", "wall s", "x real", "frames/s", "peak RSS MiB");
  std::fflush(stdout);
  std::optional<face::FaceModel> first_model;
  for (const auto& face : args.faces) {
    std::filesystem::path path;
    try {
      path = face::ResolveFaceModel(face, {});
    } catch (const std::exception& e) {
      std::printf("%-10s skipped: %s\n", face.c_str(), e.what());
      std::fflush(stdout);
      continue;
    }
    face::FaceModel model = face::FaceModel::Load(path);
    const BenchRun run = TimeSay(model, codex, codex_name, kBenchParagraph, options, "bench say " + face, global.quiet);
    std::printf("%-10s %10.2f %10.2f %10.2f %12.1f %14.1f\n", face.c_str(), run.summary.duration_s, run.wall_s,
                run.summary.duration_s / run.wall_s, run.summary.frames / run.wall_s, PeakRssMiB());
    std::fflush(stdout);
    if (!first_model) first_model.emplace(std::move(model));
  }
  if (args.words > 0 && first_model) {
    const std::string text = RepeatedText(args.words);
    const BenchRun run = TimeSay(*first_model, codex, codex_name, text, options, "bench say long", global.quiet);
    std::printf("long text: %d words, face %s: %.1f s of speech in %.1f s (%.2fx real time), %d chunks; "
                "RSS %.1f MiB after the first tenth, at most %.1f MiB during the run; peak RSS %.1f MiB\n",
                args.words, first_model->name().c_str(), run.summary.duration_s, run.wall_s,
                run.summary.duration_s / run.wall_s, run.summary.chunks, run.rss_early_mib, run.rss_max_mib,
                PeakRssMiB());
  }
}

}  // namespace say_command

void AddSayCommand(CLI::App& app, const GlobalOptions& global) {
  using namespace say_command;
  auto args = std::make_shared<SayArgs>();
  auto* cmd = app.add_subcommand(
      "say",
      "Typed text to a talking-face movie: the front end's phones and timing, triphone units from the codex\n"
      "joined into minimum-jerk marker trajectories, the face driven by them, muxed with the speech.\n"
      "Examples: viaface say \"The birch canoe slid on the smooth planks.\"\n"
      "          viaface say --lang ja \"mukashi mukashi aru tokoro ni\" -o momotaro.mp4\n"
      "          viaface say --text-file story.txt --also wav,csv,textgrid,vpt --explain -o story.mp4\n"
      "          viaface say \"Hello there.\" --also arkit,visemes,glb,web -o hello.mp4   (open hello.html)\n"
      "          viaface say --audio face \"Leaves turn brown and yellow in the fall.\" -o face.mp4\n"
      "          viaface say --framing mouth --aspect 16:9 --head fixed \"Bob bought a big bag.\" -o lips.mp4\n"
      "The first use builds the default corpus and codex of the language (about a minute; cached).");
  auto* text = cmd->add_option("text", args->text, "The text to say (English, or Japanese in romaji or kana)");
  cmd->add_option("--text-file", args->text_file, "Read the text from this UTF-8 file ('-': stdin)");
  cmd->add_option("-o,--output", args->output, "Movie to write: .mp4 (H.264 + AAC), .mkv (H.264 + PCM), .mov")
      ->capture_default_str();
  cmd->add_option("--audio", args->audio,
                  "tts: the text-to-speech waveform (flite / espeak-ng) whose timing drives the face; none: "
                  "a silent movie; face: speech synthesised from the face motion itself (the linear "
                  "face-to-acoustics model)")
      ->capture_default_str();
  cmd->add_option("--acoustic-model", args->acoustic_model,
                  "Face-to-acoustics model for --audio face (viaface acoustics train); default: the built-in "
                  "model of the language, trained on first use (under a minute; cached)")
      ->capture_default_str();
  cmd->add_option("--lang", args->lang, "en, ja, or auto (kana or romaji that is not English → ja)")->capture_default_str();
  cmd->add_option("--rate", args->rate, "Speaking-rate factor (> 1 faster)")->capture_default_str()->check(CLI::Range(0.25, 4.0));
  cmd->add_option("--face", args->face,
                  "Face: auto (the most complete face installed: person, else ict, else makehuman, else builtin), builtin, person, ict, "
                  "makehuman, or a .vfm model file")
      ->capture_default_str();
  cmd->add_option("--assets", args->assets,
                  "Third-party data folder of ict and makehuman (default: $VIAFACE_ASSETS, then the user data dir)");
  cmd->add_option("--codex", args->codex,
                  "Codex file (viaface codex build); default: the built-in codex of the language (built-in face, "
                  "retargeted onto other faces)");
  cmd->add_option("--head", args->head,
                  "Head motion: natural (driven by the voice: nods with its F0, peak about 3 degrees, and a slow "
                  "seeded sway; with --audio none the voice is made for the head alone), fixed, or scaled:K "
                  "(natural times K)")
      ->capture_default_str();
  cmd->add_option("--fps", args->fps, "Frame rate")->capture_default_str()->check(CLI::Range(1.0, 240.0));
  cmd->add_option("--size", args->size, "Frame size WxH (default 640x480, or the --aspect's)");
  cmd->add_option("--aspect", args->aspect, "Instead of --size: 16:9 (1280x720) or 4:3 (640x480)");
  AddLookOptions(*cmd, args->look);
  AddViewOptions(*cmd, args->view);
  AddPersonOptions(*cmd, args->skin, args->hair);
  cmd->add_option("--also", args->also,
                  "Side files beside the movie (OUT.wav, OUT.csv, OUT.TextGrid, OUT.vpt): wav (the speech, 16-bit), "
                  "csv (face markers, mm, head fixed), textgrid (phones and words), vpt (the via points); and the "
                  "exports: arkit (OUT.arkit.csv as Live Link Face writes it, OUT.arkit.json), visemes (OUT.oculus.csv, "
                  "OUT.azure.json, OUT.polly.jsonl, OUT.rhubarb.tsv, OUT.rhubarb.json), glb (OUT.glb, glTF 2.0 with the "
                  "audio beside as OUT.wav), web (OUT.html, a self-contained three.js player)")
      ->delimiter(',');
  AddExportOptions(*cmd, args->exports);
  cmd->add_flag("--explain", args->explain,
                "Print each phone's unit on stdout: context, back-off level, source utterance, costs");
  cmd->add_option("--phone-map", args->phone_map,
                  "JSON {\"front-end phone\": \"codex phone\"} for phones the codex names differently");
  cmd->add_option("--preset", args->preset, "x264 preset")->capture_default_str();
  cmd->add_option("--crf", args->crf, "x264 constant rate factor (lower = better)")
      ->capture_default_str()
      ->check(CLI::Range(0, 51));
  cmd->add_option("--chunk-words", args->chunk_words, "Words per synthesis chunk (long texts are streamed)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->callback([args, text, &global] {
    args->text_given = text->count() > 0;
    RunSay(*args, global);
  });
}

void AddBenchSayCommand(CLI::App& bench, const GlobalOptions& global) {
  using namespace say_command;
  auto args = std::make_shared<BenchSayArgs>();
  auto* cmd = bench.add_subcommand(
      "say",
      "Real-time factor of the whole say pipeline (seconds of speech per second of wall time) and its memory,\n"
      "on a fixed paragraph of about 25 s (Harvard sentences, list 1).\n"
      "Example: viaface bench say --faces builtin,ict --words 5000");
  cmd->add_option("--faces", args->faces, "Faces to measure (skipped with a note when unavailable)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--words", args->words,
                  "Also say a text of this many words (the paragraph repeated) with the first face and report "
                  "how its resident memory grows; 0: no")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--codex", args->codex, "Codex file (default: the built-in English codex)");
  cmd->add_option("--also", args->also,
                  "Motion exports to make with each movie, as say --also: arkit, visemes, glb, web (timed with it)")
      ->delimiter(',');
  cmd->add_option("--audio", args->audio, "tts, face or none (as for say)")->capture_default_str();
  cmd->add_option("--size", args->size, "Frame size WxH")->capture_default_str();
  cmd->add_option("--framing", args->framing, "Camera: head, shoulders or mouth (as for say)")->capture_default_str();
  cmd->add_option("--fps", args->fps, "Frame rate")->capture_default_str()->check(CLI::Range(1.0, 240.0));
  cmd->add_option("--preset", args->preset, "x264 preset")->capture_default_str();
  cmd->callback([args, &global] { RunBenchSay(*args, global); });
}

}  // namespace viaface::tools
