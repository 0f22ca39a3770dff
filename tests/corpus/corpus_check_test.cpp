#include "viaface/corpus/corpus_check.h"

#include <gtest/gtest.h>

#include <fstream>
#include <limits>

#include "corpus_test_fixture.h"
#include "test_assets.h"

namespace viaface::corpus {
namespace {

using viaface::testing::DefaultUtterance;
using viaface::testing::FixtureManifest;
using viaface::testing::FixtureUtterance;
using viaface::testing::PhoneLabels;
using viaface::testing::ScratchDir;
using viaface::testing::WriteFixtureCorpus;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Report(const std::vector<CorpusProblem>& problems) {
  std::string text;
  for (const CorpusProblem& problem : problems) text += ToString(problem) + "\n";
  return text;
}

// The one problem whose message contains `needle` (fails the test if there is not exactly one).
CorpusProblem Only(const std::vector<CorpusProblem>& problems, const std::string& needle) {
  std::vector<CorpusProblem> found;
  for (const CorpusProblem& problem : problems) {
    if (problem.message.find(needle) != std::string::npos) found.push_back(problem);
  }
  EXPECT_EQ(found.size(), 1u) << "looking for '" << needle << "' in:\n" << Report(problems);
  return found.empty() ? CorpusProblem{} : found.front();
}

std::vector<CorpusProblem> CheckOne(const std::string& name, const FixtureUtterance& u,
                                    const CorpusManifest& manifest = FixtureManifest(), const CorpusCheckOptions& options = {}) {
  const auto dir = ScratchDir("check-" + name);
  WriteFixtureCorpus(dir, {u}, manifest);
  return CheckCorpus(dir, options);
}

TEST(CorpusCheck, ValidCorpusHasNoProblems) {
  const auto problems = CheckOne("valid", DefaultUtterance());
  EXPECT_TRUE(problems.empty()) << Report(problems);
  EXPECT_EQ(CheckExitCode(problems), 0);
}

TEST(CorpusCheck, MissingManifestIsFatal) {
  const auto dir = ScratchDir("check-no-manifest");
  const auto problems = CheckCorpus(dir);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].severity, Severity::kFatal);
  EXPECT_NE(problems[0].message.find("manifest is missing"), std::string::npos);
  EXPECT_EQ(CheckExitCode(problems), 1);
}

TEST(CorpusCheck, MissingFilesAreEachReportedWithTheirName) {
  const auto dir = ScratchDir("check-missing");
  WriteFixtureCorpus(dir, {DefaultUtterance("u01"), DefaultUtterance("u02")});
  std::filesystem::remove(dir / "markers" / "u01.csv");
  std::filesystem::remove(dir / "audio" / "u02.wav");
  std::filesystem::remove(dir / "labels" / "u02.lab");
  const auto problems = CheckCorpus(dir);
  const CorpusProblem markers = Only(problems, "marker file is missing");
  EXPECT_EQ(markers.file, "markers/u01.csv");
  EXPECT_EQ(markers.place, "utterance 'u01'");
  EXPECT_EQ(markers.severity, Severity::kFatal);
  EXPECT_EQ(Only(problems, "audio file is missing").file, "audio/u02.wav");
  EXPECT_EQ(Only(problems, "labels file is missing").file, "labels/u02.lab");
  EXPECT_EQ(problems.size(), 3u) << Report(problems);
  EXPECT_EQ(ToString(markers), "fatal: markers/u01.csv: utterance 'u01': marker file is missing");
}

TEST(CorpusCheck, UnreadableMarkerFileIsReportedWithItsLine) {
  const auto dir = ScratchDir("check-corrupt");
  WriteFixtureCorpus(dir, {DefaultUtterance()});
  std::ofstream(dir / "markers" / "u01.csv", std::ios::app) << "1.0,not-a-number\n";
  const auto problems = CheckCorpus(dir);
  ASSERT_EQ(problems.size(), 1u) << Report(problems);
  EXPECT_EQ(problems[0].file, "markers/u01.csv");
  EXPECT_NE(problems[0].place.find("line"), std::string::npos) << Report(problems);
}

TEST(CorpusCheck, MarkerRateMismatchIsFatal) {
  auto u = DefaultUtterance();
  u.track = viaface::testing::FixtureTrack(50, 50.0);
  const auto problems = CheckOne("marker-rate", u);
  const CorpusProblem p = Only(problems, "marker rate 50 Hz does not match the manifest's 60 Hz");
  EXPECT_EQ(p.file, "markers/u01.csv");
  EXPECT_EQ(p.severity, Severity::kFatal);
}

TEST(CorpusCheck, AudioRateMismatchIsFatal) {
  auto u = DefaultUtterance();
  u.audio.rate_hz = 22050;
  u.audio.samples.resize(22050);
  const CorpusProblem p = Only(CheckOne("audio-rate", u), "audio rate 22050 Hz does not match the manifest's 16000 Hz");
  EXPECT_EQ(p.file, "audio/u01.wav");
  EXPECT_EQ(p.severity, Severity::kFatal);
}

