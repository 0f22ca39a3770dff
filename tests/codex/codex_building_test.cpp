// Building a codex: a planted codex (channels that are a minimum-jerk spline through known via
// points come back within the bound), neutral markers from the pauses, the same bytes for any
// thread count, phone names normalised, label gaps filled, bad labels refused.
#include "viaface/codex/codex_building.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "viaface/base/error.h"
#include "viaface/codex/codex_file.h"
#include "viaface/codex/min_jerk_spline.h"

namespace viaface::codex {
namespace {

constexpr double kRate = 60.0;

/// Channels F × C sampled at 60 Hz from the minimum-jerk spline through `via` (from its first to
/// its last via point).
Eigen::MatrixXd SampleSpline(const ViaPointArrays& via) {
  const MinJerkSpline spline(via);
  const int frames = static_cast<int>(std::lround((via.times.back() - via.times.front()) * kRate)) + 1;
  return spline.Sample(kRate, via.times.front(), frames);
}

ViaPointArrays Planted(int channels, int seed) {
  ViaPointArrays via;
  via.times = {0.0, 0.25, 0.6, 0.9, 1.3, 1.6};
  via.positions.resize(6, channels);
  for (int i = 0; i < 6; ++i) {
    for (int c = 0; c < channels; ++c) via.positions(i, c) = 5.0 * std::sin(1.7 * i + 0.9 * c + 0.37 * seed) + c;
  }
  return via;
}

TrainingUtterance Utterance(const std::string& id, const ViaPointArrays& via, std::vector<TrainingPhone> phones) {
  TrainingUtterance u;
  u.id = id;
  u.text = "text " + id;
  u.channels = SampleSpline(via);
  u.rate_hz = kRate;
  u.start_time_s = via.times.front();
  u.phones = std::move(phones);
  return u;
}

std::vector<TrainingPhone> Labels() {
  return {{"sil", 0.0, 0.2}, {"B", 0.2, 0.5}, {"AA1", 0.5, 1.1}, {"SIL", 1.1, 1.6}};
}

CodexChannels MarkerChannels() {
  CodexChannels ch;
  ch.basis = ChannelBasis::kMarkers;
  ch.model_name = "one marker";
  ch.channel_names = {"LIP_LOWER.x", "LIP_LOWER.y", "LIP_LOWER.z"};
  ch.marker_names = {"LIP_LOWER"};
  return ch;
}

CodexChannels CoefficientChannels() {
  CodexChannels ch;
  ch.basis = ChannelBasis::kFaceCoefficients;
  ch.model_name = "two coefficients";
  ch.channel_names = {"c1", "c2"};
  ch.marker_names = {"LIP_LOWER"};
  ch.output_map.resize(3, 2);
  ch.output_map << 1.0, 0.5, -0.3, 2.0, 0.2, 0.1;
  ch.output_offset = Eigen::Vector3d(0.0, -30.0, 90.0);
  return ch;
}

/// Worst-marker RMS (mm) of the codex utterance's spline against the channels, through the map.
double SplineError(const CodexUtterance& u, const TrainingUtterance& source, const CodexChannels& ch) {
  const Eigen::MatrixXd fit =
      MinJerkSpline(u.via).Sample(kRate, source.start_time_s, static_cast<int>(source.channels.rows()));
  ErrorSpec spec;
  spec.output_map = ch.output_map;
  return MeasureTrackError(fit, source.channels, spec).worst;
}

TEST(CodexBuildingTest, APlantedSplineComesBackWithinTheBound) {
  const ViaPointArrays planted = Planted(3, 0);
  const TrainingUtterance u = Utterance("planted", planted, Labels());
  CodexBuildOptions options;
  options.error_bound_mm = 0.05;
  CodexBuildSummary summary;
  const Codex codex = BuildCodex(
      1, [&](int) { return u; }, MarkerChannels(), {}, {}, options, &summary);
  ASSERT_EQ(codex.utterances().size(), 1u);
  const CodexUtterance& got = codex.utterances()[0];
  EXPECT_LE(SplineError(got, u, codex.channels()), 0.05);
  EXPECT_LE(summary.worst_error_mm, 0.05);
  EXPECT_GT(summary.worst_error_mm, 0.0);
  // The motion has 6 via points; greedy extraction on the 60 Hz grid finds about as many.
  EXPECT_GE(got.via.via_point_count(), 4);
  EXPECT_LE(got.via.via_point_count(), 9);
  EXPECT_EQ(got.via.times.front(), 0.0);
  EXPECT_NEAR(got.via.times.back(), 1.6, 1e-12);
  EXPECT_EQ(summary.via_points, got.via.via_point_count());
  EXPECT_NEAR(summary.seconds_of_speech, 1.6, 1e-12);
  EXPECT_EQ(summary.utterances, 1);
  EXPECT_EQ(summary.skipped, 0);
  EXPECT_EQ(codex.channels().rate_hz, kRate);
  EXPECT_EQ(codex.channels().error_bound_mm, 0.05);
  // Phones: the sorted set, names normalised.
  EXPECT_EQ(codex.phones(), (std::vector<std::string>{"aa", "b", "pau"}));
  ASSERT_EQ(got.phones.size(), 4u);
  EXPECT_EQ(codex.phones()[got.phones[1].phone], "b");
  EXPECT_EQ(got.phones[2].start_s, 0.5);
  // A looser bound needs fewer via points.
  options.error_bound_mm = 2.0;
  const Codex loose = BuildCodex(
      1, [&](int) { return u; }, MarkerChannels(), {}, {}, options);
  EXPECT_LT(loose.utterances()[0].via.via_point_count(), got.via.via_point_count());
  EXPECT_LE(SplineError(loose.utterances()[0], u, loose.channels()), 2.0);
}

TEST(CodexBuildingTest, TheBoundHoldsThroughTheOutputMapAndNeutralMarkersAreThePauseMean) {
  TrainingUtterance u = Utterance("coeffs", Planted(2, 3), Labels());
  u.channels(3, 1) = NAN;  // a gap inside the first pause: that frame is left out of the mean
  const CodexChannels ch = CoefficientChannels();
  CodexBuildOptions options;
  options.error_bound_mm = 0.1;
  const Codex codex = BuildCodex(
      1, [&](int) { return u; }, ch, {}, {}, options);
  EXPECT_LE(SplineError(codex.utterances()[0], u, ch), 0.1);
  // Expected: frames at t in [0, 0.2) and [1.1, 1.6] (the last frame is inside the last pause).
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int frames = 0;
  for (int f = 0; f < u.channels.rows(); ++f) {
    const double t = f / kRate;
    if (f == 3 || (t >= 0.2 && t < 1.1)) continue;
    sum += ch.output_offset + ch.output_map * u.channels.row(f).transpose();
    ++frames;
  }
  EXPECT_EQ(frames, 11 + 31);
  ASSERT_EQ(codex.channels().neutral_markers.size(), 3);
  EXPECT_LT((codex.channels().neutral_markers - sum / frames).norm(), 1e-9);
  // Given neutral markers are kept.
  CodexChannels given = ch;
  given.neutral_markers = Eigen::Vector3d(1, 2, 3);
  EXPECT_EQ(BuildCodex(
                1, [&](int) { return u; }, given, {}, {}, options)
                .channels()
                .neutral_markers,
            Eigen::Vector3d(1, 2, 3));
}

TEST(CodexBuildingTest, OutputIsByteIdenticalForAnyThreadCount) {
  std::vector<TrainingUtterance> corpus;
  for (int i = 0; i < 7; ++i) {
    std::vector<TrainingPhone> labels = Labels();
    labels[2].phone = i % 2 ? "iy" : "aa";
    corpus.push_back(Utterance(std::string("u").append(std::to_string(i)), Planted(2, i), labels));
  }
  corpus[4].phones.clear();  // skipped, noted
  auto build = [&](int threads, std::vector<int>* calls) {
    CodexBuildOptions options;
    options.error_bound_mm = 0.2;
    options.threads = threads;
    options.progress = [&](int done, int total) {
      EXPECT_EQ(total, 7);
      if (calls) calls->push_back(done);
    };
    CodexBuildSummary summary;
    CodexProvenance provenance;
    provenance.corpus_kind = "simulated";
    const Codex codex = BuildCodex(
        7, [&](int i) { return corpus[i]; }, CoefficientChannels(), {}, provenance, options, &summary);
    EXPECT_EQ(summary.utterances, 6);
    EXPECT_EQ(summary.skipped, 1);
    EXPECT_EQ(summary.notes, (std::vector<std::string>{"u4: no phone labels"}));
    return EncodeCodex(codex);
  };
  std::vector<int> calls;
  const auto one = build(1, &calls);
  EXPECT_EQ(calls, (std::vector<int>{1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(build(2, nullptr), one);
  EXPECT_EQ(build(3, nullptr), one);
}

TEST(CodexBuildingTest, PhoneNamesAreNormalised) {
  EXPECT_EQ(NormalisePhoneName("AA1"), "aa");
  EXPECT_EQ(NormalisePhoneName("eh0"), "eh");
  EXPECT_EQ(NormalisePhoneName("sil"), "pau");
  EXPECT_EQ(NormalisePhoneName("SP"), "pau");
  EXPECT_EQ(NormalisePhoneName("h#"), "pau");
  EXPECT_EQ(NormalisePhoneName(""), "pau");
  EXPECT_EQ(NormalisePhoneName(" "), "pau");
  EXPECT_EQ(NormalisePhoneName("#"), "pau");
  EXPECT_EQ(NormalisePhoneName(" aa "), "aa");
  EXPECT_EQ(NormalisePhoneName("a:"), "a:");
  EXPECT_EQ(NormalisePhoneName("N"), "N");
  EXPECT_EQ(NormalisePhoneName("Q"), "Q");
  EXPECT_EQ(NormalisePhoneName("n"), "n");
  EXPECT_EQ(NormalisePhoneName("NG"), "ng");
}

TEST(CodexBuildingTest, UpperCaseUtterancesAreFoldedWholeMixedCaseKeepsTheJapaneseN) {
  const ViaPointArrays via = Planted(2, 1);
  CodexBuildOptions options;
  options.error_bound_mm = 1.0;
  const TrainingUtterance upper =
      Utterance("upper", via, {{"SIL", 0.0, 0.3}, {"N", 0.3, 0.6}, {"AA1", 0.6, 1.2}, {"SIL", 1.2, 1.6}});
  EXPECT_EQ(BuildCodex(
                1, [&](int) { return upper; }, CoefficientChannels(), {}, {}, options)
                .phones(),
            (std::vector<std::string>{"aa", "n", "pau"}));
  const TrainingUtterance mixed = Utterance(
      "mixed", via, {{"pau", 0.0, 0.3}, {"N", 0.3, 0.6}, {"a", 0.6, 1.2}, {"Q", 1.2, 1.4}, {"pau", 1.4, 1.6}});
  EXPECT_EQ(BuildCodex(
                1, [&](int) { return mixed; }, CoefficientChannels(), {}, {}, options)
                .phones(),
            (std::vector<std::string>{"N", "Q", "a", "pau"}));
}

TEST(CodexBuildingTest, GapsBecomePausesAdjacentPausesMergeLabelsAreClipped) {
  // Labels from −0.01 s (within a frame before the first sample) to 1.61 s (after the last);
  // gaps at 0.3–0.4 and 0.6–0.65, then a "sil" that merges with the second gap.
  const TrainingUtterance u =
      Utterance("gaps", Planted(2, 2),
                {{"b", -0.01, 0.3}, {"aa", 0.4, 0.6}, {"sil", 0.65, 0.8}, {"", 0.8, 0.9}, {"iy", 0.9, 1.61}});
  CodexBuildOptions options;
  options.error_bound_mm = 1.0;
  const Codex codex = BuildCodex(
      1, [&](int) { return u; }, CoefficientChannels(), {}, {}, options);
  const CodexUtterance& got = codex.utterances()[0];
  std::vector<std::string> names;
  for (const CodexPhone& p : got.phones) names.push_back(codex.phones()[p.phone]);
  EXPECT_EQ(names, (std::vector<std::string>{"b", "pau", "aa", "pau", "iy"}));
  EXPECT_EQ(got.phones[0].start_s, 0.0);
  EXPECT_EQ(got.phones[1].start_s, 0.3);
  EXPECT_EQ(got.phones[1].end_s, 0.4);
  EXPECT_EQ(got.phones[3].start_s, 0.6);
  EXPECT_EQ(got.phones[3].end_s, 0.9);
  EXPECT_NEAR(got.phones[4].end_s, 1.6, 1e-12);
}

TEST(CodexBuildingTest, PausesRunningPastTheMarkersAreClipped) {
  // A label tier that covers the audio: silence from −0.5 s and to 2.5 s, markers 0–1.6 s.
  const TrainingUtterance u =
      Utterance("long audio", Planted(2, 5), {{"", -0.5, 0.2}, {"b", 0.2, 0.5}, {"aa", 0.5, 1.1}, {"sil", 1.1, 2.5}});
  CodexBuildOptions options;
  options.error_bound_mm = 1.0;
  const Codex codex = BuildCodex(
      1, [&](int) { return u; }, CoefficientChannels(), {}, {}, options);
  const CodexUtterance& got = codex.utterances()[0];
  ASSERT_EQ(got.phones.size(), 4u);
  EXPECT_EQ(got.phones.front().start_s, 0.0);
  EXPECT_NEAR(got.phones.back().end_s, 1.6, 1e-12);
}

/// BuildCodex must refuse the utterance with an InputError naming it.
void ExpectRefused(const TrainingUtterance& u, const CodexChannels& ch, const std::string& cause_part) {
  try {
    BuildCodex(1, [&](int) { return u; }, ch, {}, {}, {});
    ADD_FAILURE() << "accepted; expected " << cause_part;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), u.id) << e.what();
    EXPECT_NE(std::string(e.what()).find(cause_part), std::string::npos) << e.what();
  }
}

TEST(CodexBuildingTest, BadLabelsAndChannelsAreRefusedNamingTheUtterance) {
  const ViaPointArrays via = Planted(2, 4);
  const CodexChannels ch = CoefficientChannels();
  ExpectRefused(Utterance("late", via, {{"pau", 0.0, 1.0}, {"aa", 1.0, 1.7}}), ch, "more than one frame outside");
  ExpectRefused(Utterance("early", via, {{"b", -0.05, 1.0}, {"aa", 1.0, 1.6}}), ch, "more than one frame outside");
  ExpectRefused(Utterance("overlap", via, {{"pau", 0.0, 1.0}, {"aa", 0.9, 1.6}}), ch,
                "before the label before it ends");
  ExpectRefused(Utterance("backwards", via, {{"pau", 0.0, 1.0}, {"aa", 1.2, 1.1}}), ch,
                "label 2 'aa' runs from 1.2 to 1.1");
  ExpectRefused(Utterance("wide", Planted(3, 0), Labels()), ch, "has 3 channels, the codex 2");
}

TEST(CodexBuildingTest, NothingToBuildFromIsAnError) {
  TrainingUtterance u = Utterance("empty", Planted(2, 0), {});
  try {
    BuildCodex(1, [&](int) { return u; }, CoefficientChannels(), {}, {}, {});
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("empty: no phone labels"), std::string::npos) << e.what();
  }
}

TEST(CodexBuildingTest, TheSourcesErrorIsTheLowestFailingUtterance) {
  CodexBuildOptions options;
  options.threads = 2;
  options.error_bound_mm = 1.0;
  for (int run = 0; run < 3; ++run) {
    try {
      BuildCodex(
          8,
          [&](int i) -> TrainingUtterance {
            if (i == 3 || i == 6) throw InputError("u" + std::to_string(i), "", "unreadable");
            return Utterance("u" + std::to_string(i), Planted(2, i), Labels());
          },
          CoefficientChannels(), {}, {}, options);
      ADD_FAILURE();
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "u3");
    }
  }
}

}  // namespace
}  // namespace viaface::codex
