#include "viaface/frontend/espeak_speech.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace viaface::frontend {
namespace {

void ExpectContiguous(const frontend::Speech& speech) {
  ASSERT_FALSE(speech.phones.empty());
  EXPECT_DOUBLE_EQ(speech.phones.front().start_s, 0.0);
  EXPECT_NEAR(speech.phones.back().end_s, speech.audio.duration_s(), 1e-9);
  for (size_t i = 0; i < speech.phones.size(); ++i) {
    EXPECT_GT(speech.phones[i].end_s, speech.phones[i].start_s) << i;
    if (i > 0) { EXPECT_DOUBLE_EQ(speech.phones[i].start_s, speech.phones[i - 1].end_s); }
  }
}

TEST(EspeakSpeech, JapaneseVoiceSpeaksKanaWithTimedPhonemes) {
  const frontend::Speech speech = frontend::SpeakWithEspeak("むかしむかし");
  EXPECT_EQ(speech.audio.rate_hz, 22050);
  EXPECT_GT(speech.audio.duration_s(), 0.4);
  ExpectContiguous(speech);
  // espeak's own names: s\ is its ɕ (our "sh").
  std::vector<std::string> names;
  for (const auto& p : speech.phones) if (p.phone != "pau") names.push_back(p.phone);
  const std::vector<std::string> expected = {"m", "u", "k", "a", "s\\", "i", "m", "u", "k", "a", "s\\", "i"};
  EXPECT_EQ(names, expected);
  float peak = 0;
  for (float s : speech.audio.samples) peak = std::max(peak, std::abs(s));
  EXPECT_GT(peak, 0.05f);
}

TEST(EspeakSpeech, AlignsEspeakTimingToTheFrontEndPhonemes) {
  const auto morae = frontend::ParseJapanese("mukashi mukashi, aru tokoro ni, ojiisan to obaasan ga sunde imashita.");
  const frontend::JapaneseSpeech spoken = frontend::SpeakJapaneseWithEspeak(morae);
  EXPECT_TRUE(spoken.aligned);
  ExpectContiguous(spoken.speech);
  std::vector<std::string> heard, expected;
  for (const auto& p : spoken.speech.phones) if (p.phone != "pau") heard.push_back(p.phone);
  for (const auto& p : frontend::MoraePhonemes(morae)) if (p != "pau") expected.push_back(p);
  EXPECT_EQ(heard, expected);
  // The comma pauses survive as pauses inside the utterance.
  int inner_pauses = 0;
  for (size_t i = 1; i + 1 < spoken.speech.phones.size(); ++i) inner_pauses += spoken.speech.phones[i].phone == "pau";
  EXPECT_GE(inner_pauses, 2);
}

TEST(EspeakSpeech, AlignsPalatalisedGeminateAndNasalMorae) {
  const auto morae = frontend::ParseJapanese("きょう がっこう しゃしん さんま りょこう");
  const frontend::JapaneseSpeech spoken = frontend::SpeakJapaneseWithEspeak(morae);
  EXPECT_TRUE(spoken.aligned);
  std::vector<std::string> heard, expected;
  for (const auto& p : spoken.speech.phones) if (p.phone != "pau") heard.push_back(p.phone);
  for (const auto& p : frontend::MoraePhonemes(morae)) if (p != "pau") expected.push_back(p);
  EXPECT_EQ(heard, expected);
}

}  // namespace
}  // namespace viaface::frontend
