// viaface corpus check | info | import | align | simulate | default: recited corpora.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "progress.h"
#include "viaface/acoustics/forced_aligner.h"
#include "viaface/corpus/corpus_check.h"
#include "viaface/corpus/corpus_import.h"
#include "viaface/corpus/corpus_manifest.h"
#include "viaface/corpus/corpus_stats.h"
#include "viaface/corpus/error.h"
#include "viaface/corpus/textgrid.h"
#include "viaface/synth/corpus_simulation.h"
#include "viaface/synth/face_catalog.h"
#include "viaface/synth/flite_speech.h"
#include "viaface/synth/japanese_front_end.h"

namespace viaface::tools {
namespace {

// Words → phones with the project's front ends, for the text checks and coverage.
corpus::PhoneTranscriber TranscriberFor(const std::string& language) {
  if (language == "ja")
    return [](const std::string& text) -> std::optional<std::vector<std::string>> {
      try {
        return synth::MoraePhonemes(synth::ParseJapanese(text));
      } catch (const std::exception&) {
        return std::nullopt;
      }
    };
  return [](const std::string& text) -> std::optional<std::vector<std::string>> {
    try {
      return synth::TranscribeWithFlite(text);
    } catch (const std::exception&) {
      return std::nullopt;
    }
  };
}

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "cannot open the text file");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A text file as sentences: one per line, and lines split at full stops, question and
// exclamation marks, so the front end never sees a whole book at once.
std::vector<std::string> Sentences(const std::string& text) {
  std::vector<std::string> sentences;
  std::string current;
  for (char c : text) {
    if (c == '\n' || c == '\r') c = ' ';
    current += c;
    if (c == '.' || c == '?' || c == '!' || (c == ' ' && current.size() > 400)) {
      if (current.find_first_not_of(" \t.?!") != std::string::npos) sentences.push_back(current);
      current.clear();
    }
  }
  if (current.find_first_not_of(" \t.?!") != std::string::npos) sentences.push_back(current);
  return sentences;
}

struct CheckArgs {
  std::string dir;
  bool no_text = false;
};

void RunCheck(const CheckArgs& args, const GlobalOptions& global) {
  corpus::CorpusCheckOptions options;
  if (!args.no_text) {
    std::string language = "en";
    try {
      language = corpus::LoadCorpus(args.dir).manifest().language;
    } catch (const std::exception&) {
      // CheckCorpus reports the unreadable manifest itself.
    }
    options.transcriber = TranscriberFor(language);
  }
  const auto problems = corpus::CheckCorpus(args.dir, options);
  int fatal = 0;
  for (const auto& problem : problems) {
    std::printf("%s\n", corpus::ToString(problem).c_str());
    fatal += problem.severity == corpus::Severity::kFatal;
  }
  std::printf("%s: %zu problem%s (%d fatal)\n", args.dir.c_str(), problems.size(), problems.size() == 1 ? "" : "s",
              fatal);
  global.exit_code = corpus::CheckExitCode(problems);
}

struct InfoArgs {
  std::string dir, text;
};

void RunInfo(const InfoArgs& args) {
  const corpus::Corpus corpus = corpus::LoadCorpus(args.dir);
  const corpus::CorpusStats stats = corpus::ComputeCorpusStats(corpus);
  const auto& manifest = corpus.manifest();
  std::printf("corpus: %s\n", args.dir.c_str());
  std::printf("  speaker %s, language %s, provenance %s\n", manifest.speaker.c_str(), manifest.language.c_str(),
              std::string(corpus::ToString(manifest.provenance.kind)).c_str());
  std::printf("  utterances: %d (%d with labels)\n", stats.utterances, stats.utterances_with_labels);
  std::printf("  duration: %.1f s (audio %.1f s, markers %.1f s)\n", stats.total_duration_s, stats.audio_duration_s,
              stats.marker_duration_s);
  std::printf("  phone tokens: %d (+ %d silences)\n", stats.phone_tokens, stats.silence_tokens);
  std::printf("  distinct phones %d, diphones %d, triphones %d\n", stats.distinct_phones(), stats.distinct_diphones(),
              stats.distinct_triphones());
  std::printf("  phone inventory:");
  int column = 0;
  for (const auto& [phone, count] : stats.phone_counts) {
    if (column++ % 8 == 0) std::printf("\n   ");
    std::printf(" %5s %-6d", phone.c_str(), count);
  }
  std::printf("\n");
  if (!args.text.empty()) {
    const auto transcribe = TranscriberFor(manifest.language);
    std::vector<std::vector<std::string>> sequences;
    for (const auto& sentence : Sentences(ReadText(args.text)))
      if (auto phones = transcribe(sentence)) sequences.push_back(std::move(*phones));
    const double coverage = corpus::TriphoneTokenCoverage(stats, sequences);
    std::printf("  coverage of %s: %.1f %% of its triphone tokens (%zu sentences)\n", args.text.c_str(),
                100.0 * coverage, sequences.size());
  }
}

void RunImport(corpus::CorpusImportOptions options, const GlobalOptions& global) {
  const auto summary = corpus::ImportCorpus(options);
  if (global.quiet) return;
  std::fprintf(stderr, "viaface: wrote %s: %d utterances (%d with audio, %d with labels), %.1f s of markers, %d gap samples filled\n",
               options.out_dir.c_str(), summary.utterances, summary.with_audio, summary.with_labels,
               summary.marker_duration_s, summary.filled_samples);
  for (const auto& note : summary.notes) std::fprintf(stderr, "  note: %s\n", note.c_str());
}

struct AlignArgs {
  std::string dir;
  bool force = false;
};

void RunAlign(const AlignArgs& args, const GlobalOptions& global) {
  const corpus::Corpus corpus = corpus::LoadCorpus(args.dir);
  corpus::CorpusManifest manifest = corpus.manifest();
  if (manifest.language != "en")
    throw InputError(args.dir, "corpus.json", "alignment needs English (the PocketSphinx en-us model); this corpus is '" +
                                                  manifest.language + "'");
  std::vector<int> todo;
  for (int i = 0; i < corpus.utterance_count(); ++i)
    if (corpus.AudioPath(i) && !corpus.entry(i).text.empty() && (args.force || !corpus.LabelsPath(i))) todo.push_back(i);
  if (todo.empty()) {
    if (!global.quiet) std::fprintf(stderr, "viaface: nothing to align in %s\n", args.dir.c_str());
    return;
  }
  acoustics::ForcedAligner aligner;
  Progress progress("align", global.quiet);
  std::filesystem::create_directories(std::filesystem::path(args.dir) / "labels");
  int done = 0;
  for (int i : todo) {
    corpus::UtteranceLoadOptions load;
    load.markers = load.labels = false;
    const corpus::Utterance utterance = corpus.LoadUtterance(i, load);
    acoustics::Alignment alignment;
    try {
      alignment = aligner.Align(*utterance.audio, utterance.text);
    } catch (const InputError& e) {
      throw InputError(corpus.AudioPath(i)->string(), e.place(), e.cause());
    }
    const corpus::Labels labels = acoustics::AlignmentLabels(alignment);
    const std::filesystem::path relative = std::filesystem::path("labels") / (utterance.id + ".TextGrid");
    corpus::WriteTextGrid(std::filesystem::path(args.dir) / relative, labels);
    manifest.utterances[i].files.labels = relative;
    progress.Update(++done, static_cast<long>(todo.size()));
  }
  progress.Done();
  corpus::WriteCorpusManifest(args.dir, manifest);
  if (!global.quiet) std::fprintf(stderr, "viaface: aligned %d utterances in %s\n", done, args.dir.c_str());
}

struct SimulateArgs {
  std::string face = "builtin", script, out, language;
  synth::SimulationOptions options;
};

void RunSimulate(SimulateArgs args, const GlobalOptions& global) {
  const synth::FaceModel model = synth::FaceModel::Load(synth::ResolveFaceModel(args.face, {}));
  std::string language = args.language;
  if (language.empty()) language = args.script.find("_ja") != std::string::npos ? "ja" : "en";
  if (language != "en" && language != "ja") throw UsageError("--language '" + language + "': expected en or ja");
  args.options.languages = {language};
  const synth::SimulationScript script = synth::ReadSimulationScript(args.script, language);
  const auto start = std::chrono::steady_clock::now();
  const auto summary = synth::SimulateCorpus(model, script, args.out, args.options);
  if (!global.quiet)
    std::fprintf(stderr, "viaface: wrote %s: %zu utterances, %.1f s of speech, face '%s', seed %llu (%.1f s)\n",
                 args.out.c_str(), summary.utterances.size(), summary.total_duration_s, model.name().c_str(),
                 args.options.seed,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

}  // namespace

void AddCorpusCommands(CLI::App& app, const GlobalOptions& global) {
  auto* corpus = app.add_subcommand("corpus", "Recited corpora: check, describe, import, align, simulate")
                     ->require_subcommand(1);

  auto check = std::make_shared<CheckArgs>();
  auto* c = corpus->add_subcommand("check",
                                   "Validate a corpus and report every problem with its file and line or time.\n"
                                   "Exit 1 if any problem is fatal.\n"
                                   "Example: viaface corpus check my-corpus/");
  c->add_option("DIR", check->dir, "Corpus folder (with corpus.json)")->required();
  c->add_flag("--no-text-check", check->no_text, "Skip the comparison of texts with their phone labels");
  c->callback([check, &global] { RunCheck(*check, global); });

  auto info = std::make_shared<InfoArgs>();
  auto* i = corpus->add_subcommand("info",
                                   "Duration, utterances, phone inventory and triphone coverage.\n"
                                   "Example: viaface corpus info my-corpus/ --text chapter1.txt");
  i->add_option("DIR", info->dir, "Corpus folder")->required();
  i->add_option("--text", info->text, "A text file: report the share of its triphone tokens the corpus covers");
  i->callback([info] { RunInfo(*info); });

  auto import = std::make_shared<corpus::CorpusImportOptions>();
  auto mapping = std::make_shared<std::string>();
  auto transcripts = std::make_shared<std::string>();
  auto* m = corpus->add_subcommand(
      "import",
      "Make a corpus from a folder of C3D/TSV/CSV marker files, WAV audio and TextGrid/lab labels (matched by name).\n"
      "Example: viaface corpus import session1/ -o corpus1/ --mapping optotrak-to-viaface.json --speaker s1");
  m->add_option("SOURCE", import->source_dir, "Folder of recordings")->required();
  m->add_option("-o,--output", import->out_dir, "Corpus folder to create (must not exist)")->required();
  m->add_option("--mapping", *mapping, "JSON mapping of recording marker labels to the face model's names");
  m->add_option("--transcripts", *transcripts, "File of 'STEM text' lines (else STEM.txt or the word tier)");
  m->add_option("--speaker", import->speaker, "Speaker name")->capture_default_str();
  m->add_option("--language", import->language, "Language (en, ja)")->capture_default_str();
  m->add_option("--rate", import->marker_rate_hz, "Common marker rate in Hz (0: the first file's)")->capture_default_str();
  m->add_option("--audio-rate", import->audio_rate_hz, "Common audio rate in Hz (0: the first file's)")
      ->capture_default_str();
  m->add_option("--max-gap", import->max_gap_s, "Fill gaps up to this long (s) by a spline; longer stay gaps")
      ->capture_default_str();
  m->add_flag("--remove-head-motion", import->remove_head_motion, "Store face markers in the head frame");
  m->callback([import, mapping, transcripts, &global] {
    if (!mapping->empty()) import->mapping_file = *mapping;
    if (!transcripts->empty()) import->transcript_file = *transcripts;
    RunImport(*import, global);
  });

  auto align = std::make_shared<AlignArgs>();
  auto* a = corpus->add_subcommand("align",
                                   "Phone and word labels (TextGrid) for utterances with audio and text but no labels,\n"
                                   "by forced alignment with PocketSphinx (en-us model, CMU dictionary).\n"
                                   "Example: viaface corpus align my-corpus/");
  a->add_option("DIR", align->dir, "Corpus folder")->required();
  a->add_flag("--force", align->force, "Realign utterances that already have labels");
  a->callback([align, &global] { RunAlign(*align, global); });

  auto simulate = std::make_shared<SimulateArgs>();
  auto* s = corpus->add_subcommand(
      "simulate",
      "A simulated recording session: speech from flite (English) or espeak-ng (Japanese), marker motion\n"
      "from a gestural model, head motion, noise and dropouts; written as C3D, CSV, WAV, TextGrid + corpus.json.\n"
      "Example: viaface corpus simulate --face builtin --script data/corpus/script_en.txt --out sim-en/ --seed 7");
  s->add_option("--face", simulate->face, "Face: builtin, ict, makehuman, auto, or a .vfm file")->capture_default_str();
  s->add_option("--script", simulate->script, "Script: one sentence per line")->required();
  s->add_option("--out", simulate->out, "Corpus folder to write")->required();
  s->add_option("--language", simulate->language, "en or ja (default: from the script's name, else en)");
  s->add_option("--seed", simulate->options.seed, "Random seed")->capture_default_str();
  s->add_option("--repetitions", simulate->options.repetitions, "Takes per sentence")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  s->add_option("--noise", simulate->options.noise_mm, "Measurement noise (mm)")->capture_default_str();
  s->callback([simulate, &global] { RunSimulate(*simulate, global); });

  auto* d = corpus->add_subcommand("default",
                                   "Make (once, cached) and print the built-in default corpora (English, Japanese).\n"
                                   "Example: viaface corpus default");
  d->callback([&global] {
    const synth::FaceModel model = synth::FaceModel::Load(synth::ResolveFaceModel("builtin", {}));
    const auto start = std::chrono::steady_clock::now();
    const auto corpora = synth::EnsureDefaultCorpus(model);
    std::printf("%s\n%s\n", corpora.en.c_str(), corpora.ja.c_str());
    if (!global.quiet)
      std::fprintf(stderr, "viaface: default corpora %s (%.1f s)\n", corpora.generated ? "generated" : "from the cache",
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  });
}

}  // namespace viaface::tools
