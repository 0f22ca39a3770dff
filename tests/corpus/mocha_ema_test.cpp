#include "viaface/corpus/mocha_ema.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "test_assets.h"
#include "viaface/base/error.h"

namespace viaface::corpus {
namespace {

namespace fs = std::filesystem;

class MochaEmaTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = viaface::testing::ScratchDir("mocha"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// A synthetic file whose value at column j of row r is 100 × (j + 1) + r: checks the block
// pairing (coil c's x is column c or c + 5 …) and the 0.01 mm unit.
TEST_F(MochaEmaTest, ColumnsPairInBlocksOfFiveAndUnitsAreHundredthsOfAMillimetre) {
  const fs::path path = dir_ / "s.ema";
  {
    std::ofstream stream(path);
    for (int r = 0; r < 3; ++r) {
      stream << r * 0.002 << "\t" << (r == 1 ? 0 : 1) << " ";
      for (int j = 0; j < 20; ++j) stream << " " << 100 * (j + 1) + r;
      stream << "\n";
    }
  }
  const MochaEma ema = ReadMochaEma(path);
  const MarkerTrack& track = ema.track;
  ASSERT_EQ(track.marker_count(), 10);
  ASSERT_EQ(track.frame_count(), 3);
  EXPECT_DOUBLE_EQ(track.rate_hz, 500.0);
  EXPECT_EQ(track.markers[3].name, "LL");
  EXPECT_EQ(track.markers[9].name, "BN");
  EXPECT_EQ(track.IndicesWithRole(MarkerRole::kHead), (std::vector<int>{0, 8, 9}));
  // LL (coil 3): x = column 3, y = column 8 → 400 and 900 hundredths of a mm in row 0.
  EXPECT_TRUE(track.Position(0, 3).isApprox(Eigen::Vector3d(4.0, 9.0, 0.0)));
  // TB (coil 5): x = column 10, y = column 15.
  EXPECT_TRUE(track.Position(2, 5).isApprox(Eigen::Vector3d(11.02, 16.02, 0.0)));
  EXPECT_FALSE(track.IsPresent(1, 0));  // flag 0: the whole row is a gap
  EXPECT_EQ(ema.flags, (std::vector<int>{1, 0, 1}));
}

TEST_F(MochaEmaTest, MalformedRowsNameFileAndLine) {
  const fs::path path = dir_ / "bad.ema";
  std::ofstream(path) << "0.0 1 1 2 3\n";
  try {
    ReadMochaEma(path);
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("bad.ema: line 1: row has 5 numbers, expected 22"), std::string::npos)
        << error.what();
  }
}

// The evidence for the coil order and units, on the real utterance (see mocha_ema.h).
class MochaEmaDataTest : public ::testing::Test {
 protected:
  struct Segment {
    double start_s, end_s;
    std::string phone;
  };

  void Load(const fs::path& assets) {
    const fs::path folder = assets / "mocha-timit-sample";
    ema_ = ReadMochaEma(folder / "fsew0_001.ema");
    std::ifstream labels(folder / "fsew0_001.lab");
    Segment segment;
    while (labels >> segment.start_s >> segment.end_s >> segment.phone) segments_.push_back(segment);
    ASSERT_EQ(segments_.size(), 18u);
  }
  const MarkerTrack& track() const { return ema_.track; }
  int Coil(std::string_view name) const { return track().IndexOf(name); }
  double Distance(int frame, std::string_view a, std::string_view b) const {
    return (track().Position(frame, Coil(a)) - track().Position(frame, Coil(b))).norm();
  }
  // Mean of value(frame) over the frames of segment s.
  template <class F>
  double MeanOver(const Segment& s, F value) const {
    double sum = 0;
    int count = 0;
    for (int f = 0; f < track().frame_count(); ++f) {
      const double t = track().time_of_frame(f);
      if (t >= s.start_s && t < s.end_s) {
        sum += value(f);
        ++count;
      }
    }
    return sum / count;
  }
  double StdDev(int coil, int axis) const {
    const Eigen::VectorXd v = track().positions.col(3 * coil + axis);
    return std::sqrt((v.array() - v.mean()).square().mean());
  }
  // The segment (index) in which value(frame) is smallest, over the speech (not the silences).
  template <class F>
  std::string PhoneAtMinimum(F value) const {
    double best = 1e300;
    std::string phone;
    for (const Segment& s : segments_) {
      if (s.phone == "sil" || s.phone == "breath") continue;
      for (int f = 0; f < track().frame_count(); ++f) {
        const double t = track().time_of_frame(f);
        if (t >= s.start_s && t < s.end_s && value(f) < best) {
          best = value(f);
          phone = s.phone + "@" + std::to_string(s.start_s);
        }
      }
    }
    return phone;
  }

