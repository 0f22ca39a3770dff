// End-to-end: viaface codex build | info | dump on a small simulated corpus, checked as a user
// would check them: the summary, the coverage of a text, the JSON, and what bad input does.
#include <gtest/gtest.h>

#include "viaface/codex/codex_building.h"

#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "cli_fixture.h"
#include "run_viaface.h"
#include "test_assets.h"
#include "viaface/corpus/corpus_manifest.h"
#include "viaface/corpus/labels.h"

namespace fs = std::filesystem;

namespace {

using viaface::testing::Quote;
using viaface::testing::RunViaface;
using viaface::testing::RunViafaceOrThrow;

std::string Contents(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int Lines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

// A small simulated English corpus (three sentences, seed 7), its codex, and what `codex build`
// printed: a fixture.
std::unique_ptr<viaface::testing::CliFixture> NewFixture() {
  return std::make_unique<viaface::testing::CliFixture>("codex-cli", [](const fs::path& folder) {
    viaface::testing::SimulateEnglishScript(folder, viaface::testing::kThreeEnglishSentences, 7);
    std::ofstream(folder / "build-output.txt")
        << RunViafaceOrThrow("codex build " + Quote(folder / "sim-en") + " -o " + Quote(folder / "sim-en.codex"));
  });
}

TEST(MakeFixtures, CodexCliCorpusAndCodex) {
  const auto made = NewFixture();
  EXPECT_TRUE(fs::is_regular_file(made->FixtureDir() / "sim-en.codex"));
}

class CodexCliTest : public viaface::testing::CliSuite<NewFixture> {
 protected:
  static fs::path Corpus() { return Fixture().FixtureDir() / "sim-en"; }
  static fs::path Codex() { return Fixture().FixtureDir() / "sim-en.codex"; }
  static std::string BuildOutput() { return Contents(Fixture().FixtureDir() / "build-output.txt"); }
  // Every labelled phone of the corpus, utterance by utterance.
  static std::vector<std::vector<std::string>> CorpusPhones() {
    const auto corpus = viaface::corpus::LoadCorpus(Corpus());
    std::vector<std::vector<std::string>> out;
    for (int i = 0; i < corpus.utterance_count(); ++i) {
      out.emplace_back();
      // Held by name: a range-for keeps only its outermost temporary alive, not the Labels that
      // Find's pointer points into.
      const viaface::corpus::Labels labels = viaface::corpus::ReadLabels(*corpus.LabelsPath(i));
      for (const auto& l : labels.Find("phones")->labels) out.back().push_back(l.text);
    }
    return out;
  }
};

TEST_F(CodexCliTest, BuildWritesTheCodexAndPrintsWhatIsInIt) {
  EXPECT_TRUE(fs::exists(Codex()));
  const std::string out = BuildOutput();
  EXPECT_NE(out.find("3 utterances (0 skipped)"), std::string::npos) << out;
  std::size_t tokens = 0;
  std::set<std::string> phones;
  for (const auto& u : CorpusPhones()) {
    tokens += u.size();
    phones.insert(u.begin(), u.end());
  }
  EXPECT_NE(out.find(std::to_string(phones.size()) + " phones"), std::string::npos) << out;
  EXPECT_NE(out.find(std::to_string(tokens) + " tokens"), std::string::npos) << out;
  EXPECT_NE(out.find("bytes"), std::string::npos) << out;
}

TEST_F(CodexCliTest, InfoPrintsPhonesTriphonesAndTheCoverageOfAText) {
  // A sentence of the corpus itself: every one of its triphone tokens is in the codex.
  const auto own = RunViaface("codex info " + Quote(Codex()) + " --say 'Please bring me my blue umbrella.'");
  ASSERT_EQ(own.exit_code, 0) << own.output;
  EXPECT_NE(own.output.find("simulated"), std::string::npos) << own.output;
  EXPECT_NE(own.output.find("triphones"), std::string::npos) << own.output;
  EXPECT_NE(own.output.find("triphone tokens 100.0 % exact"), std::string::npos) << own.output;
  EXPECT_NE(own.output.find("missing phones: none"), std::string::npos) << own.output;

  // "Judge the usual treasure": zh (treasure, usual) and jh (judge) are in none of the sentences.
  std::ofstream(Dir() / "text.txt") << "Judge the usual treasure.\n";
  const auto other = RunViaface("codex info " + Quote(Codex()) + " --text " + Quote(Dir() / "text.txt") + " --lang en");
  ASSERT_EQ(other.exit_code, 0) << other.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(other.output, m, std::regex(R"(triphone tokens ([0-9.]+) % exact)"))) << other.output;
  EXPECT_LT(std::stod(m[1]), 50.0) << other.output;
  ASSERT_TRUE(std::regex_search(other.output, m, std::regex(R"(missing phones: ([^\n]*))"))) << other.output;
  EXPECT_NE(m[1].str().find("zh"), std::string::npos) << other.output;
  EXPECT_NE(m[1].str().find("jh"), std::string::npos) << other.output;
}

TEST_F(CodexCliTest, DumpJsonParsesWithTheRightCounts) {
  const auto dump = RunViaface("codex dump " + Quote(Codex()) + " --json --tokens");
  ASSERT_EQ(dump.exit_code, 0) << dump.output.substr(0, 400);
  const auto j = nlohmann::json::parse(dump.output);
  const auto phones = CorpusPhones();
  std::set<std::string> distinct;
  std::size_t tokens = 0;
  // The codex keeps phone names normalised (codex::NormalisePhoneName: lower case, "sil" → "pau" …).
  for (const auto& u : phones) {
    for (const auto& p : u) distinct.insert(p.empty() ? "pau" : viaface::codex::NormalisePhoneName(p));
    tokens += u.size();
  }
  // Every codex phone is a label phone; the builder drops labels clipped to nothing at the ends of
  // the marker span, so a phone seen only there may be missing from the codex (at most a couple).
  std::set<std::string> listed;
  for (const auto& p : j["phones"]) listed.insert(p.at("phone").get<std::string>());
  for (const auto& name : listed) EXPECT_TRUE(distinct.count(name)) << name;
  EXPECT_LE(distinct.size() - listed.size(), 2u);
  EXPECT_GE(listed.size(), 25u);
  ASSERT_EQ(j["utterances"].size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(j["utterances"][i]["phones"].size(), phones[i].size()) << i;
  EXPECT_EQ(j["tokens"].size(), tokens);
  EXPECT_EQ(j["provenance"]["corpus_kind"], "simulated");

  const fs::path file = Dir() / "dump.json";
  const auto to_file = RunViaface("codex dump " + Quote(Codex()) + " --json -o " + Quote(file));
  ASSERT_EQ(to_file.exit_code, 0) << to_file.output;
  const auto k = nlohmann::json::parse(Contents(file));
  EXPECT_EQ(k["utterances"].size(), 3u);
  EXPECT_FALSE(k.contains("tokens"));
}

TEST_F(CodexCliTest, ExcludeLeavesUtterancesOut) {
  const fs::path out = Dir() / "two.codex";
  const auto run = RunViaface("codex build " + Quote(Corpus()) + " -o " + Quote(out) + " --exclude en_0002");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("2 utterances (0 skipped)"), std::string::npos) << run.output;
}

TEST_F(CodexCliTest, AMissingCorpusFailsWithOneClearLine) {
  const auto run = RunViaface("codex build " + Quote(Dir() / "no-such-corpus") + " -o " + Quote(Dir() / "x.codex"));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_EQ(Lines(run.output), 1) << run.output;
  EXPECT_EQ(run.output.rfind("viaface: error: ", 0), 0u) << run.output;
  EXPECT_NE(run.output.find("no-such-corpus"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(Dir() / "x.codex"));
}

TEST_F(CodexCliTest, ACorruptCodexFailsWithOneClearLine) {
  std::string bytes = Contents(Codex());
  ASSERT_GT(bytes.size(), 100u);
  bytes[bytes.size() / 2] ^= 0x5a;
  const fs::path corrupt = Dir() / "corrupt.codex";
  std::ofstream(corrupt, std::ios::binary) << bytes;
  for (const std::string command : {"info", "dump"}) {
    const auto run = RunViaface("codex " + command + " " + Quote(corrupt));
    EXPECT_EQ(run.exit_code, 1) << command << ": " << run.output;
    EXPECT_EQ(Lines(run.output), 1) << command << ": " << run.output;
    EXPECT_NE(run.output.find("corrupt.codex"), std::string::npos) << command << ": " << run.output;
  }
  std::ofstream(Dir() / "text.codex") << "not a codex at all\n";
  const auto text = RunViaface("codex info " + Quote(Dir() / "text.codex"));
  EXPECT_EQ(text.exit_code, 1) << text.output;
  EXPECT_EQ(Lines(text.output), 1) << text.output;
}

TEST_F(CodexCliTest, AFailedBuildLeavesAnExistingOutputAlone) {
  const fs::path keep = Dir() / "keep.codex";
  std::ofstream(keep) << "the old codex\n";
  const auto unknown = RunViaface("codex build " + Quote(Corpus()) + " -o " + Quote(keep) + " --exclude en_0002,en_9999");
  EXPECT_EQ(unknown.exit_code, 1) << unknown.output;
  EXPECT_NE(unknown.output.find("en_9999"), std::string::npos) << unknown.output;
  const auto missing = RunViaface("codex build " + Quote(Dir() / "no-such-corpus") + " -o " + Quote(keep));
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_EQ(Contents(keep), "the old codex\n");
  for (const auto& entry : fs::directory_iterator(Dir()))
    EXPECT_EQ(entry.path().filename().string().find(".keep.codex.tmp"), std::string::npos) << entry.path();
}

// Two takes of each sentence: the second take of the last sentence is held out, so the codex has
// every triphone of it (from the first take) and must beat both baselines by a clear margin.
TEST_F(CodexCliTest, BenchCodexBeatsBothBaselinesOnARepeatedSentence) {
  const fs::path takes = Dir() / "takes";
  std::ofstream(Dir() / "takes.txt") << "Please bring me my blue umbrella.\nA big map of the world hung by the window.\n";
  const auto simulate = RunViaface("corpus simulate --face builtin --script " + Quote(Dir() / "takes.txt") + " --out " +
                                   Quote(takes) + " --seed 5 --repetitions 2 --language en");
  ASSERT_EQ(simulate.exit_code, 0) << simulate.output;
  const fs::path csv = Dir() / "accuracy.csv";
  const auto run = RunViaface("bench codex --corpus " + Quote(takes) + " --holdout 1 --csv " + Quote(csv));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("machine: "), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("held out the last 1"), std::string::npos) << run.output;

  std::map<std::string, std::pair<double, double>> all;  // method → (rms, r)
  std::set<std::string> markers;
  std::istringstream lines(Contents(csv));
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "method,marker,frames,rms_mm,r,r_x,r_y,r_z");
  int rows = 0;
  while (std::getline(lines, line)) {
    ++rows;
    std::vector<std::string> cells;
    std::stringstream cell(line);
    for (std::string c; std::getline(cell, c, ',');) cells.push_back(c);
    ASSERT_EQ(cells.size(), 8u) << line;
    markers.insert(cells[1]);
    if (cells[1] == "all") all[cells[0]] = {std::stod(cells[3]), std::stod(cells[4])};
  }
  EXPECT_EQ(rows, 3 * (18 + 2));
  EXPECT_TRUE(markers.count("LIP_LOWER") && markers.count("lips"));
  ASSERT_EQ(all.size(), 3u);
  for (const std::string baseline : {"cohen-massaro", "keyframe"}) {
    EXPECT_LT(all["codex"].first, 0.8 * all[baseline].first) << baseline << "\n" << run.output;
    EXPECT_GT(all["codex"].second, all[baseline].second) << baseline << "\n" << run.output;
  }
  // The bilabial-closure table: the codex's lips meet in /p b m/ (say holds them closed to the
  // codex's own closed aperture), the baselines' do not; the recording is the reference.
  const std::size_t table = run.output.find("bilabial closure: over the ");
  ASSERT_NE(table, std::string::npos) << run.output;
  std::map<std::string, double> median;
  std::istringstream rows_text(run.output.substr(table));
  for (std::string row; std::getline(rows_text, row);) {
    std::istringstream cells(row);
    std::string method;
    double m = 0;
    if (cells >> method >> m) median[method] = m;
  }
  ASSERT_EQ(median.count("codex") + median.count("cohen-massaro") + median.count("keyframe") + median.count("recorded"),
            4u)
      << run.output;
  EXPECT_LT(median["codex"], 1.2) << run.output;
  EXPECT_LT(median["recorded"], 1.2) << run.output;
  EXPECT_GT(median["cohen-massaro"], median["codex"] + 1.0) << run.output;
  EXPECT_GT(median["keyframe"], median["codex"] + 1.0) << run.output;
}

TEST_F(CodexCliTest, EverySubcommandHasHelpWithAnExample) {
  for (const std::string command : {"codex build", "codex info", "codex dump", "codex default", "bench codex"}) {
    const auto run = RunViaface(command + " --help");
    EXPECT_EQ(run.exit_code, 0) << command;
    EXPECT_NE(run.output.find("Example:"), std::string::npos) << command << ": " << run.output;
  }
}

}  // namespace
