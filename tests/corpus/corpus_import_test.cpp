#include "viaface/corpus/corpus_import.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <limits>

#include "corpus_test_fixture.h"
#include "test_assets.h"
#include "viaface/base/error.h"
#include "viaface/corpus/corpus_check.h"

namespace viaface::corpus {
namespace {

using viaface::testing::DefaultUtterance;
using viaface::testing::FixtureTrack;
using viaface::testing::ScratchDir;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A recording as a lab exports it: its own marker labels (and an extra one to drop).
MarkerTrack LabTrack(int frames, double rate_hz) {
  MarkerTrack track = FixtureTrack(frames, rate_hz);
  const char* labels[] = {"ULIP", "LLIP", "MCL", "MCR", "HD1", "HD2", "HD3"};
  for (int m = 0; m < 7; ++m) track.markers[m] = {labels[m], MarkerRole::kFace};
  track.markers.push_back({"REF", MarkerRole::kFace});
  track.positions.conservativeResize(Eigen::NoChange, 24);
  for (int f = 0; f < frames; ++f) track.SetPosition(f, 7, Eigen::Vector3d(1, 2, 3));
  return track;
}

// Moves the whole track rigidly by a rotation about z growing with time.
void MoveHead(MarkerTrack& track) {
  for (int f = 0; f < track.frame_count(); ++f) {
    const Eigen::Matrix3d r = Eigen::AngleAxisd(0.2 * f / track.frame_count(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d t(0.1 * f, -0.05 * f, 2.0);
    for (int m = 0; m < track.marker_count(); ++m) {
      if (track.IsPresent(f, m)) track.SetPosition(f, m, r * track.Position(f, m) + t);
    }
  }
}

void WriteMapping(const std::filesystem::path& path) {
  std::ofstream(path) << R"({"markers": {"ULIP": "LIP_UPPER", "LLIP": "LIP_LOWER", "MCL": "MOUTH_L", "MCR": "MOUTH_R",
    "HD1": "HEAD_L", "HD2": "HEAD_R", "HD3": "HEAD_F"}, "head": ["HD1", "HD2", "HD3"]})";
}

struct Source {
  std::filesystem::path dir;
  MarkerTrack take1;  // unmoved truth of take01 (lab names)
};

Source MakeSource(const std::string& name) {
  Source source;
  source.dir = ScratchDir("import-" + name);
  const auto u = DefaultUtterance();
  source.take1 = LabTrack(60, 60.0);
  MarkerTrack moved = source.take1;
  MoveHead(moved);
  moved.SetPosition(20, 0, Eigen::Vector3d::Constant(kNaN));  // a 2-frame gap, filled on import
  moved.SetPosition(21, 0, Eigen::Vector3d::Constant(kNaN));
  std::filesystem::create_directories(source.dir / "session" / "audio");
  WriteMarkerCsv(source.dir / "session" / "take01.csv", moved);
  Audio audio44;
  audio44.rate_hz = 44100;
  audio44.samples.assign(44100, 0.1f);
  WriteWav(source.dir / "session" / "audio" / "take01.wav", audio44);
  WriteLabels(source.dir / "session" / "take01.lab", u.labels);
  std::ofstream(source.dir / "session" / "take01.txt") << "this\n";
  // take02: 120 Hz, no labels, text from the transcript file.
  MarkerTrack take2 = LabTrack(240, 120.0);
  WriteMarkerCsv(source.dir / "take02.csv", take2);
  Audio audio16 = u.audio;
  WriteWav(source.dir / "take02.wav", audio16);
  std::ofstream(source.dir / "transcript.txt") << "take02 The second take.\n";
  WriteMapping(source.dir / "mapping.json");
  std::ofstream(source.dir / "notes.wav.bak") << "not data";
  return source;
}

TEST(CorpusImport, FolderOfRecordingsBecomesACorpusThatPassesTheCheck) {
  const Source source = MakeSource("basic");
  CorpusImportOptions options;
  options.source_dir = source.dir;
  options.out_dir = source.dir.parent_path() / (source.dir.filename().string() + "-out");
  std::filesystem::remove_all(options.out_dir);
  options.mapping_file = source.dir / "mapping.json";
  options.transcript_file = source.dir / "transcript.txt";
  options.speaker = "spk1";
  options.audio_rate_hz = 16000;
  const CorpusImportSummary summary = ImportCorpus(options);
  EXPECT_EQ(summary.utterances, 2);
  EXPECT_EQ(summary.with_audio, 2);
  EXPECT_EQ(summary.with_labels, 1);
  EXPECT_EQ(summary.filled_samples, 2);
  EXPECT_NEAR(summary.marker_duration_s, 3.0, 1e-9);  // 1 s + 2 s

  const Corpus corpus = LoadCorpus(options.out_dir);
  const CorpusManifest& manifest = corpus.manifest();
  EXPECT_EQ(manifest.provenance.kind, ProvenanceKind::kRecorded);
  EXPECT_EQ(manifest.speaker, "spk1");
  EXPECT_EQ(manifest.marker_rate_hz, 60);
  EXPECT_EQ(manifest.audio_rate_hz, 16000);
  ASSERT_EQ(manifest.markers.size(), 7u);  // REF dropped
  EXPECT_EQ(manifest.markers[0].name, "LIP_UPPER");
  EXPECT_EQ(manifest.markers[4].name, "HEAD_L");
  EXPECT_EQ(manifest.markers[4].role, MarkerRole::kHead);
  ASSERT_EQ(corpus.utterance_count(), 2);
  EXPECT_EQ(corpus.entry(0).id, "take01");
  EXPECT_EQ(corpus.entry(0).text, "this");
  EXPECT_EQ(corpus.entry(1).text, "The second take.");
  const Utterance take1 = corpus.LoadUtterance(0);
  EXPECT_EQ(take1.audio->rate_hz, 16000);
  EXPECT_NEAR(take1.audio->duration_s(), 1.0, 1e-3);
  EXPECT_TRUE(take1.markers->IsPresent(20, 0));
  const Utterance take2 = corpus.LoadUtterance(1);
  EXPECT_EQ(take2.markers->frame_count(), 120);  // 120 Hz → 60 Hz
  EXPECT_FALSE(take2.labels);
  const auto problems = CheckCorpus(options.out_dir);
  EXPECT_FALSE(HasFatalProblem(problems));
}

TEST(CorpusImport, HeadMotionRemovalRestoresTheHeadFrame) {
  const Source source = MakeSource("head");
  CorpusImportOptions options;
  options.source_dir = source.dir;
  options.out_dir = source.dir.parent_path() / (source.dir.filename().string() + "-out");
  std::filesystem::remove_all(options.out_dir);
  options.mapping_file = source.dir / "mapping.json";
  options.remove_head_motion = true;
  ImportCorpus(options);
  const Corpus corpus = LoadCorpus(options.out_dir);
  const Utterance take1 = corpus.LoadUtterance(0);
  EXPECT_TRUE(std::filesystem::exists(options.out_dir / "markers" / "take01.head.csv"));
  // The reference frame (0) has the motion's identity pose plus its offset; every later frame
  // must equal frame 0's head-frame geometry: face markers relative to it are the unmoved truth.
  const Eigen::Matrix3d r0 = Eigen::Matrix3d::Identity();
  double max_error_mm = 0;
  for (int f = 0; f < 60; ++f) {
    if (f == 20 || f == 21) continue;  // filled samples
    for (int m = 0; m < 7; ++m) {
      const Eigen::Vector3d truth = r0 * source.take1.Position(f, m) + Eigen::Vector3d(0, 0, 2.0);
      max_error_mm = std::max(max_error_mm, (take1.markers->Position(f, m) - truth).norm());
    }
  }
  EXPECT_LT(max_error_mm, 1e-3);
}

TEST(CorpusImport, FailedImportLeavesNoOutputFolder) {
  const Source source = MakeSource("fail");
  std::ofstream(source.dir / "mapping.json") << R"({"markers": {"ULIP": "LIP_UPPER", "CHIN": "CHIN"}})";
  CorpusImportOptions options;
  options.source_dir = source.dir;
  options.out_dir = source.dir.parent_path() / (source.dir.filename().string() + "-out");
  std::filesystem::remove_all(options.out_dir);
  options.mapping_file = source.dir / "mapping.json";
  try {
    ImportCorpus(options);
    FAIL() << "import of a mapping with an absent marker succeeded";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("marker 'CHIN'"), std::string::npos) << error.what();
  }
  EXPECT_FALSE(std::filesystem::exists(options.out_dir));
  for (const auto& entry : std::filesystem::directory_iterator(source.dir.parent_path())) {
    EXPECT_EQ(entry.path().filename().string().find("." + options.out_dir.filename().string() + ".tmp"), std::string::npos);
  }
  // An existing output folder is never overwritten.
  std::filesystem::create_directories(options.out_dir);
  options.mapping_file.reset();
  EXPECT_THROW(ImportCorpus(options), InputError);
}

