#include "viaface/acoustics/forced_aligner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "shared_aligner.h"
#include "viaface/base/error.h"
#include "viaface/corpus/audio_resampling.h"
#include "viaface/frontend/flite_speech.h"

namespace viaface::acoustics {
namespace {

using testing::SharedAligner;

std::vector<std::string> Texts(const corpus::LabelTier& tier, bool with_pauses = false) {
  std::vector<std::string> out;
  for (const auto& l : tier.labels)
    if (with_pauses || l.text != "pau") out.push_back(l.text);
  return out;
}

void ExpectContiguousOver(const corpus::LabelTier& tier, double duration_s) {
  ASSERT_FALSE(tier.labels.empty());
  EXPECT_DOUBLE_EQ(tier.labels.front().start_s, 0.0);
  EXPECT_DOUBLE_EQ(tier.labels.back().end_s, duration_s);
  for (size_t i = 0; i < tier.labels.size(); ++i) {
    EXPECT_LT(tier.labels[i].start_s, tier.labels[i].end_s) << tier.name << " label " << i;
    if (i == 0) continue;
    EXPECT_DOUBLE_EQ(tier.labels[i - 1].end_s, tier.labels[i].start_s) << tier.name << " label " << i;
    EXPECT_FALSE(tier.labels[i - 1].text == "pau" && tier.labels[i].text == "pau");
  }
}

TEST(ForcedAligner, WordsAreLowerCasedWithPunctuationRemoved) {
  EXPECT_EQ(ForcedAligner::Words("  Hello, World! It's 'quoted'-ok.  "),
            (std::vector<std::string>{"hello", "world", "it's", "quoted", "ok"}));
  EXPECT_TRUE(ForcedAligner::Words(" ,.; ").empty());
}

TEST(ForcedAligner, PronunciationsComeFromTheCmuDictionaryWithAlternatives) {
  VIAFACE_REQUIRE_POCKETSPHINX_MODEL();
  const auto prons = SharedAligner().Pronunciations("Hello");
  ASSERT_EQ(prons.size(), 2u);
  EXPECT_EQ(prons[0], (std::vector<std::string>{"hh", "ah", "l", "ow"}));
  EXPECT_EQ(prons[1], (std::vector<std::string>{"hh", "eh", "l", "ow"}));
  EXPECT_TRUE(SharedAligner().Pronunciations("qzxqzx").empty());
  EXPECT_EQ(SharedAligner().Pronunciations("zorblat").at(0),
            (std::vector<std::string>{"z", "ao", "r", "b", "l", "ae", "t"}));
}

TEST(ForcedAligner, UnknownWordsAreAllNamedInTheError) {
  VIAFACE_REQUIRE_POCKETSPHINX_MODEL();
  const corpus::Audio audio{16000, std::vector<float>(16000, 0.0f)};
  try {
    SharedAligner().Align(audio, "the qzxqzx met the vvbnq");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("qzxqzx, vvbnq"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not in the pronunciation dictionary"), std::string::npos) << e.what();
  }
}

TEST(ForcedAligner, BadExtraPronunciationIsRefused) {
  VIAFACE_REQUIRE_POCKETSPHINX_MODEL();
  EXPECT_THROW(ForcedAligner{testing::WithPronunciations({{"foo", "f xx"}})}, InputError);
}

TEST(ForcedAligner, MissingModelFolderIsNamed) {
  try {
    AlignmentOptions options;
    options.acoustic_model_dir = "/nonexistent/model";
    ForcedAligner aligner(options);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/model");
  }
}

TEST(ForcedAligner, AudioTooShortForTheTextIsAnError) {
  VIAFACE_REQUIRE_POCKETSPHINX_MODEL();
  const auto speech = frontend::SpeakWithFlite("Yes.");
  try {
    SharedAligner().Align(speech.audio, "the quick brown fox jumps over the lazy dog again and again and again");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no alignment path"), std::string::npos) << e.what();
  }
}

TEST(ForcedAligner, AlignsFliteSpeechIntoContiguousWordAndPhoneTiers) {
  VIAFACE_REQUIRE_POCKETSPHINX_MODEL();
  const std::string text = "The zorblat sat quietly on the mat.";
  const auto speech = frontend::SpeakWithFlite(text);
  const Alignment a = SharedAligner().Align(speech.audio, text);
  EXPECT_EQ(a.words.name, "words");
  EXPECT_EQ(a.phones.name, "phones");
  EXPECT_EQ(Texts(a.words), (std::vector<std::string>{"the", "zorblat", "sat", "quietly", "on", "the", "mat"}));
  ExpectContiguousOver(a.words, speech.audio.duration_s());
  ExpectContiguousOver(a.phones, speech.audio.duration_s());
  EXPECT_EQ(a.phones.labels.front().text, "pau");  // flite starts and ends with silence
  EXPECT_EQ(a.phones.labels.back().text, "pau");
  // The planted word: its phones in order inside its span, each at least one 3-state HMM (30 ms).
  const auto zorblat = std::find_if(a.words.labels.begin(), a.words.labels.end(),
                                    [](const corpus::Label& l) { return l.text == "zorblat"; });
  std::vector<std::string> inside;
  for (const auto& p : a.phones.labels)
    if (p.start_s >= zorblat->start_s - 1e-9 && p.end_s <= zorblat->end_s + 1e-9) {
      inside.push_back(p.text);
      EXPECT_GE(p.end_s - p.start_s, 0.03 - 1e-9);
    }
  EXPECT_EQ(inside, (std::vector<std::string>{"z", "ao", "r", "b", "l", "ae", "t"}));
  EXPECT_TRUE(std::isfinite(a.score));
  EXPECT_LT(a.score, 0.0);
}

TEST(ForcedAligner, AlignmentLabelsHoldBothTiersOverTheAudio) {
  Alignment a;
  a.phones = {"phones", {{0.0, 0.2, "pau"}, {0.2, 0.5, "ah"}, {0.5, 0.75, "pau"}}};
  a.words = {"words", {{0.0, 0.2, "pau"}, {0.2, 0.5, "a"}, {0.5, 0.75, "pau"}}};
  const corpus::Labels labels = AlignmentLabels(a);
  EXPECT_DOUBLE_EQ(labels.start_s, 0.0);
  EXPECT_DOUBLE_EQ(labels.end_s, 0.75);
  ASSERT_EQ(labels.tiers.size(), 2u);
  EXPECT_EQ(labels.tiers[0].name, "phones");
  EXPECT_EQ(labels.tiers[1].name, "words");
  EXPECT_EQ(labels.tiers[1].labels[1].text, "a");
}

TEST(ForcedAligner, AudioAtOtherRatesAlignsLikeSixteenKilohertz) {
  VIAFACE_REQUIRE_POCKETSPHINX_MODEL();
  const std::string text = "Please call Stella and ask her to bring these things.";
  const auto speech = frontend::SpeakWithFlite(text);
  ASSERT_EQ(speech.audio.rate_hz, 16000);
  const Alignment reference = SharedAligner().Align(speech.audio, text);
  auto spoken = [](const corpus::LabelTier& tier) {
    std::vector<corpus::Label> out;
    for (const auto& l : tier.labels)
      if (l.text != "pau") out.push_back(l);
    return out;
  };
  const auto reference_words = spoken(reference.words);
  for (int rate_hz : {44100, 22050}) {
    const Alignment a = SharedAligner().Align(corpus::ResampleAudio(speech.audio, rate_hz), text);
    const auto words = spoken(a.words);
    ASSERT_EQ(words.size(), reference_words.size()) << rate_hz;
    double worst_s = 0;
    for (size_t i = 0; i < words.size(); ++i) {
      worst_s = std::max(worst_s, std::abs(words[i].start_s - reference_words[i].start_s));
      worst_s = std::max(worst_s, std::abs(words[i].end_s - reference_words[i].end_s));
    }
    EXPECT_LE(worst_s, rate_hz == 8000 ? 0.05 : 0.0201) << rate_hz;
  }
}

}  // namespace
}  // namespace viaface::acoustics
