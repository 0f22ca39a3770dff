// The speech types every front end and voice shares: timed phone (or word) segments, and a
// waveform with the phones and words it was made from.
#pragma once

#include <string>
#include <vector>

#include "viaface/corpus/audio.h"

namespace viaface::frontend {

struct PhoneSegment {
  std::string phone;  // the front end's phone name (flite's ARPAbet, lower case; the Japanese
                      // front end's phonemes; "pau" for silence), or a word on a words tier
  double start_s = 0, end_s = 0;
};

struct Speech {
  corpus::Audio audio;               // mono, at the voice's rate (16 kHz for flite's slt voice)
  std::vector<PhoneSegment> phones;  // contiguous, covering the audio
  std::vector<PhoneSegment> words;   // the words (phone = the word, lower case), in order
};

}  // namespace viaface::frontend
