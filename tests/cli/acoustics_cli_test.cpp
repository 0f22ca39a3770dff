// End-to-end: viaface acoustics train → eval on a small simulated corpus, resynth, speak, bad input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "cli_fixture.h"
#include "run_viaface.h"
#include "test_assets.h"
#include "viaface/acoustics/face_acoustic_model.h"
#include "viaface/corpus/audio.h"
#include "viaface/corpus/corpus_manifest.h"

namespace fs = std::filesystem;

namespace {

using viaface::testing::Quote;
using viaface::testing::RunViaface;

// A small simulated English corpus (five sentences, seed 3), a fixture.
std::unique_ptr<viaface::testing::CliFixture> NewFixture() {
  return std::make_unique<viaface::testing::CliFixture>("acoustics-cli", [](const fs::path& folder) {
    viaface::testing::SimulateEnglishScript(folder,
                                            "The birch canoe slid on the smooth planks.\n"
                                            "Please bring me my blue umbrella.\n"
                                            "A big map of the world hung by the window.\n"
                                            "She sells fresh fish on Sunday mornings.\n"
                                            "My mother made a lemon pie for the party.\n",
                                            3);
  });
}

TEST(MakeFixtures, AcousticsCliCorpus) {
  const auto made = NewFixture();
  EXPECT_EQ(viaface::corpus::LoadCorpus(made->FixtureDir() / "sim-en").utterance_count(), 5);
}

class AcousticsCliTest : public viaface::testing::CliSuite<NewFixture> {
 protected:
  static fs::path Corpus() { return Fixture().FixtureDir() / "sim-en"; }
};

TEST_F(AcousticsCliTest, TrainThenEvalPrintsTheTable) {
  const fs::path model = Dir() / "m.acm";
  const auto train = RunViaface("acoustics train " + Quote(Corpus()) + " -o " + Quote(model) +
                                " --components 8 --holdout 0.2 --seed 4");
  ASSERT_EQ(train.exit_code, 0) << train.output;
  EXPECT_NE(train.output.find("held-out evaluation"), std::string::npos) << train.output;
  EXPECT_NE(train.output.find("log_rms"), std::string::npos) << train.output;
  ASSERT_TRUE(fs::exists(model));
  const fs::path csv = Dir() / "eval.csv";
  const auto eval = RunViaface("acoustics eval " + Quote(model) + " " + Quote(Corpus()) + " --csv " + Quote(csv));
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  EXPECT_NE(eval.output.find("held-out utterances"), std::string::npos) << eval.output;
  for (const char* row : {"lsp1", "lsp12", "log_rms", "overall"}) EXPECT_NE(eval.output.find(row), std::string::npos) << row;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "parameter,percent_variance_explained,correlation");
  const auto all = RunViaface("acoustics eval " + Quote(model) + " " + Quote(Corpus()) + " --all");
  ASSERT_EQ(all.exit_code, 0) << all.output;
  EXPECT_NE(all.output.find("on 5 utterances (all)"), std::string::npos) << all.output;

  // The analysis floor is an option and is recorded with the model (as the synthesis reads it).
  const fs::path floored = Dir() / "floored.acm";
  const auto floor = RunViaface("acoustics train " + Quote(Corpus()) + " -o " + Quote(floored) +
                                " --components 8 --holdout 0.2 --seed 4 --log-rms-floor -8");
  ASSERT_EQ(floor.exit_code, 0) << floor.output;
  const auto meta = nlohmann::json::parse(viaface::acoustics::FaceAcousticModel::Load(floored).metadata_json);
  EXPECT_DOUBLE_EQ(meta["analysis"]["log_rms_floor"].get<double>(), -8.0);
  EXPECT_EQ(RunViaface("acoustics train " + Quote(Corpus()) + " -o " + Quote(Dir() / "z.acm") + " --log-rms-floor 3")
                .exit_code,
            2);

  // Speech from the markers of one utterance alone, and with its labels.
  const auto corpus = viaface::corpus::LoadCorpus(Corpus());
  const fs::path wav = Dir() / "face.wav";
  const auto speak = RunViaface("acoustics speak " + Quote(*corpus.MarkersPath(0)) + " --model " + Quote(model) +
                                " --labels " + Quote(*corpus.LabelsPath(0)) + " -o " + Quote(wav));
  ASSERT_EQ(speak.exit_code, 0) << speak.output;
  const auto audio = viaface::corpus::ReadAudio(wav);
  EXPECT_EQ(audio.rate_hz, 16000);
  EXPECT_GT(audio.duration_s(), 1.0);
  const auto bare = RunViaface("acoustics speak " + Quote(*corpus.MarkersPath(0)) + " --model " + Quote(model) + " -o " +
                               Quote(Dir() / "bare.wav"));
  EXPECT_EQ(bare.exit_code, 0) << bare.output;
  EXPECT_NE(bare.output.find("predicted log RMS"), std::string::npos) << bare.output;
}

TEST_F(AcousticsCliTest, ResynthKeepsTheDuration) {
  const auto corpus = viaface::corpus::LoadCorpus(Corpus());
  const fs::path out = Dir() / "resynth.wav";
  const auto run = RunViaface("acoustics resynth " + Quote(*corpus.AudioPath(1)) + " -o " + Quote(out));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto in = viaface::corpus::ReadAudio(*corpus.AudioPath(1));
  const auto audio = viaface::corpus::ReadAudio(out);
  EXPECT_EQ(audio.rate_hz, in.rate_hz);
  EXPECT_NEAR(audio.duration_s(), in.duration_s(), 1.0 / 60 + 1e-9);
}

TEST_F(AcousticsCliTest, BadInputExitsOneWithOneLine) {
  auto one_line = [](const std::string& out) { return std::count(out.begin(), out.end(), '\n') == 1; };
  const auto missing = RunViaface("acoustics train " + Quote(Dir() / "nope") + " -o " + Quote(Dir() / "x.acm"));
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_TRUE(one_line(missing.output)) << missing.output;
  EXPECT_FALSE(fs::exists(Dir() / "x.acm"));
  std::ofstream(Dir() / "bad.acm") << "not a model";
  const auto bad = RunViaface("acoustics eval " + Quote(Dir() / "bad.acm") + " " + Quote(Corpus()));
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_TRUE(one_line(bad.output)) << bad.output;
  EXPECT_NE(bad.output.find("bad.acm"), std::string::npos) << bad.output;
  const auto unknown = RunViaface("acoustics train " + Quote(Corpus()) + " -o " + Quote(Dir() / "y.acm") +
                                  " --markers LIP_UPPER,NO_SUCH_MARKER");
  EXPECT_EQ(unknown.exit_code, 1) << unknown.output;
  EXPECT_NE(unknown.output.find("NO_SUCH_MARKER"), std::string::npos) << unknown.output;
}

TEST_F(AcousticsCliTest, EverySubcommandHasHelpWithAnExample) {
  for (const char* sub : {"train", "eval", "resynth", "speak", "bench", "intelligibility"}) {
    const auto run = RunViaface(std::string("acoustics ") + sub + " --help");
    EXPECT_EQ(run.exit_code, 0) << sub;
    EXPECT_NE(run.output.find("Example"), std::string::npos) << sub;
  }
}

}  // namespace
