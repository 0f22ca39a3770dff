#include "viaface/corpus/qualisys_tsv.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "test_assets.h"
#include "viaface/base/error.h"

namespace viaface::corpus {
namespace {

namespace fs = std::filesystem;

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream stream(path, std::ios::binary);
  stream << text;
}

// The header block of a QTM 3D export, as documented in qualisys_tsv.h.
std::string Header(int frames, const std::string& names = "LIP_UPPER\tLIP_LOWER\tHEAD_L", int markers = 3) {
  return "NO_OF_FRAMES\t" + std::to_string(frames) +
         "\nNO_OF_CAMERAS\t8\nNO_OF_MARKERS\t" + std::to_string(markers) +
         "\nFREQUENCY\t60\nNO_OF_ANALOG\t0\nANALOG_FREQUENCY\t0\nDESCRIPTION\t--\n"
         "TIME_STAMP\t2024-01-05, 10:11:12.123\t123.45\nDATA_INCLUDED\t3D\nMARKER_NAMES\t" + names + "\n";
}

class QualisysTsvTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = viaface::testing::ScratchDir("qualisys"); }
  void TearDown() override { fs::remove_all(dir_); }

  std::string ReadError(const std::string& text) {
    const fs::path path = dir_ / "bad.tsv";
    WriteText(path, text);
    try {
      ReadQualisysTsv(path);
    } catch (const InputError& error) {
      return error.what();
    }
    ADD_FAILURE() << "no InputError for:\n" << text;
    return {};
  }
  fs::path dir_;
};

TEST_F(QualisysTsvTest, NewerExportWithFrameAndTimeColumnsReads) {
  const fs::path path = dir_ / "take.tsv";
  WriteText(path, Header(3) +
                      "TRAJECTORY_TYPES\tMeasured\tMeasured\tGap-filled\n"
                      "Frame\tTime\tLIP_UPPER X\tLIP_UPPER Y\tLIP_UPPER Z\tLIP_LOWER X\tLIP_LOWER Y\tLIP_LOWER Z\t"
                      "HEAD_L X\tHEAD_L Y\tHEAD_L Z\r\n"
                      "1\t0.50000\t1.5\t-2.0\t3.25\t4\t5\t6\t7\t8\t9\r\n"
                      "2\t0.51667\t1.6\t-2.1\t3.35\t0.000\t0.000\t0.000\t7\t8\t9\r\n"
                      "3\t0.53333\t1.7\t-2.2\t3.45\t\t\t\t7\t8\t9.5\r\n");
  QualisysTsvOptions options;
  options.head_markers = {"HEAD_L"};
  const MarkerTrack track = ReadQualisysTsv(path, options);
  ASSERT_EQ(track.marker_count(), 3);
  ASSERT_EQ(track.frame_count(), 3);
  EXPECT_EQ(track.markers[1].name, "LIP_LOWER");
  EXPECT_EQ(track.IndicesWithRole(MarkerRole::kHead), (std::vector<int>{2}));
  EXPECT_DOUBLE_EQ(track.rate_hz, 60.0);
  EXPECT_DOUBLE_EQ(track.start_time_s, 0.5);
  EXPECT_TRUE(track.Position(0, 0).isApprox(Eigen::Vector3d(1.5, -2.0, 3.25)));
  EXPECT_TRUE(track.Position(2, 2).isApprox(Eigen::Vector3d(7, 8, 9.5)));
  EXPECT_FALSE(track.IsPresent(1, 1));  // 0 0 0: QTM's unidentified marker
  EXPECT_FALSE(track.IsPresent(2, 1));  // empty cells
  EXPECT_TRUE(track.IsPresent(1, 0));
}

TEST_F(QualisysTsvTest, OlderExportWithoutColumnHeaderReadsAndZeroCanBeKept) {
  const fs::path path = dir_ / "old.tsv";
  WriteText(path, Header(2, "A\tB", 2) + "1\t2\t3\t0\t0\t0\n4\t5\t6\t7\t8\t9\n");
  const MarkerTrack gaps = ReadQualisysTsv(path);
  EXPECT_EQ(gaps.frame_count(), 2);
  EXPECT_DOUBLE_EQ(gaps.start_time_s, 0.0);
  EXPECT_FALSE(gaps.IsPresent(0, 1));
  QualisysTsvOptions options;
  options.zero_is_gap = false;
  const MarkerTrack zeros = ReadQualisysTsv(path, options);
  EXPECT_TRUE(zeros.IsPresent(0, 1));
  EXPECT_TRUE(zeros.Position(0, 1).isZero());
  EXPECT_TRUE(zeros.Position(1, 1).isApprox(Eigen::Vector3d(7, 8, 9)));
  EXPECT_TRUE(LooksLikeQualisysTsv(path));
}

TEST_F(QualisysTsvTest, FrameColumnWithoutTimeIsInferredFromCellCount) {
  const fs::path path = dir_ / "frame.tsv";
  WriteText(path, Header(2, "A", 1) + "1\t1\t2\t3\n2\t4\t5\t6\n");
  const MarkerTrack track = ReadQualisysTsv(path);
  EXPECT_TRUE(track.Position(1, 0).isApprox(Eigen::Vector3d(4, 5, 6)));
}

TEST_F(QualisysTsvTest, MalformedFilesNameFileAndLine) {
  EXPECT_NE(ReadError(Header(3, "A", 1) + "1\t2\t3\n").find("line 1: NO_OF_FRAMES says 3 but the file has 1 data rows"),
            std::string::npos);
  EXPECT_NE(ReadError(Header(1, "A\tB", 1) + "1\t2\t3\n").find("line 10: MARKER_NAMES lists 2 names but NO_OF_MARKERS is 1"),
            std::string::npos);
  EXPECT_NE(ReadError(Header(1, "A", 1) + "1\tx\t3\n").find("line 11: column 2 (marker 'A'): 'x' is not a finite number"),
            std::string::npos);
  EXPECT_NE(ReadError(Header(2, "A", 1) + "1\t2\t3\n1\t2\n").find("line 12: row has 2 cells, expected 3"), std::string::npos);
  EXPECT_NE(ReadError("NO_OF_FRAMES\t1\nFREQUENCY\t60\n1\t2\t3\n").find("line 3: header has no NO_OF_MARKERS"),
            std::string::npos);
  EXPECT_NE(ReadError(Header(1, "A", 1) + "1\t\t3\n").find("partly empty"), std::string::npos);
  EXPECT_NE(ReadError(Header(1, "A\tA", 2) + "1\t2\t3\t4\t5\t6\n").find("duplicate marker name 'A'"), std::string::npos);
}

TEST_F(QualisysTsvTest, HugeOrFractionalCountsAreRefusedNotCast) {
  // Found by fuzzing: NO_OF_FRAMES 5e43 was cast to an integer (undefined behaviour).
  EXPECT_NE(ReadError("NO_OF_FRAMES\t5e43\nNO_OF_MARKERS\t1\nFREQUENCY\t60\nMARKER_NAMES\tA\n1\t2\t3\n")
                .find("line 1: NO_OF_FRAMES must be a whole number"),
            std::string::npos);
  EXPECT_NE(ReadError("NO_OF_FRAMES\t1\nNO_OF_MARKERS\t1.5\nFREQUENCY\t60\nMARKER_NAMES\tA\n1\t2\t3\n")
                .find("line 2: NO_OF_MARKERS must be a whole number"),
            std::string::npos);
}

}  // namespace
}  // namespace viaface::corpus
