// Japanese speech through libespeak-ng (voice "ja", from kana): the waveform and the timed
// phonemes of espeak's phoneme events, mapped onto the Japanese front end's phonemes.
//
// espeak-ng's Japanese phoneme names (its -x output, e.g. "m,ukas\,imuk'as\i k_j'ou gakk'ou"):
// vowels a i u e o; consonants k g s z t d n h b p m j(=y) r w; s\ (ɕ, our "sh"),
// t_s\ (our "ch"), d_z\ (our "j"), t_s (our "ts"), p\ (ɸ, our "f"), _j suffix for palatalised
// (k_j → "ky"), N\ / N (moraic N), a doubled consonant for Q, ' and , for stress (dropped).
// The map is in espeak_speech.cpp (kEspeakToFrontEnd); see SpeakJapaneseWithEspeak for how
// the two sequences are aligned.
#pragma once

#include <string>
#include <vector>

#include "viaface/frontend/japanese_front_end.h"
#include "viaface/frontend/speech.h"

namespace viaface::frontend {

struct EspeakOptions {
  std::string voice = "ja";
  int rate_wpm = 175;  // espeak's speaking rate (words per minute; 80–450)
};

/// Speaks UTF-8 text (synchronous mode, espeakCHARS_UTF8); phones are espeak's own phoneme
/// names with times from espeakEVENT_PHONEME events, "pau" filling silences. Throws InputError
/// when espeak-ng cannot be initialised, lacks the voice, or produces no samples.
Speech SpeakWithEspeak(const std::string& text, const EspeakOptions& options = {});

/// Speaks Japanese morae (as hiragana) and labels the audio with the front end's phonemes:
/// espeak's phonemes are mapped and aligned to MoraePhonemes(morae); when the sequences do not
/// match one to one, the front end's mora-timed phones are scaled to the voiced span instead
/// (`aligned` false). Phones are contiguous and cover the audio.
struct JapaneseSpeech {
  Speech speech;       // speech.phones in front-end phonemes
  bool aligned = true;  // espeak's timing used phone by phone
};
JapaneseSpeech SpeakJapaneseWithEspeak(const std::vector<Mora>& morae, const EspeakOptions& options = {});

}  // namespace viaface::frontend
