#include "viaface/codex/rate_distortion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include <unistd.h>

#include "viaface/codex/min_jerk_spline.h"
#include "viaface/codex/viapoint_encoder.h"

namespace viaface::codex {
namespace {

namespace fs = std::filesystem;

// 2 s at 60 Hz of 2 markers (6 channels, mm) through 7 known via points, plus 0.05 mm of
// measurement noise: the shape of lip motion, small enough to sweep in a second.
RateDistortionInput SyntheticMarkers(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  std::normal_distribution<double> noise(0.0, 0.05);
  ViaPointArrays via;
  via.times = {0.0, 0.3, 0.55, 0.9, 1.3, 1.65, 2.0};
  via.positions.resize(7, 6);
  for (int i = 0; i < 7; ++i)
    for (int c = 0; c < 6; ++c) via.positions(i, c) = u(rng) + 10.0 * c;
  RateDistortionInput input;
  input.name = "synthetic" + std::to_string(seed);
  input.rate_hz = 60;
  input.channels = MinJerkSpline(via).Sample(60, 0, 121);
  for (Eigen::Index i = 0; i < input.channels.size(); ++i) input.channels.data()[i] += noise(rng);
  input.reference_markers = input.channels;
  input.header.basis = ChannelBasis::kMarkers;
  input.header.model_name = "test markers";
  for (const char* marker : {"A", "B"})
    for (const char* axis : {".x", ".y", ".z"}) input.header.channel_names.push_back(std::string(marker) + axis);
  return input;
}

RateDistortionPoint Point(std::string method, std::string basis, double parameter, double bps, double rms,
                          double max = 0, double arrays = 0, std::int64_t bits = 0, double seconds = 0) {
  RateDistortionPoint p;
  p.method = std::move(method);
  p.basis = std::move(basis);
  p.parameter = parameter;
  p.bits_per_second = bps;
  p.rms_error_mm = rms;
  p.max_error_mm = max;
  p.arrays_per_second = arrays;
  p.bits = bits;
  p.seconds = seconds;
  return p;
}

SweepOptions SmallSweep() {
  SweepOptions options;
  options.error_bounds = {0.25, 0.5, 1.0, 2.0};
  options.fap_steps = {0.1, 0.4, 1.6, 3.2};
  return options;
}

std::vector<RateDistortionPoint> Select(const std::vector<RateDistortionPoint>& points, const std::string& method) {
  std::vector<RateDistortionPoint> out;
  for (const auto& p : points)
    if (p.method == method) out.push_back(p);
  return out;
}

class RateDistortionSweepTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    inputs_ = new std::vector<RateDistortionInput>{SyntheticMarkers(1), SyntheticMarkers(2)};
    points_ = new std::vector<RateDistortionPoint>(SweepRateDistortion(*inputs_, SmallSweep()));
  }
  static void TearDownTestSuite() {
    delete inputs_;
    delete points_;
  }
  static std::vector<RateDistortionInput>* inputs_;
  static std::vector<RateDistortionPoint>* points_;
};
std::vector<RateDistortionInput>* RateDistortionSweepTest::inputs_ = nullptr;
std::vector<RateDistortionPoint>* RateDistortionSweepTest::points_ = nullptr;

TEST_F(RateDistortionSweepTest, HasEveryMethodAtEveryParameter) {
  EXPECT_EQ(Select(*points_, "viapoints").size(), 4u);
  EXPECT_EQ(Select(*points_, "raw-float").size(), 1u);
  EXPECT_EQ(Select(*points_, "decimation").size(), 4u);
  EXPECT_EQ(Select(*points_, "fap").size(), 4u);
  for (const auto& p : *points_) {
    EXPECT_EQ(p.basis, "markers");
    EXPECT_NEAR(p.seconds, 2 * 121 / 60.0, 1e-12);
    EXPECT_NEAR(p.bits_per_second, p.bits / p.seconds, 1e-9);
  }
}

TEST_F(RateDistortionSweepTest, RawFloatsCost32BitsPerValueAndErrAlmostNothing) {
  const auto raw = Select(*points_, "raw-float").front();
  EXPECT_EQ(raw.bits, 2 * 121 * 6 * 32);
  EXPECT_NEAR(raw.bits_per_second, 6 * 32 * 60, 1e-9);
  EXPECT_LT(raw.rms_error_mm, 1e-4);
  EXPECT_NEAR(raw.arrays_per_second, 60, 1e-9);
}