TEST(CorpusImport, HeadMotionRemovalWithoutHeadMarkersNamesTheFile) {
  const Source source = MakeSource("no-head");
  std::filesystem::remove(source.dir / "mapping.json");  // lab names kept, no head roles
  CorpusImportOptions options;
  options.source_dir = source.dir;
  options.out_dir = source.dir.parent_path() / (source.dir.filename().string() + "-out");
  std::filesystem::remove_all(options.out_dir);
  options.remove_head_motion = true;
  try {
    ImportCorpus(options);
    FAIL() << "head motion removed without head markers";
  } catch (const InputError& error) {
    EXPECT_NE(error.file().find("take01.csv"), std::string::npos) << error.what();
  }
  EXPECT_FALSE(std::filesystem::exists(options.out_dir));
}

TEST(CorpusImport, MarkerMappingFileErrorsNameTheFile) {
  const auto dir = ScratchDir("import-mapping");
  std::ofstream(dir / "bad.json") << R"({"markers": {"A": "X", "B": "X"}})";
  EXPECT_THROW(ReadMarkerMapping(dir / "bad.json"), InputError);
  std::ofstream(dir / "bad2.json") << R"({"markers": {"A": "X"}, "head": ["B"]})";
  EXPECT_THROW(ReadMarkerMapping(dir / "bad2.json"), InputError);
  std::ofstream(dir / "good.json") << R"({"markers": {"A": "X"}, "head": ["A"]})";
  const MarkerMapping mapping = ReadMarkerMapping(dir / "good.json");
  EXPECT_EQ(mapping.rename.at("A"), "X");
  EXPECT_EQ(mapping.head, std::vector<std::string>{"A"});
}

