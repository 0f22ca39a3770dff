#include "viaface/corpus/c3d.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include "expect_same_track.h"
#include "test_assets.h"
#include "viaface/base/error.h"
#include "viaface/corpus/marker_csv.h"

namespace viaface::corpus {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Coordinates are float-representable so that float storage can round-trip them exactly.
MarkerTrack SampleTrack(int frames = 9) {
  MarkerTrack track;
  track.rate_hz = 60.0;
  track.start_time_s = 1.5;  // frame 91
  track.markers = {{"LIP_UPPER", MarkerRole::kFace}, {"HEAD_L", MarkerRole::kHead}, {"CHIN", MarkerRole::kFace},
                   {"A_LONG_MARKER_NAME_OF_32_CHARS__", MarkerRole::kHead}};
  track.positions.resize(frames, 12);
  for (int f = 0; f < frames; ++f) {
    for (int c = 0; c < 12; ++c) {
      track.positions(f, c) = static_cast<float>(std::sin(0.37 * f + 1.3 * c) * 123.45678 - 7.0 * c);
    }
  }
  track.SetPosition(2, 0, Eigen::Vector3d::Constant(kNaN));
  track.SetPosition(5, 3, Eigen::Vector3d::Constant(kNaN));
  track.SetPosition(5, 1, Eigen::Vector3d::Constant(kNaN));
  return track;
}

void ExpectSameTrack(const MarkerTrack& expected, const MarkerTrack& actual, double tolerance_mm) {
  testing::ExpectSameTrack(expected, actual, {tolerance_mm, 1e-9, 1e-9});
}

// Reads bytes from memory, expecting an InputError; returns its message.
std::string DecodeError(const std::vector<std::uint8_t>& bytes, const std::string& name = "bad.c3d") {
  try {
    ReadC3dPointsFromMemory(bytes, name);
  } catch (const InputError& error) {
    return error.what();
  }
  ADD_FAILURE() << "no InputError for " << bytes.size() << " bytes";
  return {};
}

class C3dTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = viaface::testing::ScratchDir("c3d"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(C3dTest, FloatStorageRoundTripIsBitIdenticalWithGapsAndRoles) {
  const MarkerTrack track = SampleTrack();
  const fs::path path = dir_ / "take.c3d";
  WriteC3d(path, track);
  ExpectSameTrack(track, ReadC3d(path), 0.0);
  const C3dPoints points = ReadC3dPoints(path);
  EXPECT_LT(points.scale, 0.0);
  EXPECT_EQ(points.units, "mm");
  EXPECT_FLOAT_EQ(points.residual_mm(2, 0), -1.0f);
  EXPECT_FLOAT_EQ(points.residual_mm(3, 0), 0.0f);
  EXPECT_EQ(fs::file_size(path) % 512, 0u);
}

TEST_F(C3dTest, ResidualsAndCameraMasksRoundTripInBothStorages) {
  C3dPoints points;
  points.track = SampleTrack();
  const int frames = points.track.frame_count(), markers = points.track.marker_count();
  points.residual_mm.resize(frames, markers);
  points.camera_mask.resize(frames, markers);
  for (int f = 0; f < frames; ++f) {
    for (int m = 0; m < markers; ++m) {
      points.residual_mm(f, m) = points.track.IsPresent(f, m) ? 0.1f * static_cast<float>((7 * f + 3 * m) % 200) : -1.0f;
      points.camera_mask(f, m) = static_cast<std::uint8_t>((f + 5 * m) % 128);
    }
  }
  points.residual_mm(1, 2) = -1.0f;  // occluded by its residual alone
  for (double scale : {-0.1, 0.1}) {
    SCOPED_TRACE(scale);
    C3dWriteOptions options;
    options.scale = scale;
    const fs::path path = dir_ / "r.c3d";
    WriteC3dPoints(path, points, options);
    const C3dPoints read = ReadC3dPoints(path);
    EXPECT_FALSE(read.track.IsPresent(1, 2));
    for (int f = 0; f < frames; ++f) {
      for (int m = 0; m < markers; ++m) {
        if (points.residual_mm(f, m) < 0) {
          EXPECT_FLOAT_EQ(read.residual_mm(f, m), -1.0f);
          continue;
        }
        EXPECT_NEAR(read.residual_mm(f, m), points.residual_mm(f, m), 1e-4) << f << " " << m;
        EXPECT_EQ(read.camera_mask(f, m), points.camera_mask(f, m)) << f << " " << m;
      }
    }
  }
}

TEST_F(C3dTest, IntegerStorageRoundTripsWithinHalfTheScale) {
  const MarkerTrack track = SampleTrack();
  const fs::path path = dir_ / "int.c3d";
  C3dWriteOptions options;
  options.scale = 0.05;
  WriteC3d(path, track, options);
  ExpectSameTrack(track, ReadC3d(path), 0.05 / 2 + 1e-9);
  EXPECT_DOUBLE_EQ(ReadC3dPoints(path).scale, static_cast<float>(0.05));
  // Not better than the scale allows either: the storage really is integer.
  const MarkerTrack read = ReadC3d(path);
  EXPECT_GT((read.positions - track.positions).unaryExpr([](double v) { return std::isnan(v) ? 0.0 : std::abs(v); }).maxCoeff(),
            1e-4);
}

TEST_F(C3dTest, CsvAndC3dAgreeForTheSameTrack) {
  const MarkerTrack track = SampleTrack(40);
  WriteC3d(dir_ / "a.c3d", track);
  WriteMarkerCsv(dir_ / "a.csv", track);
  ExpectSameTrack(ReadMarkerCsv(dir_ / "a.csv"), ReadC3d(dir_ / "a.c3d"), 1e-4);
}

TEST_F(C3dTest, IntegerValuesOutOfRangeAreRefusedAndLeaveNoFile) {
  MarkerTrack track = SampleTrack();
  track.positions(4, 7) = 5000.0;  // 5000 / 0.1 = 50000 counts > 32767
  C3dWriteOptions options;
  options.scale = 0.1;
  const fs::path path = dir_ / "out.c3d";
  try {
    WriteC3d(path, track, options);
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("frame 4"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("CHIN"), std::string::npos) << error.what();
  }
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(C3dTest, HeadMarkersComeFromOptionsAndUnknownOnesAreAnError) {
  MarkerTrack track = SampleTrack();
  for (auto& marker : track.markers) marker.role = MarkerRole::kFace;
  const fs::path path = dir_ / "h.c3d";
  WriteC3d(path, track);
  EXPECT_TRUE(ReadC3d(path).IndicesWithRole(MarkerRole::kHead).empty());
  C3dReadOptions options;
  options.head_markers = {"CHIN"};
  EXPECT_EQ(ReadC3d(path, options).IndicesWithRole(MarkerRole::kHead), (std::vector<int>{2}));
  options.head_markers = {"NOSE"};
  EXPECT_THROW(ReadC3d(path, options), InputError);
}

// A minimal C3D assembled byte by byte from the user guide, independent of the writer:
// integer storage at scale 0.5 cm, 2 points, 3 frames starting at frame 11, 100 Hz, one analog
// sample per frame, UNITS "cm", labels "P1  " and "P2  ", P2 occluded in frame 2.
std::vector<std::uint8_t> HandBuiltC3d() {
  std::vector<std::uint8_t> b(3 * 512, 0);
  auto put16 = [&](std::size_t at, int v) {
    b[at] = static_cast<std::uint8_t>(v & 0xff);
    b[at + 1] = static_cast<std::uint8_t>((v >> 8) & 0xff);
  };
  auto putf = [&](std::size_t at, float v) {
    const auto bits = std::bit_cast<std::uint32_t>(v);
    for (int k = 0; k < 4; ++k) b[at + k] = static_cast<std::uint8_t>(bits >> (8 * k));
  };
  // Header block (words are 1-based in the guide: word n is at byte 2(n-1)).
  b[0] = 2;
  b[1] = 0x50;
  put16(2, 2);     // points
  put16(4, 1);     // analog samples per frame
  put16(6, 11);    // first frame
  put16(8, 13);    // last frame
  putf(12, 0.5f);  // scale
  put16(16, 3);    // data start block
  put16(18, 1);
  putf(20, 100.0f);
  // Parameter block.
  std::size_t p = 512;
  b[p++] = 1;
  b[p++] = 0x50;
  b[p++] = 1;   // one block
  b[p++] = 84;  // Intel
  auto name = [&](const std::string& n, int id) {
    b[p++] = static_cast<std::uint8_t>(n.size());
    b[p++] = static_cast<std::uint8_t>(static_cast<std::int8_t>(id));
    for (char c : n) b[p++] = static_cast<std::uint8_t>(c);
  };
  // Group POINT (id 1).
  name("POINT", -1);
  put16(p, 3);
  p += 2;
  b[p++] = 0;
  // A description is written on USED to check the reader skips it.
  name("USED", 1);
  put16(p, 2 + 2 + 2 + 1 + 4);
  p += 2;
  b[p++] = 2;  // int16
  b[p++] = 0;
  put16(p, 2);
  p += 2;
  b[p++] = 4;
  for (char c : std::string("used")) b[p++] = static_cast<std::uint8_t>(c);
  name("UNITS", 1);
  put16(p, 2 + 2 + 1 + 2 + 1);
  p += 2;
  b[p++] = static_cast<std::uint8_t>(-1);
  b[p++] = 1;
  b[p++] = 2;
  b[p++] = 'c';
  b[p++] = 'm';
  b[p++] = 0;
  name("LABELS", 1);
  put16(p, 2 + 1 + 1 + 2 + 8 + 1);
  p += 2;
  b[p++] = static_cast<std::uint8_t>(-1);
  b[p++] = 2;
  b[p++] = 4;
  b[p++] = 2;
  for (char c : std::string("P1  P2  ")) b[p++] = static_cast<std::uint8_t>(c);
  b[p++] = 0;
  name("RATE", 1);
  put16(p, 0);  // last parameter
  p += 2;
  b[p++] = 4;
  b[p++] = 0;
  putf(p, 100.0f);
  // Data: per frame P1 (x y z r), P2 (x y z r), one analog word.
  std::size_t d = 1024;
  const int frames[3][2][4] = {{{10, -20, 30, (3 << 8) | 4}, {1, 2, 3, 0}},
                               {{11, -21, 31, 0}, {0, 0, 0, -1}},
                               {{12, -22, 32, 0}, {4, 5, 6, 7}}};
  for (const auto& frame : frames) {
    for (const auto& point : frame) {
      for (int v : point) {
        put16(d, v);
        d += 2;
      }
    }
    put16(d, 999);  // analog sample, skipped
    d += 2;
  }
  return b;
}

TEST_F(C3dTest, HandBuiltMinimalIntegerFileReadsCorrectly) {
  const C3dPoints points = ReadC3dPointsFromMemory(HandBuiltC3d(), "hand.c3d");
  const MarkerTrack& track = points.track;
  ASSERT_EQ(track.marker_count(), 2);
  ASSERT_EQ(track.frame_count(), 3);
  EXPECT_EQ(track.markers[0].name, "P1");
  EXPECT_EQ(track.markers[1].name, "P2");
  EXPECT_DOUBLE_EQ(track.rate_hz, 100.0);
  EXPECT_DOUBLE_EQ(track.start_time_s, 0.10);  // first frame 11
  EXPECT_EQ(points.units, "cm");
  // counts × 0.5 scale × 10 mm/cm
  EXPECT_TRUE(track.Position(0, 0).isApprox(Eigen::Vector3d(50, -100, 150)));
  EXPECT_TRUE(track.Position(2, 0).isApprox(Eigen::Vector3d(60, -110, 160)));
  EXPECT_TRUE(track.Position(2, 1).isApprox(Eigen::Vector3d(20, 25, 30)));
  EXPECT_FALSE(track.IsPresent(1, 1));
  EXPECT_TRUE(track.IsPresent(1, 0));
  EXPECT_EQ(points.camera_mask(0, 0), 3);
  EXPECT_FLOAT_EQ(points.residual_mm(0, 0), 4 * 0.5f * 10);
  EXPECT_FLOAT_EQ(points.residual_mm(2, 1), 7 * 0.5f * 10);
  EXPECT_FLOAT_EQ(points.residual_mm(1, 1), -1.0f);
}

TEST_F(C3dTest, NonIntelProcessorTypesAreRefusedClearly) {
  std::vector<std::uint8_t> bytes = EncodeC3d(SampleTrack());
  bytes[512 + 3] = 85;
  std::string message = DecodeError(bytes, "dec.c3d");
  EXPECT_NE(message.find("dec.c3d: byte 515"), std::string::npos) << message;
  EXPECT_NE(message.find("DEC"), std::string::npos) << message;
  bytes[512 + 3] = 86;
  message = DecodeError(bytes, "sgi.c3d");
  EXPECT_NE(message.find("MIPS"), std::string::npos) << message;
  EXPECT_NE(message.find("only Intel"), std::string::npos) << message;
}

TEST_F(C3dTest, NotAC3dFileSaysSo) {
  std::vector<std::uint8_t> bytes(1024, 'x');
  EXPECT_NE(DecodeError(bytes, "text.c3d").find("text.c3d: byte 1: not a C3D file"), std::string::npos);
}

TEST_F(C3dTest, TruncatedFilesNameTheFileAndByteOffset) {
  const std::vector<std::uint8_t> whole = EncodeC3d(SampleTrack(30));
  for (std::size_t cut : {std::size_t{0}, std::size_t{1}, std::size_t{100}, std::size_t{511}, std::size_t{512},
                          std::size_t{515}, std::size_t{530}, std::size_t{1024}, std::size_t{1025}, whole.size() / 2,
                          whole.size() - 512 - 1}) {
    SCOPED_TRACE("cut at " + std::to_string(cut));
    const std::vector<std::uint8_t> part(whole.begin(), whole.begin() + cut);
    const std::string message = DecodeError(part, "cut.c3d");
    EXPECT_EQ(message.rfind("cut.c3d: byte ", 0), 0u) << message;
  }
  // Data truncation names the frame.
  const std::vector<std::uint8_t> part(whole.begin(), whole.begin() + whole.size() / 2);
  EXPECT_NE(DecodeError(part).find("inside frame"), std::string::npos);
}

TEST_F(C3dTest, CorruptedBytesGiveInputErrorsNeverCrashes) {
  const std::vector<std::uint8_t> whole = EncodeC3d(SampleTrack(8));
  std::mt19937 random(1234);
  int errors = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<std::uint8_t> bytes = whole;
    const int flips = 1 + static_cast<int>(random() % 8);
    for (int k = 0; k < flips; ++k) {
      // Mostly in the header and parameters, where structure lives.
      const std::size_t at = random() % 3 ? random() % 1100 : random() % bytes.size();
      bytes[at] = static_cast<std::uint8_t>(random());
    }
    if (trial % 7 == 0) bytes.resize(random() % bytes.size());
    try {
      const C3dPoints points = ReadC3dPointsFromMemory(bytes, "fuzz.c3d");
      EXPECT_EQ(points.track.positions.cols(), 3 * points.track.marker_count());
    } catch (const InputError& error) {
      ++errors;
      EXPECT_EQ(std::string(error.what()).rfind("fuzz.c3d", 0), 0u) << error.what();
    }
  }
  EXPECT_GT(errors, 100);  // the mutations do reach the checks
  // Pure noise with the signature byte.
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<std::uint8_t> bytes(512 + random() % 3000);
    for (auto& byte : bytes) byte = static_cast<std::uint8_t>(random());
    bytes[1] = 0x50;
    try {
      ReadC3dPointsFromMemory(bytes, "noise.c3d");
    } catch (const InputError&) {
    }
  }
}

TEST_F(C3dTest, MissingFileNamesTheFile) {
  try {
    ReadC3d(dir_ / "absent.c3d");
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("absent.c3d: no such file"), std::string::npos) << error.what();
  }
}

TEST_F(C3dTest, WriterDoesNotClobberAnExistingFileOnFailure) {
  const fs::path path = dir_ / "keep.c3d";
  WriteC3d(path, SampleTrack());
  const auto size = fs::file_size(path);
  MarkerTrack bad = SampleTrack();
  bad.markers[1].name = bad.markers[0].name;  // duplicate label
  EXPECT_THROW(WriteC3d(path, bad), InputError);
  EXPECT_EQ(fs::file_size(path), size);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

}  // namespace
}  // namespace viaface::corpus
