#include "viaface/frontend/viseme_tables.h"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include "error_of.h"
#include "viaface/frontend/flite_speech.h"
#include "viaface/frontend/japanese_front_end.h"

namespace viaface::frontend {
namespace {

using viaface::testing::ErrorOf;

// Microsoft SAPI SPVISEMES, transcribed from its enum's comments independently of the table.
const std::map<int, std::vector<std::string>> kSapiVisemes = {
    {0, {"pau"}}, {1, {"ae", "ax", "ah"}}, {2, {"aa"}}, {3, {"ao"}}, {4, {"ey", "eh", "uh"}}, {5, {"er"}},
    {6, {"y", "iy", "ih"}}, {7, {"w", "uw"}}, {8, {"ow"}}, {9, {"aw"}}, {10, {"oy"}}, {11, {"ay"}},
    {12, {"hh"}}, {13, {"r"}}, {14, {"l"}}, {15, {"s", "z"}}, {16, {"sh", "ch", "jh", "zh"}},
    {17, {"th", "dh"}}, {18, {"f", "v"}}, {19, {"d", "t", "n"}}, {20, {"k", "g", "ng"}}, {21, {"p", "b", "m"}}};

// AWS Polly "Phoneme/Viseme Table, English (US)", IPA rows written in flite's ARPAbet.
const std::map<std::string, std::string> kPollyEnglish = {
    {"b", "p"},   {"d", "t"},   {"jh", "S"}, {"dh", "T"}, {"f", "f"},  {"g", "k"},  {"hh", "k"}, {"y", "i"},
    {"k", "k"},   {"l", "t"},   {"m", "p"},  {"n", "t"},  {"ng", "k"}, {"p", "p"},  {"r", "r"},  {"s", "s"},
    {"sh", "S"},  {"t", "t"},   {"ch", "S"}, {"th", "T"}, {"v", "f"},  {"w", "u"},  {"z", "s"},  {"zh", "S"},
    {"ax", "@"},  {"ae", "a"},  {"ay", "a"}, {"aw", "a"}, {"aa", "a"}, {"ey", "e"}, {"er", "E"}, {"eh", "E"},
    {"iy", "i"},  {"ih", "i"},  {"ow", "o"}, {"ao", "O"}, {"oy", "O"}, {"uw", "u"}, {"uh", "u"}, {"ah", "E"},
    {"pau", "sil"}};

const std::set<std::string> kPollyVisemes = {"p", "t", "S", "T", "f", "k", "i", "r", "s",
                                             "u", "@", "a", "e", "E", "o", "O", "sil"};

TEST(VisemeTables, AzureIdsAreSapisVisemesForEveryEnglishPhone) {
  for (const auto& [id, phones] : kSapiVisemes)
    for (const std::string& phone : phones) EXPECT_EQ(AzureVisemeId(phone, "en"), id) << phone;
}

TEST(VisemeTables, PollyVisemesAreTheDocumentedEnglishRows) {
  for (const auto& [phone, viseme] : kPollyEnglish) EXPECT_EQ(PollyViseme(phone, "en"), viseme) << phone;
}

TEST(VisemeTables, OculusVisemesMatchMetasExamplePhonemes) {
  const std::map<std::string, std::string> examples = {
      {"pau", "sil"}, {"p", "PP"}, {"b", "PP"}, {"m", "PP"}, {"f", "FF"}, {"v", "FF"}, {"th", "TH"},
      {"t", "DD"},    {"d", "DD"}, {"k", "kk"}, {"g", "kk"}, {"ch", "CH"}, {"jh", "CH"}, {"sh", "CH"},
      {"s", "SS"},    {"z", "SS"}, {"n", "nn"}, {"l", "nn"}, {"r", "RR"}, {"aa", "aa"}, {"eh", "E"},
      {"ih", "I"},    {"ow", "O"}, {"uh", "U"}};
  for (const auto& [phone, viseme] : examples)
    EXPECT_EQ(OculusVisemeNames()[OculusViseme(phone, "en")], viseme) << phone;
}

TEST(VisemeTables, EveryPhoneOfBothFrontEndsIsInEveryTable) {
  const std::string shapes = "ABCDEFGHX";
  for (const auto& [language, inventory] :
       {std::pair{std::string("en"), FlitePhoneInventory()}, std::pair{std::string("ja"), JapanesePhonemeInventory()}}) {
    ASSERT_FALSE(inventory.empty());
    for (const std::string& phone : inventory) {
      const int oculus = OculusViseme(phone, language), azure = AzureVisemeId(phone, language);
      EXPECT_TRUE(oculus >= 0 && oculus < kOculusVisemeCount) << phone;
      EXPECT_TRUE(azure >= 0 && azure <= 21) << phone;
      EXPECT_TRUE(kPollyVisemes.count(std::string(PollyViseme(phone, language)))) << language << " " << phone;
      for (double duration_s : {0.05, 0.4}) {
        const RhubarbRule rule = RhubarbShapes(phone, language, duration_s);
        EXPECT_FALSE(rule.shapes.empty()) << phone;
        for (char c : std::string(rule.shapes) + std::string(rule.second_shapes))
          EXPECT_NE(shapes.find(c), std::string::npos) << phone;
      }
    }
  }
}

TEST(VisemeTables, JapanesePhonemesMapByArticulation) {
  EXPECT_EQ(AzureVisemeId("a:", "ja"), 2);
  EXPECT_EQ(AzureVisemeId("my", "ja"), 21);
  EXPECT_EQ(AzureVisemeId("r", "ja"), 19);  // the flap, like d; English r is 13
  EXPECT_EQ(AzureVisemeId("r", "en"), 13);
  EXPECT_EQ(AzureVisemeId("N", "ja"), 20);  // moraic nasal, dorsal; "n" is alveolar
  EXPECT_EQ(AzureVisemeId("n", "ja"), 19);
  EXPECT_EQ(PollyViseme("ts", "ja"), "s");
  EXPECT_EQ(PollyViseme("j", "ja"), "S");
  EXPECT_EQ(OculusVisemeNames()[OculusViseme("sh", "ja")], "CH");
  EXPECT_EQ(RhubarbShapes("o", "ja", 0.1).shapes, "E");
}

TEST(VisemeTables, StressDigitsAndCaseAreNormalisedButNAndQStayJapanese) {
  EXPECT_EQ(AzureVisemeId("AA1", "en"), 2);
  EXPECT_EQ(PollyViseme("IY0", "en"), "i");
  EXPECT_EQ(NormaliseVisemePhone("N", "ja"), "N");
  EXPECT_EQ(NormaliseVisemePhone("N", "en"), "n");
  EXPECT_EQ(NormaliseVisemePhone("SIL", "en"), "pau");
  EXPECT_EQ(AzureVisemeId("sp", "ja"), 0);
}

TEST(VisemeTables, AnUnknownPhoneIsRefusedNamingItAndTheTable) {
  const std::string error = ErrorOf([] { AzureVisemeId("xx", "en"); });
  EXPECT_NE(error.find("viseme table azure"), std::string::npos) << error;
  EXPECT_NE(error.find("phone 'xx'"), std::string::npos) << error;
  EXPECT_NE(ErrorOf([] { PollyViseme("ky", "en"); }).find("English"), std::string::npos);  // a Japanese phone
  EXPECT_NE(ErrorOf([] { OculusViseme("dh", "ja"); }).find("viseme table oculus"), std::string::npos);
  EXPECT_NE(ErrorOf([] { RhubarbShapes("q", "ja", 0.1); }).find("viseme table rhubarb"), std::string::npos);
}

TEST(VisemeTables, RhubarbRulesFollowRhubarbsLengthDependentChoices) {
  EXPECT_EQ(RhubarbShapes("ah", "en", 0.10).shapes, "C");
  EXPECT_EQ(RhubarbShapes("ah", "en", 0.25).shapes, "D");
  EXPECT_EQ(RhubarbShapes("l", "en", 0.25).shapes, "H");
  EXPECT_EQ(RhubarbShapes("ow", "en", 0.2).second_shapes, "F");
  EXPECT_EQ(RhubarbShapes("b", "en", 0.1).shapes, "A");
}

TEST(VisemeTables, AGeminateTakesTheConsonantItHolds) {
  const std::vector<PhoneSegment> phones = {{"k", 0, 1}, {"a", 1, 2}, {"Q", 2, 3}, {"t", 3, 4},
                                            {"a", 4, 5}, {"Q", 5, 6}, {"pau", 6, 7}};
  const auto resolved = ResolveGeminates(phones, "ja");
  EXPECT_EQ(resolved[2].phone, "t");
  EXPECT_EQ(resolved[5].phone, "a");  // before a pause: the previous phone
  EXPECT_EQ(resolved[2].start_s, 2);
  EXPECT_EQ(ResolveGeminates({{"Q", 0, 1}}, "ja")[0].phone, "pau");
  EXPECT_EQ(ResolveGeminates(phones, "en")[2].phone, "Q");  // English: untouched
}

}  // namespace
}  // namespace viaface::frontend