TEST(CorpusImport, RemoveCorpusHeadMotionWritesAHeadFixedCopy) {
  const auto dir = ScratchDir("head-corpus");
  auto u = DefaultUtterance();
  MoveHead(u.track);
  viaface::testing::WriteFixtureCorpus(dir / "in", {u});
  EXPECT_EQ(RemoveCorpusHeadMotion(dir / "in", dir / "out"), 1);
  const Corpus out = LoadCorpus(dir / "out");
  const Utterance fixed = out.LoadUtterance(0);
  ASSERT_TRUE(fixed.audio && fixed.labels);
  const MarkerTrack truth = FixtureTrack();
  double max_error_mm = 0;
  for (int f = 0; f < 60; ++f) {
    for (int m = 0; m < 7; ++m) {
      max_error_mm = std::max(max_error_mm, (fixed.markers->Position(f, m) - truth.Position(f, m) - Eigen::Vector3d(0, 0, 2)).norm());
    }
  }
  EXPECT_LT(max_error_mm, 1e-3);
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "markers" / "u01.head.csv"));
}

TEST(CorpusImport, BenchmarkReportsThroughput) {
  // A corpus as the source: head roles come from its manifest, so head motion is removed.
  const auto dir = ScratchDir("bench-corpus");
  viaface::testing::WriteFixtureCorpus(dir, {DefaultUtterance("u01"), DefaultUtterance("u02")});
  const CorpusThroughput throughput = BenchmarkCorpusImport(dir);
  EXPECT_EQ(throughput.utterances, 2);
  EXPECT_NEAR(throughput.data_minutes, 2.0 / 60.0, 1e-9);
  EXPECT_GT(throughput.minutes_per_s, 0.0);
}

}  // namespace
}  // namespace viaface::corpus
