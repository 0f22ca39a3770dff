#include "viaface/frontend/script_selection.h"
#include "viaface/synth/corpus_simulation.h"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "error_of.h"
#include "test_assets.h"
#include "viaface/base/error.h"
#include "viaface/corpus/c3d.h"
#include "viaface/corpus/corpus_manifest.h"
#include "viaface/corpus/marker_csv.h"
#include "viaface/face/builtin_head.h"
#include "viaface/frontend/espeak_speech.h"
#include "viaface/frontend/flite_speech.h"
#include "viaface/frontend/japanese_front_end.h"

namespace viaface::synth {
namespace {

const face::FaceModel& Model() {
  static const face::FaceModel model = face::FaceModel::Build(face::MakeBuiltinHeadSource());
  return model;
}

SimulationScript English() {
  return {{{"en_a", "en", "Bob bought a big bag of bagels."}, {"en_b", "en", "The sea breeze feels cool."}}};
}

std::string Bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CorpusSimulation, SameSeedGivesByteIdenticalFilesAndOtherSeedsDiffer) {
  const auto dir = testing::ScratchDir("simulate-seed");
  SimulationOptions options;
  options.seed = 7;
  SimulateCorpus(Model(), English(), dir / "one", options);
  SimulateCorpus(Model(), English(), dir / "two", options);
  options.seed = 8;
  SimulateCorpus(Model(), English(), dir / "three", options);
  for (const std::string id : {"en_a", "en_b"}) {
    for (const std::string ext : {".c3d", ".csv"}) {
      const auto name = std::filesystem::path("markers") / (id + ext);
      EXPECT_EQ(Bytes(dir / "one" / name), Bytes(dir / "two" / name)) << name;
      EXPECT_NE(Bytes(dir / "one" / name), Bytes(dir / "three" / name)) << name;
    }
    EXPECT_EQ(Bytes(dir / "one/labels" / (id + ".TextGrid")), Bytes(dir / "two/labels" / (id + ".TextGrid")));
  }
  EXPECT_EQ(Bytes(dir / "one/corpus.json"), Bytes(dir / "two/corpus.json"));
  std::filesystem::remove_all(dir);
}

TEST(CorpusSimulation, WritesASimulatedCorpusThatReadsBack) {
  const auto dir = testing::ScratchDir("simulate-read");
  SimulationOptions options;
  options.seed = 3;
  options.repetitions = 2;
  options.dropouts_per_minute = 120;  // make sure some appear in a few seconds
  const SimulationSummary summary = SimulateCorpus(Model(), English(), dir, options);
  ASSERT_EQ(summary.utterances.size(), 4u);
  EXPECT_EQ(summary.utterances[1].id, "en_a_r2");
  const corpus::Corpus corpus = corpus::LoadCorpus(dir);
  const corpus::CorpusManifest& m = corpus.manifest();
  EXPECT_EQ(m.provenance.kind, corpus::ProvenanceKind::kSimulated);
  EXPECT_EQ(m.provenance.version, kCorpusSimulatorVersion);
  ASSERT_TRUE(m.provenance.seed.has_value());
  EXPECT_EQ(*m.provenance.seed, 3u);
  EXPECT_EQ(m.language, "en");
  EXPECT_EQ(m.marker_rate_hz, 60.0);
  EXPECT_EQ(m.audio_rate_hz, 16000);
  EXPECT_EQ(m.markers.size(), 23u);
  int dropouts = 0;
  for (int i = 0; i < corpus.utterance_count(); ++i) {
    const corpus::Utterance u = corpus.LoadUtterance(i);
    ASSERT_TRUE(u.markers && u.audio && u.labels);
    EXPECT_EQ(u.markers->rate_hz, 60.0);
    EXPECT_EQ(u.markers->IndicesWithRole(corpus::MarkerRole::kHead).size(), 5u);
    EXPECT_NEAR(u.markers->duration_s(), u.audio->duration_s(), 1.0 / 60.0);
    const corpus::LabelTier* phones = u.labels->Find("phones");
    const corpus::LabelTier* words = u.labels->Find("words");
    ASSERT_TRUE(phones && words);
    EXPECT_GT(phones->labels.size(), 10u);
    EXPECT_GE(words->labels.size(), 5u);
    EXPECT_NEAR(phones->labels.back().end_s, u.audio->duration_s(), 1e-3);
    // C3D and CSV hold the same track (float storage: within 1e-3 mm).
    const corpus::MarkerTrack csv = corpus::ReadMarkerCsv(dir / "markers" / (u.id + ".csv"));
    ASSERT_EQ(csv.frame_count(), u.markers->frame_count());
    for (int f = 0; f < csv.frame_count(); ++f)
      for (int c = 0; c < csv.positions.cols(); ++c) {
        const double a = csv.positions(f, c), b = u.markers->positions(f, c);
        ASSERT_EQ(std::isnan(a), std::isnan(b));
        if (!std::isnan(a)) { ASSERT_NEAR(a, b, 1e-3); }
        dropouts += std::isnan(a);
      }
  }
  EXPECT_GT(dropouts, 0);
  std::filesystem::remove_all(dir);
}

TEST(CorpusSimulation, HeadMotionIsRigidAndNoiseIsAboutATenthOfAMillimetre) {
  const auto dir = testing::ScratchDir("simulate-head");
  SimulationOptions options;
  options.dropouts_per_minute = 0;
  options.head_rotation_deg = 3;
  SimulateCorpus(Model(), English(), dir, options);
  const corpus::MarkerTrack track = corpus::ReadMarkerCsv(dir / "markers/en_a.csv");
  const std::vector<int> head = track.IndicesWithRole(corpus::MarkerRole::kHead);
  ASSERT_EQ(head.size(), 5u);
  // Distances between head markers stay fixed up to noise (σ 0.1 mm per coordinate → the
  // distance of two markers varies with σ ≈ 0.14 mm); the head itself moves by millimetres.
  double max_distance_change = 0, max_motion = 0;
  Eigen::VectorXd changes(track.frame_count());
  const double d0 = (track.Position(0, head[0]) - track.Position(0, head[3])).norm();
  for (int f = 0; f < track.frame_count(); ++f) {
    changes[f] = (track.Position(f, head[0]) - track.Position(f, head[3])).norm() - d0;
    max_distance_change = std::max(max_distance_change, std::abs(changes[f]));
    max_motion = std::max(max_motion, (track.Position(f, head[0]) - track.Position(0, head[0])).norm());
  }
  const double sd = std::sqrt((changes.array() - changes.mean()).square().mean());
  EXPECT_GT(sd, 0.07);
  EXPECT_LT(sd, 0.3);
  EXPECT_LT(max_distance_change, 1.2);
  EXPECT_GT(max_motion, 1.0);
  std::filesystem::remove_all(dir);
}

TEST(CorpusSimulation, SimulatesJapaneseFromRomajiAndKana) {
  const auto dir = testing::ScratchDir("simulate-ja");
  SimulationOptions options;
  options.write_c3d = false;
  const SimulationScript script{{{"ja_1", "ja", "mukashi mukashi, aru tokoro ni ojiisan to obaasan ga sunde imashita."},
                                 {"ja_2", "ja", "きょうわ がっこうで べんきょうします。"}}};
  const SimulationSummary summary = SimulateCorpus(Model(), script, dir, options);
  EXPECT_EQ(summary.utterances.size(), 2u);
  EXPECT_GT(summary.bilabial_phones, 2);
  const corpus::Corpus corpus = corpus::LoadCorpus(dir);
  EXPECT_EQ(corpus.manifest().language, "ja");
  const corpus::Utterance u = corpus.LoadUtterance(0);
  const corpus::LabelTier* words = u.labels->Find("words");
  ASSERT_TRUE(words);
  std::vector<std::string> spoken;  // the TextGrid writer fills gaps with empty intervals
  for (const corpus::Label& l : words->labels) if (!l.text.empty()) spoken.push_back(l.text);
  ASSERT_EQ(spoken.size(), 11u);
  EXPECT_EQ(spoken[0], "mukashi");
  EXPECT_EQ(spoken[7], "obaasan");
  std::filesystem::remove_all(dir);
}

TEST(CorpusSimulation, RefusesAScriptThatMixesLanguages) {
  const auto dir = testing::ScratchDir("simulate-mixed");
  const SimulationScript script{{{"a", "en", "Hello there."}, {"b", "ja", "konnichiwa"}}};
  EXPECT_THROW(SimulateCorpus(Model(), script, dir), InputError);
  std::filesystem::remove_all(dir);
}

TEST(CorpusSimulation, RefusesAScriptWithInvalidUtf8NamingLineAndByte) {
  const auto dir = testing::ScratchDir("simulate-utf8");
  const auto path = dir / "script.txt";
  // Line 2 holds an overlong encoding of '/' (C0 AF), which a structure-only check would pass.
  std::ofstream(path, std::ios::binary) << "Hello there.\nab\xC0\xAF.\n";
  const std::string error = testing::ErrorOf([&] { ReadSimulationScript(path, "en"); });
  EXPECT_NE(error.find("script.txt"), std::string::npos) << error;
  EXPECT_NE(error.find("line 2, byte 3"), std::string::npos) << error;
  EXPECT_NE(error.find("invalid UTF-8"), std::string::npos) << error;
  std::filesystem::remove_all(dir);
}

TEST(CorpusSimulation, DefaultScriptsHaveTheirSizesAndMomotaro) {
  const SimulationScript en = ReadSimulationScript(DefaultScriptDir() / "script_en.txt", "en");
  const SimulationScript ja = ReadSimulationScript(DefaultScriptDir() / "script_ja.txt", "ja");
  EXPECT_GE(en.sentences.size(), 300u);
  EXPECT_GE(ja.sentences.size(), 50u);
  EXPECT_EQ(ja.sentences[0].text.rfind("mukashi mukashi, aru tokoro ni, ojiisan to obaasan", 0), 0u);
  for (const ScriptSentence& s : ja.sentences) EXPECT_NO_THROW(frontend::ParseJapanese(s.text)) << s.id << ": " << s.text;
}

// Triphone tokens: consecutive phone triples inside each sentence, pauses excluded (a pause
// breaks the chain). Coverage = share of the held-out text's tokens whose triphone occurs in the script.
// The target is 90 %. The script was chosen by `viaface corpus select` with the triphone
// weights of data/corpus/dev_prose_en.txt; the held-out text played no part in the choice (see
// data/corpus/README.md), and it shares no sentence with the script (the next test).
TEST(CorpusSimulation, EnglishScriptCoversNinetyPercentOfHeldOutTriphoneTokens) {
  const auto triphones = [](const std::string& text, const auto& visit) {
    std::vector<std::string> chain;
    for (const std::string& p : frontend::TranscribeWithFlite(text)) {
      if (p == "pau") {
        chain.clear();
        continue;
      }
      chain.push_back(p);
      if (chain.size() >= 3) visit(chain[chain.size() - 3] + "-" + chain[chain.size() - 2] + "+" + chain.back());
    }
  };
  std::set<std::string> known;
  for (const ScriptSentence& s : ReadSimulationScript(DefaultScriptDir() / "script_en.txt", "en").sentences)
    triphones(s.text, [&](const std::string& t) { known.insert(t); });
  std::ifstream in(DefaultScriptDir() / "heldout_prose_en.txt");
  std::ostringstream prose;
  prose << in.rdbuf();
  int tokens = 0, covered = 0;
  triphones(prose.str(), [&](const std::string& t) {
    ++tokens;
    covered += known.count(t) > 0;
  });
  ASSERT_GT(tokens, 500);
  const double coverage = static_cast<double>(covered) / tokens;
  std::cout << "held-out triphone-token coverage: " << covered << " / " << tokens << " = " << coverage << "\n";
  EXPECT_GE(coverage, 0.90);
}

// Held-out means held out: no sentence of the test text (nor of the development text that guided
// the selection) is in the script. Sentences compared letters and digits only, case folded.
TEST(CorpusSimulation, EnglishScriptSharesNoSentenceWithTheHeldOutOrDevText) {
  std::set<std::string> script;
  for (const ScriptSentence& s : ReadSimulationScript(DefaultScriptDir() / "script_en.txt", "en").sentences)
    script.insert(frontend::NormalisedSentence(s.text));
  EXPECT_GT(script.size(), 700u);
  for (const char* name : {"heldout_prose_en.txt", "dev_prose_en.txt"}) {
    const auto sentences = frontend::ReadCandidateSentences((DefaultScriptDir() / name).string());
    EXPECT_GT(sentences.size(), 10u) << name;
    for (const std::string& sentence : sentences)
      EXPECT_EQ(script.count(frontend::NormalisedSentence(sentence)), 0u) << name << ": " << sentence;
  }
}

// How the Japanese default sentences are timed: by espeak-ng's phoneme events (its phonemes
// aligned one to one with the mora front end's) or, when they disagree, by the fallback mora
// timing stretched over the audio. Measured: 61 of 61 sentences aligned (see the README).
TEST(CorpusSimulation, JapaneseDefaultSentencesAreTimedByEspeakPhonemeEvents) {
  const SimulationScript ja = ReadSimulationScript(DefaultScriptDir() / "script_ja.txt", "ja");
  int aligned = 0;
  std::vector<std::string> fallback;
  for (const ScriptSentence& s : ja.sentences) {
    if (frontend::SpeakJapaneseWithEspeak(frontend::ParseJapanese(s.text)).aligned) ++aligned;
    else fallback.push_back(s.id);
  }
  std::cout << "Japanese default script: " << aligned << " of " << ja.sentences.size()
            << " sentences timed by espeak-ng phoneme events, " << fallback.size() << " by mora timing";
  for (const auto& id : fallback) std::cout << " " << id;
  std::cout << "\n";
  EXPECT_EQ(aligned, static_cast<int>(ja.sentences.size()));
}

TEST(CorpusSimulation, DefaultCorpusIsGeneratedOnceAndThenCached) {
  const auto dir = testing::ScratchDir("default-corpus");
  std::filesystem::create_directories(dir / "scripts");
  std::ofstream(dir / "scripts/script_en.txt") << "# tiny\nA map of the bay.\n";
  std::ofstream(dir / "scripts/script_ja.txt") << "momo ga nagarete kimashita.\n";
  DefaultCorpusOptions options;
  options.cache_dir = dir / "cache";
  options.script_dir = dir / "scripts";
  const DefaultCorpus first = EnsureDefaultCorpus(Model(), options);
  EXPECT_TRUE(first.generated);
  EXPECT_TRUE(std::filesystem::exists(first.en / "corpus.json"));
  EXPECT_TRUE(std::filesystem::exists(first.ja / "corpus.json"));
  const DefaultCorpus second = EnsureDefaultCorpus(Model(), options);
  EXPECT_FALSE(second.generated);
  EXPECT_EQ(second.root, first.root);
  // A different seed is a different cache entry.
  options.simulation.seed = 2;
  const DefaultCorpus third = EnsureDefaultCorpus(Model(), options);
  EXPECT_TRUE(third.generated);
  EXPECT_NE(third.root, first.root);
  // No temporary folders left behind: the two corpora and their lock files.
  std::set<std::string> entries;
  for (const auto& e : std::filesystem::directory_iterator(dir / "cache")) entries.insert(e.path().filename().string());
  const std::string a = first.root.filename().string(), b = third.root.filename().string();
  EXPECT_EQ(entries, (std::set<std::string>{a, b, "." + a + ".lock", "." + b + ".lock"}));
  std::filesystem::remove_all(dir);
}

// Manual measurement (disabled: about a minute): the whole default corpus from the project's
// scripts. Run with --gtest_also_run_disabled_tests --gtest_filter='*FullDefaultCorpus*'.
TEST(CorpusSimulation, DISABLED_GeneratesTheFullDefaultCorpus) {
  const auto dir = testing::ScratchDir("full-default-corpus");
  DefaultCorpusOptions options;
  options.cache_dir = dir;
  const auto start = std::chrono::steady_clock::now();
  const DefaultCorpus corpus = EnsureDefaultCorpus(Model(), options);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const corpus::Corpus en = corpus::LoadCorpus(corpus.en), ja = corpus::LoadCorpus(corpus.ja);
  std::cout << "default corpus: " << en.utterance_count() << " en + " << ja.utterance_count()
            << " ja utterances in " << wall_s << " s wall\n";
  EXPECT_GE(en.utterance_count(), 300);
  EXPECT_GE(ja.utterance_count(), 50);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace viaface::synth
