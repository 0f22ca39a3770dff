// Viseme classes of both front ends' phones: every class, stress digits and case ignored, the
// case-significant Japanese N and Q, the language-dependent r, unknown phones alone in a class.
#include "viaface/codex/phone_classes.h"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

namespace viaface::codex {
namespace {

TEST(PhoneClassesTest, EveryFliteAndJapanesePhoneHasItsDocumentedClass) {
  const std::map<std::string, std::vector<std::string>> classes = {
      {"silence", {"pau", "sil", "sp", "h#", "#"}},
      {"bilabial", {"p", "b", "m", "py", "by", "my"}},
      {"labiodental", {"f", "v", "\xC9\xB8"}},
      {"dental", {"th", "dh"}},
      {"alveolar", {"t", "d", "n", "s", "z", "l", "ts"}},
      {"postalveolar", {"sh", "zh", "ch", "jh", "j"}},
      {"rounded", {"w", "r", "er"}},
      {"dorsal", {"k", "g", "ng", "y", "hh", "h", "ky", "gy", "hy", "ny", "ry", "N", "Q"}},
      {"open", {"aa", "ae", "ah", "ay", "aw", "a", "a:"}},
      {"mid", {"eh", "ey", "ax", "e", "e:"}},
      {"close", {"iy", "ih", "i", "i:"}},
      {"round-vowel", {"uw", "uh", "ow", "oy", "ao", "o", "o:", "u", "u:"}},
  };
  for (const auto& [viseme, phones] : classes) {
    for (const std::string& phone : phones) EXPECT_EQ(VisemeClass(phone), viseme) << phone;
  }
  // The whole flite inventory and the whole Japanese inventory have a listed class.
  const std::vector<std::string> flite = {"aa", "ae", "ah", "ao", "aw", "ay", "b",  "ch", "d",  "dh",
                                          "eh", "er", "ey", "f",  "g",  "hh", "ih", "iy", "jh", "k",
                                          "l",  "m",  "n",  "ng", "ow", "oy", "p",  "r",  "s",  "sh",
                                          "t",  "th", "uh", "uw", "v",  "w",  "y",  "z",  "zh", "pau"};
  const std::vector<std::string> japanese = {
      "a", "i", "u", "e", "o", "a:", "i:", "u:", "e:", "o:", "k",  "g",  "s",  "z",  "t",  "d",  "n",  "h", "b", "p",
      "m", "y", "r", "w", "f", "sh", "ch", "j",  "ts", "ky", "gy", "ny", "hy", "by", "py", "my", "ry", "N", "Q", "pau"};
  for (const auto* inventory : {&flite, &japanese}) {
    for (const std::string& phone : *inventory) {
      EXPECT_TRUE(classes.count(VisemeClass(phone, inventory == &japanese ? "ja" : "en"))) << phone;
    }
  }
}

TEST(PhoneClassesTest, StressDigitsAndCaseAreIgnored) {
  EXPECT_EQ(VisemeClass("AA1"), "open");
  EXPECT_EQ(VisemeClass("aa0"), "open");
  EXPECT_EQ(VisemeClass("Er2"), "rounded");
  EXPECT_EQ(VisemeClass("UW"), "round-vowel");
  EXPECT_EQ(VisemeClass("SIL"), "silence");
  EXPECT_EQ(VisemeClass("NG"), "dorsal");
  EXPECT_EQ(VisemeClass("P"), "bilabial");
}

TEST(PhoneClassesTest, JapaneseMoraicNasalAndGeminateAreNotFoldedToLowerCase) {
  EXPECT_EQ(VisemeClass("N"), "dorsal");
  EXPECT_EQ(VisemeClass("n"), "alveolar");
  EXPECT_EQ(VisemeClass("Q"), "dorsal");
  EXPECT_EQ(VisemeClass("q"), "q");  // not a phone of either front end
}

TEST(PhoneClassesTest, TheRhoticDependsOnTheLanguage) {
  EXPECT_EQ(VisemeClass("r"), "rounded");
  EXPECT_EQ(VisemeClass("r", "en"), "rounded");
  EXPECT_EQ(VisemeClass("r", "ja"), "alveolar");
  EXPECT_EQ(VisemeClass("ry", "ja"), "dorsal");
  EXPECT_EQ(VisemeClass("w", "ja"), "rounded");
}

TEST(PhoneClassesTest, AnUnlistedPhoneIsItsOwnClass) {
  EXPECT_EQ(VisemeClass("ix"), "ix");
  EXPECT_EQ(VisemeClass("IX0"), "ix");
  EXPECT_NE(VisemeClass("ix"), VisemeClass("ux"));
}

// Schwa (ARPAbet "ax") was once a class of its own, so a codex without it had no same-class
// stand-in. It is a mid central vowel: with eh, not with the wide-open ah.
TEST(PhoneClassesTest, SchwaIsAMidVowelWithStressAndCaseIgnored) {
  EXPECT_EQ(VisemeClass("ax"), "mid");
  EXPECT_EQ(VisemeClass("AX0"), "mid");
  EXPECT_EQ(VisemeClass("ax", "en"), VisemeClass("eh", "en"));
  EXPECT_NE(VisemeClass("ax"), VisemeClass("ah"));
  EXPECT_FALSE(IsSilencePhone("ax"));
}

TEST(PhoneClassesTest, SilencePhonesAreThePausesAndTheEdge) {
  for (const char* p : {"pau", "sil", "sp", "h#", "#", "PAU", "SIL"}) EXPECT_TRUE(IsSilencePhone(p)) << p;
  for (const char* p : {"p", "aa", "N", "Q", "", "pause"}) EXPECT_FALSE(IsSilencePhone(p)) << p;
}

}  // namespace
}  // namespace viaface::codex
