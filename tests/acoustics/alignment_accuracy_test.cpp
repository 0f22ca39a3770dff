// Boundary accuracy of the forced aligner on speech whose boundaries are known: flite reports
// the segment times it synthesised, so they are the reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>

#include "shared_aligner.h"
#include "viaface/acoustics/forced_aligner.h"
#include "viaface/frontend/flite_speech.h"

namespace viaface::acoustics {
namespace {

using testing::SharedAligner;

// Harvard sentences (IEEE 1969 Recommended Practice for Speech Quality Measurements), lists 1–2.
const char* const kSentences[] = {
    "The birch canoe slid on the smooth planks.",       "Glue the sheet to the dark blue background.",
    "It's easy to tell the depth of a well.",           "These days a chicken leg is a rare dish.",
    "Rice is often served in round bowls.",             "The juice of lemons makes fine punch.",
    "The box was thrown beside the parked truck.",      "The hogs were fed chopped corn and garbage.",
    "Four hours of steady work faced us.",              "A large size in stockings is hard to sell.",
    "The boy was there when the sun rose.",             "A rod is used to catch pink salmon.",
    "The source of the huge river is the clear spring.", "Kick the ball straight and follow through.",
    "Help the woman get back to her feet.",             "A pot of tea helps to pass the evening.",
    "Smoky fires lack flame and heat.",                 "The soft cushion broke the man's fall.",
    "The salt breeze came across from the sea.",        "The girl at the booth sold fifty bonds.",
};

/// flite's phone names (cmulex, ARPAbet-like) → the aligner's CMU dictionary phones. flite's
/// lexicon uses the CMU set itself, plus reduced vowels and flaps from older ARPAbet; "pau" is
/// silence on both sides.
std::string FliteToCmu(const std::string& p) {
  static const std::map<std::string, std::string> kMap = {
      {"ax", "ah"}, {"axr", "er"}, {"ix", "ih"}, {"dx", "t"}, {"el", "l"}, {"em", "m"},
      {"en", "n"},  {"nx", "n"},   {"hv", "hh"}, {"wh", "w"}, {"h#", "pau"}};
  auto it = kMap.find(p);
  return it == kMap.end() ? p : it->second;
}

struct BoundaryErrors {
  std::vector<double> errors_s;  // one per boundary between two phones matched on both sides
  size_t reference_boundaries = 0;
};

/// Pairs the two phone sequences by edit distance and measures every boundary whose phones on
/// both sides were matched (same name after mapping) in both sequences.
void CompareBoundaries(const std::vector<frontend::PhoneSegment>& reference, const corpus::LabelTier& aligned,
                       BoundaryErrors& out) {
  const size_t n = reference.size(), m = aligned.labels.size();
  std::vector<std::vector<int>> cost(n + 1, std::vector<int>(m + 1, 0));
  for (size_t i = 0; i <= n; ++i) cost[i][0] = static_cast<int>(i);
  for (size_t j = 0; j <= m; ++j) cost[0][j] = static_cast<int>(j);
  auto same = [&](size_t i, size_t j) { return FliteToCmu(reference[i].phone) == aligned.labels[j].text; };
  for (size_t i = 1; i <= n; ++i)
    for (size_t j = 1; j <= m; ++j)
      cost[i][j] = std::min({cost[i - 1][j] + 1, cost[i][j - 1] + 1, cost[i - 1][j - 1] + (same(i - 1, j - 1) ? 0 : 1)});
  std::vector<std::pair<size_t, size_t>> matches;  // in reverse order
  for (size_t i = n, j = m; i > 0 && j > 0;) {
    if (cost[i][j] == cost[i - 1][j - 1] + (same(i - 1, j - 1) ? 0 : 1)) {
      if (same(i - 1, j - 1)) matches.push_back({i - 1, j - 1});
      --i, --j;
    } else if (cost[i][j] == cost[i - 1][j] + 1) {
      --i;
    } else {
      --j;
    }
  }
  std::reverse(matches.begin(), matches.end());
  out.reference_boundaries += n - 1;
  for (size_t k = 0; k + 1 < matches.size(); ++k) {
    const auto [i, j] = matches[k];
    if (matches[k + 1].first != i + 1 || matches[k + 1].second != j + 1) continue;
    out.errors_s.push_back(std::abs(reference[i].end_s - aligned.labels[j].end_s));
  }
}

TEST(AlignmentAccuracy, FlitePhoneBoundariesAreMostlyWithinTwentyMilliseconds) {
  VIAFACE_REQUIRE_POCKETSPHINX_MODEL();
  BoundaryErrors boundaries;
  for (const char* sentence : kSentences) {
    const auto speech = frontend::SpeakWithFlite(sentence);
    const Alignment a = SharedAligner().Align(speech.audio, sentence);
    CompareBoundaries(speech.phones, a.phones, boundaries);
  }
  ASSERT_FALSE(boundaries.errors_s.empty());
  double sum_s = 0;
  size_t within = 0;
  for (double e : boundaries.errors_s) {
    sum_s += e;
    within += e <= 0.020 ? 1 : 0;
  }
  const double mean_ms = 1000.0 * sum_s / boundaries.errors_s.size();
  const double within_share = static_cast<double>(within) / boundaries.errors_s.size();
  const double measured_share = static_cast<double>(boundaries.errors_s.size()) / boundaries.reference_boundaries;
  std::cout << "alignment accuracy on " << std::size(kSentences) << " flite sentences: "
            << boundaries.errors_s.size() << " of " << boundaries.reference_boundaries
            << " boundaries comparable (" << 100.0 * measured_share << " %), mean absolute error " << mean_ms
            << " ms, " << 100.0 * within_share << " % within 20 ms\n";
  RecordProperty("mean_abs_boundary_error_ms", std::to_string(mean_ms));
  RecordProperty("share_within_20ms", std::to_string(within_share));
  EXPECT_GT(measured_share, 0.8);  // the dictionary and flite's lexicon mostly agree
  EXPECT_LT(mean_ms, 20.0);  // measured 14.2 ms
  EXPECT_GT(within_share, 0.7);  // measured 0.778
}

}  // namespace
}  // namespace viaface::acoustics
