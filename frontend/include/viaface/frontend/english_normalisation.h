// English text normalisation for flite: what flite's own text analysis misreads (abbreviations,
// years, currencies it drops, units, symbols) spelled out, and typography folded to ASCII.
#pragma once

#include <string>
#include <string_view>

namespace viaface::frontend {

/// English text normalisation before flite, only where flite's own text analysis reads wrongly
/// (probed; english_normalisation_test.cpp keeps the evidence). flite already reads as a person
/// would: cardinals, "1,234", decimals, ordinals "3rd", "$25.50", "$1 million", "10%", fractions
/// "1/2", times "10:30", "1990s", "Dr." / "St." (doctor / drive, saint / street by context), "Mr."
/// "Mrs." "vs." "etc.", "+", "=", initialisms (FBI, U.S.A.), and it pauses at , ; : . ! ? Added
/// here: e.g. i.e. Prof. Jr. Sr. Mt. Ave. Inc. Ltd. Co. approx. … (flite spells them or reads "Co."
/// as Colorado), "No. 5", "Jan. 5"; years 1000–2099 after a cue ("in 1492", "since 1066", "the
/// summer of 1969", "May 5, 1998", "1500 BC": flite's number model reads some as cardinals, "one
/// thousand four hundred ninety two", depending on the context); "£20" "€5" "¥100" (flite drops the
/// sign), "$0.99" → 99 cents; "#1" → number one; "&" → and (flite: "ampersand"); units after a
/// number (km kg cm mm m g mg ml mph km/h ft lb oz Hz °C °F °); "6 x 7" → times, "2x" → 2 times,
/// "1920x1080" → by; typographic quotes and dashes, letters with diacritics folded to ASCII (é →
/// e), an em dash read as a comma. Punctuation is kept. Throws InputError("text", "byte N", …) for
/// kana, kanji or letters of other scripts.
std::string NormaliseEnglishText(std::string_view text);

}  // namespace viaface::frontend
