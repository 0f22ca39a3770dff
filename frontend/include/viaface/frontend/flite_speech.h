// English text-to-speech through flite (CMU lexicon, letter-to-sound, duration model):
// the waveform and the timed phone segments it was made from.
#pragma once

#include <string>
#include <vector>

#include "viaface/frontend/speech.h"

namespace viaface::frontend {

/// Speaks `text` with flite's cmu_us_slt voice. rate: speaking-rate factor (> 1 faster).
/// Throws InputError when flite produces nothing (e.g. empty text).
Speech SpeakWithFlite(const std::string& text, double rate = 1.0);

/// Phones only (no waveform, much faster): flite's lexicon and letter-to-sound for `text`, in
/// order, pauses ("pau") included as flite places them. For coverage counts on large texts.
/// Empty text gives an empty vector.
std::vector<std::string> TranscribeWithFlite(const std::string& text);

/// Every phone flite's English front end can put in a Segment relation, stress digits dropped,
/// sorted: the phones of the CMU lexicon's phone table, of its letter-to-sound rules (whose
/// composite outputs such as "k-s" are split) and of its addenda, plus the voice phone set's
/// silence ("pau"). For cmu_us_slt: the 39 ARPAbet phones, "ax" and "pau". Read from flite at
/// run time, not typed in; every name is checked against the voice's phone set.
std::vector<std::string> FlitePhoneInventory();

/// Whether flite's compiled CMU lexicon (or its addenda) holds `word` (lower case). Note: flite
/// stores only the words its letter-to-sound rules get wrong (that is how it compresses CMUdict),
/// so common words such as "the" or "canoe" are not in it; this is no English dictionary.
bool InFliteLexicon(const std::string& word);

}  // namespace viaface::frontend
