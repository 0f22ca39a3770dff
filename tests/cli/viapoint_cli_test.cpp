// End-to-end: viaface viapoint encode | decode | info | sweep and animate --viapoints, on a track
// of the built-in face moving through its postures (with head sway and noise), checked as a user
// would check them: the bits info reports, the decoded markers, the CSV and SVG, the movie.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>

#include "cli_fixture.h"
#include "run_viaface.h"
#include "test_assets.h"
#include "viaface/codex/via_point_extraction.h"
#include "viaface/corpus/marker_csv.h"
#include "viaface/corpus/marker_file.h"
#include "viaface/corpus/track_resampling.h"
#include "viaface/face/face_catalog.h"
#include "viaface/render/movie_writer.h"
#include "viaface/synth/viapoint_coding.h"

namespace fs = std::filesystem;

namespace {

using viaface::testing::Quote;
using viaface::testing::RunViaface;
using viaface::testing::RunViafaceOrThrow;

constexpr double kSeconds = 1.8;  // the posture sequence below

std::string Contents(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

long long Number(const std::string& text, const std::string& pattern) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(pattern))) return -1;
  return std::stoll(m[1]);
}

// The posed markers (with head sway and noise), a fixture.
std::unique_ptr<viaface::testing::CliFixture> NewFixture() {
  return std::make_unique<viaface::testing::CliFixture>("viapoint-cli", [](const fs::path& folder) {
    RunViafaceOrThrow("face pose --face builtin --sequence relaxed:0.4,open:0.6,relaxed:0.4,a:0.4 "
                      "--head-sway 3 --head-sway-mm 4 --noise 0.05 -o " +
                      Quote(folder / "posed.csv"));
  });
}

TEST(MakeFixtures, ViaPointCliMarkers) {
  const auto made = NewFixture();
  EXPECT_TRUE(fs::is_regular_file(made->FixtureDir() / "posed.csv"));
}

class ViaPointCliTest : public viaface::testing::CliSuite<NewFixture> {
 protected:
  static fs::path Markers() { return Fixture().FixtureDir() / "posed.csv"; }
};

TEST_F(ViaPointCliTest, EncodeThenInfoReportTheSameBits) {
  const fs::path vpt = Dir() / "info.vpt";
  const auto encode = RunViaface("viapoint encode " + Quote(Markers()) + " -o " + Quote(vpt) + " --error 1.0 --face builtin");
  ASSERT_EQ(encode.exit_code, 0) << encode.output;
  const long long bits = Number(encode.output, R"((\d+) bits \(\+)");
  const long long arrays = Number(encode.output, R"((\d+) arrays)");
  ASSERT_GT(bits, 0) << encode.output;
  ASSERT_GT(arrays, 1) << encode.output;

  const auto info = RunViaface("viapoint info " + Quote(vpt) + " --json");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  const auto j = nlohmann::json::parse(info.output);
  EXPECT_EQ(j["payload_bits"].get<long long>(), bits);
  EXPECT_EQ(j["arrays"].get<long long>(), arrays);
  EXPECT_EQ(j["basis"], "markers");
  EXPECT_EQ(j["channels"], 54);
  EXPECT_NEAR(j["duration_s"].get<double>(), kSeconds, 1e-9);
  EXPECT_NEAR(j["bits_per_second"].get<double>(), bits / kSeconds, 1e-6);
  // The file holds the header and the payload: at least that many bytes, plus magic and CRC.
  EXPECT_GE(static_cast<long long>(fs::file_size(vpt)) * 8, j["total_bits"].get<long long>());

  const auto text = RunViaface("viapoint info " + Quote(vpt));
  ASSERT_EQ(text.exit_code, 0) << text.output;
  EXPECT_EQ(Number(text.output, R"(payload bits:\s+(\d+))"), bits) << text.output;
}

