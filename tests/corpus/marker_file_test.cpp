#include "viaface/corpus/marker_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "test_assets.h"
#include "viaface/base/error.h"
#include "viaface/corpus/c3d.h"
#include "viaface/corpus/marker_csv.h"

namespace viaface::corpus {
namespace {

namespace fs = std::filesystem;

MarkerTrack SmallTrack() {
  MarkerTrack track;
  track.rate_hz = 100.0;
  track.markers = {{"A", MarkerRole::kFace}, {"B", MarkerRole::kFace}};
  track.positions.resize(3, 6);
  for (int i = 0; i < 18; ++i) track.positions(i / 6, i % 6) = 0.5 * i + 1;
  return track;
}

class MarkerFileTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = viaface::testing::ScratchDir("marker-file"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(MarkerFileTest, FormatIsDetectedFromContentThenExtension) {
  const MarkerTrack track = SmallTrack();
  WriteC3d(dir_ / "a.c3d", track);
  WriteC3d(dir_ / "c3d_without_extension.dat", track);
  WriteMarkerCsv(dir_ / "a.csv", track);
  WriteMarkerCsv(dir_ / "a.tsv", track);
  std::ofstream(dir_ / "q.tsv") << "NO_OF_FRAMES\t1\nNO_OF_MARKERS\t1\nFREQUENCY\t60\nMARKER_NAMES\tA\n1\t2\t3\n";
  std::ofstream(dir_ / "m.ema") << "0 1" << std::string(20 * 2, ' ') << "\n";
  EXPECT_EQ(DetectMarkerFileFormat(dir_ / "a.c3d"), MarkerFileFormat::kC3d);
  EXPECT_EQ(DetectMarkerFileFormat(dir_ / "c3d_without_extension.dat"), MarkerFileFormat::kC3d);
  EXPECT_EQ(DetectMarkerFileFormat(dir_ / "a.csv"), MarkerFileFormat::kCsv);
  EXPECT_EQ(DetectMarkerFileFormat(dir_ / "a.tsv"), MarkerFileFormat::kTsv);
  EXPECT_EQ(DetectMarkerFileFormat(dir_ / "q.tsv"), MarkerFileFormat::kQualisysTsv);
  EXPECT_EQ(DetectMarkerFileFormat(dir_ / "m.ema"), MarkerFileFormat::kMochaEma);
  EXPECT_EQ(DetectMarkerFileFormat(dir_ / "absent.C3D"), MarkerFileFormat::kC3d);
  EXPECT_EQ(DetectMarkerFileFormat(dir_ / "absent.TSV"), MarkerFileFormat::kTsv);
  EXPECT_EQ(ToString(MarkerFileFormat::kQualisysTsv), "qualisys-tsv");
}

TEST_F(MarkerFileTest, ReadMarkerFileGivesTheSameTrackFromEveryFormat) {
  const MarkerTrack track = SmallTrack();
  WriteMarkerFile(dir_ / "a.c3d", track);
  WriteMarkerFile(dir_ / "a.csv", track);
  WriteMarkerFile(dir_ / "a.tsv", track);
  std::ofstream(dir_ / "q.tsv") << "NO_OF_FRAMES\t3\nNO_OF_MARKERS\t2\nFREQUENCY\t100\nMARKER_NAMES\tA\tB\n"
                                   "1\t1.5\t2\t2.5\t3\t3.5\n4\t4.5\t5\t5.5\t6\t6.5\n7\t7.5\t8\t8.5\t9\t9.5\n";
  MarkerFileOptions options;
  options.head_markers = {"B"};
  for (const char* name : {"a.c3d", "a.csv", "a.tsv", "q.tsv"}) {
    SCOPED_TRACE(name);
    const MarkerTrack read = ReadMarkerFile(dir_ / name, options);
    ASSERT_EQ(read.frame_count(), 3);
    ASSERT_EQ(read.marker_count(), 2);
    EXPECT_DOUBLE_EQ(read.rate_hz, 100.0);
    EXPECT_EQ(read.markers[1].role, MarkerRole::kHead);
    EXPECT_TRUE(read.positions.isApprox(track.positions, 1e-6));
  }
  EXPECT_EQ(std::ifstream(dir_ / "a.c3d").get(), 2);  // WriteMarkerFile chose C3D by extension
}

// Needs ../shared/data: its own suite so that the `data` label can select it.
TEST(MarkerFileDataTest, ReadsTheMochaSampleThroughTheDispatcher) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const MarkerTrack track = ReadMarkerFile(assets / "mocha-timit-sample" / "fsew0_001.ema");
  EXPECT_EQ(track.marker_count(), 10);
  EXPECT_DOUBLE_EQ(track.rate_hz, 500.0);
}

TEST_F(MarkerFileTest, ErrorsComeFromTheChosenReader) {
  std::ofstream(dir_ / "broken.c3d") << "not really";
  EXPECT_THROW(ReadMarkerFile(dir_ / "broken.c3d"), InputError);
  EXPECT_THROW(ReadMarkerFile(dir_ / "absent.csv"), InputError);
}

}  // namespace
}  // namespace viaface::corpus
