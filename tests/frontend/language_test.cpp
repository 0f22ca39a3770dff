#include "viaface/frontend/language.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "frontend_test_support.h"
#include "viaface/base/error.h"
#include "viaface/frontend/english_normalisation.h"
#include "viaface/frontend/text_chunking.h"

namespace viaface::frontend {
namespace {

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
  const InputError error = testing::ThrownError([] { frontend::DetectLanguage("昔"); });
  EXPECT_EQ(error.file(), "text");
  EXPECT_EQ(error.place(), "byte 0");
  EXPECT_NE(error.cause().find("U+6614"), std::string::npos) << error.what();
  EXPECT_NE(error.cause().find("kanji"), std::string::npos) << error.what();
  EXPECT_NE(error.cause().find("kana or romaji"), std::string::npos) << error.what();
  EXPECT_EQ(testing::ThrownError([] { frontend::DetectLanguage("むかし昔"); }).place(), "byte 9");
}

TEST(FrontEndLanguage, OtherScriptsAreRefusedNamingTheCharacterAndItsByte) {
  const InputError russian = testing::ThrownError([] { frontend::DetectLanguage("Привет"); });
  EXPECT_EQ(russian.place(), "byte 0");
  EXPECT_NE(russian.cause().find("'П' (U+041F, Cyrillic)"), std::string::npos) << russian.what();
  const InputError greek = testing::ThrownError([] { frontend::DetectLanguage("hello Γειά"); });
  EXPECT_EQ(greek.place(), "byte 6");
  EXPECT_NE(greek.cause().find("Greek"), std::string::npos) << greek.what();
  EXPECT_NE(testing::ThrownError([] { frontend::DetectLanguage("مرحبا"); }).cause().find("Arabic"), std::string::npos);
  EXPECT_NE(testing::ThrownError([] { frontend::DetectLanguage("안녕"); }).cause().find("U+C548, Hangul"), std::string::npos);
  EXPECT_NE(testing::ThrownError([] { frontend::DetectLanguage("ሰላም"); }).cause().find("Ethiopic"), std::string::npos);
  // A character of no known script or symbol block: its code point.
  EXPECT_NE(testing::ThrownError([] { frontend::DetectLanguage("la \U0001D11E"); }).cause().find("'\U0001D11E' (U+1D11E)"), std::string::npos);
  // Emoji and other symbols are passed over, not refused.
  EXPECT_EQ(frontend::DetectLanguage("ok \U0001F600 \u2192 fine"), frontend::Language::kEnglish);
  EXPECT_EQ(frontend::NormaliseEnglishText("ok \U0001F600 \u2192 fine"), "ok fine");
}

TEST(FrontEndLanguage, InvalidUtf8IsRefusedAtItsByte) {
  const InputError stray = testing::ThrownError([] { frontend::DetectLanguage("ab\xff"); });
  EXPECT_EQ(stray.place(), "byte 2");
  EXPECT_NE(stray.cause().find("invalid UTF-8"), std::string::npos);
  EXPECT_EQ(testing::ThrownError([] { frontend::DetectLanguage("x\xC0\xAF"); }).place(), "byte 1");        // overlong '/'
  EXPECT_EQ(testing::ThrownError([] { frontend::DetectLanguage("abc\xE3\x81"); }).place(), "byte 3");      // truncated
  EXPECT_EQ(testing::ThrownError([] { frontend::DetectLanguage("\xED\xA0\x80"); }).place(), "byte 0");     // a surrogate
  EXPECT_EQ(testing::ThrownError([] { frontend::SplitIntoChunks("Fine. Then\xff."); }).place(), "byte 10");
}

}  // namespace
}  // namespace viaface::frontend
