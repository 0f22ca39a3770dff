#include "viaface/frontend/english_normalisation.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "frontend_test_support.h"
#include "viaface/base/error.h"
#include "viaface/frontend/flite_speech.h"

namespace viaface::frontend {
namespace {

TEST(EnglishNormalisation, LeavesWhatFliteAlreadyReadsAlone) {
  // The probe behind the list in english_normalisation.h: flite reads these as a person would.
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
  const InputError kana = testing::ThrownError([] { frontend::NormaliseEnglishText("hello むかし"); });
  EXPECT_EQ(kana.place(), "byte 6");
  EXPECT_NE(kana.cause().find("--lang ja"), std::string::npos) << kana.what();
  EXPECT_NE(testing::ThrownError([] { frontend::NormaliseEnglishText("Привет"); }).cause().find("U+041F"), std::string::npos);
  EXPECT_NE(testing::ThrownError([] { frontend::NormaliseEnglishText("a 昔"); }).cause().find("kanji"), std::string::npos);
}

}  // namespace
}  // namespace viaface::frontend