TEST_F(RateDistortionSweepTest, ViaPointsBeatRawFloatsByOrdersOfMagnitudeAndErrorsRiseWithTheBound) {
  const auto via = Select(*points_, "viapoints");
  const double raw_bps = Select(*points_, "raw-float").front().bits_per_second;
  for (std::size_t i = 0; i < via.size(); ++i) {
    EXPECT_LT(via[i].bits_per_second * 30, raw_bps) << via[i].parameter;
    // The bound is on the worst marker's RMS, so the pooled RMS lies below it — when the
    // encoder met it (a failure there is the encoder's, reported through within_bound).
    if (via[i].within_bound) {
      EXPECT_LE(via[i].rms_error_mm, via[i].parameter);
    }
    if (i > 0 && via[i].within_bound && via[i - 1].within_bound) {
      EXPECT_GE(via[i].rms_error_mm, via[i - 1].rms_error_mm) << via[i].parameter;
      EXPECT_LE(via[i].bits, via[i - 1].bits) << via[i].parameter;
    }
  }
  EXPECT_GT(via.back().rms_error_mm, 2 * via.front().rms_error_mm);
  EXPECT_LT(via.back().bits, via.front().bits);
  // At the loosest bound the 7 planted via points per 2 s (or fewer) suffice.
  EXPECT_LE(via.back().arrays_per_second, 7 / (121 / 60.0) + 1e-9);
}

TEST_F(RateDistortionSweepTest, DecimationSpendsTheViaPointBitBudget) {
  const auto via = Select(*points_, "viapoints");
  const auto decimation = Select(*points_, "decimation");
  for (std::size_t i = 0; i < via.size(); ++i) {
    // Within 2 %, or — when one more kept array per input costs more than that, as on these
    // short inputs — within the bits of one kept array per input (the nearest achievable).
    const double arrays = decimation[i].arrays_per_second * decimation[i].seconds;
    const double one_array_each = 2 * decimation[i].bits / arrays;
    EXPECT_NEAR(static_cast<double>(decimation[i].bits), static_cast<double>(via[i].bits),
                std::max(0.02 * via[i].bits, one_array_each))
        << "bound " << via[i].parameter << ", kept rate " << decimation[i].parameter << " Hz";
    EXPECT_GT(decimation[i].parameter, 0);
    EXPECT_LT(decimation[i].parameter, 60);
  }
}

TEST_F(RateDistortionSweepTest, FapBitsFallAndErrorsRiseWithTheStep) {
  const auto fap = Select(*points_, "fap");
  for (std::size_t i = 1; i < fap.size(); ++i) {
    EXPECT_LT(fap[i].bits, fap[i - 1].bits);
    EXPECT_GT(fap[i].rms_error_mm, fap[i - 1].rms_error_mm);
  }
  for (const auto& p : fap) EXPECT_NEAR(p.arrays_per_second, 2 * 51 / p.seconds, 1e-9);  // 25 fps frames
}

TEST_F(RateDistortionSweepTest, ReportsBitsPerSecondAtOneMillimetre) {
  // The figures of the final report; each method must reach 1 mm inside its measured range.
  for (const char* method : {"viapoints", "decimation", "fap"}) {
    const double bps = BitRateAtError(*points_, method, "markers", 1.0);
    const double bps_half = BitRateAtError(*points_, method, "markers", 0.5);
    std::printf("synthetic 2 × 2 s, 2 markers: %-10s %8.1f bps at 1 mm RMS, %8.1f bps at 0.5 mm\n", method, bps,
                bps_half);
  }
  for (const auto& p : *points_)
    std::printf("  %-10s parameter %7.3f: %9.1f bps, RMS %.3f mm, max %.3f mm, %.2f arrays/s%s\n", p.method.c_str(),
                p.parameter, p.bits_per_second, p.rms_error_mm, p.max_error_mm, p.arrays_per_second,
                p.within_bound ? "" : " (bound not met)");
  EXPECT_TRUE(std::isfinite(BitRateAtError(*points_, "viapoints", "markers", 0.5)));
  EXPECT_TRUE(std::isfinite(BitRateAtError(*points_, "fap", "markers", 0.5)));
  EXPECT_TRUE(std::isfinite(BitRateAtError(*points_, "fap", "markers", 1.0)));
}

TEST_F(RateDistortionSweepTest, IsDeterministicAndReportsProgress) {
  int calls = 0;
  SweepOptions options = SmallSweep();
  options.progress = [&](const RateDistortionPoint&) { ++calls; };
  const auto again = SweepRateDistortion(*inputs_, options);
  EXPECT_EQ(calls, 13);
  ASSERT_EQ(again.size(), points_->size());
  for (std::size_t i = 0; i < again.size(); ++i) {
    EXPECT_EQ(again[i].bits, (*points_)[i].bits);
    EXPECT_EQ(again[i].rms_error_mm, (*points_)[i].rms_error_mm);
  }
}

