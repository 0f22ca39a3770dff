#include "viaface/frontend/spoken_chunk.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "frontend_test_support.h"
#include "viaface/base/error.h"
#include "viaface/frontend/flite_speech.h"
#include "viaface/frontend/japanese_front_end.h"

namespace viaface::frontend {
namespace {

/// The SpokenChunk guarantees (spoken_chunk.h).
void ExpectWellFormed(const frontend::SpokenChunk& chunk) {
  ASSERT_FALSE(chunk.phones.empty());
  EXPECT_EQ(chunk.phones.front().phone, "pau");
  EXPECT_EQ(chunk.phones.back().phone, "pau");
  EXPECT_EQ(chunk.phones.front().start_s, 0.0);
  for (size_t i = 0; i < chunk.phones.size(); ++i) {
    EXPECT_GE(chunk.phones[i].end_s - chunk.phones[i].start_s, 0.001) << chunk.phones[i].phone << " at " << i;
    if (i > 0) {
      EXPECT_EQ(chunk.phones[i].start_s, chunk.phones[i - 1].end_s) << i;
      EXPECT_FALSE(chunk.phones[i].phone == "pau" && chunk.phones[i - 1].phone == "pau") << i;
    }
  }
  for (size_t i = 0; i < chunk.words.size(); ++i) {
    EXPECT_GE(chunk.words[i].start_s, 0.0);
    EXPECT_GT(chunk.words[i].end_s, chunk.words[i].start_s);
    EXPECT_LE(chunk.words[i].end_s, chunk.phones.back().end_s);
    if (i > 0) {
      EXPECT_GE(chunk.words[i].start_s, chunk.words[i - 1].end_s);
    }
  }
  if (chunk.audio) {
    EXPECT_NEAR(chunk.audio->duration_s(), chunk.phones.back().end_s, 1e-9);
  }
}

double Duration(const frontend::SpokenChunk& chunk) { return chunk.phones.back().end_s; }

TEST(SpeakChunk, EnglishHasFlitePhonesFramedByPausesAndItsAudio) {
  const frontend::SpokenChunk chunk = frontend::SpeakChunk("The birch canoe slid on the smooth planks.", frontend::Language::kEnglish);
  ExpectWellFormed(chunk);
  ASSERT_TRUE(chunk.audio.has_value());
  EXPECT_EQ(chunk.audio->rate_hz, 16000);
  const std::vector<std::string> phones = Names(chunk.phones);
  for (const char* bilabial : {"b", "p", "m"}) EXPECT_GE(Count(phones, bilabial), 1) << bilabial;
  EXPECT_TRUE(HasRun(phones, "b er ch")) << Joined(phones);
  EXPECT_EQ(Joined(Names(chunk.words)), "the birch canoe slid on the smooth planks");
  const std::vector<std::string> inventory = frontend::FrontEndPhoneInventory(frontend::Language::kEnglish);
  for (const std::string& p : phones) EXPECT_TRUE(std::count(inventory.begin(), inventory.end(), p)) << p;
  // Without the waveform: the same phones and times, no audio.
  const frontend::SpokenChunk silent = frontend::SpeakChunk("The birch canoe slid on the smooth planks.", frontend::Language::kEnglish, {1.0, false});
  EXPECT_FALSE(silent.audio.has_value());
  EXPECT_EQ(Names(silent.phones), phones);
  EXPECT_NEAR(Duration(silent), Duration(chunk), 1e-9);
}

TEST(SpeakChunk, UnknownWordsGoThroughLetterToSound) {
  const frontend::SpokenChunk chunk = frontend::SpeakChunk("blorptastic", frontend::Language::kEnglish, {1.0, false});
  ExpectWellFormed(chunk);
  EXPECT_TRUE(HasRun(Names(chunk.phones), "b l ao r p t ae s t ih k")) << Joined(Names(chunk.phones));
  ASSERT_EQ(chunk.words.size(), 1u);
  EXPECT_EQ(chunk.words[0].phone, "blorptastic");
}

TEST(SpeakChunk, CommasGivePausesAndSentencesEndInOne) {
  const frontend::SpokenChunk chunk = frontend::SpeakChunk("One, two; three: four. Five", frontend::Language::kEnglish, {1.0, false});
  ExpectWellFormed(chunk);
  // Inner pauses after one, two, three and four; the framing pauses besides.
  EXPECT_EQ(Count(Names(chunk.phones), "pau"), 6) << Joined(Names(chunk.phones));
  for (size_t i = 1; i + 1 < chunk.phones.size(); ++i)
    if (chunk.phones[i].phone == "pau") {
      EXPECT_GT(chunk.phones[i].end_s - chunk.phones[i].start_s, 0.05);
    }
  EXPECT_GT(chunk.phones.back().end_s - chunk.phones.back().start_s, 0.05);
}

TEST(SpeakChunk, RateTwoRoughlyHalvesTheDuration) {
  const std::string text = "It is easy to tell the depth of a well, and the sheet is glued to the blue background.";
  const double normal = Duration(frontend::SpeakChunk(text, frontend::Language::kEnglish, {1.0, false}));
  const double fast = Duration(frontend::SpeakChunk(text, frontend::Language::kEnglish, {2.0, false}));
  const double slow = Duration(frontend::SpeakChunk(text, frontend::Language::kEnglish, {0.5, false}));
  EXPECT_NEAR(fast / normal, 0.5, 0.05) << normal << " " << fast;
  EXPECT_NEAR(slow / normal, 2.0, 0.2);
  const std::string japanese = "mukashi mukashi, aru tokoro ni";
  const double ja_normal = Duration(frontend::SpeakChunk(japanese, frontend::Language::kJapanese, {1.0, false}));
  EXPECT_NEAR(Duration(frontend::SpeakChunk(japanese, frontend::Language::kJapanese, {2.0, false})) / ja_normal, 0.5, 1e-9);
  const double espeak_normal = Duration(frontend::SpeakChunk(japanese, frontend::Language::kJapanese, {1.0, true}));
  const double espeak_fast = Duration(frontend::SpeakChunk(japanese, frontend::Language::kJapanese, {2.0, true}));
  EXPECT_GT(espeak_fast / espeak_normal, 0.35);
  EXPECT_LT(espeak_fast / espeak_normal, 0.7);
}

TEST(SpeakChunk, RatesOutsideAQuarterToFourAreUsageErrors) {
  for (double rate : {0.2, 4.5, 0.0, -1.0, std::nan("")})
    EXPECT_THROW(frontend::SpeakChunk("hello", frontend::Language::kEnglish, {rate, false}), UsageError) << rate;
  EXPECT_NO_THROW(frontend::SpeakChunk("hello", frontend::Language::kEnglish, {0.25, false}));
  EXPECT_NO_THROW(frontend::SpeakChunk("hello", frontend::Language::kEnglish, {4.0, false}));
}

TEST(SpeakChunk, NothingToSayIsAClearInputError) {
  for (frontend::Language language : {frontend::Language::kEnglish, frontend::Language::kJapanese}) {
    for (const char* text : {"", "   ", "...", "!?", ", ; :", "。、"}) {
      const InputError error = testing::ThrownError([&] { frontend::SpeakChunk(text, language, {1.0, false}); });
      EXPECT_EQ(error.file(), "text");
      EXPECT_NE(error.cause().find("nothing to say"), std::string::npos) << text << ": " << error.what();
    }
  }
  EXPECT_NE(testing::ThrownError([] { frontend::SpeakChunk("昔", frontend::Language::kJapanese, {1.0, false}); }).cause().find("kanji"), std::string::npos);
}

TEST(SpeakChunk, JapaneseMoraeLastSixtyOverThreeHundredFortySeconds) {
  const std::string text = "mukashi mukashi aru tokoro ni";
  const frontend::SpokenChunk chunk = frontend::SpeakChunk(text, frontend::Language::kJapanese, {1.0, false});
  ExpectWellFormed(chunk);
  EXPECT_FALSE(chunk.audio.has_value());
  const size_t morae = frontend::ParseJapanese(text).size();  // mu ka shi ×2, a ru, to ko ro, ni: 12
  EXPECT_EQ(morae, 12u);
  const double speech_s = chunk.phones.back().start_s - chunk.phones.front().end_s;
  EXPECT_NEAR(speech_s, morae * 60.0 / 340.0, 1e-9);
  EXPECT_NEAR(chunk.phones.front().end_s, 0.15, 1e-12);
  // Words: the five pieces, each over its own phones.
  ASSERT_EQ(chunk.words.size(), 5u);
  EXPECT_EQ(Joined(Names(chunk.words)), "mukashi mukashi aru tokoro ni");
  EXPECT_NEAR(chunk.words[0].start_s, chunk.phones[1].start_s, 1e-12);
  EXPECT_NEAR(chunk.words[2].end_s - chunk.words[2].start_s, 2 * 60.0 / 340.0, 1e-9);  // a-ru
  EXPECT_NEAR(chunk.words[4].end_s, chunk.phones.back().start_s, 1e-12);
}

TEST(SpeakChunk, JapaneseKeepsLongVowelsMoraicNAndGeminates) {
  const auto phones = [](const char* text) { return Names(frontend::SpeakChunk(text, frontend::Language::kJapanese, {1.0, false}).phones); };
  EXPECT_EQ(Joined(phones("gakkō")), "pau g a Q k o: pau");
  EXPECT_EQ(Joined(phones("kon'nichiwa")), "pau k o N n i ch i w a pau");
  EXPECT_EQ(Joined(phones("kyōto")), "pau ky o: t o pau");
  EXPECT_EQ(Joined(phones("がっこう")), "pau g a Q k o: pau");
  // A long vowel lasts two morae, N and Q one each.
  const frontend::SpokenChunk chunk = frontend::SpeakChunk("gakkō", frontend::Language::kJapanese, {1.0, false});
  const double mora_s = 60.0 / 340.0;
  EXPECT_NEAR(chunk.phones[3].end_s - chunk.phones[3].start_s, mora_s, 1e-9);      // Q
  EXPECT_NEAR(chunk.phones[5].end_s - chunk.phones[5].start_s, 1.6 * mora_s, 1e-9);  // o: (0.6 + 1 mora)
}

TEST(SpeakChunk, JapaneseWithEspeakIsTimedByItsAudio) {
  const frontend::SpokenChunk chunk = frontend::SpeakChunk("kyōto no gakkō, kon'nichiwa.", frontend::Language::kJapanese);
  ExpectWellFormed(chunk);
  ASSERT_TRUE(chunk.audio.has_value());
  EXPECT_GT(chunk.audio->duration_s(), 1.0);
  const std::vector<std::string> phones = Names(chunk.phones);
  for (const char* p : {"ky", "o:", "Q", "N"}) EXPECT_GE(Count(phones, p), 1) << p << ": " << Joined(phones);
  EXPECT_EQ(Joined(Names(chunk.words)), "kyōto no gakkō kon'nichiwa");
  const std::vector<std::string> inventory = frontend::FrontEndPhoneInventory(frontend::Language::kJapanese);
  for (const std::string& p : phones) EXPECT_TRUE(std::count(inventory.begin(), inventory.end(), p)) << p;
}

TEST(SpeakChunk, FramingMendsGapsShortPhonesAndMissingPauses) {
  frontend::SpokenChunk chunk;
  chunk.phones = {{"h", 0.0, 0.1}, {"a", 0.12, 0.3}, {"t", 0.3, 0.3004}, {"pau", 0.3004, 0.4}, {"pau", 0.4, 0.5},
                  {"m", 0.5, 0.6}};
  chunk.words = {{"hat", 0.0, 0.3004}, {"m", 0.5, 0.6}, {"gone", 0.7, 0.8}};
  chunk.audio = corpus::Audio{};
  chunk.audio->rate_hz = 1000;
  chunk.audio->samples.assign(550, 0.5f);  // 0.55 s: shorter than the phones
  frontend::FrameSpokenChunk(chunk);
  ExpectWellFormed(chunk);
  // 50 ms of silence before; "t" (0.4 ms) merged into "a"; the two pauses merged; the gap before
  // "a" closed; a closing pause after "m"; the audio padded to the phones' end.
  EXPECT_EQ(Joined(Names(chunk.phones)), "pau h a pau m pau");
  EXPECT_NEAR(chunk.phones[1].start_s, 0.05, 1e-12);
  EXPECT_NEAR(chunk.phones[2].start_s, 0.15, 1e-12);
  EXPECT_NEAR(chunk.phones[2].end_s, 0.3504, 1e-12);
  EXPECT_NEAR(chunk.phones[3].end_s, 0.55, 1e-12);
  EXPECT_NEAR(chunk.phones.back().end_s, 0.70, 1e-12);
  ASSERT_EQ(chunk.audio->samples.size(), 700u);
  EXPECT_EQ(chunk.audio->samples[0], 0.0f);
  EXPECT_EQ(chunk.audio->samples[50], 0.5f);
  EXPECT_EQ(chunk.audio->samples[650], 0.0f);
  EXPECT_EQ(Joined(Names(chunk.words)), "hat m");  // "gone" lay past the end
  EXPECT_NEAR(chunk.words[1].start_s, 0.55, 1e-12);
  // Without audio the same phones; an empty chunk becomes one pause.
  frontend::SpokenChunk empty;
  frontend::FrameSpokenChunk(empty);
  EXPECT_EQ(Joined(Names(empty.phones)), "pau");
  EXPECT_NEAR(empty.phones[0].end_s, 0.05, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Phone inventories

TEST(FrontEndInventory, EnglishIsFlitesArpabetWithSchwaAndPause) {
  const std::vector<std::string> inventory = frontend::FrontEndPhoneInventory(frontend::Language::kEnglish);
  // Read from flite (its lexicon, letter-to-sound and addenda tables): this is what it gives.
  EXPECT_EQ(Joined(inventory),
            "aa ae ah ao aw ax ay b ch d dh eh er ey f g hh ih iy jh k l m n ng ow oy p pau r s sh t th uh uw v w y z "
            "zh");
  // A phonetically rich text, unknown words included, stays inside it and covers it.
  const std::string rich =
      "The quick brown fox jumps over the lazy dog. Pack my box with five dozen liquor jugs. The boy's measure "
      "of vision: a cow, a book, a thin sheep, the azure genre, and then blorptastic zhivago thought, she "
      "says, father is here, you owe her the oil, I put the hat in good water, that is bad, the rouge kings sing in church.";
  std::set<std::string> seen;
  for (const std::string& p : frontend::TranscribeWithFlite(rich)) {
    EXPECT_TRUE(std::binary_search(inventory.begin(), inventory.end(), p)) << p;
    seen.insert(p);
  }
  EXPECT_EQ(seen.size(), inventory.size()) << "covered: " << Joined({seen.begin(), seen.end()});
}

TEST(FrontEndInventory, JapaneseHoldsEveryPhonemeOfTheMoraTable) {
  const std::vector<std::string> inventory = frontend::FrontEndPhoneInventory(frontend::Language::kJapanese);
  std::set<std::string> from_text;
  const std::string gojuon =
      "あいうえお かきくけこ さしすせそ たちつてと なにぬねの はひふへほ まみむめも やゆよ らりるれろ わを ん "
      "がぎぐげご ざじずぜぞ だぢづでど ばびぶべぼ ぱぴぷぺぽ きゃ ぎゃ しゃ じゃ ちゃ にゃ ひゃ びゃ ぴゃ みゃ りゃ "
      "ふぁ っか あー いー うー えー おー、";
  for (const frontend::PhoneSegment& p : frontend::MoraTimedPhones(frontend::ParseJapanese(gojuon))) from_text.insert(p.phone);
  EXPECT_EQ(Joined({from_text.begin(), from_text.end()}), Joined(inventory));
  EXPECT_EQ(inventory.size(), 5u + 5u + 19u + 8u + 2u + 1u);  // vowels, long vowels, consonants, palatalised, N Q, pau
}

}  // namespace
}  // namespace viaface::frontend
