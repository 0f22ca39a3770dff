#include "viaface/frontend/japanese_front_end.h"

#include <gtest/gtest.h>

#include "viaface/base/error.h"

namespace viaface::frontend {
namespace {

std::string Joined(const std::vector<std::string>& phonemes) {
  std::string out;
  for (const std::string& p : phonemes) out += (out.empty() ? "" : " ") + p;
  return out;
}

std::string Phonemes(std::string_view text) { return Joined(frontend::MoraePhonemes(frontend::ParseJapanese(text))); }

TEST(JapaneseFrontEnd, HepburnAndKunreiGiveTheSameMorae) {
  EXPECT_EQ(Phonemes("shi chi tsu fu ji sha shu sho cha chu cho ja ju jo"),
            Phonemes("si ti tu hu zi sya syu syo tya tyu tyo zya zyu zyo"));
  EXPECT_EQ(Phonemes("shi chi tsu fu ji"), "sh i ch i ts u f u j i");
}

TEST(JapaneseFrontEnd, RomajiHiraganaAndKatakanaAgree) {
  EXPECT_EQ(Phonemes("mukashi mukashi"), "m u k a sh i m u k a sh i");
  EXPECT_EQ(Phonemes("むかしむかし"), Phonemes("mukashi mukashi"));
  EXPECT_EQ(Phonemes("ムカシムカシ"), Phonemes("mukashi mukashi"));
  EXPECT_EQ(Phonemes("きょう"), Phonemes("kyou"));
  EXPECT_EQ(Phonemes("しゃしん"), Phonemes("shashin"));
}

TEST(JapaneseFrontEnd, ReadsLongVowelsGeminatesAndMoraicN) {
  EXPECT_EQ(Phonemes("ojiisan"), "o j i: s a N");
  EXPECT_EQ(Phonemes("obaasan"), "o b a: s a N");
  EXPECT_EQ(Phonemes("toukyou"), "t o: ky o:");
  EXPECT_EQ(Phonemes("tōkyō"), "t o: ky o:");
  EXPECT_EQ(Phonemes("tôkyô"), "t o: ky o:");
  EXPECT_EQ(Phonemes("がっこう"), "g a Q k o:");
  EXPECT_EQ(Phonemes("gakkou"), "g a Q k o:");
  EXPECT_EQ(Phonemes("コーヒー"), "k o: h i:");
  EXPECT_EQ(Phonemes("matcha"), "m a Q ch a");
  EXPECT_EQ(Phonemes("onna"), "o N n a");
  EXPECT_EQ(Phonemes("kin'en"), "k i N e N");
  EXPECT_EQ(Phonemes("kinen"), "k i n e N");
  EXPECT_EQ(Phonemes("ryokou"), "ry o k o:");
  // A long vowel never spans a word boundary: "to obaasan" keeps its two o's.
  EXPECT_EQ(Phonemes("to obaasan"), "t o o b a: s a N");
}

TEST(JapaneseFrontEnd, CountsMoraeNotSyllables) {
  // to-u-kyo-u: four morae (long vowels, N and Q are morae of their own).
  EXPECT_EQ(frontend::ParseJapanese("toukyou").size(), 4u);
  EXPECT_EQ(frontend::ParseJapanese("がっこう").size(), 4u);
  EXPECT_EQ(frontend::ParseJapanese("にほん").size(), 3u);
}

TEST(JapaneseFrontEnd, PunctuationGivesPauses) {
  const auto morae = frontend::ParseJapanese("mukashi, aru tokoro ni.");
  int pauses = 0;
  for (const frontend::Mora& m : morae) pauses += m.pause();
  EXPECT_EQ(pauses, 2);
  EXPECT_EQ(frontend::MoraeToHiragana(morae), "むかし、 ある ところ に、");  // word spaces kept for espeak
}

TEST(JapaneseFrontEnd, HiraganaSpellingReadsBackToTheSameMorae) {
  const std::string text = "ojiisan to obaasan ga sunde imashita. kyou wa gakkou e ikimasu.";
  const auto morae = frontend::ParseJapanese(text);
  EXPECT_EQ(Joined(frontend::MoraePhonemes(frontend::ParseJapanese(frontend::MoraeToHiragana(morae)))), Joined(frontend::MoraePhonemes(morae)));
}

TEST(JapaneseFrontEnd, MoraTimingRunsAtTheRequestedRate) {
  const auto morae = frontend::ParseJapanese("mukashi mukashi aru tokoro ni ojiisan to obaasan ga sunde imashita");
  frontend::MoraTimingOptions options;
  options.morae_per_minute = 340;
  const auto phones = frontend::MoraTimedPhones(morae, options);
  double speech_s = 0;
  for (size_t i = 0; i < phones.size(); ++i) {
    if (i > 0) { EXPECT_DOUBLE_EQ(phones[i].start_s, phones[i - 1].end_s); }
    if (phones[i].phone != "pau") speech_s += phones[i].end_s - phones[i].start_s;
  }
  EXPECT_EQ(phones.front().phone, "pau");
  EXPECT_EQ(phones.back().phone, "pau");
  EXPECT_NEAR(morae.size() / (speech_s / 60.0), 340.0, 1e-6);
}

TEST(JapaneseFrontEnd, WordsCarryTheirMoraSpans) {
  const auto words = frontend::JapaneseWords("ojiisan to obaasan");
  ASSERT_EQ(words.size(), 3u);
  EXPECT_EQ(words[1].text, "to");
  EXPECT_EQ(words[1].first_mora, 5);  // o-ji-i-sa-n
  EXPECT_EQ(words[2].mora_count, 5);  // o-ba-a-sa-n
}

TEST(JapaneseFrontEnd, RefusesKanjiNamingTheByte) {
  try {
    frontend::ParseJapanese("kyou wa 日本");
    FAIL() << "kanji accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("byte 8"), std::string::npos) << e.what();
  }
  EXPECT_THROW(frontend::ParseJapanese("xq"), InputError);
  EXPECT_THROW(frontend::ParseJapanese("ーa"), InputError);
}

}  // namespace
}  // namespace viaface::frontend
