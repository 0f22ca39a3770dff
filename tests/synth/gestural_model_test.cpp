#include "viaface/synth/gestural_model.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "test_assets.h"
#include "viaface/base/error.h"
#include "viaface/face/builtin_head.h"
#include "viaface/synth/corpus_simulation.h"

namespace viaface::synth {
namespace {

const face::FaceModel& Model() {
  static const face::FaceModel model = face::FaceModel::Build(face::MakeBuiltinHeadSource());
  return model;
}

std::vector<frontend::PhoneSegment> Timed(const std::vector<std::pair<std::string, double>>& phones) {
  std::vector<frontend::PhoneSegment> out;
  double t = 0;
  for (const auto& [phone, duration] : phones) {
    out.push_back({phone, t, t + duration});
    t += duration;
  }
  return out;
}

TEST(GesturalModel, DefaultTableIsTheDataFile) {
  const std::filesystem::path file = DefaultScriptDir() / "gesture_targets.txt";
  const GestureTable from_file = ReadGestureTable(file);
  const GestureTable built_in = DefaultGestureTable();
  ASSERT_EQ(from_file.targets.size(), built_in.targets.size());
  for (const auto& [phone, target] : from_file.targets) {
    ASSERT_TRUE(built_in.targets.count(phone)) << phone;
    EXPECT_EQ(built_in.targets.at(phone).posture_weights, target.posture_weights) << phone;
    EXPECT_EQ(built_in.targets.at(phone).dominance, target.dominance) << phone;
    EXPECT_EQ(built_in.targets.at(phone).bilabial, target.bilabial) << phone;
  }
  EXPECT_TRUE(built_in.Find("p").bilabial && built_in.Find("b").bilabial && built_in.Find("m").bilabial);
  EXPECT_FALSE(built_in.Find("f").bilabial);
}

TEST(GesturalModel, TableReaderNamesTheLineOfABadPosture) {
  const auto dir = testing::ScratchDir("gesture-table");
  std::ofstream(dir / "t.txt") << "# ok\npau 0.4 0 relaxed=1\nxx 1 0 smile=1\n";
  try {
    ReadGestureTable(dir / "t.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("smile"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(GesturalModel, WeightsSumToOneAndSettleOnAHeldTarget) {
  const auto phones = Timed({{"pau", 0.2}, {"aa", 1.0}, {"pau", 0.2}});
  const Eigen::MatrixXd w = GesturePostureWeights(Model().posture_names(), DefaultGestureTable(), phones);
  ASSERT_EQ(w.rows(), 84);  // 1.4 s at 60 Hz
  for (int f = 0; f < w.rows(); ++f) EXPECT_NEAR(w.row(f).sum(), 1.0, 1e-9) << f;
  // Mid-vowel: a=0.7, open=0.3 (table), reached to within 1e-3 after ~0.5 s at τ = 22 ms.
  const int mid = 42;
  EXPECT_NEAR(w(mid, 0), 0.7, 1e-3);
  EXPECT_NEAR(w(mid, 5), 0.3, 1e-3);
  EXPECT_NEAR(w(0, 6), 1.0, 1e-6);  // starts at rest on the relaxed pause target
}

TEST(GesturalModel, CriticallyDampedGestureApproachesWithoutOvershoot) {
  GesturalModelOptions options;
  options.overlap_s = 1e-3;  // a near step in the target
  const auto phones = Timed({{"pau", 0.3}, {"iy", 0.6}});
  const Eigen::MatrixXd w = GesturePostureWeights(Model().posture_names(), DefaultGestureTable(), phones, options);
  for (int f = 1; f < w.rows(); ++f) {
    EXPECT_GE(w(f, 1), w(f - 1, 1) - 1e-12) << f;  // "i" weight rises monotonically …
    EXPECT_LE(w(f, 1), 1.0 + 1e-12) << f;          // … and never overshoots
  }
  // Critically damped step response 1 − (1 + t/τ) e^{−t/τ} at t = 50 ms after onset.
  const double tau = options.time_constant_s, t = 21.0 / 60.0 - 0.3;
  EXPECT_NEAR(w(21, 1), 1.0 - (1.0 + t / tau) * std::exp(-t / tau), 0.02);
}

TEST(GesturalModel, BilabialClosureIsEnforcedEvenInFastSpeech) {
  // Very short /b/ and /p/ between open vowels: the dynamics alone cannot close the lips.
  const auto phones = Timed({{"pau", 0.2}, {"aa", 0.15}, {"b", 0.03}, {"aa", 0.15}, {"p", 0.035},
                             {"aa", 0.15}, {"m", 0.05}, {"aa", 0.2}, {"pau", 0.2}});
  GestureSummary summary;
  const corpus::MarkerTrack track = AnimateGestures(Model(), DefaultGestureTable(), phones, {}, {}, &summary);
  EXPECT_EQ(summary.bilabial_phones, 3);
  EXPECT_GE(summary.closures_fixed, 1);
  EXPECT_LE(summary.max_closure_error_mm, GesturalModelOptions{}.closure_tolerance_mm + 1e-9);
  const Eigen::VectorXd aperture = LipAperture(track);
  // Closed-posture aperture, for reference.
  const int relaxed = 6;
  const corpus::MarkerTrack rest = AnimateGestures(Model(), DefaultGestureTable(), Timed({{"pau", 0.5}}));
  const double closed_mm = LipAperture(rest)[10];
  for (const frontend::PhoneSegment& p : phones) {
    if (p.phone != "b" && p.phone != "p" && p.phone != "m") continue;
    double smallest = 1e9;
    for (int f = 0; f < track.frame_count(); ++f) {
      const double t = f / 60.0;
      if (t >= p.start_s - 1.0 / 120 && t <= p.end_s + 1.0 / 120) smallest = std::min(smallest, aperture[f]);
    }
    EXPECT_LE(smallest, closed_mm + 1.5) << p.phone << " at " << p.start_s;
  }
  // The open vowels really are open: far larger aperture than the closures.
  EXPECT_GT(aperture[static_cast<int>(0.27 * 60)], closed_mm + 5.0);
  (void)relaxed;
}

TEST(GesturalModel, SpeakerVariationShiftsTheTargets) {
  const auto phones = Timed({{"pau", 0.2}, {"iy", 0.5}, {"pau", 0.2}});
  GestureVariation variation;
  Eigen::VectorXd offset = Eigen::VectorXd::Zero(8);
  offset[1] = -0.1;
  offset[3] = 0.1;  // less i, more e
  variation.target_offsets["iy"] = offset;
  const Eigen::MatrixXd plain = GesturePostureWeights(Model().posture_names(), DefaultGestureTable(), phones);
  const Eigen::MatrixXd varied =
      GesturePostureWeights(Model().posture_names(), DefaultGestureTable(), phones, {}, variation);
  EXPECT_NEAR(plain(27, 1) - varied(27, 1), 0.1, 1e-3);
  EXPECT_NEAR(varied(27, 3), 0.1, 1e-3);
}

}  // namespace
}  // namespace viaface::synth
