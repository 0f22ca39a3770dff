#include "viaface/corpus/marker_csv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include "expect_same_track.h"
#include "test_assets.h"
#include "viaface/base/error.h"

namespace viaface::corpus {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream stream(path, std::ios::binary);
  stream << text;
}

// Reads `text` as a CSV file and returns the InputError message (fails the test if none).
std::string ReadError(const fs::path& path, const std::string& text) {
  WriteText(path, text);
  try {
    ReadMarkerCsv(path);
  } catch (const InputError& error) {
    return error.what();
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return {};
}

MarkerTrack SampleTrack() {
  MarkerTrack track;
  track.rate_hz = 60.0;
  track.start_time_s = 1.5;
  track.markers = {{"LIP_UPPER", MarkerRole::kFace}, {"HEAD_L", MarkerRole::kHead}, {"CHIN", MarkerRole::kFace},
                   {"HEAD_R", MarkerRole::kHead}};
  track.positions.resize(7, 12);
  for (int f = 0; f < 7; ++f) {
    for (int c = 0; c < 12; ++c) track.positions(f, c) = std::sin(0.37 * f + 1.3 * c) * 123.45678 - 7.0 * c;
  }
  track.SetPosition(2, 0, Eigen::Vector3d::Constant(kNaN));  // gaps
  track.SetPosition(5, 3, Eigen::Vector3d::Constant(kNaN));
  return track;
}

class MarkerCsvTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = viaface::testing::ScratchDir("marker-csv"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

void ExpectSameTrack(const MarkerTrack& expected, const MarkerTrack& actual, double tolerance_mm) {
  testing::ExpectSameTrack(expected, actual, {tolerance_mm, 0.0, 1e-6});
}

TEST_F(MarkerCsvTest, WriteThenReadRoundTripsPositionsGapsAndHeadRoles) {
  const MarkerTrack track = SampleTrack();
  const fs::path path = dir_ / "take1.csv";
  WriteMarkerCsv(path, track);
  ExpectSameTrack(track, ReadMarkerCsv(path), 1e-4);
}

TEST_F(MarkerCsvTest, TsvRoundTripsAndUsesTabs) {
  const MarkerTrack track = SampleTrack();
  const fs::path path = dir_ / "take1.tsv";
  WriteMarkerCsv(path, track);
  std::ifstream stream(path);
  std::string text((std::istreambuf_iterator<char>(stream)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("time_s\tLIP_UPPER.x\tLIP_UPPER.y"), std::string::npos);
  EXPECT_EQ(text.find(','), std::string::npos);
  ExpectSameTrack(track, ReadMarkerCsv(path), 1e-4);
}

TEST_F(MarkerCsvTest, WriterEmitsTheDocumentedHeader) {
  const fs::path path = dir_ / "take1.csv";
  WriteMarkerCsv(path, SampleTrack());
  std::ifstream stream(path);
  std::string line;
  std::getline(stream, line);
  EXPECT_EQ(line, "# viaface-markers 1");
  std::getline(stream, line);
  EXPECT_EQ(line, "# units: mm");
  std::getline(stream, line);
  EXPECT_EQ(line, "# rate_hz: 60");
  std::getline(stream, line);
  EXPECT_EQ(line, "# head: HEAD_L HEAD_R");
  std::getline(stream, line);
  EXPECT_EQ(line.substr(0, 36), "time_s,LIP_UPPER.x,LIP_UPPER.y,LIP_U");
  std::getline(stream, line);
  EXPECT_EQ(line.substr(0, 9), "1.500000,");
  std::getline(stream, line);
  std::getline(stream, line);  // frame 2: LIP_UPPER is a gap
  EXPECT_EQ(line.substr(0, 13), "1.533333,,,,-");  // then HEAD_L.x, negative here
}

TEST_F(MarkerCsvTest, ReadsAHandWrittenFileWithoutOptionalLines) {
  const fs::path path = dir_ / "plain.csv";
  WriteText(path,
            "time_s, A.x, A.y, A.z, B.x,B.y,B.z\r\n"
            "0.00, 1, 2, 3, , , \r\n"
            "0.01, 4, 5, 6, 7,8,+9e0\r\n"
            "\r\n"
            "0.02, -1, -2, -3, 0.5,0.25,0.125\r\n");
  const MarkerTrack track = ReadMarkerCsv(path);
  EXPECT_NEAR(track.rate_hz, 100.0, 1e-9);
  EXPECT_EQ(track.frame_count(), 3);
  EXPECT_EQ(track.marker_count(), 2);
  EXPECT_FALSE(track.IsPresent(0, 1));
  EXPECT_EQ(track.Position(1, 1), Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(track.Position(2, 0), Eigen::Vector3d(-1, -2, -3));
  EXPECT_TRUE(track.IndicesWithRole(MarkerRole::kHead).empty());
}

TEST_F(MarkerCsvTest, CentimetresAndMetresConvertToMillimetres) {
  const std::string rows = "time_s,A.x,A.y,A.z\n0,1.5,-2,0.25\n0.5,1,1,1\n";
  WriteText(dir_ / "cm.csv", "# units: cm\n" + rows);
  WriteText(dir_ / "m.csv", "# units: m\n" + rows);
  WriteText(dir_ / "mm.csv", "# units: mm\n" + rows);
  EXPECT_TRUE(ReadMarkerCsv(dir_ / "cm.csv").Position(0, 0).isApprox(Eigen::Vector3d(15, -20, 2.5)));
  EXPECT_TRUE(ReadMarkerCsv(dir_ / "m.csv").Position(0, 0).isApprox(Eigen::Vector3d(1500, -2000, 250)));
  EXPECT_TRUE(ReadMarkerCsv(dir_ / "mm.csv").Position(0, 0).isApprox(Eigen::Vector3d(1.5, -2, 0.25)));
  EXPECT_NEAR(ReadMarkerCsv(dir_ / "m.csv").rate_hz, 2.0, 1e-12);
}

TEST_F(MarkerCsvTest, HeadMarkersComeFromHeaderSideFileAndOptions) {
  const fs::path path = dir_ / "take2.csv";
  WriteText(path, "# head: A\ntime_s,A.x,A.y,A.z,B.x,B.y,B.z,C.x,C.y,C.z,D.x,D.y,D.z\n0,1,2,3,4,5,6,7,8,9,1,2,3\n1,1,2,3,4,5,6,7,8,9,1,2,3\n");
  WriteText(dir_ / "take2.csv.head", "# the appliance\nB\n");
  MarkerCsvOptions options;
  options.head_markers = {"C"};
  const MarkerTrack track = ReadMarkerCsv(path, options);
  EXPECT_EQ(track.IndicesWithRole(MarkerRole::kHead), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(track.IndicesWithRole(MarkerRole::kFace), (std::vector<int>{3}));

  fs::remove(dir_ / "take2.csv.head");
  WriteText(dir_ / "take2.head", "D\n");  // the other spelling of the side file
  EXPECT_EQ(ReadMarkerCsv(path).IndicesWithRole(MarkerRole::kHead), (std::vector<int>{0, 3}));
}

TEST_F(MarkerCsvTest, UnknownHeadMarkerIsAnError) {
  const fs::path path = dir_ / "take3.csv";
  WriteText(path, "time_s,A.x,A.y,A.z\n0,1,2,3\n1,1,2,3\n");
  MarkerCsvOptions options;
  options.head_markers = {"NOPE"};
  try {
    ReadMarkerCsv(path, options);
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("NOPE"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("take3.csv"), std::string::npos) << error.what();
  }
}

TEST_F(MarkerCsvTest, OneFrameNeedsADeclaredRate) {
  const fs::path path = dir_ / "one.csv";
  WriteText(path, "# rate_hz: 50\ntime_s,A.x,A.y,A.z\n0.25,1,2,3\n");
  const MarkerTrack track = ReadMarkerCsv(path);
  EXPECT_EQ(track.frame_count(), 1);
  EXPECT_EQ(track.rate_hz, 50.0);
  EXPECT_EQ(track.start_time_s, 0.25);
  EXPECT_NE(ReadError(path, "time_s,A.x,A.y,A.z\n0.25,1,2,3\n").find("line 2"), std::string::npos);
}

TEST_F(MarkerCsvTest, MissingFileNamesTheFile) {
  try {
    ReadMarkerCsv(dir_ / "absent.csv");
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("absent.csv"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("no such file"), std::string::npos) << error.what();
  }
}

struct BadCsv {
  const char* what;
  const char* text;
  const char* expected_place;   // must appear in the message
  const char* expected_cause;   // must appear in the message
};

TEST_F(MarkerCsvTest, EachMalformedFileGivesAnErrorNamingFileAndLine) {
  const BadCsv cases[] = {
      {"wrong first column", "time,A.x,A.y,A.z\n0,1,2,3\n", "line 1, column 1 'time'", "time_s"},
      {"wrong axis name", "time_s,A.x,A.y,B.z\n0,1,2,3\n", "line 1, column 4 'B.z'", "'A.z'"},
      {"axis order", "# c\ntime_s,A.y,A.x,A.z\n0,1,2,3\n", "line 2, column 2", "NAME.x"},
      {"not triples", "time_s,A.x,A.y,A.z,B.x\n0,1,2,3,4\n", "line 1", "multiple of 3"},
      {"duplicate marker", "time_s,A.x,A.y,A.z,A.x,A.y,A.z\n0,1,2,3,4,5,6\n", "line 1, column 5", "duplicate marker 'A'"},
      {"too few cells", "time_s,A.x,A.y,A.z\n0,1,2,3\n0.1,1,2\n", "line 3", "3 cells"},
      {"too many cells", "time_s,A.x,A.y,A.z\n0,1,2,3,4\n", "line 2", "5 cells"},
      {"NaN", "time_s,A.x,A.y,A.z\n0,1,2,3\n0.1,1,NaN,3\n", "line 3, column 3 'A.y'", "'NaN' is not a finite number"},
      {"inf", "time_s,A.x,A.y,A.z\n0,1,2,3\n0.1,1,2,inf\n", "line 3, column 4 'A.z'", "not a finite number"},
      {"not a number", "time_s,A.x,A.y,A.z\n0,1,2,3x\n", "line 2, column 4 'A.z'", "'3x'"},
      {"bad time", "time_s,A.x,A.y,A.z\nabc,1,2,3\n", "line 2, column 1 'time_s'", "'abc'"},
      {"zero frames", "# viaface-markers 1\ntime_s,A.x,A.y,A.z\n", "", "no frames"},
      {"empty file", "", "", "no column header"},
      {"non-uniform time", "time_s,A.x,A.y,A.z\n0,1,2,3\n0.1,1,2,3\n0.2,1,2,3\n0.35,1,2,3\n0.4,1,2,3\n", "line 5",
       "uniformly spaced"},
      {"time not increasing", "time_s,A.x,A.y,A.z\n0,1,2,3\n0.1,1,2,3\n0.1,1,2,3\n0.3,1,2,3\n", "line 4", "does not increase"},
      {"half-empty marker", "time_s,A.x,A.y,A.z\n0,1,2,3\n0.1,1,,3\n", "line 3, column 3 'A.y'", "partly empty"},
      {"unknown unit", "# units: inch\ntime_s,A.x,A.y,A.z\n0,1,2,3\n", "line 1", "unknown unit 'inch'"},
      {"future version", "# viaface-markers 2\ntime_s,A.x,A.y,A.z\n0,1,2,3\n", "line 1", "version"},
      {"rate disagrees", "# rate_hz: 30\ntime_s,A.x,A.y,A.z\n0,1,2,3\n0.1,1,2,3\n", "line 1", "disagrees"},
  };
  for (const BadCsv& bad : cases) {
    const fs::path path = dir_ / "bad_take.csv";
    const std::string message = ReadError(path, bad.text);
    EXPECT_NE(message.find(path.string() + ": "), std::string::npos) << bad.what << ": " << message;
    EXPECT_NE(message.find(bad.expected_place), std::string::npos) << bad.what << ": " << message;
    EXPECT_NE(message.find(bad.expected_cause), std::string::npos) << bad.what << ": " << message;
  }
}

TEST_F(MarkerCsvTest, SmallTimeJitterIsAccepted) {
  const fs::path path = dir_ / "jitter.csv";
  WriteText(path, "time_s,A.x,A.y,A.z\n0.0000,1,2,3\n0.01002,1,2,3\n0.0200,1,2,3\n0.02999,1,2,3\n");
  EXPECT_NEAR(ReadMarkerCsv(path).rate_hz, 1.0 / (0.02999 / 3), 1e-9);
}

TEST_F(MarkerCsvTest, UnwritableNamesAreRefusedAndLeaveNoFile) {
  MarkerTrack track = SampleTrack();
  track.markers[1].name = "HEAD L";
  const fs::path path = dir_ / "out.csv";
  EXPECT_THROW(WriteMarkerCsv(path, track), InputError);
  EXPECT_TRUE(fs::is_empty(dir_));
}

}  // namespace
}  // namespace viaface::corpus
