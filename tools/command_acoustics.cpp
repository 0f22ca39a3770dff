// viaface acoustics train | eval | resynth | speak | bench | intelligibility: the linear
// face-to-acoustics model (Yehia, Rubin & Vatikiotis-Bateson 1998) from corpora, and speech from it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>

#include "commands.h"
#include "progress.h"
#include "viaface/acoustics/face_acoustic_model.h"
#include "viaface/acoustics/speech_analysis.h"
#include "viaface/acoustics/speech_recogniser.h"
#include "viaface/acoustics/speech_synthesis.h"
#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"
#include "viaface/codex/codex_file.h"
#include "viaface/corpus/corpus_manifest.h"
#include "viaface/corpus/marker_file.h"
#include "viaface/face/face_catalog.h"
#include "viaface/frontend/flite_speech.h"
#include "viaface/frontend/language.h"
#include "viaface/synth/animate.h"
#include "viaface/synth/codex_training.h"
#include "viaface/synth/face_acoustics.h"
#include "viaface/synth/gestural_model.h"
#include "viaface/synth/phone_mapping.h"
#include "viaface/synth/say.h"
#include "viaface/synth/viapoint_coding.h"

namespace viaface::tools {
// Named, not anonymous: the CLI is a unity build (tools/CMakeLists.txt), and there the helpers of
// several command files share one translation unit.
namespace acoustics_command {

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

std::optional<face::FaceModel> LoadFace(const std::string& face) {
  if (face.empty() || face == "none") return std::nullopt;
  return face::FaceModel::Load(face::ResolveFaceModel(face, {}));
}

void CheckOutputFolder(const std::filesystem::path& output) {
  const std::filesystem::path folder = output.parent_path().empty() ? "." : output.parent_path();
  if (!std::filesystem::is_directory(folder))
    throw InputError(output.string(), "", "the folder " + folder.string() + " does not exist");
}

void PrintVariance(const acoustics::VarianceExplained& v, const std::string& title, FILE* out) {
  std::fprintf(out, "%s (%d frames)\n", title.c_str(), v.frames);
  std::fprintf(out, "  %-10s %10s %8s\n", "parameter", "% var exp", "r");
  for (std::size_t i = 0; i < v.names.size(); ++i)
    std::fprintf(out, "  %-10s %10.1f %8.3f\n", v.names[i].c_str(), v.percent(static_cast<Eigen::Index>(i)),
                 v.correlation(static_cast<Eigen::Index>(i)));
  std::fprintf(out, "  %-10s %10.1f %8.3f\n", "overall", v.overall_percent, v.mean_correlation);
  std::fprintf(out, "  (pooled in raw units: %.1f %%)\n", v.pooled_raw_percent);
}

void WriteVarianceCsv(const acoustics::VarianceExplained& v, const std::filesystem::path& path) {
  CheckOutputFolder(path);
  std::ostringstream stream;
  stream << "parameter,percent_variance_explained,correlation\n";
  stream.precision(6);
  for (std::size_t i = 0; i < v.names.size(); ++i)
    stream << v.names[i] << ',' << v.percent(static_cast<Eigen::Index>(i)) << ','
           << v.correlation(static_cast<Eigen::Index>(i)) << '\n';
  stream << "overall," << v.overall_percent << ',' << v.mean_correlation << '\n';
  base::WriteFileAtomically(path, stream.str());
}

std::vector<std::string> SplitCommas(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

// ---------------------------------------------------------------------------------------------
struct TrainArgs {
  std::string corpus, output, face = "builtin", basis = "markers", markers, split = "utterances";
  int context = 2, components = 0, order = 12, rate = 10000, max_utterances = 0;
  double holdout = 0.2, fps = 0, log_rms_floor = acoustics::AnalysisOptions{}.log_rms_floor;
  std::uint64_t seed = 1;
};

void RunTrain(const TrainArgs& args, const GlobalOptions& global) {
  const auto start = Clock::now();
  CheckOutputFolder(args.output);
  const std::optional<face::FaceModel> face = LoadFace(args.face);
  synth::FaceAcousticCorpusOptions options;
  options.inputs.basis = synth::FaceAcousticBasisFromString(args.basis);
  if (options.inputs.basis == synth::FaceAcousticBasis::kCoefficients && !face)
    throw UsageError("the coefficient basis needs a face model: --face builtin|ict|makehuman|auto|M.vfm");
  options.inputs.model = face ? &*face : nullptr;
  options.inputs.markers = SplitCommas(args.markers);
  options.model.context_frames = args.context;
  options.model.input_components = args.components;
  options.analysis.lpc_order = args.order;
  options.analysis.analysis_rate_hz = args.rate;
  options.analysis.log_rms_floor = args.log_rms_floor;
  options.holdout_fraction = args.holdout;
  options.seed = args.seed;
  options.frame_rate_hz = args.fps;
  options.max_utterances = args.max_utterances;
  if (args.split == "time") options.split = synth::FaceAcousticSplit::kTime;
  else if (args.split != "utterances") throw UsageError("--split '" + args.split + "': expected utterances or time");
  StageProgress progress{global.quiet, {}};
  options.progress = [&progress](const std::string& s, int d, int t) { progress(s, d, t); };

  const corpus::Corpus corpus = corpus::LoadCorpus(args.corpus);
  const synth::FaceAcousticTrainingResult result = synth::TrainFaceAcoustics(corpus, options);
  result.model.Save(args.output);
  const auto& summary = result.model.training_summary();
  if (!global.quiet)
    for (const auto& note : result.notes) std::fprintf(stderr, "viaface: note: %s\n", note.c_str());
  std::printf("wrote %s: %zu training and %zu held-out utterances (seed %llu), %d frames used, %d dropped "
              "(gaps in the context window), %d inputs × %d frames → %d features (%.1f %% of input variance), "
              "λ = %g, %.1f s\n",
              args.output.c_str(), result.train_ids.size(), result.heldout_ids.size(),
              static_cast<unsigned long long>(args.seed), summary.frames_used, summary.frames_dropped,
              static_cast<int>(result.model.input_names().size()), 2 * args.context + 1, summary.components,
              100 * summary.input_variance_kept, result.model.ridge_lambda(), SecondsSince(start));
  if (result.skipped_utterances > 0) std::printf("skipped %d utterances (see the notes)\n", result.skipped_utterances);
  if (result.heldout.frames > 0) PrintVariance(result.heldout, "held-out evaluation", stdout);
}

// ---------------------------------------------------------------------------------------------
struct EvalArgs {
  std::string model, corpus, face = "builtin", csv;
  std::vector<std::string> ids;
  bool all = false;
};

void RunEval(const EvalArgs& args, const GlobalOptions&) {
  const acoustics::FaceAcousticModel model = acoustics::FaceAcousticModel::Load(args.model);
  const std::optional<face::FaceModel> face = LoadFace(args.face);
  const corpus::Corpus corpus = corpus::LoadCorpus(args.corpus);
  int utterances = 0;
  const acoustics::VarianceExplained v =
      synth::EvaluateFaceAcoustics(model, corpus, args.ids, args.all, face ? &*face : nullptr, &utterances);
  const std::string which = args.all            ? "utterances (all)"
                            : args.ids.empty() ? "held-out utterances (recorded in the model)"
                                               : "utterances (given)";
  PrintVariance(v, args.model + " on " + std::to_string(utterances) + " " + which, stdout);
  if (!args.csv.empty()) WriteVarianceCsv(v, args.csv);
}

// ---------------------------------------------------------------------------------------------
struct ResynthArgs {
  std::string audio, output;
  int order = 12, rate = 10000;
  double fps = 60;
};

corpus::Audio Resynthesise(const corpus::Audio& audio, const std::string& name, const acoustics::AnalysisOptions& analysis) {
  const int frames = std::max(1, static_cast<int>(std::ceil(audio.duration_s() * analysis.frame_rate_hz)));
  const acoustics::SpeechParameters p = acoustics::AnalyseSpeech(audio, frames, name, analysis);
  acoustics::SynthesisOptions synthesis;
  synthesis.output_rate_hz = audio.rate_hz;
  synthesis.synthesis_rate_hz = analysis.analysis_rate_hz;
  synthesis.pre_emphasis = analysis.pre_emphasis;
  synthesis.min_lsp_gap = analysis.min_lsp_gap;
  return acoustics::SynthesiseSpeech(p.frames, synth::ExcitationFromPitch(p.pitch), synthesis);
}

void RunResynth(const ResynthArgs& args, const GlobalOptions&) {
  CheckOutputFolder(args.output);
  const corpus::Audio audio = corpus::ReadAudio(args.audio);
  acoustics::AnalysisOptions analysis;
  analysis.lpc_order = args.order;
  analysis.analysis_rate_hz = args.rate;
  analysis.frame_rate_hz = args.fps;
  const auto start = Clock::now();
  const corpus::Audio out = Resynthesise(audio, args.audio, analysis);
  corpus::WriteWav(args.output, out);
  std::printf("wrote %s: %.2f s at %d Hz (LPC order %d at %d Hz, %g frames/s; %.2f s)\n", args.output.c_str(),
              out.duration_s(), out.rate_hz, args.order, args.rate, args.fps, SecondsSince(start));
}

// ---------------------------------------------------------------------------------------------
struct SpeakArgs {
  std::string markers, output, model, labels, face = "builtin";
  int rate = 16000;
};

void RunSpeak(const SpeakArgs& args, const GlobalOptions&) {
  CheckOutputFolder(args.output);
  const acoustics::FaceAcousticModel model = acoustics::FaceAcousticModel::Load(args.model);
  const std::optional<face::FaceModel> face = LoadFace(args.face);
  const synth::FaceAcousticCorpusOptions options = synth::CorpusOptionsOfModel(model, face ? &*face : nullptr);
  if (options.inputs.basis == synth::FaceAcousticBasis::kCoefficients && !face)
    throw UsageError("the model reads face coefficients: give its face model (--face)");
  const corpus::MarkerTrack track = corpus::ReadMarkerFile(args.markers);
  synth::LabelSegments labels;
  if (!args.labels.empty()) labels = synth::ReadLabelSegments(args.labels);
  const synth::TrackSpeech speech = synth::SpeechFromTrack(model, args.model, track, args.markers, face ? &*face : nullptr,
                                                           labels.phones, labels.words, args.rate);
  const corpus::Audio& audio = speech.audio;
  const int frames = speech.frames;
  const char* voicing = speech.voicing_from_labels
                            ? "voicing from the labels"
                            : "voiced where the predicted log RMS is within 20 dB of its 95th percentile";
  corpus::WriteWav(args.output, audio);
  std::printf("wrote %s: %.2f s at %d Hz from %d frames of %s (%s)\n", args.output.c_str(), audio.duration_s(),
              audio.rate_hz, frames, args.markers.c_str(), voicing);
}

// ---------------------------------------------------------------------------------------------
constexpr const char* kBenchText =
    "The birch canoe slid on the smooth planks. Glue the sheet to the dark blue background. It is easy to "
    "tell the depth of a well. These days a chicken leg is a rare dish. Rice is often served in round bowls.";

void RunBench(double min_seconds, const GlobalOptions&) {
  const frontend::Speech speech = frontend::SpeakWithFlite(kBenchText);
  const corpus::Audio& audio = speech.audio;
  const acoustics::AnalysisOptions analysis;
  const int frames = static_cast<int>(std::ceil(audio.duration_s() * analysis.frame_rate_hz));
  acoustics::SpeechParameters p;
  int runs = 0;
  auto start = Clock::now();
  do {
    p = acoustics::AnalyseSpeech(audio, frames, "bench", analysis);
    ++runs;
  } while (SecondsSince(start) < min_seconds);
  const double analysis_s = SecondsSince(start) / runs;
  acoustics::SynthesisOptions synthesis;
  synthesis.output_rate_hz = audio.rate_hz;
  const acoustics::ExcitationTrack excitation = synth::ExcitationFromPitch(p.pitch);
  int synth_runs = 0;
  start = Clock::now();
  do {
    (void)acoustics::SynthesiseSpeech(p.frames, excitation, synthesis);
    ++synth_runs;
  } while (SecondsSince(start) < min_seconds);
  const double synthesis_s = SecondsSince(start) / synth_runs;
  std::printf("speech: %.2f s (flite, %d Hz), %d frames at %g Hz, LPC order %d at %d Hz\n", audio.duration_s(),
              audio.rate_hz, frames, analysis.frame_rate_hz, analysis.lpc_order, analysis.analysis_rate_hz);
  std::printf("analysis:  %.4f s per run (%d runs) = %.0f s of speech per second (LPC, LSP, YIN pitch)\n", analysis_s,
              runs, audio.duration_s() / analysis_s);
  std::printf("synthesis: %.4f s per run (%d runs) = %.0f s of speech per second (to %d Hz)\n", synthesis_s, synth_runs,
              audio.duration_s() / synthesis_s, synthesis.output_rate_hz);
}

// ---------------------------------------------------------------------------------------------
// Harvard sentences (IEEE 1969), lists 10 and 11: none is in data/corpus/script_en.txt or the
// pools it was selected from (checked when they were chosen), so the default corpus never saw them.
constexpr const char* kIntelligibilitySentences[] = {
    "The pipe began to rust while new.",        "Add the sum to the product of these three.",
    "Thieves who rob friends deserve jail.",    "The ripe taste of cheese improves with age.",
    "Act on these orders with great speed.",    "The hog crawled under the high fence.",
    "Move the vat over the hot fire.",          "The bark of the pine tree was shiny and dark.",
    "Leaves turn brown and yellow in the fall.", "The pennant waved when the wind blew.",
    "Split the log with a quick, sharp blow.",  "Burn peat after the logs give out.",
    "He ordered peach pie with ice cream.",     "Weave the carpet on the right hand side.",
    "Hemp is a weed found in parts of the tropics.", "A lame back kept his score low.",
    "We find joy in the simplest things.",      "Type out three lists of orders.",
    "The harder he tried the less he got done.", "The boss ran the show with a watchful eye."};

struct IntelligibilityArgs {
  std::string sentences, model = "default", face = "builtin", csv, keep;
};

void RunIntelligibility(const IntelligibilityArgs& args, const GlobalOptions& global) {
  const auto start = Clock::now();
  std::vector<std::string> sentences;
  if (args.sentences.empty()) {
    sentences.assign(std::begin(kIntelligibilitySentences), std::end(kIntelligibilitySentences));
  } else {
    std::ifstream in(args.sentences);
    if (!in) throw InputError(args.sentences, "", "cannot open the sentence file");
    for (std::string line; std::getline(in, line);)
      if (!line.empty() && line[0] != '#' && line.find_first_not_of(" \t\r") != std::string::npos) sentences.push_back(line);
    if (sentences.empty()) throw InputError(args.sentences, "", "no sentences (one a line, # comments)");
  }
  const std::optional<face::FaceModel> face = LoadFace(args.face);
  if (!face) throw UsageError("intelligibility needs a face model (--face): the face motion is retargeted onto it");
  std::filesystem::path model_path = args.model;
  if (args.model == "default") {
    FirstUseProgress progress("en acoustic model", global.quiet);
    const synth::DefaultAcousticModel made = synth::EnsureDefaultAcousticModel(*face, "en", std::ref(progress));
    progress.Report(made.corpus_generated, made.generated);
    model_path = made.path;
  }
  const acoustics::FaceAcousticModel model = acoustics::FaceAcousticModel::Load(model_path);
  const synth::FaceAcousticCorpusOptions options = synth::CorpusOptionsOfModel(model, &*face);
  // The face motion `say --audio face` makes: the default English codex (the built-in face's,
  // as say uses whatever face it renders), flite's phones mapped onto the codex's phones.
  const face::FaceModel builtin = face::FaceModel::Load(face::ResolveFaceModel("builtin", {}));
  FirstUseProgress codex_progress("en codex", global.quiet);
  const synth::DefaultCodex made = synth::EnsureDefaultCodex(builtin, "en", std::ref(codex_progress));
  codex_progress.Report(made.corpus_generated, made.generated);
  const codex::Codex codex = codex::ReadCodexFile(made.path);
  const synth::PhoneMapping mapping = synth::CheckPhoneMapping(codex, made.path.string(), frontend::Language::kEnglish);
  if (!args.keep.empty()) std::filesystem::create_directories(args.keep);

  acoustics::SpeechRecogniser recogniser;
  const synth::GestureTable table = synth::DefaultGestureTable();
  constexpr int kKinds = 4;
  acoustics::WordErrors totals[kKinds];
  const char* kinds[kKinds] = {"tts", "resynth", "face", "face_gestural"};
  std::vector<std::string> csv_rows;
  Progress progress("intelligibility", global.quiet);
  for (std::size_t s = 0; s < sentences.size(); ++s) {
    progress.Update(static_cast<long>(s), static_cast<long>(sentences.size()));
    const std::string& text = sentences[s];
    const std::string name = "sentence " + std::to_string(s + 1);
    const frontend::Speech speech = frontend::SpeakWithFlite(text);
    corpus::Audio audio[kKinds];
    audio[0] = speech.audio;
    audio[1] = Resynthesise(speech.audio, name, options.analysis);
    // Face motion as `say` makes it: unit selection over the codex, minimum-jerk spline,
    // bilabial closures, retargeted onto the face, at say's 60 frames per second.
    std::vector<codex::TargetPhone> targets;
    for (const auto& ph : speech.phones) targets.push_back({mapping.Map(ph.phone), ph.start_s, ph.end_s});
    const synth::PhoneTrajectory trajectory = synth::SynthesiseTrajectory(codex, targets, 60.0, {}, &*face);
    // Speech from the face markers alone through the model, voicing and F0 from flite's phones.
    audio[2] = synth::SpeechFromTrack(model, model_path.string(), trajectory.markers, name, &*face, speech.phones,
                                      speech.words, speech.audio.rate_hz)
                   .audio;
    // The gestural model's motion on the same phones (the simulator's own, without head motion
    // or noise): what the model was trained on, so the gap to row 3 is the codex's share.
    audio[3] = synth::SpeechFromTrack(model, model_path.string(), synth::AnimateGestures(*face, table, speech.phones),
                                      name, &*face, speech.phones, speech.words, speech.audio.rate_hz)
                   .audio;
    const std::vector<std::string> reference = acoustics::NormaliseWords(text);
    for (int k = 0; k < kKinds; ++k) {
      const std::vector<std::string> words = recogniser.Recognise(audio[k], kinds[k]);
      const acoustics::WordErrors e = acoustics::AlignWords(reference, words);
      totals[k].substitutions += e.substitutions;
      totals[k].deletions += e.deletions;
      totals[k].insertions += e.insertions;
      totals[k].reference_words += e.reference_words;
      std::string hyp;
      for (const auto& w : words) hyp += (hyp.empty() ? "" : " ") + w;
      csv_rows.push_back(std::to_string(s + 1) + "," + kinds[k] + "," + std::to_string(e.accuracy()) + ",\"" + hyp + "\"");
      if (!args.keep.empty())
        corpus::WriteWav(std::filesystem::path(args.keep) / ("s" + std::to_string(s + 1) + "_" + kinds[k] + ".wav"), audio[k]);
    }
  }
  progress.Done();
  std::printf("PocketSphinx word accuracy on %zu sentences (%d words; en-us model, its trigram LM):\n",
              sentences.size(), totals[0].reference_words);
  const char* names[kKinds] = {"flite TTS", "resynthesised (analysis-synthesis ceiling)",
                               "from face motion (codex, as say --audio face)", "from face motion (gestural model)"};
  for (int k = 0; k < kKinds; ++k)
    std::printf("  %-46s %6.1f %%  (S %d, D %d, I %d)\n", names[k], 100 * totals[k].accuracy(), totals[k].substitutions,
                totals[k].deletions, totals[k].insertions);
  std::printf("model %s; codex %s; %.1f s\n", model_path.c_str(), made.path.c_str(), SecondsSince(start));
  if (!args.csv.empty()) {
    CheckOutputFolder(args.csv);
    std::string text = "sentence,kind,word_accuracy,recognised\n";
    for (const auto& row : csv_rows) text += row + '\n';
    base::WriteFileAtomically(args.csv, text);
  }
}

}  // namespace acoustics_command

void AddAcousticsCommands(CLI::App& app, const GlobalOptions& global) {
  using namespace acoustics_command;
  auto* ac = app.add_subcommand("acoustics", "The linear face-to-acoustics model and speech from face motion")
                 ->require_subcommand(1);

  auto train = std::make_shared<TrainArgs>();
  auto* t = ac->add_subcommand(
      "train",
      "Train the face-to-acoustics model on a corpus with markers and audio: inputs the face markers (head\n"
      "motion removed) or the face model's coefficients with context frames, outputs LSPs and log RMS of the\n"
      "speech at the marker frames; ridge λ by cross-validation. Prints the held-out evaluation; the split\n"
      "(seed, held-out ids) and the corpus provenance are recorded in the model.\n"
      "Example: viaface acoustics train $(viaface corpus default | head -1) -o en.acm --context 2\n"
      "MOCHA-TIMIT (one utterance, lip and jaw coils): viaface acoustics train mocha/ -o mocha.acm --face none\n"
      "  --markers UL,LL,LI --split time --holdout 0.5");
  t->add_option("corpus", train->corpus, "Corpus folder (corpus.json, markers, audio)")->required();
  t->add_option("-o,--output", train->output, "The .acm file to write")->required();
  t->add_option("--face", train->face, "Face model (builtin, person, ict, makehuman, auto, M.vfm) or none")->capture_default_str();
  t->add_option("--basis", train->basis, "Inputs: markers (x, y, z per face marker) or coefficients (the face model's)")
      ->capture_default_str();
  t->add_option("--markers", train->markers, "Only these face markers, comma-separated (e.g. UL,LL,LI)");
  t->add_option("--context", train->context, "Frames of context either side")->capture_default_str()->check(CLI::Range(0, 30));
  t->add_option("--components", train->components, "PCA components of the stacked inputs (0: all)")
      ->capture_default_str()
      ->check(CLI::Range(0, 10000));
  t->add_option("--order", train->order, "LPC order")->capture_default_str()->check(CLI::Range(2, 40));
  t->add_option("--rate", train->rate, "Analysis rate (Hz)")->capture_default_str()->check(CLI::Range(4000, 48000));
  t->add_option("--log-rms-floor", train->log_rms_floor,
                "Floor of the log RMS (natural log, full scale 1): silence counts as this loud")
      ->capture_default_str()
      ->check(CLI::Range(-30.0, -1.0));
  t->add_option("--fps", train->fps, "Resample the markers to this rate first (0: the corpus's rate)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  t->add_option("--split", train->split,
                "utterances (a seeded choice of whole utterances held out) or time (each utterance's last part)")
      ->capture_default_str();
  t->add_option("--holdout", train->holdout, "Fraction held out")->capture_default_str()->check(CLI::Range(0.0, 0.95));
  t->add_option("--seed", train->seed, "Seed of the split")->capture_default_str();
  t->add_option("--max-utterances", train->max_utterances, "Use at most this many utterances (0: all)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  t->callback([train, &global] { RunTrain(*train, global); });

  auto eval = std::make_shared<EvalArgs>();
  auto* e = ac->add_subcommand(
      "eval",
      "Percent variance explained, 100 (1 - residual variance / variance), per parameter and overall, and\n"
      "correlation, of a model on the held-out utterances it records (default), given ids, or --all.\n"
      "Example: viaface acoustics eval en.acm $(viaface corpus default | head -1) --csv en-eval.csv");
  e->add_option("model", eval->model, "The .acm file")->required();
  e->add_option("corpus", eval->corpus, "Corpus folder")->required();
  e->add_option("--ids", eval->ids, "Utterance ids, comma-separated (instead of the held-out ones)")->delimiter(',');
  e->add_flag("--all", eval->all, "Every utterance of the corpus");
  e->add_option("--face", eval->face, "Face model the model was trained with (or none)")->capture_default_str();
  e->add_option("--csv", eval->csv, "Also write the table as CSV to this file");
  e->callback([eval, &global] { RunEval(*eval, global); });

  auto resynth = std::make_shared<ResynthArgs>();
  auto* r = ac->add_subcommand(
      "resynth",
      "Analysis then synthesis of a recording with the tracker's own pitch: the analysis-synthesis ceiling\n"
      "of speech from LSPs and log RMS.\nExample: viaface acoustics resynth take1.wav -o take1-lpc.wav");
  r->add_option("audio", resynth->audio, "Audio file (WAV, FLAC)")->required();
  r->add_option("-o,--output", resynth->output, "The WAV file to write")->required();
  r->add_option("--order", resynth->order, "LPC order")->capture_default_str()->check(CLI::Range(2, 40));
  r->add_option("--rate", resynth->rate, "Analysis rate (Hz)")->capture_default_str()->check(CLI::Range(4000, 48000));
  r->add_option("--fps", resynth->fps, "Frames per second")->capture_default_str()->check(CLI::Range(10.0, 1000.0));
  r->callback([resynth, &global] { RunResynth(*resynth, global); });

  auto speak = std::make_shared<SpeakArgs>();
  auto* s = ac->add_subcommand(
      "speak",
      "Speech from measured markers alone, through a face-to-acoustics model. Voicing and F0: from a\n"
      "phone-labelled TextGrid when given (Fujisaki contour with accents on content words); else a plain\n"
      "declination contour, voiced where the predicted log RMS is within 20 dB of its 95th percentile.\n"
      "Example: viaface acoustics speak take1.csv --model en.acm --labels take1.TextGrid -o take1-face.wav");
  s->add_option("markers", speak->markers, "Marker file (CSV, TSV, C3D, EMA)")->required();
  s->add_option("-o,--output", speak->output, "The WAV file to write")->required();
  s->add_option("--model", speak->model, "The .acm file")->required();
  s->add_option("--labels", speak->labels, "Phone (and word) labels: TextGrid, .lab or .json");
  s->add_option("--face", speak->face, "Face model the model was trained with (or none)")->capture_default_str();
  s->add_option("--rate", speak->rate, "Output sample rate (Hz)")->capture_default_str()->check(CLI::Range(8000, 96000));
  s->callback([speak, &global] { RunSpeak(*speak, global); });

  auto seconds = std::make_shared<double>(1.0);
  auto* b = ac->add_subcommand("bench",
                               "Analysis and synthesis speed, in seconds of speech per second of wall time (one core),\n"
                               "on about 10 s of flite speech.\nExample: viaface acoustics bench");
  b->add_option("--seconds", *seconds, "Minimum wall time per measurement")->capture_default_str()->check(CLI::Range(0.0, 600.0));
  b->callback([seconds, &global] { RunBench(*seconds, global); });

  auto intel = std::make_shared<IntelligibilityArgs>();
  auto* i = ac->add_subcommand(
      "intelligibility",
      "The intelligibility proxy: PocketSphinx word accuracy on sentences spoken four ways - flite TTS,\n"
      "resynthesised from that audio's own analysis (the ceiling), synthesised from face motion as\n"
      "`say --audio face` makes it (flite's phones through the default English codex, retargeted onto the\n"
      "face, then the model; voicing and F0 from the phones), and the same from the gestural model's motion\n"
      "(the simulator's own, which the default model was trained on).\n"
      "Default sentences: 20 Harvard sentences (lists 10-11) not in the corpus scripts.\n"
      "Example: viaface acoustics intelligibility --model default --csv intelligibility.csv");
  i->add_option("--sentences", intel->sentences, "Text file, one sentence a line");
  i->add_option("--model", intel->model, "The .acm file, or default (the cached default English model)")->capture_default_str();
  i->add_option("--face", intel->face, "Face model the motion is retargeted onto and the model reads")->capture_default_str();
  i->add_option("--csv", intel->csv, "Per sentence and kind: accuracy and recognised words");
  i->add_option("--keep", intel->keep, "Folder to write every audio to (s1_tts.wav, s1_resynth.wav, s1_face.wav, s1_face_gestural.wav, …)");
  i->callback([intel, &global] { RunIntelligibility(*intel, global); });
}

}  // namespace viaface::tools