TEST(RateDistortionTest, ViaPointFiguresAreThoseOfTheEncodedStream) {
  // One input: the sweep's decode (Dequantise → spline → markers) must agree with the
  // encoder's own check of the decoded stream, and its bits with the stream's payload.
  const RateDistortionInput in = SyntheticMarkers(8);
  SweepOptions options;
  options.error_bounds = {0.5};
  options.fap_steps = {};
  const auto via = Select(SweepRateDistortion({in}, options), "viapoints").front();
  EncoderOptions encoder;
  encoder.extraction.error_bound = 0.5;
  encoder.extraction.error.channels_per_point = 3;
  encoder.header = in.header;
  const EncodeResult result = EncodeTrajectory(in.channels, 60, 0, encoder);
  StreamSize size;
  EncodeViaPointStream(result.stream, &size);
  EXPECT_EQ(via.bits, size.payload_bits);
  EXPECT_NEAR(via.rms_error_mm, result.decoded_error.rms, 1e-9);
  EXPECT_NEAR(via.max_error_mm, result.decoded_error.max, 1e-9);
  EXPECT_EQ(via.within_bound, result.within_bound);
  EXPECT_NEAR(via.arrays_per_second, result.stream.array_count() / via.seconds, 1e-12);
}

TEST(RateDistortionTest, PoolsErrorsAndBitsOverInputsRatherThanAveragingThem) {
  // Two inputs of different lengths: the pooled RMS weighs every marker-frame equally.
  RateDistortionInput a = SyntheticMarkers(3), b = SyntheticMarkers(4);
  b.channels = b.channels.topRows(61).eval();
  b.reference_markers = b.channels;
  SweepOptions options;
  options.error_bounds = {};
  options.fap_steps = {1.0};
  const auto pa = SweepRateDistortion({a}, options), pb = SweepRateDistortion({b}, options),
             both = SweepRateDistortion({a, b}, options);
  const auto fa = Select(pa, "fap").front(), fb = Select(pb, "fap").front(), f = Select(both, "fap").front();
  EXPECT_EQ(f.bits, fa.bits + fb.bits);
  EXPECT_NEAR(f.seconds, fa.seconds + fb.seconds, 1e-12);
  const double pooled = std::sqrt((121 * fa.rms_error_mm * fa.rms_error_mm + 61 * fb.rms_error_mm * fb.rms_error_mm) / 182);
  EXPECT_NEAR(f.rms_error_mm, pooled, 1e-9);
  EXPECT_EQ(f.max_error_mm, std::max(fa.max_error_mm, fb.max_error_mm));
}

TEST(RateDistortionTest, CoefficientChannelsAreMeasuredAsMarkersThroughTheOutputMap) {
  // Two coefficients driving 2 markers linearly; reference = the mapped coefficients, so
  // raw floats err by float precision only, and FAP steps are mm through the column norms.
  RateDistortionInput in;
  in.rate_hz = 60;
  in.channels.resize(121, 2);
  for (int f = 0; f < 121; ++f) {
    in.channels(f, 0) = std::sin(f / 20.0);
    in.channels(f, 1) = std::cos(f / 13.0);
  }
  in.output_map.resize(6, 2);
  in.output_map << 3, 0, 0, 4, 1, 1, -2, 0, 0, 0, 5, 2;
  in.output_offset = Eigen::VectorXd::LinSpaced(6, 10, 60);
  in.reference_markers = (in.channels * in.output_map.transpose()).rowwise() + in.output_offset.transpose();
  in.header.basis = ChannelBasis::kFaceCoefficients;
  in.header.channel_names = {"c1", "c2"};
  SweepOptions options;
  options.error_bounds = {0.5};
  options.fap_steps = {0.01, 1.0};
  const auto points = SweepRateDistortion({in}, options);
  const auto raw = Select(points, "raw-float").front();
  EXPECT_EQ(raw.basis, "coefficients");
  EXPECT_EQ(raw.bits, 121 * 2 * 32);
  EXPECT_LT(raw.rms_error_mm, 1e-5);
  const auto via = Select(points, "viapoints").front();
  if (via.within_bound) {
    EXPECT_LE(via.rms_error_mm, 0.5);
  }
  const auto fap = Select(points, "fap");
  // Step 0.01 mm-equivalent: quantisation is negligible, the error is 25-fps interpolation.
  EXPECT_LT(fap[0].rms_error_mm, fap[1].rms_error_mm);
  EXPECT_LT(fap[1].max_error_mm, 1.0 + 0.2);  // one step moves the markers ≤ 1 mm in all; ± half a step
}

