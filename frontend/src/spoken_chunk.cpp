// Speaking a chunk (spoken_chunk.h): the text made readable for its front end, timed phones and
// words from flite, espeak-ng or the mora front end, then framed to SpeakChunk's guarantees.
#include "viaface/frontend/spoken_chunk.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <utility>

#include "text_characters.h"
#include "viaface/base/error.h"
#include "viaface/frontend/english_normalisation.h"
#include "viaface/frontend/espeak_speech.h"
#include "viaface/frontend/flite_speech.h"
#include "viaface/frontend/japanese_front_end.h"

namespace viaface::frontend {

using detail::Decode;
using detail::HasSomethingToSay;
using detail::IsReadable;
using detail::IsSilentSymbol;
using detail::RejectUnreadable;

namespace {

constexpr double kMinimumPhone_s = 0.001, kEdgePause_s = 0.05;

/// The text's first 60 or so bytes, whole characters, for messages (tabs and newlines as spaces).
std::string Excerpt(std::string_view text) {
  std::string out;
  for (std::size_t pos = 0; pos < text.size() && out.size() < 60;) {
    char32_t c = 0;
    const int length = Decode(text, pos, &c);
    out += c == '\n' || c == '\t' || c == '\r' ? std::string(" ") : std::string(text.substr(pos, length));
    pos += length;
  }
  return out.size() < text.size() ? out + "…" : out;
}

void CheckRate(double rate) {
  if (!(rate >= 0.25 && rate <= 4.0)) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%g", rate);
    throw UsageError(std::string("--rate ") + buffer + ": the speaking rate must be between 0.25 and 4");
  }
}

[[noreturn]] void NothingToSay(std::string_view chunk) {
  throw InputError("text", "", "nothing to say in '" + Excerpt(chunk) + "' (only spaces or punctuation)");
}

/// Drops what the Japanese front end would misread as kanji: symbols and emoji.
std::string JapaneseReadable(std::string_view text) {
  std::string out;
  for (std::size_t pos = 0; pos < text.size();) {
    char32_t c = 0;
    const int length = Decode(text, pos, &c);
    if (IsSilentSymbol(c)) {
      out += ' ';
    } else if (!IsReadable(c)) {
      RejectUnreadable(text, pos, length, c);
    } else {
      out += text.substr(pos, length);
    }
    pos += length;
  }
  return out;
}

/// Word spans from the morae: each word's phones are found by walking the phones' non-pause
/// entries alongside the morae's phonemes (both TimeJapanese paths keep that order).
std::vector<PhoneSegment> JapaneseWordSegments(std::string_view text, const std::vector<Mora>& morae,
                                               const std::vector<PhoneSegment>& phones) {
  // Slot = index among non-pause phonemes; per mora its first and last slot (-1: none).
  std::vector<int> first_slot(morae.size(), -1), last_slot(morae.size(), -1);
  int slot = 0;
  for (std::size_t m = 0; m < morae.size(); ++m) {
    const Mora& mora = morae[m];
    if (mora.pause()) continue;
    if (mora.phonemes.size() == 1 && mora.phonemes[0] == ":") {
      first_slot[m] = last_slot[m] = slot - 1;  // lengthens the vowel before
      continue;
    }
    first_slot[m] = slot;
    slot += static_cast<int>(mora.phonemes.size());
    last_slot[m] = slot - 1;
  }
  std::vector<int> phone_of_slot;
  for (std::size_t p = 0; p < phones.size(); ++p)
    if (phones[p].phone != "pau") phone_of_slot.push_back(static_cast<int>(p));
  const bool consistent = static_cast<int>(phone_of_slot.size()) == slot;
  std::vector<PhoneSegment> words;
  const double speech_start = phones.empty() ? 0.0 : phones.front().end_s;
  const double speech_end = phones.empty() ? 0.0 : phones.back().start_s;
  for (const JapaneseWord& word : JapaneseWords(text)) {
    int first = -1, last = -1;
    for (int m = word.first_mora; m < word.first_mora + word.mora_count && m < static_cast<int>(morae.size()); ++m) {
      if (first_slot[m] < 0) continue;
      if (first < 0) first = first_slot[m];
      last = last_slot[m];
    }
    if (first < 0) continue;
    double start = 0, end = 0;
    if (consistent) {
      start = phones[phone_of_slot[first]].start_s;
      end = phones[phone_of_slot[last]].end_s;
    } else {
      // Defensive: spread by phoneme position over the speech when the sequences disagree.
      start = speech_start + (speech_end - speech_start) * first / std::max(1, slot);
      end = speech_start + (speech_end - speech_start) * (last + 1) / std::max(1, slot);
    }
    words.push_back({word.text, start, end});
  }
  return words;
}

/// Each phone from where the one before ends (the first from 0); a phone shorter than 1 ms, or a
/// pause after a pause, merged into the one before (a first phone that short into the next).
std::vector<PhoneSegment> ContiguousPhones(const std::vector<PhoneSegment>& phones) {
  std::vector<PhoneSegment> clean;
  for (PhoneSegment p : phones) {
    p.start_s = clean.empty() ? 0.0 : clean.back().end_s;
    p.end_s = std::max(p.end_s, p.start_s);
    if (!clean.empty() && (p.end_s - p.start_s < kMinimumPhone_s || (p.phone == "pau" && clean.back().phone == "pau"))) {
      clean.back().end_s = p.end_s;  // too short, or a second pause: its time goes to the one before
      continue;
    }
    clean.push_back(p);
  }
  if (clean.size() > 1 && clean.front().end_s - clean.front().start_s < kMinimumPhone_s) {
    clean[1].start_s = 0.0;
    clean.erase(clean.begin());
  }
  return clean;
}

/// A 50 ms pause first when the phones do not begin with one (the chunk's words shifted with
/// them, as much silence put before its audio), and last when they do not end with one.
void FrameWithPauses(std::vector<PhoneSegment>& phones, SpokenChunk& chunk) {
  const double sample_s = chunk.audio ? 1.0 / chunk.audio->rate_hz : 0.0;  // the pad is whole samples
  const auto silence = [&](double seconds) {
    return std::vector<float>(static_cast<std::size_t>(std::lround(seconds * chunk.audio->rate_hz)), 0.0f);
  };
  if (phones.empty() || phones.front().phone != "pau") {
    const double shift = chunk.audio ? silence(kEdgePause_s).size() * sample_s : kEdgePause_s;
    for (std::vector<PhoneSegment>* segments : {&phones, &chunk.words}) {
      for (PhoneSegment& p : *segments) {
        p.start_s += shift;
        p.end_s += shift;
      }
    }
    if (!phones.empty()) phones.front().start_s = shift;
    phones.insert(phones.begin(), PhoneSegment{"pau", 0.0, shift});
    if (chunk.audio) {
      const std::vector<float> pad = silence(kEdgePause_s);
      chunk.audio->samples.insert(chunk.audio->samples.begin(), pad.begin(), pad.end());
    }
  }
  if (phones.back().phone != "pau") {
    const double start = phones.back().end_s;
    phones.push_back({"pau", start, start + kEdgePause_s});
  }
}

/// The words clipped to [0, end_s], in order (none before the end of the one before); those
/// with nothing left dropped.
std::vector<PhoneSegment> ClippedWords(const std::vector<PhoneSegment>& words, double end_s) {
  std::vector<PhoneSegment> clipped;
  for (PhoneSegment w : words) {
    w.start_s = std::clamp(w.start_s, clipped.empty() ? 0.0 : clipped.back().end_s, end_s);
    w.end_s = std::clamp(w.end_s, w.start_s, end_s);
    if (w.end_s > w.start_s) clipped.push_back(std::move(w));
  }
  return clipped;
}

/// NormaliseEnglishText, then flite.
void SpeakEnglish(std::string_view chunk, const FrontEndOptions& options, SpokenChunk& out) {
  const std::string text = NormaliseEnglishText(chunk);
  if (!HasSomethingToSay(text)) NothingToSay(chunk);
  Speech speech = SpeakWithFlite(text, options.rate);
  if (std::none_of(speech.phones.begin(), speech.phones.end(), [](const PhoneSegment& p) { return p.phone != "pau"; }))
    NothingToSay(chunk);
  out.phones = std::move(speech.phones);
  out.words = std::move(speech.words);
  if (options.waveform) out.audio = std::move(speech.audio);
}

/// ParseJapanese, then espeak-ng aligned to the morae (with waveform) or the morae's own timing.
void SpeakJapanese(std::string_view chunk, const FrontEndOptions& options, SpokenChunk& out) {
  const std::string text = JapaneseReadable(chunk);
  if (!HasSomethingToSay(text)) NothingToSay(chunk);
  const std::vector<Mora> morae = ParseJapanese(text);
  if (std::all_of(morae.begin(), morae.end(), [](const Mora& m) { return m.pause(); })) NothingToSay(chunk);
  if (options.waveform) {
    EspeakOptions espeak;
    // espeak-ng's rate is in words per minute, 175 by default, within 80–450: rates outside
    // 0.46–2.57 are clamped there.
    espeak.rate_wpm = std::clamp(static_cast<int>(std::lround(175.0 * options.rate)), 80, 450);
    JapaneseSpeech speech = SpeakJapaneseWithEspeak(morae, espeak);
    out.phones = std::move(speech.speech.phones);
    out.audio = std::move(speech.speech.audio);
    out.espeak_aligned = speech.aligned;
  } else {
    MoraTimingOptions timing;
    timing.morae_per_minute *= options.rate;
    timing.pause_s /= options.rate;
    timing.edge_pause_s /= options.rate;
    out.phones = MoraTimedPhones(morae, timing);
  }
  out.words = JapaneseWordSegments(text, morae, out.phones);
}

}  // namespace