TEST_F(ViaPointCliTest, DecodedMarkersHaveTheFramesAndLieWithinTheBoundOfTheInput) {
  for (const std::string basis : {"markers", "coefficients"}) {
    SCOPED_TRACE(basis);
    const fs::path vpt = Dir() / ("decode-" + basis + ".vpt"), csv = Dir() / ("decoded-" + basis + ".csv");
    const double bound = 0.5;
    const auto encode = RunViaface("viapoint encode " + Quote(Markers()) + " -o " + Quote(vpt) +
                                   " --error 0.5 --face builtin --basis " + basis);
    ASSERT_EQ(encode.exit_code, 0) << encode.output;
    const auto decode = RunViaface("viapoint decode " + Quote(vpt) + " -o " + Quote(csv) + " --rate 60");
    ASSERT_EQ(decode.exit_code, 0) << decode.output;
    const auto decoded = viaface::corpus::ReadMarkerCsv(csv);
    EXPECT_EQ(decoded.frame_count(), static_cast<int>(std::lround(kSeconds * 60)));
    ASSERT_EQ(decoded.marker_count(), 18);
    EXPECT_GE(decoded.IndexOf("LIP_UPPER"), 0);
    EXPECT_GE(decoded.IndexOf("MOUTH_CORNER_L"), 0);
    EXPECT_TRUE(decoded.IndicesWithRole(viaface::corpus::MarkerRole::kHead).empty());

    // Against the input's face markers with the head motion removed, in the model's frame.
    const auto model = viaface::face::FaceModel::Load(viaface::face::ResolveFaceModel("builtin"));
    viaface::synth::ViaPointChannelOptions options;
    options.model = &model;
    const auto reference = viaface::synth::ChannelsFromTrack(viaface::corpus::ReadMarkerCsv(Markers()), "posed", options);
    ASSERT_EQ(reference.marker_names.size(), 18u);
    Eigen::MatrixXd ordered(decoded.frame_count(), 54);
    for (int m = 0; m < 18; ++m)
      ordered.middleCols(3 * m, 3) = decoded.positions.middleCols(3 * decoded.IndexOf(reference.marker_names[m]), 3);
    const auto error = viaface::codex::MeasureTrackError(ordered, reference.reference_markers, {});
    if (basis == "markers") {
      // The bound holds on every marker (the CSV's 4 decimals add at most 0.0001 mm).
      EXPECT_LE(error.per_point_rms.maxCoeff(), bound + 1e-3);
    } else {
      // Coefficients: the bound holds against the face model's image of the markers; the
      // measured markers add the 0.05 mm noise the model cannot follow.
      EXPECT_LE(error.per_point_rms.maxCoeff(), bound + 0.1);
    }
  }
}

