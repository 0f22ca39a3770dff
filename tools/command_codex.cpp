// viaface codex build | info | dump | default: the triphone codex of via-point arrays.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>

#include "commands.h"
#include "progress.h"
#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"
#include "viaface/codex/codex.h"
#include "viaface/codex/codex_building.h"
#include "viaface/codex/codex_file.h"
#include "viaface/corpus/corpus_manifest.h"
#include "viaface/face/face_catalog.h"
#include "viaface/frontend/language.h"
#include "viaface/frontend/spoken_chunk.h"
#include "viaface/frontend/text_chunking.h"
#include "viaface/synth/codex_training.h"

namespace viaface::tools {
// Named, not anonymous: the CLI is a unity build (tools/CMakeLists.txt), and there the helpers of
// several command files share one translation unit.
namespace codex_command {

std::string ThousandsOf(long long n) {
  std::string digits = std::to_string(n < 0 ? -n : n), out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return n < 0 ? "-" + out : out;
}

std::string ReadTextFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "cannot open the text file");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A progress callback safe to call from the builder's worker threads.
std::function<void(int, int)> LockedProgress(Progress& progress) {
  auto lock = std::make_shared<std::mutex>();
  return [&progress, lock](int done, int total) {
    std::lock_guard<std::mutex> guard(*lock);
    progress.Update(done, total);
  };
}

// ---------------------------------------------------------------------------------------------
// "default" or a path.

std::filesystem::path DefaultCodexPath(const std::string& face, const std::string& language, bool quiet) {
  const face::FaceModel model = face::FaceModel::Load(face::ResolveFaceModel(face, {}));
  FirstUseProgress progress(language + " codex", quiet);
  const auto result = synth::EnsureDefaultCodex(model, language, std::ref(progress));
  progress.Report(result.corpus_generated, result.generated);
  return result.path;
}

struct NamedCodex {
  std::string name;
  codex::Codex codex;
};

NamedCodex LoadCodexArgument(const std::string& spec, const std::string& language, bool quiet) {
  if (spec == "default") {
    const auto path = DefaultCodexPath("builtin", language, quiet);
    return {path.string(), codex::ReadCodexFile(path)};
  }
  if (!std::filesystem::exists(spec)) throw InputError(spec, "", "no such codex file (or give 'default')");
  return {spec, codex::ReadCodexFile(spec)};
}

// ---------------------------------------------------------------------------------------------
struct BuildArgs {
  std::string corpus, output, basis = "coefficients", face = "builtin";
  double error_mm = synth::kDefaultCodexErrorBoundMm;
  double head_motion_s = 30.0;
  bool refine = false;
  int threads = 2;
  std::vector<std::string> exclude;
};

void RunBuild(const BuildArgs& args, const GlobalOptions& global) {
  const auto start = std::chrono::steady_clock::now();
  const std::filesystem::path output = args.output;
  const std::filesystem::path folder = output.parent_path().empty() ? "." : output.parent_path();
  if (!std::filesystem::is_directory(folder))
    throw InputError(output.string(), "", "the folder " + folder.string() + " does not exist");
  synth::CodexTrainingOptions options;
  options.basis = codex::ChannelBasisFromString(args.basis);
  std::optional<face::FaceModel> model;
  if (!args.face.empty() && args.face != "none") model = face::FaceModel::Load(face::ResolveFaceModel(args.face, {}));
  if (options.basis == codex::ChannelBasis::kFaceCoefficients && !model)
    throw UsageError("the coefficient basis needs a face model: --face builtin|ict|makehuman|auto|M.vfm");
  options.model = model ? &*model : nullptr;
  options.build.error_bound_mm = args.error_mm;
  options.build.refine_times = args.refine;
  options.build.threads = args.threads;
  options.exclude = args.exclude;
  options.head_motion_s = args.head_motion_s;

  const corpus::Corpus corpus = corpus::LoadCorpus(args.corpus);
  Progress progress("codex build", global.quiet);
  options.build.progress = LockedProgress(progress);
  codex::CodexBuildSummary summary;
  const codex::Codex built = synth::BuildCodexFromCorpus(corpus, options, &summary);
  progress.Done();
  codex::WriteCodexFile(output, built);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::printf("wrote %s: %d utterances (%d skipped), %s via points, %zu phones, %s triphones, %s tokens, "
              "%.1f s of speech, worst error %.3f mm, %.1f s to build, %s bytes\n",
              output.c_str(), summary.utterances, summary.skipped, ThousandsOf(summary.via_points).c_str(),
              built.phones().size(), ThousandsOf(built.triphone_count()).c_str(),
              ThousandsOf(static_cast<long long>(built.tokens().size())).c_str(), summary.seconds_of_speech,
              summary.worst_error_mm, seconds,
              ThousandsOf(static_cast<long long>(std::filesystem::file_size(output))).c_str());
  for (const auto& note : summary.notes) std::printf("  skipped %s\n", note.c_str());
}

// ---------------------------------------------------------------------------------------------
struct InfoArgs {
  std::string codex, text_file, say, language = "auto";
};

// Whether a chunk has anything to read (letters, digits, or any non-ASCII character).
bool HasWords(const std::string& chunk) {
  return std::any_of(chunk.begin(), chunk.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u >= 0x80 || std::isalnum(u);
  });
}