TEST(CorpusCheck, LabelsPastTheEndOfTheAudioAreFatalWithTheirTime) {
  auto u = DefaultUtterance();
  u.labels = PhoneLabels({{"sil", 0.2}, {"dh", 0.3}, {"ih", 0.4}, {"s", 0.6}, {"sil", 1.25}});
  const CorpusProblem p = Only(CheckOne("past-end", u), "label ends after the end of the audio (1.000 s)");
  EXPECT_EQ(p.file, "labels/u01.lab");
  EXPECT_EQ(p.place, "tier 'phones', label 5 'sil' at t = 1.250 s");
}

TEST(CorpusCheck, UnsortedLabelsAreFatal) {
  auto u = DefaultUtterance();
  u.labels = PhoneLabels({{"sil", 0.2}, {"dh", 0.3}, {"ih", 0.4}, {"s", 0.6}, {"sil", 1.0}});
  std::swap(u.labels.tiers[0].labels[1], u.labels.tiers[0].labels[2]);
  const CorpusProblem p = Only(CheckOne("unsorted", u), "labels are not sorted");
  EXPECT_EQ(p.place, "tier 'phones', label 3 'dh' at t = 0.200 s");
}

TEST(CorpusCheck, OverlappingLabelsAreFatal) {
  auto u = DefaultUtterance();
  u.labels.tiers[0].labels[2].start_s = 0.25;  // 'ih' starts inside 'dh' (0.2–0.3)
  const CorpusProblem p = Only(CheckOne("overlap", u), "overlaps the previous label 'dh' which ends at t = 0.300 s");
  EXPECT_EQ(p.place, "tier 'phones', label 3 'ih' at t = 0.250 s");
  EXPECT_EQ(p.severity, Severity::kFatal);
}

TEST(CorpusCheck, MarkerWithoutAnySampleIsFatal) {
  auto u = DefaultUtterance();
  for (int f = 0; f < u.track.frame_count(); ++f) u.track.SetPosition(f, 2, Eigen::Vector3d::Constant(kNaN));
  const CorpusProblem p = Only(CheckOne("no-sample", u), "marker is missing in every frame");
  EXPECT_EQ(p.place, "marker 'MOUTH_L'");
  EXPECT_EQ(p.severity, Severity::kFatal);
}

TEST(CorpusCheck, ManifestMarkerAbsentFromTheFileIsFatal) {
  CorpusManifest manifest = FixtureManifest();
  manifest.markers.push_back({"CHIN", MarkerRole::kFace});
  const CorpusProblem p = Only(CheckOne("absent-marker", DefaultUtterance(), manifest), "not in the file");
  EXPECT_EQ(p.place, "marker 'CHIN'");
}

TEST(CorpusCheck, StretchWithEveryFaceMarkerMissingIsAWarningWithItsFrames) {
  auto u = DefaultUtterance();
  for (int f = 30; f < 36; ++f) {
    for (int m = 0; m < 4; ++m) u.track.SetPosition(f, m, Eigen::Vector3d::Constant(kNaN));
  }
  const auto problems = CheckOne("all-missing", u);
  const CorpusProblem p = Only(problems, "every face marker is missing (6 frames");
  EXPECT_EQ(p.severity, Severity::kWarning);
  EXPECT_EQ(p.place, "frames 30-35 (t = 0.500-0.583 s)");
  EXPECT_EQ(CheckExitCode(problems), 0);
}

TEST(CorpusCheck, FewerThanThreeHeadMarkersIsFatal) {
  CorpusManifest manifest = FixtureManifest();
  manifest.markers[6].role = MarkerRole::kFace;  // HEAD_F no longer on the head appliance
  const CorpusProblem p = Only(CheckOne("two-head", DefaultUtterance(), manifest), "only 2 head marker(s) (HEAD_L HEAD_R)");
  EXPECT_EQ(p.place, "head markers");
  EXPECT_EQ(p.severity, Severity::kFatal);
}

TEST(CorpusCheck, CollinearHeadMarkersAreFatal) {
  auto u = DefaultUtterance();
  for (int f = 0; f < u.track.frame_count(); ++f) u.track.SetPosition(f, 6, Eigen::Vector3d(10, 40, 0));  // on L–R
  const CorpusProblem p = Only(CheckOne("collinear", u), "are collinear");
  EXPECT_EQ(p.place, "frame 0 (t = 0.000 s)");
  EXPECT_EQ(p.severity, Severity::kFatal);
}

