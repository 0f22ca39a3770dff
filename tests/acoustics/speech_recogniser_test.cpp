#include "viaface/acoustics/speech_recogniser.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>

#include "viaface/base/error.h"

namespace viaface::acoustics {
namespace {

TEST(SpeechRecogniser, NormaliseWordsStripsPunctuationAndCase) {
  EXPECT_EQ(NormaliseWords("Split the log, with a QUICK sharp blow!"),
            (std::vector<std::string>{"split", "the", "log", "with", "a", "quick", "sharp", "blow"}));
  EXPECT_EQ(NormaliseWords("  don't -- 'quote' \t"), (std::vector<std::string>{"don't", "quote"}));
  EXPECT_TRUE(NormaliseWords(" , . ").empty());
}

TEST(SpeechRecogniser, WordAccuracyKnownAnswers) {
  // Hand-counted edits.
  EXPECT_DOUBLE_EQ(WordAccuracy("the cat sat on the mat", "the cat sat on the mat"), 1.0);
  EXPECT_DOUBLE_EQ(WordAccuracy("the cat sat on the mat", "the hat sat on the mat"), 1.0 - 1.0 / 6);  // 1 S
  EXPECT_DOUBLE_EQ(WordAccuracy("the cat sat on the mat", "the cat on the mat"), 1.0 - 1.0 / 6);      // 1 D
  EXPECT_DOUBLE_EQ(WordAccuracy("the cat sat on the mat", "the cat sat down on the mat"), 1.0 - 1.0 / 6);  // 1 I
  EXPECT_DOUBLE_EQ(WordAccuracy("The cat sat.", "the, CAT sat"), 1.0);
  EXPECT_DOUBLE_EQ(WordAccuracy("a b c d", ""), 0.0);                  // 4 D
  EXPECT_DOUBLE_EQ(WordAccuracy("a b", "x y z w"), 1.0 - 4.0 / 2);     // 2 S + 2 I: negative
  const WordErrors e = AlignWords({"go", "forward", "ten", "meters"}, {"go", "four", "word", "ten", "meters"});
  EXPECT_EQ(e.substitutions, 1);
  EXPECT_EQ(e.insertions, 1);
  EXPECT_EQ(e.deletions, 0);
  EXPECT_EQ(e.reference_words, 4);
  EXPECT_DOUBLE_EQ(e.accuracy(), 0.5);
  EXPECT_DOUBLE_EQ(AlignWords({}, {}).accuracy(), 1.0);
  EXPECT_DOUBLE_EQ(AlignWords({}, {"x"}).accuracy(), 0.0);
}

TEST(SpeechRecogniser, RecognisesGoForward) {
  const std::filesystem::path raw = "/usr/share/pocketsphinx/test/data/goforward.raw";
  if (!std::filesystem::is_regular_file(raw)) GTEST_SKIP() << raw << " is absent (Debian package pocketsphinx-testdata)";
  if (!std::filesystem::is_regular_file("/usr/share/pocketsphinx/model/en-us/en-us.lm.bin"))
    GTEST_SKIP() << "the en-us language model is absent (Debian package pocketsphinx-en-us)";
  // 16-bit little-endian mono at 16 kHz, "go forward ten meters".
  std::ifstream in(raw, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  corpus::Audio audio;
  audio.rate_hz = 16000;
  for (std::size_t i = 0; i + 1 < bytes.size(); i += 2) {
    const auto lo = static_cast<std::uint8_t>(bytes[i]), hi = static_cast<std::uint8_t>(bytes[i + 1]);
    audio.samples.push_back(static_cast<std::int16_t>(lo | (hi << 8)) / 32768.0f);
  }
  SpeechRecogniser recogniser;
  const std::vector<std::string> words = recogniser.Recognise(audio, "goforward.raw");
  std::string text;
  for (const auto& w : words) text += w + " ";
  EXPECT_GE(AlignWords({"go", "forward", "ten", "meters"}, words).accuracy(), 0.5) << text;
  // The decoder is reused: the same audio again gives the same words.
  EXPECT_EQ(recogniser.Recognise(audio, "goforward.raw"), words);
}

TEST(SpeechRecogniser, MissingModelIsAnInputError) {
  RecogniserOptions options;
  options.language_model_path = "/nonexistent/en-us.lm.bin";
  if (!std::filesystem::is_directory(options.acoustic_model_dir)) GTEST_SKIP() << "no en-us acoustic model";
  try {
    SpeechRecogniser recogniser(options);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/en-us.lm.bin"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace viaface::acoustics
