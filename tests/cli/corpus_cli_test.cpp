// End-to-end: the corpus commands on a small simulated session of the project's own.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "cli_fixture.h"
#include "run_viaface.h"
#include "test_assets.h"
#include "viaface/corpus/corpus_manifest.h"

namespace fs = std::filesystem;

namespace {

using viaface::testing::Quote;
using viaface::testing::RunViaface;

std::string Contents(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The scripts and a small simulated English corpus (three sentences, seed 7), a fixture.
std::unique_ptr<viaface::testing::CliFixture> NewFixture() {
  return std::make_unique<viaface::testing::CliFixture>("corpus-cli", [](const fs::path& folder) {
    viaface::testing::SimulateEnglishScript(folder, viaface::testing::kThreeEnglishSentences, 7);
    std::ofstream(folder / "script_ja.txt") << "mukashi mukashi aru tokoro ni\n"
                                               "ojiisan to obaasan ga sunde imashita\n";
  });
}

TEST(MakeFixtures, CorpusCliCorpus) {
  const auto made = NewFixture();
  EXPECT_EQ(viaface::corpus::LoadCorpus(made->FixtureDir() / "sim-en").utterance_count(), 3);
}

class CorpusCliTest : public viaface::testing::CliSuite<NewFixture> {
 protected:
  static fs::path Script(const std::string& language) { return Fixture().FixtureDir() / ("script_" + language + ".txt"); }
  static fs::path Corpus() { return Fixture().FixtureDir() / "sim-en"; }
};

TEST_F(CorpusCliTest, SimulatedCorpusIsMarkedSimulatedAndPassesItsOwnCheck) {
  const auto corpus = viaface::corpus::LoadCorpus(Corpus());
  EXPECT_EQ(corpus.manifest().provenance.kind, viaface::corpus::ProvenanceKind::kSimulated);
  ASSERT_TRUE(corpus.manifest().provenance.seed.has_value());
  EXPECT_EQ(*corpus.manifest().provenance.seed, 7u);
  EXPECT_EQ(corpus.utterance_count(), 3);
  const auto check = RunViaface("corpus check " + Quote(Corpus()));
  EXPECT_EQ(check.exit_code, 0) << check.output;
  EXPECT_NE(check.output.find("0 fatal"), std::string::npos) << check.output;
}

TEST_F(CorpusCliTest, SimulationIsDeterministicForASeed) {
  const fs::path again = Dir() / "sim-en-again", other = Dir() / "sim-en-other";
  ASSERT_EQ(RunViaface("corpus simulate --face builtin --script " + Quote(Script("en")) + " --out " +
                       Quote(again) + " --seed 7")
                .exit_code,
            0);
  ASSERT_EQ(RunViaface("corpus simulate --face builtin --script " + Quote(Script("en")) + " --out " +
                       Quote(other) + " --seed 8")
                .exit_code,
            0);
  const auto corpus = viaface::corpus::LoadCorpus(Corpus());
  const auto same = viaface::corpus::LoadCorpus(again);
  const auto different = viaface::corpus::LoadCorpus(other);
  ASSERT_TRUE(corpus.MarkersPath(0) && same.MarkersPath(0) && different.MarkersPath(0));
  EXPECT_EQ(Contents(*corpus.MarkersPath(0)), Contents(*same.MarkersPath(0)));
  EXPECT_NE(Contents(*corpus.MarkersPath(0)), Contents(*different.MarkersPath(0)));
  EXPECT_EQ(Contents(*corpus.AudioPath(0)), Contents(*same.AudioPath(0)));
}

TEST_F(CorpusCliTest, InfoReportsPhonesAndCoverageOfAText) {
  std::ofstream(Dir() / "text.txt") << "The canoe slid by the window. Bring the map.";
  const auto run = RunViaface("corpus info " + Quote(Corpus()) + " --text " + Quote(Dir() / "text.txt"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("utterances: 3"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("distinct phones"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("coverage of"), std::string::npos) << run.output;
}

TEST_F(CorpusCliTest, CheckReportsAMissingAudioFileAndExitsOne) {
  const fs::path broken = Dir() / "broken";
  fs::copy(Corpus(), broken, fs::copy_options::recursive);
  const auto corpus = viaface::corpus::LoadCorpus(broken);
  ASSERT_TRUE(corpus.AudioPath(1));
  fs::remove(*corpus.AudioPath(1));
  const auto run = RunViaface("corpus check " + Quote(broken));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find(corpus.AudioPath(1)->filename().string()), std::string::npos) << run.output;
}

TEST_F(CorpusCliTest, AnimateTakesASimulatedC3dTake) {
  const auto corpus = viaface::corpus::LoadCorpus(Corpus());
  fs::path c3d;
  for (const auto& entry : fs::recursive_directory_iterator(Corpus()))
    if (entry.path().extension() == ".c3d") c3d = entry.path();
  ASSERT_FALSE(c3d.empty()) << "no C3D written";
  const fs::path movie = Dir() / "take.mp4";
  const auto run = RunViaface("animate --face builtin --markers " + Quote(c3d) + " --audio " +
                              Quote(*corpus.AudioPath(0)) + " -o " + Quote(movie));
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(fs::exists(movie));
}

TEST_F(CorpusCliTest, ImportMakesACorpusFromAFolderOfRecordings) {
  // A lab's folder: C3D + WAV + TextGrid side by side, matched by name.
  const fs::path session = Dir() / "session", imported = Dir() / "imported";
  fs::create_directories(session);
  for (const auto& entry : fs::recursive_directory_iterator(Corpus())) {
    const auto ext = entry.path().extension();
    if (ext == ".c3d" || ext == ".wav" || ext == ".TextGrid") fs::copy_file(entry.path(), session / entry.path().filename());
  }
  const auto run = RunViaface("corpus import " + Quote(session) + " -o " + Quote(imported) + " --speaker lab");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto corpus = viaface::corpus::LoadCorpus(imported);
  EXPECT_EQ(corpus.utterance_count(), 3);
  EXPECT_EQ(corpus.manifest().provenance.kind, viaface::corpus::ProvenanceKind::kRecorded);
  const auto check = RunViaface("corpus check --no-text-check " + Quote(imported));
  EXPECT_EQ(check.exit_code, 0) << check.output;
}

TEST_F(CorpusCliTest, JapaneseScriptsSimulateFromRomaji) {
  const fs::path out = Dir() / "sim-ja";
  const auto run = RunViaface("corpus simulate --face builtin --language ja --script " +
                              Quote(Script("ja")) + " --out " + Quote(out) + " --seed 1");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto corpus = viaface::corpus::LoadCorpus(out);
  EXPECT_EQ(corpus.manifest().language, "ja");
  EXPECT_EQ(corpus.utterance_count(), 2);
  const auto check = RunViaface("corpus check " + Quote(out));
  EXPECT_EQ(check.exit_code, 0) << check.output;
}

// viaface corpus select on a tiny pool: filters, exclusions, kept sentences first, the header,
// the greedy prefix property (a shorter --count gives a prefix of the longer script), determinism.
TEST(CorpusSelectCli, SelectsAScriptFromAPool) {
  const fs::path dir = viaface::testing::ScratchDir("corpus-select-cli");
  std::ofstream(dir / "pool.txt") << "# written for the CLI test\n"
                                     "The cat sat on the mat.\n"           // in the dev text: never taken
                                     "We bought seven apples on 3 May.\n"  // a digit: not speakable
                                     "A big map of the world hung by the window.\n"
                                     "Please bring me my blue umbrella.\n"
                                     "Short one.\n"                        // under --min-words
                                     "The bay was calm and the boats were still.\n";
  std::ofstream(dir / "dev.txt") << "The cat sat on the mat. A map of the bay was on the wall by the window.\n"
                                    "Please bring the blue bowl to me. The boats were in the bay.\n";
  std::ofstream(dir / "keep.txt") << "# the old script\nBirds sing in the morning.\n";
  const std::string common = "corpus select " + Quote(dir / "pool.txt") + " --keep " + Quote(dir / "keep.txt") +
                             " --dev-text " + Quote(dir / "dev.txt");
  const auto run = RunViaface(common + " -o " + Quote(dir / "script.txt"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("coverage of"), std::string::npos) << run.output;
  const std::string script = Contents(dir / "script.txt");
  std::vector<std::string> sentences;
  std::istringstream lines(script);
  for (std::string line; std::getline(lines, line);)
    if (!line.empty() && line[0] != '#') sentences.push_back(line);
  ASSERT_GE(sentences.size(), 2u) << script;
  EXPECT_LE(sentences.size(), 4u) << script;
  EXPECT_EQ(sentences[0], "Birds sing in the morning.");
  EXPECT_EQ(script.find("The cat sat"), std::string::npos) << script;
  EXPECT_EQ(script.find("apples"), std::string::npos) << script;
  EXPECT_EQ(script.find("Short one"), std::string::npos) << script;
  EXPECT_NE(script.find("#   written for the CLI test"), std::string::npos) << script;
  EXPECT_NE(script.find("#   the old script"), std::string::npos) << script;
  EXPECT_NE(script.find("# Pool files: "), std::string::npos) << script;
  // The same inputs give the same bytes.
  ASSERT_EQ(RunViaface(common + " -o " + Quote(dir / "again.txt")).exit_code, 0);
  EXPECT_EQ(Contents(dir / "again.txt"), script);
  // --count 2: the kept sentence and the first selected one.
  ASSERT_EQ(RunViaface(common + " --count 2 -o " + Quote(dir / "two.txt")).exit_code, 0);
  const std::string two = Contents(dir / "two.txt");
  EXPECT_NE(two.find("\nBirds sing in the morning.\n" + sentences[1] + "\n"), std::string::npos) << two;
  EXPECT_EQ(two.find(sentences.size() > 2 ? sentences[2] : "no third sentence"), std::string::npos) << two;
  // Usage errors exit 2; a missing output folder exits 1 and writes nothing.
  EXPECT_EQ(RunViaface(common + " --lang ja -o " + Quote(dir / "ja.txt")).exit_code, 2);
  EXPECT_FALSE(fs::exists(dir / "ja.txt"));
  EXPECT_EQ(RunViaface(common + " -o " + Quote(dir / "no/such/dir/s.txt")).exit_code, 1);
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  const auto help = RunViaface("corpus select --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("Example: viaface corpus select"), std::string::npos) << help.output;
  fs::remove_all(dir);
}

}  // namespace