TEST(CorpusCheck, TextThatDisagreesWithThePhoneLabelsIsFatal) {
  CorpusCheckOptions options;
  options.transcriber = [](const std::string& text) -> std::optional<std::vector<std::string>> {
    if (text == "this") return std::vector<std::string>{"pau", "DH", "IH1", "S", "pau"};
    if (text == "that") return std::vector<std::string>{"dh", "ae", "t"};
    if (text == "bazooka") return std::vector<std::string>{"b", "ax", "z", "uw", "k", "ax"};
    return std::nullopt;
  };
  auto u = DefaultUtterance();
  EXPECT_TRUE(CheckOne("text-agrees", u, FixtureManifest(), options).empty());
  u.text = "that";  // 2 edits of 3 phones: tolerated up to 40 % only
  const CorpusProblem p = Only(CheckOne("text-close", u, FixtureManifest(), options), "text and phone labels disagree");
  EXPECT_EQ(p.severity, Severity::kFatal);
  u.text = "bazooka";
  const CorpusProblem q = Only(CheckOne("text-far", u, FixtureManifest(), options), "text and phone labels disagree");
  EXPECT_NE(q.message.find("text gives \"b ax z uw k ax\", labels have \"dh ih s\""), std::string::npos) << q.message;
  EXPECT_EQ(q.place, "tier 'phones'");
  u.text = "untranscribable";
  const CorpusProblem w = Only(CheckOne("text-none", u, FixtureManifest(), options), "could not be transcribed");
  EXPECT_EQ(w.severity, Severity::kWarning);
}

TEST(CorpusCheck, PhoneComparisonToleratesASmallDifference) {
  CorpusCheckOptions options;
  options.transcriber = [](const std::string&) -> std::optional<std::vector<std::string>> {
    return std::vector<std::string>{"dh", "ih", "s", "ih", "z", "ih", "t"};  // 7 phones
  };
  auto u = DefaultUtterance();
  u.labels = PhoneLabels({{"sil", 0.1}, {"dh", 0.2}, {"ih", 0.3}, {"s", 0.4}, {"ih", 0.5}, {"s", 0.6}, {"ih", 0.7}, {"t", 0.8}, {"sil", 1.0}});
  EXPECT_TRUE(CheckOne("text-tolerant", u, FixtureManifest(), options).empty());  // one substitution z → s
}

TEST(CorpusCheck, WordTierThatDisagreesWithTheTextIsFatal) {
  auto u = DefaultUtterance();
  u.text = "This was easy for us.";
  u.labels_name = "u01.TextGrid";
  LabelTier words{"words", {{0.0, 0.2, ""}, {0.2, 0.4, "This"}, {0.4, 0.6, "was"}, {0.6, 0.8, "easy"}, {0.8, 0.9, "for"}, {0.9, 1.0, "us"}}};
  u.labels.tiers.push_back(words);
  EXPECT_TRUE(CheckOne("words-agree", u).empty());
  u.labels.tiers[1].labels[3].text = "hard";
  u.labels.tiers[1].labels[5].text = "them";
  // "thiswaseasyforus" against "thiswashardforthem": 7 letter edits of 18.
  const CorpusProblem p = Only(CheckOne("words-disagree", u), "text and word labels disagree (7 letter edits of 18)");
  EXPECT_EQ(p.file, "labels/u01.TextGrid");
  EXPECT_EQ(p.place, "tier 'words'");
}

TEST(CorpusCheck, ContractionsSplitOrJoinedDifferentlyStillAgree) {
  auto u = DefaultUtterance();
  u.text = "Don't feed Zoe's zebra.";
  u.labels_name = "u01.TextGrid";
  LabelTier words{"words", {{0.0, 0.2, "dont"}, {0.2, 0.4, "feed"}, {0.4, 0.6, "zoe"}, {0.6, 0.8, "s"}, {0.8, 1.0, "zebra"}}};
  u.labels.tiers.push_back(words);
  EXPECT_TRUE(CheckOne("contractions", u).empty());
}

TEST(CorpusCheck, EveryProblemIsReportedNotOnlyTheFirst) {
  const auto dir = ScratchDir("check-many");
  auto bad_rate = DefaultUtterance("u01");
  bad_rate.audio.rate_hz = 8000;
  bad_rate.audio.samples.resize(8000);
  auto bad_labels = DefaultUtterance("u02");
  bad_labels.labels.tiers[0].labels[2].start_s = 0.25;
  bad_labels.labels.tiers[0].labels[4].end_s = 2.0;
  auto fine = DefaultUtterance("u03");
  WriteFixtureCorpus(dir, {bad_rate, bad_labels, fine});
  std::filesystem::remove(dir / "audio" / "u03.wav");
  const auto problems = CheckCorpus(dir);
  EXPECT_EQ(problems.size(), 4u) << Report(problems);
  Only(problems, "audio rate 8000 Hz");
  Only(problems, "overlaps");
  Only(problems, "label ends after the end of the audio");
  Only(problems, "audio file is missing");
  EXPECT_EQ(CheckExitCode(problems), 1);
}

TEST(CorpusCheck, EditDistanceCountsInsertionsDeletionsAndSubstitutions) {
  EXPECT_EQ(EditDistance({}, {}), 0);
  EXPECT_EQ(EditDistance({"a", "b", "c"}, {}), 3);
  EXPECT_EQ(EditDistance({"k", "i", "t", "t", "e", "n"}, {"s", "i", "t", "t", "i", "n", "g"}), 3);
  EXPECT_EQ(EditDistance({"a", "b"}, {"a", "b"}), 0);
}

}  // namespace
}  // namespace viaface::corpus
