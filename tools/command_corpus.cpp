// viaface corpus check | info | import | align | simulate | select | default: recited corpora.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <unordered_set>
#include <sstream>

#include "commands.h"
#include "progress.h"
#include "viaface/acoustics/forced_aligner.h"
#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"
#include "viaface/corpus/corpus_check.h"
#include "viaface/corpus/corpus_import.h"
#include "viaface/corpus/corpus_manifest.h"
#include "viaface/corpus/corpus_stats.h"
#include "viaface/corpus/textgrid.h"
#include "viaface/face/face_catalog.h"
#include "viaface/frontend/flite_speech.h"
#include "viaface/frontend/japanese_front_end.h"
#include "viaface/frontend/script_selection.h"
#include "viaface/synth/corpus_simulation.h"

namespace viaface::tools {
// Named, not anonymous: the CLI is a unity build (tools/CMakeLists.txt), and there the helpers of
// several command files share one translation unit.
namespace corpus_command {

// Words → phones with the project's front ends, for the text checks and coverage.
corpus::PhoneTranscriber TranscriberFor(const std::string& language) {
  if (language == "ja")
    return [](const std::string& text) -> std::optional<std::vector<std::string>> {
      try {
        return frontend::MoraePhonemes(frontend::ParseJapanese(text));
      } catch (const std::exception&) {
        return std::nullopt;
      }
    };
  return [](const std::string& text) -> std::optional<std::vector<std::string>> {
    try {
      return frontend::TranscribeWithFlite(text);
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
  const face::FaceModel model = face::FaceModel::Load(face::ResolveFaceModel(args.face, {}));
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


struct SelectArgs {
  std::vector<std::string> pools;
  std::string output, dev_text, keep, test_text, language = "en";
  std::vector<std::string> exclude;
  int count = 0, min_words = 4, max_words = 20;
  double target_coverage = 0;
  bool no_normalise = false;
};

std::string Percent(double share) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f %%", 100.0 * share);
  return buffer;
}

void RunSelect(const SelectArgs& args, const GlobalOptions& global) {
  if (args.language != "en")
    throw UsageError("--lang '" + args.language + "': only en (the triphones come from flite's English front end)");
  if (args.target_coverage > 1) throw UsageError("--target-coverage is a share between 0 and 1, e.g. 0.9");
  if (args.min_words < 1 || args.max_words < args.min_words)
    throw UsageError("--min-words and --max-words: need 1 <= min <= max");
  const auto start = std::chrono::steady_clock::now();
  const auto note = [&](const std::string& line) {
    if (!global.quiet) std::fprintf(stderr, "viaface: select: %s\n", line.c_str());
  };

  // Sentences that must never be selected: the dev text's own and any --exclude file's.
  std::unordered_set<std::string> excluded;
  std::vector<std::vector<std::string>> dev_phones;
  if (!args.dev_text.empty())
    for (const std::string& s : frontend::ReadCandidateSentences(args.dev_text)) {
      excluded.insert(frontend::NormalisedSentence(s));
      dev_phones.push_back(frontend::EnglishPhones(s));
    }
  std::vector<std::vector<std::string>> test_phones;
  if (!args.test_text.empty())
    for (const std::string& s : frontend::ReadCandidateSentences(args.test_text)) {
      excluded.insert(frontend::NormalisedSentence(s));
      test_phones.push_back(frontend::EnglishPhones(s));
    }
  for (const std::string& file : args.exclude)
    for (const std::string& s : frontend::ReadCandidateSentences(file)) excluded.insert(frontend::NormalisedSentence(s));

  std::vector<frontend::Candidate> kept;
  std::unordered_set<std::string> seen;
  if (!args.keep.empty())
    for (const auto& s : synth::ReadSimulationScript(args.keep, "en").sentences) {
      if (excluded.count(frontend::NormalisedSentence(s.text)))
        throw InputError(args.keep, s.id, "the kept sentence '" + s.text + "' is in the dev or excluded text");
      seen.insert(frontend::NormalisedSentence(s.text));
      kept.push_back({s.text, frontend::EnglishPhones(s.text)});
    }

  struct PoolStats {
    int read = 0, speakable = 0, candidates = 0, selected = 0;
  };
  std::vector<PoolStats> pool_stats(args.pools.size());
  std::vector<frontend::Candidate> candidates;
  std::vector<int> candidate_pool;
  for (std::size_t f = 0; f < args.pools.size(); ++f) {
    for (const std::string& s : frontend::ReadCandidateSentences(args.pools[f])) {
      ++pool_stats[f].read;
      if (!frontend::IsSpeakable(s, args.min_words, args.max_words)) continue;
      ++pool_stats[f].speakable;
      const std::string key = frontend::NormalisedSentence(s);
      if (excluded.count(key) || !seen.insert(key).second) continue;
      std::vector<std::string> phones;
      try {
        phones = frontend::EnglishPhones(s);
      } catch (const std::exception&) {
        continue;  // flite could not read it: not a candidate
      }
      ++pool_stats[f].candidates;
      candidates.push_back({s, std::move(phones)});
      candidate_pool.push_back(static_cast<int>(f));
    }
    note(args.pools[f] + ": " + std::to_string(pool_stats[f].read) + " sentences, " +
         std::to_string(pool_stats[f].speakable) + " speakable, " + std::to_string(pool_stats[f].candidates) +
         " new candidates");
  }
  if (candidates.empty() && kept.empty()) throw InputError(args.pools.front(), "", "no speakable sentence in the pool");

  // Weights: the dev text's triphone frequencies, else the pool's own (kept sentences included).
  frontend::TriphoneWeights weights;
  std::string weights_from;
  if (!args.dev_text.empty()) {
    weights = frontend::CountTriphones(dev_phones);
    weights_from = args.dev_text;
    if (weights.empty()) throw InputError(args.dev_text, "", "the dev text has no triphones");
  } else {
    std::vector<std::vector<std::string>> all;
    for (const auto& c : kept) all.push_back(c.phones);
    for (const auto& c : candidates) all.push_back(c.phones);
    weights = frontend::CountTriphones(all);
    weights_from = "the pool";
  }

  frontend::ScriptSelectionOptions options;
  options.count = args.count;
  options.target_coverage = args.target_coverage;
  options.normalise_by_length = !args.no_normalise;
  options.progress = [&](int size, double coverage) {
    if (size % 100 == 0) note(std::to_string(size) + " sentences: " + Percent(coverage) + " of " + weights_from);
  };
  note(std::to_string(candidates.size()) + " candidates; kept sentences: " + std::to_string(kept.size()));
  const frontend::ScriptSelection selection = frontend::SelectScript(candidates, kept, weights, options);
  for (int i : selection.selected) ++pool_stats[candidate_pool[i]].selected;

  // Coverage of the test text: measured on the result only, never used for the choice.
  std::string test_report;
  if (!args.test_text.empty()) {
    std::vector<std::string> script_triphones;
    for (const auto& c : kept)
      for (const std::string& t : frontend::Triphones(c.phones)) script_triphones.push_back(t);
    for (int i : selection.selected)
      for (const std::string& t : frontend::Triphones(candidates[i].phones)) script_triphones.push_back(t);
    test_report = "; of the test text " + args.test_text + ": " +
                  Percent(frontend::WeightedCoverage(frontend::CountTriphones(test_phones), script_triphones));
  }

  // The script: a header (how it was made, where its sentences come from), then the sentences.
  std::ostringstream out;
  out << "# Recording script made by `viaface corpus select` (greedy selection: each step takes the\n"
      << "# sentence whose not-yet-covered triphones weigh most per phone; weights = triphone token\n"
      << "# frequencies of " << weights_from << ").\n";
  out << "# Parameters: --min-words " << args.min_words << " --max-words " << args.max_words;
  if (args.count > 0) out << " --count " << args.count;
  if (args.target_coverage > 0) out << " --target-coverage " << args.target_coverage;
  if (args.no_normalise) out << " --no-length-normalisation";
  out << "\n# Pool files:";
  for (const std::string& pool : args.pools) out << " " << pool;
  if (!args.keep.empty()) out << "; kept script: " << args.keep;
  out << "\n";
  out << "# Sentences: " << kept.size() + selection.selected.size() << " (" << kept.size() << " kept, "
      << selection.selected.size() << " selected from " << candidates.size() << " candidates).\n";
  out << "# Triphone-token coverage of " << weights_from << ": " << Percent(selection.kept_coverage)
      << " with the kept sentences, " << Percent(selection.final_coverage) << " in all; distinct triphones "
      << selection.final_triphone_types << ".\n";
  const auto provenance = [&](const std::string& file, const std::string& what) {
    out << "#\n# " << what << " " << std::filesystem::path(file).filename().string() << ":\n";
    for (const std::string& line : frontend::LeadingComments(file)) out << "#   " << line << "\n";
  };
  if (!args.keep.empty()) provenance(args.keep, "Kept, first and in their order: the sentences of");
  for (std::size_t f = 0; f < args.pools.size(); ++f)
    provenance(args.pools[f], std::to_string(pool_stats[f].selected) + " sentences selected from");
  for (const auto& c : kept) out << c.text << "\n";
  for (int i : selection.selected) out << candidates[i].text << "\n";

  const std::filesystem::path output = std::filesystem::absolute(args.output);
  base::WriteFileAtomically(output, out.str());
  std::printf("%s: %zu sentences (%zu kept + %zu selected), triphone-token coverage of %s: %s (kept alone %s)%s%s\n",
              args.output.c_str(), kept.size() + selection.selected.size(), kept.size(), selection.selected.size(),
              weights_from.c_str(), Percent(selection.final_coverage).c_str(),
              Percent(selection.kept_coverage).c_str(),
              args.target_coverage > 0 && !selection.target_reached ? ", target not reached" : "",
              test_report.c_str());
  note("done in " + std::to_string(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()) +
       " s");
}

}  // namespace corpus_command

void AddCorpusCommands(CLI::App& app, const GlobalOptions& global) {
  using namespace corpus_command;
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
  s->add_option("--face", simulate->face, "Face: builtin, person, ict, makehuman, auto, or a .vfm file")->capture_default_str();
  s->add_option("--script", simulate->script, "Script: one sentence per line")->required();
  s->add_option("--out", simulate->out, "Corpus folder to write")->required();
  s->add_option("--language", simulate->language, "en or ja (default: from the script's name, else en)");
  s->add_option("--seed", simulate->options.seed, "Random seed")->capture_default_str();
  s->add_option("--repetitions", simulate->options.repetitions, "Takes per sentence")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  s->add_option("--noise", simulate->options.noise_mm, "Measurement noise (mm)")->capture_default_str();
  s->callback([simulate, &global] { RunSimulate(*simulate, global); });

  auto select = std::make_shared<SelectArgs>();
  auto* sel = corpus->add_subcommand(
      "select",
      "Choose a recording script from a pool of candidate sentences: greedy triphone coverage, each\n"
      "triphone weighted by its frequency in a development text (or in the pool), per phone of the\n"
      "sentence, as for CMU ARCTIC. Pool files hold one sentence per line, or prose (split into\n"
      "sentences); their leading '#' comments (provenance) are copied into the script's header.\n"
      "Example: viaface corpus select pool/*.txt --keep old_script.txt --dev-text dev.txt\n"
      "           --target-coverage 0.9 -o script.txt");
  sel->add_option("POOL_FILE", select->pools, "Candidate sentences (text files)")->required()->check(CLI::ExistingFile);
  sel->add_option("-o,--output", select->output, "Script file to write (replaced atomically)")->required();
  sel->add_option("--count", select->count, "Stop at this many sentences in the script (kept ones included)")
      ->check(CLI::Range(1, 10000000));
  sel->add_option("--target-coverage", select->target_coverage,
                  "Stop when this share of the weight text's triphone tokens is covered (e.g. 0.9)");
  sel->add_option("--dev-text", select->dev_text,
                  "Development text: triphone weights and the coverage measure (its sentences are never taken)")
      ->check(CLI::ExistingFile);
  sel->add_option("--keep", select->keep, "An existing script whose sentences stay first, in order")
      ->check(CLI::ExistingFile);
  sel->add_option("--exclude", select->exclude, "Text whose sentences must never be taken (e.g. a test text)")
      ->check(CLI::ExistingFile);
  sel->add_option("--test-text", select->test_text,
                  "Held-out text: its coverage is reported, never used for the choice (its sentences are never taken)")
      ->check(CLI::ExistingFile);
  sel->add_option("--min-words", select->min_words, "Shortest candidate, in words")->capture_default_str();
  sel->add_option("--max-words", select->max_words, "Longest candidate, in words")->capture_default_str();
  sel->add_option("--lang", select->language, "Language (en)")->capture_default_str();
  sel->add_flag("--no-length-normalisation", select->no_normalise, "Rank by raw gain, not gain per phone");
  sel->callback([select, &global] { RunSelect(*select, global); });

  auto* d = corpus->add_subcommand("default",
                                   "Make (once, cached) and print the built-in default corpora (English, Japanese).\n"
                                   "Example: viaface corpus default");
  d->callback([&global] {
    const face::FaceModel model = face::FaceModel::Load(face::ResolveFaceModel("builtin", {}));
    const auto start = std::chrono::steady_clock::now();
    const auto corpora = synth::EnsureDefaultCorpus(model);
    std::printf("%s\n%s\n", corpora.en.c_str(), corpora.ja.c_str());
    if (!global.quiet)
      std::fprintf(stderr, "viaface: default corpora %s (%.1f s)\n", corpora.generated ? "generated" : "from the cache",
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  });
}

}  // namespace viaface::tools
