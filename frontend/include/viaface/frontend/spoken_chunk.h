// One chunk of text spoken: the front end's timed phones and words (English by flite, Japanese
// by the mora front end), framed by pauses, with the text-to-speech waveform whose timing they
// are when asked.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "viaface/corpus/audio.h"
#include "viaface/frontend/language.h"
#include "viaface/frontend/speech.h"

namespace viaface::frontend {

struct FrontEndOptions {
  double rate = 1.0;          // speaking-rate factor (> 1 faster), 0.25 … 4
  bool waveform = true;       // also make the text-to-speech audio (flite / espeak-ng)
};

/// Phones (front-end names: flite's ARPAbet, the Japanese front end's phonemes; "pau" for
/// pauses), contiguous from 0, framed by "pau"; words with their spans; the TTS waveform when
/// asked (then the phones are its timing).
struct SpokenChunk {
  Language language = Language::kEnglish;
  std::string text;
  std::vector<PhoneSegment> phones;
  std::vector<PhoneSegment> words;
  std::optional<corpus::Audio> audio;
  bool espeak_aligned = true;  // Japanese with waveform: espeak's timing used phone by phone
};

/// English: NormaliseEnglishText, then flite (SpeakWithFlite; its duration model scaled by
/// 1/rate; the audio dropped when !waveform). Japanese: ParseJapanese, then with waveform
/// espeak-ng at 175·rate words per minute (clamped to espeak's 80–450) aligned to the morae,
/// without it MoraTimedPhones at 340·rate morae per minute (pauses scaled by 1/rate).
/// Guarantees: phones contiguous from 0, none shorter than 1 ms (merged into the one before),
/// no two pauses in a row, "pau" first and last (a 50 ms pause, with silence in the audio, is
/// added if the synthesiser left none), the audio as long as the phones, words inside them.
/// Throws UsageError for a rate outside [0.25, 4]; InputError("text", …) for a chunk with
/// nothing to say (empty, only spaces or punctuation) or that the front end cannot read.
SpokenChunk SpeakChunk(std::string_view chunk, Language language, const FrontEndOptions& options = {});

/// Enforces SpeakChunk's guarantees on timed phones (SpeakChunk calls it; public for callers
/// that time phones themselves, and for tests): each phone starts where the one before ends
/// (the first at 0); a phone shorter than 1 ms gives its time to the one before (the first to
/// the next); a pause after a pause merges into it; a 50 ms "pau" is put first or last when the
/// phones do not begin or end with one, with as much silence added to the audio; the audio is
/// padded with silence to the phones' end, or the last pause stretched to the audio's end; words
/// are clipped to the phones, in order, and dropped when nothing of them is left.
void FrameSpokenChunk(SpokenChunk& chunk);

/// Every phone a front end can produce (for the load-time check against a codex), sorted:
/// English FlitePhoneInventory() (read from flite: 39 ARPAbet phones, "ax" and "pau"), Japanese
/// JapanesePhonemeInventory() (the mora table's phonemes, long vowels, N, Q and "pau").
std::vector<std::string> FrontEndPhoneInventory(Language language);

}  // namespace viaface::frontend