TEST_F(ViaPointCliTest, ATruncatedStreamFailsWithOneLineNamingTheFile) {
  const fs::path vpt = Dir() / "whole.vpt", cut = Dir() / "cut.vpt", out = Dir() / "cut.csv";
  ASSERT_EQ(RunViaface("viapoint encode " + Quote(Markers()) + " -o " + Quote(vpt) + " --face builtin").exit_code, 0);
  const std::string bytes = Contents(vpt);
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() * 2 / 3);
  for (const std::string command : {"viapoint info ", "viapoint decode "}) {
    const auto run = RunViaface(command + Quote(cut) + (command == "viapoint decode " ? " -o " + Quote(out) : ""));
    EXPECT_EQ(run.exit_code, 1) << run.output;
    EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
    EXPECT_NE(run.output.find("viaface: error: " + cut.string()), std::string::npos) << run.output;
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(ViaPointCliTest, AFailedRunLeavesAnExistingOutputUntouched) {
  const fs::path out = Dir() / "kept.vpt", bad = Dir() / "bad.csv";
  std::ofstream(out) << "precious";
  std::ofstream(bad) << "time_s,A.x,A.y,A.z\n0,1,2,3\n0.1,1,nan,3\n";
  const auto run = RunViaface("viapoint encode " + Quote(bad) + " -o " + Quote(out));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_EQ(Contents(out), "precious");
}

TEST_F(ViaPointCliTest, SweepWritesEveryMethodToTheCsvAndLabelsTheSeriesInTheSvg) {
  const fs::path csv = Dir() / "rd.csv", svg = Dir() / "rd.svg";
  const auto run = RunViaface("viapoint sweep " + Quote(Markers()) + " --face builtin --bounds 1,2 --no-refine --csv " +
                              Quote(csv) + " --plot " + Quote(svg));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string table = Contents(csv);
  for (const std::string basis : {"markers", "coefficients"})
    for (const std::string method : {"viapoints", "raw-float", "decimation", "fap"}) {
      const std::regex row("(^|\n)" + method + "," + basis + ",");
      EXPECT_TRUE(std::regex_search(table, row)) << method << " " << basis << "\n" << table;
    }
  const std::string plot = Contents(svg);
  EXPECT_EQ(plot.rfind("<?xml", 0) == 0 || plot.rfind("<svg", 0) == 0, true) << plot.substr(0, 80);
  for (const std::string label : {"via points (markers)", "via points (coefficients)", "raw 32-bit floats (markers)",
                                  "uniform decimation (markers)", "FAP-style prediction (coefficients)", "100 bps"})
    EXPECT_NE(plot.find(label), std::string::npos) << label;
  // The summary names each method's rate at 1 mm.
  EXPECT_NE(run.output.find("at 1 mm"), std::string::npos) << run.output;
}

TEST_F(ViaPointCliTest, AnimateViaPointsWritesAMovieAsLongAsTheStream) {
  const fs::path vpt = Dir() / "movie.vpt", movie = Dir() / "decoded.mp4";
  ASSERT_EQ(RunViaface("viapoint encode " + Quote(Markers()) + " -o " + Quote(vpt) +
                       " --face builtin --basis coefficients")
                .exit_code,
            0);
  // No --face: a coefficient stream brings its own; no --audio: a silent movie.
  const auto run = RunViaface("animate --viapoints " + Quote(vpt) + " --size 160x120 -o " + Quote(movie));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto info = viaface::render::ProbeMovie(movie);
  EXPECT_TRUE(info.has_video);
  EXPECT_FALSE(info.has_audio);
  EXPECT_NEAR(info.fps, 60.0, 1e-6);
  EXPECT_EQ(info.video_frames, static_cast<int>(std::lround(kSeconds * 60)));
  EXPECT_NEAR(info.video_duration_s, kSeconds, 1.0 / 60);
  // A stream of one face refused by another (same postures, 5 components: another fingerprint).
  const fs::path five = Dir() / "five.vfm";
  ASSERT_EQ(RunViaface("face build --builtin --components 5 -o " + Quote(five)).exit_code, 0);
  const auto other = RunViaface("animate --viapoints " + Quote(vpt) + " --face " + Quote(five) +
                                " --size 160x120 -o " + Quote(Dir() / "other.mp4"));
  EXPECT_EQ(other.exit_code, 1) << other.output;
  EXPECT_NE(other.output.find("fingerprint"), std::string::npos) << other.output;
  EXPECT_FALSE(fs::exists(Dir() / "other.mp4"));
}

TEST_F(ViaPointCliTest, BadUsageExitsWithTwo) {
  EXPECT_EQ(RunViaface("viapoint encode " + Quote(Markers())).exit_code, 2);  // no -o
  EXPECT_EQ(RunViaface("viapoint encode " + Quote(Markers()) + " -o x.vpt --basis pixels").exit_code, 2);
  EXPECT_EQ(RunViaface("viapoint encode " + Quote(Markers()) + " -o x.vpt --measure mean").exit_code, 2);
  EXPECT_EQ(RunViaface("viapoint encode " + Quote(Markers()) + " -o x.vpt --basis coefficients --face none").exit_code, 2);
  EXPECT_EQ(RunViaface("viapoint sweep " + Quote(Markers()) + " --bounds 1").exit_code, 2);  // no output asked for
  EXPECT_EQ(RunViaface("animate --viapoints a.vpt --markers b.csv -o c.mp4").exit_code, 2);
  EXPECT_EQ(RunViaface("viapoint").exit_code, 2);
  const auto help = RunViaface("viapoint sweep --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("Example:"), std::string::npos) << help.output;
}

// The lip and jaw coils of the real MOCHA-TIMIT utterance, marker basis (no face model has its coils).
TEST(ViaPointCliDataTest, MochaLipAndJawCoilsDecodeWithinTheBound) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const fs::path ema = assets / "mocha-timit-sample" / "fsew0_001.ema";
  ASSERT_TRUE(fs::exists(ema));
  const fs::path dir = viaface::testing::ScratchDir("viapoint-mocha");
  const fs::path vpt = dir / "mocha.vpt", csv = dir / "mocha.csv";
  const auto encode = RunViaface("viapoint encode " + Quote(ema) + " -o " + Quote(vpt) +
                                 " --markers UL,LL,LI --resample 60 --error 0.5 --face none");
  ASSERT_EQ(encode.exit_code, 0) << encode.output;
  const auto decode = RunViaface("viapoint decode " + Quote(vpt) + " -o " + Quote(csv));
  ASSERT_EQ(decode.exit_code, 0) << decode.output;
  const auto decoded = viaface::corpus::ReadMarkerCsv(csv);
  ASSERT_EQ(decoded.marker_count(), 3);
  EXPECT_EQ(decoded.markers[0].name, "UL");

  viaface::synth::ViaPointChannelOptions options;
  options.markers = {"UL", "LL", "LI"};
  auto track = viaface::corpus::ReadMarkerFile(ema);
  const auto reference = viaface::synth::ChannelsFromTrack(
      viaface::corpus::ResampleTrack(track, 60.0), ema.string(), options);
  ASSERT_EQ(decoded.frame_count(), reference.frame_count());
  const auto error = viaface::codex::MeasureTrackError(decoded.positions, reference.reference_markers, {});
  EXPECT_LE(error.per_point_rms.maxCoeff(), 0.5 + 1e-3);
  // The lower lip moves by centimetres in this sentence: the bound is not met by a constant.
  EXPECT_GT((reference.reference_markers.col(3 * 1 + 1).maxCoeff() - reference.reference_markers.col(4).minCoeff()), 5.0);
  fs::remove_all(dir);
}

}  // namespace