TEST(RateDistortionTest, BitRateAtErrorInterpolatesLogBitsLinearlyInError) {
  std::vector<RateDistortionPoint> points(4);
  points[0] = Point("viapoints", "markers", 0.5, 400, 0.4);
  points[1] = Point("viapoints", "markers", 1.0, 100, 1.2);
  points[2] = Point("viapoints", "markers", 2.0, 25, 2.0);
  points[3] = Point("fap", "markers", 0.1, 2000, 1.0);
  // 0.8 mm: halfway between 0.4 (400 bps) and 1.2 (100 bps): exp((ln 400 + ln 100)/2) = 200.
  EXPECT_NEAR(BitRateAtError(points, "viapoints", "markers", 0.8), 200, 1e-9);
  // 1.6 mm: halfway between 100 and 25 → 50.
  EXPECT_NEAR(BitRateAtError(points, "viapoints", "markers", 1.6), 50, 1e-9);
  // A quarter of the way from 0.4 to 1.2: 400^(3/4) · 100^(1/4) = 400 / 2^(1/2).
  EXPECT_NEAR(BitRateAtError(points, "viapoints", "markers", 0.6), 400 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(BitRateAtError(points, "viapoints", "markers", 1.2), 100, 1e-9);
  EXPECT_NEAR(BitRateAtError(points, "fap", "markers", 1.0), 2000, 1e-9);
  EXPECT_TRUE(std::isnan(BitRateAtError(points, "viapoints", "markers", 0.3)));
  EXPECT_TRUE(std::isnan(BitRateAtError(points, "viapoints", "markers", 2.5)));
  EXPECT_TRUE(std::isnan(BitRateAtError(points, "fap", "markers", 0.9)));
  EXPECT_TRUE(std::isnan(BitRateAtError(points, "viapoints", "coefficients", 1.0)));
  EXPECT_TRUE(std::isnan(BitRateAtError(points, "decimation", "markers", 1.0)));
}

TEST(RateDistortionTest, CsvReadsBackWithEveryNumber) {
  const fs::path dir = fs::temp_directory_path() / ("viaface_rd_csv_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<RateDistortionPoint> points(2);
  points[0] = Point("viapoints", "markers", 1.0, 87.654321, 0.61234567, 1.9, 6.5, 1771, 20.2);
  points[1] = Point("raw-float", "coefficients", 0.0, 13440, 1e-7, 3e-7, 60, 271488, 20.2);
  points[0].within_bound = false;
  const fs::path path = dir / "rd.csv";
  WriteRateDistortionCsv(path, points);
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "method,basis,parameter,bits_per_second,rms_error_mm,max_error_mm,arrays_per_second,bits,seconds,"
            "within_bound");
  for (const auto& p : points) {
    ASSERT_TRUE(std::getline(in, line));
    std::stringstream row(line);
    std::vector<std::string> cells;
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    ASSERT_EQ(cells.size(), 10u) << line;
    EXPECT_EQ(cells[0], p.method);
    EXPECT_EQ(cells[1], p.basis);
    EXPECT_DOUBLE_EQ(std::stod(cells[2]), p.parameter);
    EXPECT_NEAR(std::stod(cells[3]), p.bits_per_second, 1e-9 * p.bits_per_second);
    EXPECT_NEAR(std::stod(cells[4]), p.rms_error_mm, 1e-9 * p.rms_error_mm);
    EXPECT_NEAR(std::stod(cells[5]), p.max_error_mm, 1e-9 * p.max_error_mm);
    EXPECT_NEAR(std::stod(cells[6]), p.arrays_per_second, 1e-9 * p.arrays_per_second);
    EXPECT_EQ(std::stoll(cells[7]), p.bits);
    EXPECT_DOUBLE_EQ(std::stod(cells[8]), p.seconds);
    EXPECT_EQ(cells[9], p.within_bound ? "1" : "0");
  }
  EXPECT_FALSE(std::getline(in, line));
  // Atomic: a folder that does not exist leaves nothing behind and throws.
  EXPECT_ANY_THROW(WriteRateDistortionCsv(dir / "missing" / "rd.csv", points));
  std::size_t files = std::distance(fs::directory_iterator(dir), fs::directory_iterator());
  EXPECT_EQ(files, 1u);
  fs::remove_all(dir);
}

TEST(RateDistortionTest, MismatchedInputsAreRefused) {
  RateDistortionInput in = SyntheticMarkers(5);
  in.reference_markers = in.reference_markers.leftCols(3).eval();
  EXPECT_THROW(SweepRateDistortion({in}), std::invalid_argument);
  EXPECT_THROW(SweepRateDistortion({}), std::invalid_argument);
  RateDistortionInput coefficients = SyntheticMarkers(6);
  coefficients.header.basis = ChannelBasis::kFaceCoefficients;
  EXPECT_THROW(SweepRateDistortion({SyntheticMarkers(7), coefficients}), std::invalid_argument);
}

}  // namespace
}  // namespace viaface::codex
