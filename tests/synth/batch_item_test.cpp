// One stimulus's pieces with known answers: the phone alignment of an incongruent pair, and the
// face–sound link figure on a planted relation.
#include "viaface/synth/batch_item.h"

#include <gtest/gtest.h>

#include <cmath>

#include "scratch_folder.h"
#include "viaface/base/error.h"
#include "viaface/corpus/labels.h"
#include "viaface/corpus/marker_csv.h"

namespace viaface::synth {
namespace {

namespace fs = std::filesystem;

corpus::Labels Phones(const std::vector<std::pair<std::string, double>>& phones) {
  corpus::Labels labels;
  corpus::LabelTier tier;
  tier.name = "phones";
  double t = 0;
  for (const auto& [phone, duration] : phones) {
    tier.labels.push_back({t, t + duration, phone});
    t += duration;
  }
  labels.end_s = t;
  labels.tiers.push_back(tier);
  return labels;
}

TEST(BatchItemTest, PhoneAlignmentLinesUpPairsAndFallsBackToTheOnset) {
  testing::ScratchFolder scratch("batch-item");
  // /ba/ after 0.30 s of pause, /ga/ after 0.20 s, and g 0.02 s longer than b.
  corpus::WriteLabels(scratch / "ba.TextGrid", Phones({{"pau", 0.30}, {"b", 0.08}, {"aa", 0.25}, {"pau", 0.2}}));
  corpus::WriteLabels(scratch / "ga.TextGrid", Phones({{"pau", 0.20}, {"g", 0.10}, {"aa", 0.25}, {"pau", 0.2}}));
  // Boundaries (start, end) of b vs g: 0.30−0.20, 0.38−0.30; of aa: 0.38−0.30, 0.63−0.55.
  EXPECT_NEAR(PhoneAlignmentShift(scratch / "ba.TextGrid", scratch / "ga.TextGrid"), (0.10 + 0.08 + 0.08 + 0.08) / 4, 1e-9);
  EXPECT_NEAR(PhoneAlignmentShift(scratch / "ga.TextGrid", scratch / "ba.TextGrid"), -(0.10 + 0.08 + 0.08 + 0.08) / 4, 1e-9);
  // Different phone counts: the onsets.
  corpus::WriteLabels(scratch / "bag.TextGrid", Phones({{"sil", 0.45}, {"b", 0.08}, {"ae", 0.2}, {"g", 0.1}}));
  EXPECT_NEAR(PhoneAlignmentShift(scratch / "bag.TextGrid", scratch / "ga.TextGrid"), 0.45 - 0.20, 1e-9);
  corpus::WriteLabels(scratch / "silent.TextGrid", Phones({{"pau", 1.0}}));
  EXPECT_THROW(PhoneAlignmentShift(scratch / "silent.TextGrid", scratch / "ga.TextGrid"), InputError);
}

TEST(BatchItemTest, TheLinkFigureIsOneForLoudnessThatFollowsTheLipsAndMinusOneAgainst) {
  testing::ScratchFolder scratch("batch-link");
  corpus::MarkerTrack track;
  track.rate_hz = 60;
  track.markers = {{"LIP_UPPER", corpus::MarkerRole::kFace}, {"LIP_LOWER", corpus::MarkerRole::kFace}};
  const int frames = 120;
  track.positions.resize(frames, 6);
  std::vector<double> aperture(frames);
  for (int f = 0; f < frames; ++f) {
    aperture[f] = 6 + 5 * std::sin(f * 0.21);
    track.positions.row(f) << 0, 10, 80, 0, 10 - aperture[f], 80;
  }
  corpus::WriteMarkerCsv(scratch / "lips.csv", track);
  corpus::Audio follows, against;
  follows.rate_hz = against.rate_hz = 16000;
  for (int n = 0; n < frames * 16000 / 60; ++n) {
    const int f = n * 60 / 16000;
    const double tone = std::sin(2 * M_PI * 300 * n / 16000.0);
    follows.samples.push_back(float(std::exp(0.2 * aperture[f]) * 0.01 * tone));
    against.samples.push_back(float(std::exp(-0.2 * aperture[f]) * 0.1 * tone));
  }
  EXPECT_GT(AudioFaceLink(follows, scratch / "lips.csv"), 0.97);
  EXPECT_LT(AudioFaceLink(against, scratch / "lips.csv"), -0.97);
  corpus::Audio silence;
  silence.rate_hz = 16000;
  silence.samples.assign(follows.samples.size(), 0.0f);
  EXPECT_TRUE(std::isnan(AudioFaceLink(silence, scratch / "lips.csv")));
}

}  // namespace
}  // namespace viaface::synth