void FrameSpokenChunk(SpokenChunk& chunk) {
  std::vector<PhoneSegment> phones = ContiguousPhones(chunk.phones);
  FrameWithPauses(phones, chunk);
  if (chunk.audio) {
    // The audio and the phones end together: silence pads the audio, the last pause the phones.
    const auto target = static_cast<std::size_t>(std::lround(phones.back().end_s * chunk.audio->rate_hz));
    if (chunk.audio->samples.size() < target) chunk.audio->samples.resize(target, 0.0f);
    phones.back().end_s = chunk.audio->duration_s();
  }
  chunk.words = ClippedWords(chunk.words, phones.back().end_s);
  chunk.phones = std::move(phones);
}

SpokenChunk SpeakChunk(std::string_view chunk, Language language, const FrontEndOptions& options) {
  CheckRate(options.rate);
  SpokenChunk out;
  out.language = language;
  out.text = std::string(chunk);
  if (language == Language::kEnglish) {
    SpeakEnglish(chunk, options, out);
  } else {
    SpeakJapanese(chunk, options, out);
  }
  FrameSpokenChunk(out);
  return out;
}

std::vector<std::string> FrontEndPhoneInventory(Language language) {
  return language == Language::kEnglish ? FlitePhoneInventory() : JapanesePhonemeInventory();
}

}  // namespace viaface::frontend
