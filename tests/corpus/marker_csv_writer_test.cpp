#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>

#include "expect_same_track.h"
#include "file_contents.h"
#include "scratch_folder.h"
#include "viaface/base/error.h"
#include "viaface/corpus/marker_csv.h"

namespace viaface::corpus {
namespace {

namespace fs = std::filesystem;

using viaface::testing::FileContents;

// 240 frames (4 s at 60 Hz) of three face markers and two head markers, with gaps.
MarkerTrack Track() {
  MarkerTrack track;
  track.rate_hz = 60.0;
  track.start_time_s = 0.25;
  track.markers = {{"LIP_UPPER", MarkerRole::kFace}, {"HEAD_L", MarkerRole::kHead}, {"LIP_LOWER", MarkerRole::kFace},
                   {"HEAD_R", MarkerRole::kHead}, {"CHIN", MarkerRole::kFace}};
  track.positions.resize(240, 15);
  for (int f = 0; f < 240; ++f)
    for (int c = 0; c < 15; ++c) track.positions(f, c) = 80.0 * std::sin(0.05 * f + 0.7 * c) - 3.0 * c;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int f = 100; f < 112; ++f) track.SetPosition(f, 2, Eigen::Vector3d::Constant(nan));
  track.SetPosition(0, 4, Eigen::Vector3d::Constant(nan));
  return track;
}

void AddRows(MarkerCsvWriter& writer, const MarkerTrack& track) {
  for (int f = 0; f < track.frame_count(); ++f) writer.Add(track.time_of_frame(f), track.positions.row(f).transpose());
}

TEST(MarkerCsvWriter, RowByRowGivesTheBytesOfOneWriteMarkerCsv) {
  const viaface::testing::ScratchFolder dir("marker-writer-rows");
  const MarkerTrack track = Track();
  for (const char* ext : {".csv", ".tsv"}) {
    const fs::path whole = dir / (std::string("whole") + ext), rows = dir / (std::string("rows") + ext);
    WriteMarkerCsv(whole, track);
    MarkerCsvWriter writer(rows, track.markers, track.rate_hz);
    AddRows(writer, track);
    writer.Commit();
    EXPECT_EQ(FileContents(rows), FileContents(whole)) << ext;
    testing::ExpectSameTrack(track, ReadMarkerCsv(rows), {1e-4, 0.0, 1e-6});
  }
  // .tsv: tabs, no commas.
  const std::string tsv = FileContents(dir / "rows.tsv");
  EXPECT_NE(tsv.find("time_s\tLIP_UPPER.x\tLIP_UPPER.y\tLIP_UPPER.z\tHEAD_L.x"), std::string::npos);
  EXPECT_EQ(tsv.find(','), std::string::npos);
}

TEST(MarkerCsvWriter, CommentLinesFollowTheDirectivesAndReadBackAsComments) {
  const viaface::testing::ScratchFolder dir("marker-writer-comments");
  const MarkerTrack track = Track();
  const fs::path path = dir / "say.csv";
  MarkerCsvWriter writer(path, track.markers, track.rate_hz, {"made by viaface say", "face: builtin"});
  AddRows(writer, track);
  writer.Commit();
  std::ifstream stream(path);
  std::string lines[6];
  for (std::string& line : lines) std::getline(stream, line);
  EXPECT_EQ(lines[0], "# viaface-markers 1");
  EXPECT_EQ(lines[1], "# units: mm");
  EXPECT_EQ(lines[2], "# rate_hz: 60");
  EXPECT_EQ(lines[3], "# head: HEAD_L HEAD_R");
  EXPECT_EQ(lines[4], "# made by viaface say");
  EXPECT_EQ(lines[5], "# face: builtin");
  testing::ExpectSameTrack(track, ReadMarkerCsv(path), {1e-4, 0.0, 1e-6});
}

TEST(MarkerCsvWriter, AnUncommittedWriterLeavesNothing) {
  const viaface::testing::ScratchFolder dir("marker-writer-uncommitted");
  const MarkerTrack track = Track();
  {
    MarkerCsvWriter writer(dir / "half.csv", track.markers, track.rate_hz);
    writer.Add(track.start_time_s, track.positions.row(0).transpose());
  }
  {
    MarkerCsvWriter writer(dir / "closed.tsv", track.markers, track.rate_hz);
    AddRows(writer, track);
    writer.Close();  // finished, but never renamed into place
  }
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(MarkerCsvWriter, AFailedRunDoesNotClobberTheFileItWouldReplace) {
  const viaface::testing::ScratchFolder dir("marker-writer-clobber");
  const MarkerTrack track = Track();
  const fs::path path = dir / "say.csv";
  WriteMarkerCsv(path, track);
  const std::string before = FileContents(path);
  try {
    MarkerCsvWriter writer(path, {{"A", MarkerRole::kFace}}, 100.0);
    writer.Add(0.0, Eigen::Vector3d(1, 2, 3));
    throw std::runtime_error("the render failed");  // as a later stage of the run would
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(FileContents(path), before);
  // Names the layout cannot hold are refused before anything is written.
  EXPECT_THROW(MarkerCsvWriter(path, {{"A,B", MarkerRole::kFace}}, 60.0), InputError);
  EXPECT_THROW(MarkerCsvWriter(path, {{"A", MarkerRole::kFace}, {"A", MarkerRole::kHead}}, 60.0), InputError);
  EXPECT_EQ(FileContents(path), before);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

}  // namespace
}  // namespace viaface::corpus