  MochaEma ema_;
  std::vector<Segment> segments_;
};

TEST_F(MochaEmaDataTest, SampleReadsAt500HzInMillimetres) {
  VIAFACE_REQUIRE_ASSETS(assets);
  Load(assets);
  EXPECT_DOUBLE_EQ(track().rate_hz, 500.0);
  EXPECT_EQ(track().frame_count(), 966);
  // Units: read as 0.01 mm, bridge of nose to upper incisor is a face's 40–80 mm.
  const double ui_bn_mm = Distance(0, "UI", "BN");
  EXPECT_GT(ui_bn_mm, 40.0);
  EXPECT_LT(ui_bn_mm, 80.0);
}

TEST_F(MochaEmaDataTest, ReferenceCoilsAreStillAndArticulatorsMove) {
  VIAFACE_REQUIRE_ASSETS(assets);
  Load(assets);
  for (std::string_view reference : {"UI", "REF", "BN"}) {
    EXPECT_LT(StdDev(Coil(reference), 0), 0.7) << reference;
    EXPECT_LT(StdDev(Coil(reference), 1), 0.7) << reference;
  }
  // UI is the origin the data were corrected to.
  EXPECT_LT(track().Position(0, Coil("UI")).norm(), 1.0);
  for (std::string_view articulator : {"LI", "LL", "TT", "TB", "TD"}) {
    EXPECT_GT(std::max(StdDev(Coil(articulator), 0), StdDev(Coil(articulator), 1)), 1.0) << articulator;
  }
  // The jaw (LI) moves vertically more than horizontally; the lower lip more than the upper.
  EXPECT_GT(StdDev(Coil("LI"), 1), StdDev(Coil("LI"), 0));
  EXPECT_GT(StdDev(Coil("LL"), 1), StdDev(Coil("UL"), 1));
}

TEST_F(MochaEmaDataTest, CoilsLieWhereAnatomyPutsThem) {
  VIAFACE_REQUIRE_ASSETS(assets);
  Load(assets);
  auto mean = [&](std::string_view coil, int axis) { return track().positions.col(3 * Coil(coil) + axis).mean(); };
  // Lips in front of the incisors (x grows backwards), upper lip above lower lip, LI below UI.
  EXPECT_LT(mean("UL", 0), mean("UI", 0));
  EXPECT_LT(mean("LL", 0), mean("LI", 0));
  EXPECT_GT(mean("UL", 1), mean("LL", 1));
  EXPECT_LT(mean("LI", 1), mean("UI", 1) - 10.0);
  // Tongue coils front to back, then the velum behind them.
  EXPECT_LT(mean("TT", 0), mean("TB", 0));
  EXPECT_LT(mean("TB", 0), mean("TD", 0));
  EXPECT_LT(mean("TD", 0), mean("V", 0));
  // The velum moves along one line (x–y correlation near ±1).
  const Eigen::VectorXd vx = track().positions.col(3 * Coil("V")).array() - mean("V", 0);
  const Eigen::VectorXd vy = track().positions.col(3 * Coil("V") + 1).array() - mean("V", 1);
  EXPECT_GT(std::abs(vx.dot(vy)) / (vx.norm() * vy.norm()), 0.95);
}

TEST_F(MochaEmaDataTest, LipsAndTongueTipMoveWithThePhoneLabels) {
  VIAFACE_REQUIRE_ASSETS(assets);
  Load(assets);
  // Labiodental /f/ ("for"): the lower lip comes closest to the upper incisor there (or in the
  // vowel just before it, anticipating), closer than in every vowel of the utterance but that one.
  const std::string ll_ui = PhoneAtMinimum([&](int f) { return Distance(f, "LL", "UI"); });
  EXPECT_TRUE(ll_ui == "f@1.110000" || ll_ui == "iy@0.980000") << ll_ui;
  const auto f_segment = *std::find_if(segments_.begin(), segments_.end(), [](const Segment& s) { return s.phone == "f"; });
  const double f_mm = MeanOver(f_segment, [&](int f) { return Distance(f, "LL", "UI"); });
  for (const Segment& s : segments_) {
    if (s.phone == "i" || s.phone == "ii" || s.phone == "uh" || s.phone == "@") {
      EXPECT_LT(f_mm, MeanOver(s, [&](int f) { return Distance(f, "LL", "UI"); })) << s.phone << " at " << s.start_s;
    }
  }
  // /w/ ("was") narrows the lips: aperture below that of the open vowels /i ii uh/.
  const auto w_segment = *std::find_if(segments_.begin(), segments_.end(), [](const Segment& s) { return s.phone == "w"; });
  const double w_mm = MeanOver(w_segment, [&](int f) { return Distance(f, "UL", "LL"); });
  for (const Segment& s : segments_) {
    if (s.phone == "i" || s.phone == "ii" || s.phone == "uh") {
      EXPECT_LT(w_mm, MeanOver(s, [&](int f) { return Distance(f, "UL", "LL"); })) << s.phone;
    }
  }
  // The tongue tip is highest in an alveolar fricative /s z/.
  const std::string tt = PhoneAtMinimum([&](int f) { return -track().Position(f, Coil("TT")).y(); });
  EXPECT_TRUE(tt.rfind("s@", 0) == 0 || tt.rfind("z@", 0) == 0) << tt;
}

}  // namespace
}  // namespace viaface::corpus
