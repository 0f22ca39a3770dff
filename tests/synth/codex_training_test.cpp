#include "viaface/synth/codex_training.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>

#include "small_corpus.h"
#include "viaface/base/error.h"
#include "viaface/codex/codex_file.h"
#include "viaface/corpus/corpus_manifest.h"
#include "viaface/corpus/labels.h"
#include "viaface/synth/corpus_simulation.h"
#include "viaface/synth/viapoint_coding.h"

namespace viaface::synth {
namespace {

namespace fs = std::filesystem;

const face::FaceModel& Model() { return testing::BuiltinFace(); }

SimulationScript Script() {
  return {{{"en_a", "en", "Bob bought a big bag of bagels."},
           {"en_b", "en", "The sea breeze feels cool."},
           {"en_c", "en", "Please bring me my blue umbrella."},
           {"en_d", "en", "A big map of the world hung by the window."}}};
}

constexpr unsigned long long kSeed = 11;

// One small simulated corpus for the whole suite (four sentences, about 10 s), a fixture.
std::unique_ptr<testing::SmallCorpus> NewCorpus() {
  return std::make_unique<testing::SmallCorpus>("codex-training", Script(), testing::SmallCorpusOptions(kSeed));
}

TEST(MakeFixtures, CodexTrainingCorpus) {
  const auto made = NewCorpus();
  EXPECT_EQ(made->Load().utterance_count(), 4);
}

class CodexTrainingTest : public testing::SmallCorpusSuite<NewCorpus> {
 protected:
  static corpus::Corpus Corpus() { return Fixture().Load(); }
  static CodexTrainingOptions Options() {
    CodexTrainingOptions options = DefaultCodexTrainingOptions(Model());
    options.build.threads = 2;
    return options;
  }
  // The labelled phones of every utterance of a corpus, in order.
  static std::vector<std::vector<corpus::Label>> LabelledPhones(const corpus::Corpus& corpus) {
    std::vector<std::vector<corpus::Label>> out;
    for (int i = 0; i < corpus.utterance_count(); ++i)
      out.push_back(corpus::ReadLabels(*corpus.LabelsPath(i)).Find(corpus::kPhoneTierName)->labels);
    return out;
  }
};

TEST_F(CodexTrainingTest, TrainingUtteranceHoldsTheModelsCoefficientsAndThePhoneTier) {
  const auto corpus = Corpus();
  const auto utterance = LoadTrainingUtterance(corpus, 1, Options());
  EXPECT_EQ(utterance.id, "en_b");
  EXPECT_EQ(utterance.text, "The sea breeze feels cool.");
  EXPECT_EQ(utterance.channels.cols(), Model().component_count());
  EXPECT_DOUBLE_EQ(utterance.rate_hz, 60.0);
  const auto labels = LabelledPhones(corpus)[1];
  ASSERT_EQ(utterance.phones.size(), labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    EXPECT_EQ(utterance.phones[i].phone, labels[i].text);
    EXPECT_DOUBLE_EQ(utterance.phones[i].start_s, labels[i].start_s);
    EXPECT_DOUBLE_EQ(utterance.phones[i].end_s, labels[i].end_s);
  }
  // The recording spans the phones (to within a frame).
  EXPECT_NEAR(utterance.start_time_s + utterance.channels.rows() / utterance.rate_hz, labels.back().end_s, 1.0 / 60);

  CodexTrainingOptions markers = Options();
  markers.basis = codex::ChannelBasis::kMarkers;
  const auto as_markers = LoadTrainingUtterance(corpus, 1, markers);
  EXPECT_EQ(as_markers.channels.cols(), 3 * static_cast<Eigen::Index>(Model().FaceMarkerIndices().size()));
  EXPECT_EQ(as_markers.channels.rows(), utterance.channels.rows());
}

TEST_F(CodexTrainingTest, CodexHasTheCorpusPhonesAndOneTokenPerLabelledPhone) {
  const auto corpus = Corpus();
  codex::CodexBuildSummary summary;
  const codex::Codex codex = BuildCodexFromCorpus(corpus, Options(), &summary);
  std::set<std::string> labelled;
  std::size_t phone_count = 0;
  for (const auto& phones : LabelledPhones(corpus)) {
    phone_count += phones.size();
    for (const auto& p : phones) labelled.insert(codex::NormalisePhoneName(p.text));
  }
  EXPECT_EQ(std::set<std::string>(codex.phones().begin(), codex.phones().end()), labelled);
  EXPECT_EQ(codex.tokens().size(), phone_count);
  EXPECT_EQ(summary.utterances, 4);
  EXPECT_EQ(summary.skipped, 0);
  EXPECT_GT(summary.via_points, 4 * 2);
  EXPECT_LE(summary.worst_error_mm, kDefaultCodexErrorBoundMm + 1e-9);
  ASSERT_EQ(codex.utterances().size(), 4u);
  EXPECT_EQ(codex.utterances()[3].id, "en_d");

  const auto& channels = codex.channels();
  EXPECT_EQ(channels.basis, codex::ChannelBasis::kFaceCoefficients);
  EXPECT_EQ(channels.model_fingerprint, FaceModelFingerprint(Model()));
  EXPECT_EQ(channels.marker_names, FaceMarkerNames(Model()));
  EXPECT_EQ(channels.output_map.rows(), 3 * static_cast<Eigen::Index>(channels.marker_names.size()));
  EXPECT_EQ(channels.output_map.cols(), Model().component_count());
  EXPECT_DOUBLE_EQ(channels.error_bound_mm, kDefaultCodexErrorBoundMm);
}

TEST_F(CodexTrainingTest, ProvenanceSaysSimulatedWithTheSeed) {
  const codex::Codex codex = BuildCodexFromCorpus(Corpus(), Options());
  const auto& p = codex.contents().provenance;
  EXPECT_EQ(p.corpus_kind, "simulated");
  EXPECT_EQ(p.corpus_generator, "viaface corpus simulate");
  ASSERT_TRUE(p.corpus_seed.has_value());
  EXPECT_EQ(*p.corpus_seed, kSeed);
  EXPECT_EQ(p.language, "en");
  EXPECT_EQ(p.corpus_source.rfind("corpus", 0), 0u) << p.corpus_source;
  EXPECT_EQ(p.builder, std::string("viaface codex build ") + kCodexBuilderVersion);
  EXPECT_NE(p.build_options.find("basis coefficients"), std::string::npos) << p.build_options;
  EXPECT_NE(p.build_options.find("0.5 mm"), std::string::npos) << p.build_options;
}

TEST_F(CodexTrainingTest, ExcludedUtterancesAreLeftOutAndAnUnknownIdIsRefused) {
  CodexTrainingOptions options = Options();
  options.exclude = {"en_b", "en_d"};
  codex::CodexBuildSummary summary;
  const codex::Codex codex = BuildCodexFromCorpus(Corpus(), options, &summary);
  ASSERT_EQ(codex.utterances().size(), 2u);
  EXPECT_EQ(codex.utterances()[0].id, "en_a");
  EXPECT_EQ(codex.utterances()[1].id, "en_c");
  EXPECT_EQ(summary.skipped, 0);  // excluded is not skipped
  EXPECT_NE(codex.contents().provenance.build_options.find("excluded 2: en_b en_d"), std::string::npos);

  options.exclude = {"en_a", "en_zz"};
  try {
    BuildCodexFromCorpus(Corpus(), options);
    FAIL() << "an unknown excluded id was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("en_zz"), std::string::npos) << e.what();
  }
}

TEST_F(CodexTrainingTest, HeadMotionIsNaturalAndCentredOnItsMeanPose) {
  CodexTrainingOptions options = Options();
  options.head_motion_s = 5.0;
  const auto head = BuildCodexFromCorpus(Corpus(), options).contents().head_motion;
  ASSERT_EQ(head.pose.cols(), 6);
  EXPECT_EQ(head.pose.rows(), 300);  // 5 s at 60 Hz: longer than any one utterance, so stretches were joined
  EXPECT_DOUBLE_EQ(head.rate_hz, 60.0);
  const Eigen::VectorXd mean = head.pose.colwise().mean();
  for (int a = 0; a < 3; ++a) {
    EXPECT_LT(std::abs(mean[a]), 1e-4) << "rotation " << a;         // rad: the mean rotation is the identity
    EXPECT_LT(std::abs(mean[3 + a]), 1e-9) << "translation " << a;  // mm: exactly zero by construction
  }
  // The simulated head sways by about 1.5 degrees and 2 mm per axis: the motion is there and of that size.
  const Eigen::ArrayXd sd = ((head.pose.rowwise() - mean.transpose()).array().square().colwise().mean()).sqrt();
  for (int a = 0; a < 3; ++a) {
    EXPECT_GT(sd[a], 0.05 * M_PI / 180) << "rotation " << a;
    EXPECT_LT(head.pose.col(a).cwiseAbs().maxCoeff(), 6 * M_PI / 180) << "rotation " << a;
    EXPECT_GT(sd[3 + a], 0.05) << "translation " << a;
    EXPECT_LT(head.pose.col(3 + a).cwiseAbs().maxCoeff(), 8.0) << "translation " << a;
  }
  // The stretch is smooth (marker noise filtered, joins cross-faded): no frame-to-frame change above
  // 0.15 degrees (unfiltered, the noise alone gives 0.6).
  const double jump = (head.pose.topRows(head.pose.rows() - 1) - head.pose.bottomRows(head.pose.rows() - 1))
                          .leftCols(3)
                          .cwiseAbs()
                          .maxCoeff();
  EXPECT_LT(jump, 0.15 * M_PI / 180);

  options.head_motion_s = 0;
  EXPECT_EQ(BuildCodexFromCorpus(Corpus(), options).contents().head_motion.pose.rows(), 0);
}

TEST_F(CodexTrainingTest, AStillHeadGivesNoHeadMotion) {
  SimulationOptions still;
  still.seed = 3;
  still.head_rotation_deg = 0;
  still.head_translation_mm = 0;
  still.noise_mm = 0;
  still.dropouts_per_minute = 0;
  still.write_csv = false;
  SimulateCorpus(Model(), {{Script().sentences[0]}}, Dir() / "still", still);
  const auto head = BuildCodexFromCorpus(corpus::LoadCorpus(Dir() / "still"), Options()).contents().head_motion;
  ASSERT_GT(head.pose.rows(), 60);
  EXPECT_LT(head.pose.leftCols(3).cwiseAbs().maxCoeff(), 1e-6);   // rad
  EXPECT_LT(head.pose.rightCols(3).cwiseAbs().maxCoeff(), 1e-4);  // mm
}

TEST_F(CodexTrainingTest, UtterancesWithoutPhoneLabelsAreSkippedWithANote) {
  const fs::path copy = Dir() / "no-labels";
  fs::remove_all(copy);
  fs::copy(Fixture().CorpusDir(), copy, fs::copy_options::recursive);
  auto manifest = corpus::ReadCorpusManifest(copy / corpus::kCorpusManifestName);
  manifest.utterances[2].files.labels.clear();
  corpus::WriteCorpusManifest(copy, manifest);
  const auto corpus = corpus::LoadCorpus(copy);

  try {
    LoadTrainingUtterance(corpus, 2, Options());
    FAIL() << "an utterance without labels was loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("en_c"), std::string::npos) << e.what();
  }
  codex::CodexBuildSummary summary;
  const codex::Codex codex = BuildCodexFromCorpus(corpus, Options(), &summary);
  EXPECT_EQ(codex.utterances().size(), 3u);
  EXPECT_EQ(summary.skipped, 1);
  ASSERT_FALSE(summary.notes.empty());
  EXPECT_NE(summary.notes.front().find("en_c"), std::string::npos) << summary.notes.front();
}

TEST_F(CodexTrainingTest, TheCodexIsTheSameForAnyThreadCount) {
  CodexTrainingOptions one = Options(), two = Options();
  one.build.threads = 1;
  two.build.threads = 2;
  const auto a = codex::EncodeCodex(BuildCodexFromCorpus(Corpus(), one));
  const auto b = codex::EncodeCodex(BuildCodexFromCorpus(Corpus(), two));
  EXPECT_EQ(a, b);
}

TEST_F(CodexTrainingTest, NeutralMarkersAreTheFaceAtRest) {
  const codex::Codex codex = BuildCodexFromCorpus(Corpus(), Options());
  const Eigen::VectorXd& neutral = codex.channels().neutral_markers;
  ASSERT_EQ(neutral.size(), 3 * static_cast<Eigen::Index>(Model().FaceMarkerIndices().size()));
  ASSERT_TRUE(neutral.allFinite());
  // At pauses the simulated speaker holds the relaxed posture, so the neutral markers are near it
  // and nearer to it than to the open posture.
  const auto& names = Model().posture_names();
  const auto posture = [&](const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    EXPECT_NE(it, names.end()) << name;
    const Eigen::VectorXd coeffs = Model().posture_coefficients().col(it - names.begin());
    return Eigen::VectorXd(Model().FaceMarkersOfShape(Model().ShapeFromCoefficients(coeffs)));
  };
  const double to_relaxed = (neutral - posture("relaxed")).norm(), to_open = (neutral - posture("open")).norm();
  EXPECT_LT(to_relaxed, 0.5 * to_open) << "relaxed " << to_relaxed << " mm, open " << to_open << " mm";
}

}  // namespace
}  // namespace viaface::synth