void RunInfo(const InfoArgs& args, const GlobalOptions& global) {
  if (!args.text_file.empty() && !args.say.empty()) throw UsageError("give --text FILE or --say TEXT, not both");
  const std::string text = !args.text_file.empty() ? ReadTextFile(args.text_file) : args.say;
  const bool with_text = !args.text_file.empty() || !args.say.empty();
  std::optional<frontend::Language> language;
  if (args.language != "auto") language = frontend::LanguageFromString(args.language);
  else if (with_text) language = frontend::DetectLanguage(text);
  const std::string default_language = language ? std::string(frontend::ToString(*language)) : "en";
  const NamedCodex loaded = LoadCodexArgument(args.codex, default_language, global.quiet);
  std::printf("codex: %s\n%s", loaded.name.c_str(), codex::DescribeCodex(loaded.codex).c_str());
  if (!with_text) return;

  codex::CodexCoverage total;
  std::set<std::string> missing;
  int chunks = 0;
  frontend::FrontEndOptions front;
  front.waveform = false;
  for (const auto& chunk : frontend::SplitIntoChunks(text)) {
    if (!HasWords(chunk)) continue;
    const frontend::SpokenChunk spoken = frontend::SpeakChunk(chunk, *language, front);
    std::vector<std::string> phones;
    for (const auto& p : spoken.phones) phones.push_back(codex::NormalisePhoneName(p.phone));
    const auto coverage = codex::MeasureCodexCoverage(loaded.codex, phones);
    total.triphone_tokens += coverage.triphone_tokens;
    total.covered_triphones += coverage.covered_triphones;
    total.phone_tokens += coverage.phone_tokens;
    total.covered_phones += coverage.covered_phones;
    missing.insert(coverage.missing_phones.begin(), coverage.missing_phones.end());
    ++chunks;
  }
  if (chunks == 0) throw InputError(args.text_file.empty() ? "text" : args.text_file, "", "nothing to say in the text");
  const std::string what = args.text_file.empty() ? "the text" : args.text_file;
  auto share = [](int part, int whole) { return whole > 0 ? 100.0 * part / whole : 0.0; };
  std::printf("coverage of %s (%s front end, %d chunk%s): triphone tokens %.1f %% exact (%d of %d); "
              "phone tokens %.1f %% (%d of %d)\n",
              what.c_str(), std::string(frontend::ToString(*language)).c_str(), chunks, chunks == 1 ? "" : "s",
              share(total.covered_triphones, total.triphone_tokens), total.covered_triphones, total.triphone_tokens,
              share(total.covered_phones, total.phone_tokens), total.covered_phones, total.phone_tokens);
  std::printf("missing phones: ");
  if (missing.empty()) std::printf("none");
  bool first = true;
  for (const auto& p : missing) std::printf("%s%s", first ? "" : " ", p.c_str()), first = false;
  std::printf("\n");
}

// ---------------------------------------------------------------------------------------------
struct DumpArgs {
  std::string codex, output, language = "en";
  bool json = true, tokens = false;
};

void RunDump(const DumpArgs& args, const GlobalOptions& global) {
  const NamedCodex loaded = LoadCodexArgument(args.codex, args.language, global.quiet);
  const std::string json = codex::CodexToJson(loaded.codex, args.tokens) + "\n";
  if (args.output.empty() || args.output == "-") {
    std::fwrite(json.data(), 1, json.size(), stdout);
    return;
  }
  base::WriteFileAtomically(args.output, json);
  if (!global.quiet) std::fprintf(stderr, "viaface: wrote %s (%zu bytes)\n", args.output.c_str(), json.size());
}

}  // namespace codex_command

