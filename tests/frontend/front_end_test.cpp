#include "viaface/frontend/front_end.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

#include "test_assets.h"
#include "viaface/base/error.h"
#include "viaface/frontend/flite_speech.h"
#include "viaface/frontend/japanese_front_end.h"

namespace viaface::frontend {
namespace {

std::string Joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : " ") + s;
  return out;
}

std::vector<std::string> Names(const std::vector<frontend::PhoneSegment>& segments) {
  std::vector<std::string> names;
  for (const frontend::PhoneSegment& s : segments) names.push_back(s.phone);
  return names;
}

/// Whether `needle` (space-separated phones) occurs as a run in `phones`.
bool HasRun(const std::vector<std::string>& phones, const std::string& needle) {
  std::string haystack = " ", run = " ";
  haystack.append(Joined(phones)).append(" ");
  run.append(needle).append(" ");
  return haystack.find(run) != std::string::npos;
}

int Count(const std::vector<std::string>& phones, const std::string& phone) {
  return static_cast<int>(std::count(phones.begin(), phones.end(), phone));
}

/// Runs `action` and returns the InputError it throws (fails the test when it throws none).
template <typename F>
InputError ErrorOf(F action) {
  try {
    action();
  } catch (const InputError& error) {
    return error;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("", "", "");
}

/// The SpokenChunk guarantees (front_end.h).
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

// ---------------------------------------------------------------------------------------------
// Language

TEST(FrontEndLanguage, NamesRoundTripAndOthersAreUsageErrors) {
  EXPECT_EQ(ToString(frontend::Language::kEnglish), "en");
  EXPECT_EQ(ToString(frontend::Language::kJapanese), "ja");
  EXPECT_EQ(frontend::LanguageFromString("en"), frontend::Language::kEnglish);
  EXPECT_EQ(frontend::LanguageFromString("ja"), frontend::Language::kJapanese);
  EXPECT_THROW(frontend::LanguageFromString("fr"), UsageError);
  EXPECT_THROW(frontend::LanguageFromString("auto"), UsageError);  // the caller resolves auto
}

TEST(FrontEndLanguage, RomajiIsJapaneseAndEnglishIsEnglish) {
  EXPECT_EQ(frontend::DetectLanguage("mukashi mukashi aru tokoro ni"), frontend::Language::kJapanese);
  EXPECT_EQ(frontend::DetectLanguage("Mukashi mukashi, aru tokoro ni ojiisan to obaasan ga sunde imashita."), frontend::Language::kJapanese);
  EXPECT_EQ(frontend::DetectLanguage("kon'nichiwa"), frontend::Language::kJapanese);
  EXPECT_EQ(frontend::DetectLanguage("tōkyō ni ikimasu"), frontend::Language::kJapanese);
  EXPECT_EQ(frontend::DetectLanguage("The birch canoe slid on the smooth planks."), frontend::Language::kEnglish);
  EXPECT_EQ(frontend::DetectLanguage("I paid $25 for 3 books."), frontend::Language::kEnglish);
  EXPECT_EQ(frontend::DetectLanguage("..."), frontend::Language::kEnglish);  // no words: English (nothing to say later)
}

TEST(FrontEndLanguage, KanaIsJapaneseEvenAmongLatin) {
  EXPECT_EQ(frontend::DetectLanguage("むかしむかし"), frontend::Language::kJapanese);
  EXPECT_EQ(frontend::DetectLanguage("コーヒー"), frontend::Language::kJapanese);
  EXPECT_EQ(frontend::DetectLanguage("kore wa ペン desu"), frontend::Language::kJapanese);
}

TEST(FrontEndLanguage, RomajiThatIsAlsoEnglishStaysEnglish) {
  if (!std::filesystem::exists(frontend::kEnglishWordListPath))
    GTEST_SKIP() << frontend::kEnglishWordListPath << " is missing (Debian package pocketsphinx-en-us)";
  // Every word below parses as romaji; the word list decides.
  EXPECT_EQ(frontend::DetectLanguage("go home"), frontend::Language::kEnglish);
  EXPECT_EQ(frontend::DetectLanguage("Banana, mama, tomato."), frontend::Language::kEnglish);
  EXPECT_EQ(frontend::DetectLanguage("sushi o tabemasu"), frontend::Language::kJapanese);  // a tie goes to Japanese
  EXPECT_EQ(frontend::DetectLanguage("watashi wa gakusei desu"), frontend::Language::kJapanese);
}

TEST(FrontEndLanguage, KanjiAreRefusedWithTheAdviceToWriteKanaOrRomaji) {
  const InputError error = ErrorOf([] { frontend::DetectLanguage("昔"); });
  EXPECT_EQ(error.file(), "text");
  EXPECT_EQ(error.place(), "byte 0");
  EXPECT_NE(error.cause().find("U+6614"), std::string::npos) << error.what();
  EXPECT_NE(error.cause().find("kanji"), std::string::npos) << error.what();
  EXPECT_NE(error.cause().find("kana or romaji"), std::string::npos) << error.what();
  EXPECT_EQ(ErrorOf([] { frontend::DetectLanguage("むかし昔"); }).place(), "byte 9");
}

TEST(FrontEndLanguage, OtherScriptsAreRefusedNamingTheCharacterAndItsByte) {
  const InputError russian = ErrorOf([] { frontend::DetectLanguage("Привет"); });
  EXPECT_EQ(russian.place(), "byte 0");
  EXPECT_NE(russian.cause().find("'П' (U+041F, Cyrillic)"), std::string::npos) << russian.what();
  const InputError greek = ErrorOf([] { frontend::DetectLanguage("hello Γειά"); });
  EXPECT_EQ(greek.place(), "byte 6");
  EXPECT_NE(greek.cause().find("Greek"), std::string::npos) << greek.what();
  EXPECT_NE(ErrorOf([] { frontend::DetectLanguage("مرحبا"); }).cause().find("Arabic"), std::string::npos);
  EXPECT_NE(ErrorOf([] { frontend::DetectLanguage("안녕"); }).cause().find("U+C548, Hangul"), std::string::npos);
  EXPECT_NE(ErrorOf([] { frontend::DetectLanguage("ሰላም"); }).cause().find("Ethiopic"), std::string::npos);
  // A character of no known script or symbol block: its code point.
  EXPECT_NE(ErrorOf([] { frontend::DetectLanguage("la \U0001D11E"); }).cause().find("'\U0001D11E' (U+1D11E)"), std::string::npos);
  // Emoji and other symbols are passed over, not refused.
  EXPECT_EQ(frontend::DetectLanguage("ok \U0001F600 \u2192 fine"), frontend::Language::kEnglish);
  EXPECT_EQ(frontend::NormaliseEnglishText("ok \U0001F600 \u2192 fine"), "ok fine");
}

TEST(FrontEndLanguage, InvalidUtf8IsRefusedAtItsByte) {
  const InputError stray = ErrorOf([] { frontend::DetectLanguage("ab\xff"); });
  EXPECT_EQ(stray.place(), "byte 2");
  EXPECT_NE(stray.cause().find("invalid UTF-8"), std::string::npos);
  EXPECT_EQ(ErrorOf([] { frontend::DetectLanguage("x\xC0\xAF"); }).place(), "byte 1");        // overlong '/'
  EXPECT_EQ(ErrorOf([] { frontend::DetectLanguage("abc\xE3\x81"); }).place(), "byte 3");      // truncated
  EXPECT_EQ(ErrorOf([] { frontend::DetectLanguage("\xED\xA0\x80"); }).place(), "byte 0");     // a surrogate
  EXPECT_EQ(ErrorOf([] { frontend::SplitIntoChunks("Fine. Then\xff."); }).place(), "byte 10");
}

// ---------------------------------------------------------------------------------------------
// English normalisation

TEST(EnglishNormalisation, LeavesWhatFliteAlreadyReadsAlone) {
  // The probe behind the list in front_end.h: flite reads these as a person would.
  const std::string text = "Dr. Smith paid $25.50 on the 3rd of May, at 10% interest, Mr. and Mrs. Jones "
                           "live on Elm St. near St. Paul's; 1,234 people, 3.14, 1/2 cup, at 10:30, the 1990s, "
                           "Tom vs. Jerry, 2+2=4, the FBI and the U.S.A. etc.";
  EXPECT_EQ(frontend::NormaliseEnglishText(text), text);
  const std::vector<std::string> phones = frontend::TranscribeWithFlite(text);
  EXPECT_TRUE(HasRun(phones, "d aa k t er s m ih th")) << Joined(phones);  // doctor Smith
  EXPECT_TRUE(HasRun(phones, "d aa l er z f ih f t iy s eh n t s"));      // dollars fifty cents
  EXPECT_TRUE(HasRun(phones, "th er d"));                                   // third
  EXPECT_TRUE(HasRun(phones, "p er s eh n t"));                             // per cent
  EXPECT_TRUE(HasRun(phones, "m ih s t er"));                               // mister
  EXPECT_TRUE(HasRun(phones, "s t r iy t"));                                // Elm street
  EXPECT_TRUE(HasRun(phones, "s ey n t p ao l"));                           // saint Paul
  EXPECT_TRUE(HasRun(phones, "v er s ax z"));                               // versus
}

TEST(EnglishNormalisation, ExpandsWhatFliteMisreads) {
  const std::pair<const char*, const char*> cases[] = {
      {"Apples, e.g. these.", "Apples, for example these."},
      {"One, i.e. this", "One, that is this"},
      {"Prof. Lee and John Smith Jr. and Mt. Fuji", "professor Lee and John Smith junior and mount Fuji"},
      {"It was Acme Inc. He left.", "It was Acme incorporated. He left."},
      {"Acme Ltd. and Acme Co. are rivals", "Acme limited and Acme company are rivals"},
      {"No. 5 on Jan. 5 and Fifth Ave.", "number 5 on January 5 and Fifth avenue."},
      {"I said No. Then", "I said No. Then"},  // "No." before no number stays a word
      {"Born in 1998.", "Born in nineteen ninety eight."},
      {"since 1066, in 1905, in 1900, in 2005, by 2021", "since ten sixty six, in nineteen oh five, in nineteen hundred, "
                                                          "in two thousand five, by twenty twenty one"},
      {"the summer of 1969, a total of 1500", "the summer of nineteen sixty nine, a total of 1500"},
      {"On May 5, 1998 and 1500 BC", "On May 5, nineteen ninety eight and fifteen hundred BC"},
      {"1776 men", "1776 men"},  // a quantity stays a number
      {"£20, £1, €3.50, ¥100 and £5 million", "20 pounds, 1 pound, 3 euros 50 cents, 100 yen and 5 million pounds"},
      {"$0.99 and $0.01", "99 cents and 1 cent"},
      {"We are #1.", "We are number 1."},
      {"Tom & Jerry do R&D", "Tom and Jerry do R and D"},
      {"70 kg, 1 km, 5km, 25°C, 30 ° C, 20℉ and 60 mph", "70 kilograms, 1 kilometer, 5 kilometers, 25 degrees Celsius, "
                                                         "30 degrees Celsius, 20 degrees Fahrenheit and 60 miles per hour"},
      {"6 x 7 is 3 * 14, 2x faster, 1920x1080", "6 times 7 is 3 times 14, 2 times faster, 1920 by 1080"},
      {"“Café” — naïve ‘résumé’…", "\"Cafe\", naive 'resume'..."},
      {"  spaced\tout\n text  ", "spaced out text"},
  };
  for (const auto& [input, expected] : cases) EXPECT_EQ(frontend::NormaliseEnglishText(input), expected) << input;
}

TEST(EnglishNormalisation, FliteThenReadsTheExpansions) {
  // What flite made of the raw forms (the probe) is gone after normalisation.
  const auto phones = [](const std::string& text) { return frontend::TranscribeWithFlite(frontend::NormaliseEnglishText(text)); };
  EXPECT_TRUE(HasRun(frontend::TranscribeWithFlite("Tom & Jerry"), "ae m p er s ae n d"));  // flite: ampersand
  EXPECT_FALSE(HasRun(phones("Tom & Jerry"), "ae m p er s ae n d"));
  EXPECT_TRUE(HasRun(frontend::TranscribeWithFlite("e.g."), "iy jh iy"));  // flite: "e g"
  EXPECT_TRUE(HasRun(phones("e.g."), "f ao r"));
  // flite's number model reads some years as cardinals, depending on the context ("Born in
  // 1998." is a year to it, "He was born in 1998. In 2021 …" is not).
  EXPECT_TRUE(HasRun(frontend::TranscribeWithFlite("In 1492 Columbus sailed."), "w ah n th aw z ax n d"));
  EXPECT_FALSE(HasRun(phones("In 1492 Columbus sailed."), "th aw z ax n d"));
  EXPECT_TRUE(HasRun(phones("In 1492 Columbus sailed."), "f ao r t iy n"));
  EXPECT_TRUE(HasRun(frontend::TranscribeWithFlite("He was born in 1998. In 2021 he paid."), "th aw z ax n d"));
  EXPECT_FALSE(HasRun(phones("He was born in 1998. In 2021 he paid."), "th aw z ax n d"));
  EXPECT_TRUE(HasRun(frontend::TranscribeWithFlite("70 kg"), "k ey jh iy"));  // flite spells "k g"
  EXPECT_FALSE(HasRun(phones("70 kg"), "k ey jh iy"));
}

TEST(EnglishNormalisation, RefusesKanaAndOtherScripts) {
  const InputError kana = ErrorOf([] { frontend::NormaliseEnglishText("hello むかし"); });
  EXPECT_EQ(kana.place(), "byte 6");
  EXPECT_NE(kana.cause().find("--lang ja"), std::string::npos) << kana.what();
  EXPECT_NE(ErrorOf([] { frontend::NormaliseEnglishText("Привет"); }).cause().find("U+041F"), std::string::npos);
  EXPECT_NE(ErrorOf([] { frontend::NormaliseEnglishText("a 昔"); }).cause().find("kanji"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Chunking

TEST(Chunking, SplitsAtSentenceEndsAndBlankLines) {
  const auto chunks = frontend::SplitIntoChunks("One two. Three four! Five six? Seven\n\nEight\nnine.  \"Ten.\" Eleven");
  const std::vector<std::string> expected = {"One two.", "Three four!", "Five six?", "Seven", "Eight\nnine.",
                                             "\"Ten.\"", "Eleven"};
  EXPECT_EQ(chunks, expected);
}

TEST(Chunking, AbbreviationsInitialsAndDecimalsDoNotEndASentence) {
  const auto chunks = frontend::SplitIntoChunks(
      "Dr. Smith met Mr. Jones at 3.14 p.m. on St. Paul's Rd. He left. J. R. R. Tolkien wrote e.g. this, "
      "No. 5 etc. and more etc. Then the U.S.A. grew. Well... Yes.");
  const std::vector<std::string> expected = {"Dr. Smith met Mr. Jones at 3.14 p.m. on St. Paul's Rd.", "He left.",
                                             "J. R. R. Tolkien wrote e.g. this, No. 5 etc. and more etc.",
                                             "Then the U.S.A. grew.", "Well...", "Yes."};
  EXPECT_EQ(chunks, expected);
}

TEST(Chunking, JapaneseFullStopsEndSentences) {
  EXPECT_EQ(frontend::SplitIntoChunks("むかしむかし。あるところに！おじいさん？"),
            (std::vector<std::string>{"むかしむかし。", "あるところに！", "おじいさん？"}));
  EXPECT_EQ(frontend::SplitIntoChunks("mukashi mukashi. aru tokoro ni."),
            (std::vector<std::string>{"mukashi mukashi.", "aru tokoro ni."}));
}

TEST(Chunking, LongSentencesAreCutAtTheirLastCommaWithinTheLimit) {
  std::string text;
  for (int i = 1; i <= 50; ++i) text.append("w").append(std::to_string(i)).append(i == 12 || i == 30 ? ", " : " ");
  const auto chunks = frontend::SplitIntoChunks(text, 40);
  ASSERT_EQ(chunks.size(), 2u);
  EXPECT_TRUE(chunks[0].starts_with("w1 ")) << chunks[0];
  EXPECT_TRUE(chunks[0].ends_with(" w30,")) << chunks[0];
  EXPECT_TRUE(chunks[1].starts_with("w31 ")) << chunks[1];
  // Without commas: at the limit.
  std::string plain;
  for (int i = 1; i <= 100; ++i) plain += "word ";
  const auto cut = frontend::SplitIntoChunks(plain, 40);
  ASSERT_EQ(cut.size(), 3u);
  EXPECT_EQ(std::count(cut[0].begin(), cut[0].end(), ' '), 39);
  EXPECT_EQ(std::count(cut[2].begin(), cut[2].end(), ' '), 19);
  EXPECT_THROW(frontend::SplitIntoChunks("a b", 0), UsageError);
}

TEST(Chunking, KanaWithoutSpacesIsCutOnlyBeforeAFullSizeKana) {
  std::string text;
  for (int i = 0; i < 60; ++i) text += "きょうはがっこうへいきましょう";
  const auto chunks = frontend::SplitIntoChunks(text, 10);
  ASSERT_GT(chunks.size(), 10u);
  std::string joined;
  for (const std::string& chunk : chunks) {
    joined += chunk;
    EXPECT_LE(chunk.size(), 3u * 5u * 10u);  // 10 pieces of 3 kana (and a small kana or ー after) of 3 bytes
    EXPECT_NO_THROW(frontend::ParseJapanese(chunk)) << chunk;                // no chunk starts with ょ or ー
  }
  EXPECT_EQ(joined, text);
}

TEST(Chunking, PiecesWithNothingToSayAreDropped) {
  EXPECT_EQ(frontend::SplitIntoChunks("Hello. ... World. !?"), (std::vector<std::string>{"Hello.", "World."}));
  EXPECT_TRUE(frontend::SplitIntoChunks("").empty());
  EXPECT_TRUE(frontend::SplitIntoChunks("  ... !!\n\n 。、").empty());
}

// ---------------------------------------------------------------------------------------------
// Speaking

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
      const InputError error = ErrorOf([&] { frontend::SpeakChunk(text, language, {1.0, false}); });
      EXPECT_EQ(error.file(), "text");
      EXPECT_NE(error.cause().find("nothing to say"), std::string::npos) << text << ": " << error.what();
    }
  }
  EXPECT_NE(ErrorOf([] { frontend::SpeakChunk("昔", frontend::Language::kJapanese, {1.0, false}); }).cause().find("kanji"), std::string::npos);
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

