#include "viaface/frontend/flite_speech.h"

#include <gtest/gtest.h>

#include <cstdlib>

namespace viaface::frontend {
namespace {

TEST(FliteSpeech, TheSameTextGivesTheSameSamplesWithinAProcess) {
  const frontend::Speech first = frontend::SpeakWithFlite("Thieves who rob friends deserve jail.");
  std::rand();
  frontend::SpeakWithFlite("Something else in between, to move any hidden state on.");
  const frontend::Speech again = frontend::SpeakWithFlite("Thieves who rob friends deserve jail.");
  ASSERT_EQ(first.audio.samples.size(), again.audio.samples.size());
  EXPECT_TRUE(first.audio.samples == again.audio.samples);
}

}  // namespace
}  // namespace viaface::frontend