void AddCodexCommands(CLI::App& app, const GlobalOptions& global) {
  using namespace codex_command;
  auto* cx = app.add_subcommand("codex", "The triphone codex of via-point arrays that `say` concatenates")
                 ->require_subcommand(1);

  auto build = std::make_shared<BuildArgs>();
  auto* b = cx->add_subcommand(
      "build",
      "Build a codex from a phone-labelled corpus: via points per utterance, triphone tokens, phone\n"
      "durations, head motion and provenance. An existing output is replaced only when the build succeeds.\n"
      "Example: viaface codex build $(viaface corpus default | head -1) -o en.codex --error 0.5");
  b->add_option("corpus", build->corpus, "Corpus folder (corpus.json, markers, TextGrid/lab labels)")->required();
  b->add_option("-o,--output", build->output, "The .codex file to write")->required();
  b->add_option("--basis", build->basis, "Channels: coefficients (the face model's) or markers (x, y, z per face marker)")
      ->capture_default_str();
  b->add_option("--face", build->face,
                "Face model: builtin, person, ict, makehuman, auto, a .vfm file, or none (markers basis only)")
      ->capture_default_str();
  b->add_option("--error", build->error_mm, "Via-point error bound: worst face marker's RMS (mm)")
      ->capture_default_str()
      ->check(CLI::Range(1e-3, 100.0));
  b->add_flag("--refine", build->refine, "Ceres refinement of via-point times (better fits, about 10x slower)");
  b->add_option("--threads", build->threads, "Utterances extracted in parallel (the codex is the same for any count)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  b->add_option("--exclude", build->exclude, "Utterance ids to leave out, comma-separated (a held-out set)")
      ->delimiter(',');
  b->add_option("--head-motion", build->head_motion_s, "Seconds of natural head motion to keep (0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 3600.0));
  b->callback([build, &global] { RunBuild(*build, global); });

  auto info = std::make_shared<InfoArgs>();
  auto* i = cx->add_subcommand(
      "info",
      "What a codex holds (provenance, channels, phones with tokens and mean durations, triphones),\n"
      "and with a text how many of its triphone tokens the codex has exactly, and the phones it lacks.\n"
      "CODEX is a .codex file or 'default' (the cached default codex of the language).\n"
      "Example: viaface codex info default --say \"The birch canoe slid on the smooth planks.\"");
  i->add_option("codex", info->codex, "A .codex file or 'default'")->required();
  i->add_option("--text", info->text_file, "A text file whose coverage to report");
  i->add_option("--say", info->say, "A text (on the command line) whose coverage to report");
  i->add_option("--lang", info->language, "Front end for the text: en, ja or auto (from the text)")
      ->capture_default_str();
  i->callback([info, &global] { RunInfo(*info, global); });

  auto dump = std::make_shared<DumpArgs>();
  auto* d = cx->add_subcommand(
      "dump",
      "Everything in a codex as JSON: provenance, channels, phones, utterances with phones and via points;\n"
      "with --tokens also every token with its triphone and normalised via points.\n"
      "Example: viaface codex dump en.codex --json --tokens -o en.json");
  d->add_option("codex", dump->codex, "A .codex file or 'default'")->required();
  d->add_flag("--json", dump->json, "JSON output (the only format; accepted for clarity)");
  d->add_flag("--tokens", dump->tokens, "Include every token");
  d->add_option("-o,--output", dump->output, "File to write (default: standard output)");
  d->add_option("--lang", dump->language, "Language of 'default': en or ja")->capture_default_str();
  d->callback([dump, &global] { RunDump(*dump, global); });

  auto language = std::make_shared<std::string>();
  auto face = std::make_shared<std::string>("builtin");
  auto* f = cx->add_subcommand("default",
                               "Make (once, cached) and print the default codexes, built from the default corpora\n"
                               "(coefficient basis, 0.5 mm bound). Without --lang: English, then Japanese.\n"
                               "Example: viaface codex default --lang en");
  f->add_option("--lang", *language, "en or ja (default: both)");
  f->add_option("--face", *face, "The face model the default corpora and codexes are made with")->capture_default_str();
  f->callback([language, face, &global] {
    std::vector<std::string> languages = language->empty() ? std::vector<std::string>{"en", "ja"}
                                                           : std::vector<std::string>{*language};
    for (const auto& l : languages) std::printf("%s\n", DefaultCodexPath(*face, l, global.quiet).c_str());
  });
}

}  // namespace viaface::tools
