// The corpus pipeline on the one real recording we have: the MOCHA-TIMIT utterance
// (EMA + speech + phone labels) imported, checked and counted.
#include <gtest/gtest.h>

#include <fstream>

#include "test_assets.h"
#include "viaface/corpus/corpus_check.h"
#include "viaface/corpus/corpus_import.h"
#include "viaface/corpus/corpus_stats.h"

namespace viaface::corpus {
namespace {

using viaface::testing::ScratchDir;

TEST(CorpusDataTest, MochaUtteranceImportsChecksAndCounts) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const auto dir = ScratchDir("mocha-import");
  const auto source = dir / "source";
  std::filesystem::create_directories(source);
  // Links, not copies: the third-party files stay where they are.
  for (const char* ext : {".ema", ".wav", ".lab"}) {
    std::filesystem::create_symlink(assets / "mocha-timit-sample" / (std::string("fsew0_001") + ext),
                                    source / (std::string("fsew0_001") + ext));
  }
  std::ofstream(source / "fsew0_001.txt") << "This was easy for us.\n";
  CorpusImportOptions options;
  options.source_dir = source;
  options.out_dir = dir / "corpus";
  options.speaker = "fsew0";
  const CorpusImportSummary summary = ImportCorpus(options);
  EXPECT_EQ(summary.utterances, 1);
  EXPECT_EQ(summary.with_labels, 1);

  const Corpus corpus = LoadCorpus(options.out_dir);
  EXPECT_EQ(corpus.manifest().marker_rate_hz, 500);
  EXPECT_EQ(corpus.manifest().audio_rate_hz, 16000);
  EXPECT_EQ(corpus.manifest().markers.size(), 10u);
  EXPECT_EQ(corpus.entry(0).text, "This was easy for us.");

  // MOCHA phones: sil breath sil dh i s w @ z ii z iy f @ r uh s sil — breath and sil are pauses.
  const CorpusStats stats = ComputeCorpusStats(corpus);
  EXPECT_EQ(stats.phone_tokens, 14);
  EXPECT_EQ(stats.silence_tokens, 4);
  EXPECT_EQ(stats.distinct_phones(), 11);
  EXPECT_EQ(stats.distinct_diphones(), 13);
  EXPECT_EQ(stats.distinct_triphones(), 12);
  EXPECT_EQ(stats.phone_counts.at("s"), 2);
  EXPECT_EQ(stats.phone_counts.at("z"), 2);
  EXPECT_NEAR(stats.total_duration_s, 2.2, 0.1);

  // Labels end at 2.2 s, inside the audio; the rates agree with the manifest; the three
  // near-static coils (UI, REF, BN) make a valid, non-collinear head set: nothing to report.
  const std::vector<CorpusProblem> problems = CheckCorpus(options.out_dir);
  std::string report;
  for (const CorpusProblem& problem : problems) report += ToString(problem) + "\n";
  EXPECT_TRUE(problems.empty()) << report;
}

}  // namespace
}  // namespace viaface::corpus
