#include "viaface/frontend/espeak_speech.h"

#include <espeak-ng/speak_lib.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>

#include "viaface/base/error.h"

namespace viaface::frontend {
namespace {

// espeak-ng keeps global state (one voice, one callback): initialise once, speak one at a time.
std::mutex espeak_mutex;

struct Capture {
  std::vector<float> samples;
  struct Event {
    std::string phoneme;
    double time_s;
  };
  std::vector<Event> events;
};
Capture* capture = nullptr;  // guarded by espeak_mutex

int OnSynth(short* wav, int count, espeak_EVENT* events) {
  if (capture == nullptr) return 0;
  for (int i = 0; wav != nullptr && i < count; ++i) capture->samples.push_back(wav[i] / 32768.0f);
  for (espeak_EVENT* e = events; e != nullptr && e->type != espeakEVENT_LIST_TERMINATED; ++e) {
    if (e->type != espeakEVENT_PHONEME) continue;
    // id.string holds the phoneme mnemonic, at most 8 bytes and not always NUL-terminated.
    capture->events.push_back({std::string(e->id.string, strnlen(e->id.string, sizeof(e->id.string))),
                               e->audio_position / 1000.0});
  }
  return 0;
}

int Initialise() {
  static const int rate_hz = [] {
    const int rate = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr,
                                       espeakINITIALIZE_PHONEME_EVENTS | espeakINITIALIZE_DONT_EXIT);
    if (rate > 0) espeak_SetSynthCallback(OnSynth);
    return rate;
  }();
  return rate_hz;
}

bool IsEspeakPause(const std::string& p) { return !p.empty() && p[0] == '_' && p != "_j"; }

// espeak-ng Japanese phoneme (after merging "_j" into its consonant) → the front end's phoneme.
// Names not listed map to themselves (a i u e o k g s z t d n h b p m w).
const std::map<std::string, std::string> kEspeakToFrontEnd = {
    {"s\\", "sh"}, {"t_s\\", "ch"}, {"d_z\\", "j"}, {"t_s", "ts"}, {"d_z", "z"}, {"p\\", "f"},
    {"r`", "r"},   {"j", "y"},      {"C", "hy"},   {"N", "N"},   {"N\\", "N"}, {"u~", "N"},
    {"k_j", "ky"}, {"g_j", "gy"},   {"n_j", "ny"}, {"h_j", "hy"}, {"b_j", "by"}, {"p_j", "py"},
    {"m_j", "my"}, {"r`_j", "ry"},  {"J", "ny"},
};

std::string MapEspeak(const std::string& p) {
  const auto it = kEspeakToFrontEnd.find(p);
  return it == kEspeakToFrontEnd.end() ? p : it->second;
}

bool IsVowelPhone(const std::string& p) {
  return !p.empty() && std::strchr("aiueo", p[0]) != nullptr && (p.size() == 1 || p == std::string(1, p[0]) + ":");
}

// Substitution cost between a front-end phoneme and a mapped espeak phoneme: 0 for the same,
// small for what espeak legitimately realises differently (Q as the first of a doubled
// consonant, N assimilated to m/n/ng, a long vowel as its short vowel, i/u devoiced), 1 otherwise.
double MatchCost(const std::string& front, const std::string& espeak) {
  if (front == espeak) return 0.0;
  if (front == "pau") return IsEspeakPause(espeak) ? 0.0 : 1.5;
  if (IsEspeakPause(espeak)) return 1.5;
  if (front == "Q") return IsVowelPhone(espeak) ? 1.0 : 0.2;
  if (front == "N") return (espeak == "m" || espeak == "n" || espeak == "N") ? 0.2 : 1.0;
  if (front.size() == 2 && front[1] == ':' && espeak.size() == 1 && espeak[0] == front[0]) return 0.0;
  if (front.size() == 2 && espeak.size() == 1 && front[0] == espeak[0] && front[1] == 'y') return 0.3;
  return 1.0;
}

}  // namespace

Speech SpeakWithEspeak(const std::string& text, const EspeakOptions& options) {
  std::lock_guard lock(espeak_mutex);
  const int rate_hz = Initialise();
  if (rate_hz <= 0) throw InputError("espeak-ng", "", "cannot initialise libespeak-ng (is espeak-ng-data installed?)");
  if (espeak_SetVoiceByName(options.voice.c_str()) != EE_OK)
    throw InputError("espeak-ng", "voice " + options.voice, "the voice is not installed");
  espeak_SetParameter(espeakRATE, std::clamp(options.rate_wpm, 80, 450), 0);
  Capture captured;
  capture = &captured;
  const espeak_ERROR result = espeak_Synth(text.c_str(), text.size() + 1, 0, POS_CHARACTER, 0, espeakCHARS_UTF8,
                                           nullptr, nullptr);
  espeak_Synchronize();
  capture = nullptr;
  if (result != EE_OK || captured.samples.empty())
    throw InputError("espeak-ng", "", "no speech for '" + text.substr(0, 80) + "'");
  Speech speech;
  speech.audio.rate_hz = rate_hz;
  speech.audio.samples = std::move(captured.samples);
  const double end_s = speech.audio.duration_s();
  // Merge the palatalisation event "_j" into the consonant before it (k _j → k_j).
  std::vector<Capture::Event> events;
  for (const Capture::Event& e : captured.events) {
    if (e.phoneme == "_j" && !events.empty() && !IsEspeakPause(events.back().phoneme)) {
      events.back().phoneme += "_j";
    } else if (!events.empty() && IsEspeakPause(e.phoneme) && IsEspeakPause(events.back().phoneme)) {
      continue;  // "_:" then "_": one pause
    } else {
      events.push_back(e);
    }
  }
  double previous_s = 0.0;
  for (size_t i = 0; i < events.size(); ++i) {
    const double start_s = std::clamp(events[i].time_s, previous_s, end_s);
    const double next_s = i + 1 < events.size() ? std::clamp(events[i + 1].time_s, start_s, end_s) : end_s;
    if (i == 0 && start_s > 0.0) speech.phones.push_back({"pau", 0.0, start_s});
    if (next_s <= start_s) continue;  // zero-length event (e.g. a trailing pause at the very end)
    speech.phones.push_back({IsEspeakPause(events[i].phoneme) ? "pau" : events[i].phoneme, start_s, next_s});
    previous_s = next_s;
  }
  if (speech.phones.empty()) speech.phones.push_back({"pau", 0.0, end_s});
  speech.phones.back().end_s = end_s;
  return speech;
}

JapaneseSpeech SpeakJapaneseWithEspeak(const std::vector<Mora>& morae, const EspeakOptions& options) {
  const std::vector<std::string> front = MoraePhonemes(morae);
  if (front.empty() || std::all_of(front.begin(), front.end(), [](const std::string& p) { return p == "pau"; }))
    throw InputError("japanese text", "", "nothing to speak");
  JapaneseSpeech out;
  out.speech = SpeakWithEspeak(MoraeToHiragana(morae), options);
  const std::vector<PhoneSegment> heard = out.speech.phones;
  std::vector<std::string> mapped;
  for (const PhoneSegment& s : heard) mapped.push_back(s.phone == "pau" ? "_" : MapEspeak(s.phone));

  // Needleman–Wunsch alignment of front-end phonemes (rows) with espeak's (columns). Skipping an
  // espeak phoneme is cheap when it is a vowel after a long vowel (o: heard as o u) or a pause.
  const int n = static_cast<int>(front.size()), m = static_cast<int>(mapped.size());
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<std::vector<double>> cost(n + 1, std::vector<double>(m + 1, inf));
  std::vector<std::vector<char>> move(n + 1, std::vector<char>(m + 1, 0));
  const auto skip_heard = [&](int i, int j) {  // cost of leaving espeak phoneme j unmatched after front i−1
    if (IsEspeakPause(mapped[j])) return 0.1;
    if (i > 0 && front[i - 1].size() == 2 && front[i - 1][1] == ':' && IsVowelPhone(mapped[j])) return 0.1;
    return 0.8;
  };
  const auto skip_front = [&](int i) { return front[i] == "pau" ? 0.2 : 1.0; };
  cost[0][0] = 0.0;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= m; ++j) {
      if (i > 0 && j > 0 && cost[i - 1][j - 1] + MatchCost(front[i - 1], mapped[j - 1]) < cost[i][j]) {
        cost[i][j] = cost[i - 1][j - 1] + MatchCost(front[i - 1], mapped[j - 1]);
        move[i][j] = 'm';
      }
      if (i > 0 && cost[i - 1][j] + skip_front(i - 1) < cost[i][j]) {
        cost[i][j] = cost[i - 1][j] + skip_front(i - 1);
        move[i][j] = 'f';
      }
      if (j > 0 && cost[i][j - 1] + skip_heard(i, j - 1) < cost[i][j]) {
        cost[i][j] = cost[i][j - 1] + skip_heard(i, j - 1);
        move[i][j] = 'h';
      }
    }
  }
  // Trace back: matched front phones take the start of their espeak phone.
  std::vector<double> start(n, std::numeric_limits<double>::quiet_NaN());
  std::vector<std::pair<double, double>> extra_pauses;  // espeak pauses nothing matched
  int mismatches = 0;
  for (int i = n, j = m; i > 0 || j > 0;) {
    const char step = move[i][j];
    if (step == 'm') {
      start[i - 1] = heard[j - 1].start_s;
      if (MatchCost(front[i - 1], mapped[j - 1]) >= 1.0) ++mismatches;
      --i;
      --j;
    } else if (step == 'f') {
      if (front[i - 1] != "pau") ++mismatches;
      --i;
    } else {
      if (IsEspeakPause(mapped[j - 1])) extra_pauses.emplace_back(heard[j - 1].start_s, heard[j - 1].end_s);
      else if (skip_heard(i, j - 1) > 0.5) ++mismatches;
      --j;
    }
  }
  const double end_s = out.speech.audio.duration_s();
  const int speech_phones = static_cast<int>(std::count_if(front.begin(), front.end(), [](auto& p) { return p != "pau"; }));
  out.aligned = mismatches <= std::max(1, speech_phones / 10);
  std::vector<PhoneSegment> phones;
  if (out.aligned) {
    // Unmatched front phones share the span between their matched neighbours evenly.
    for (int i = 0; i < n;) {
      if (!std::isnan(start[i])) {
        ++i;
        continue;
      }
      int k = i;
      while (k < n && std::isnan(start[k])) ++k;
      const double from = i > 0 ? start[i - 1] : 0.0;
      const double to = k < n ? start[k] : end_s;
      for (int r = i; r < k; ++r) start[r] = from + (to - from) * (r - i + 1) / (k - i + 1);
      i = k;
    }
    for (int i = 0; i < n; ++i) {
      const double end = i + 1 < n ? start[i + 1] : end_s;
      phones.push_back({front[i], start[i], end});
    }
    // Split in espeak's own pauses that nothing matched (end of the sentence, after a comma).
    for (const auto& [from, to] : extra_pauses) {
      for (size_t k = 0; k < phones.size(); ++k) {
        if (phones[k].phone == "pau" || from <= phones[k].start_s || from >= phones[k].end_s) continue;
        const double pause_end = std::min(to, phones[k].end_s);
        const PhoneSegment tail{"pau", from, pause_end};
        const double old_end = phones[k].end_s;
        phones[k].end_s = from;
        phones.insert(phones.begin() + k + 1, tail);
        if (pause_end < old_end) phones.insert(phones.begin() + k + 2, PhoneSegment{"pau", pause_end, old_end});
        break;
      }
    }
    if (phones.front().start_s > 0.0) phones.insert(phones.begin(), PhoneSegment{"pau", 0.0, phones.front().start_s});
  } else {
    // Fallback: the mora-timed phones stretched over the audio.
    phones = MoraTimedPhones(morae);
    const double scale = end_s / phones.back().end_s;
    for (PhoneSegment& p : phones) {
      p.start_s *= scale;
      p.end_s *= scale;
    }
  }
  // Drop zero-length segments and merge neighbouring pauses; keep contiguity.
  std::vector<PhoneSegment> clean;
  for (const PhoneSegment& p : phones) {
    if (p.end_s - p.start_s <= 1e-6) continue;
    if (!clean.empty() && clean.back().phone == "pau" && p.phone == "pau") {
      clean.back().end_s = p.end_s;
      continue;
    }
    clean.push_back(p);
  }
  for (size_t k = 1; k < clean.size(); ++k) clean[k].start_s = clean[k - 1].end_s;
  clean.front().start_s = 0.0;
  clean.back().end_s = end_s;
  out.speech.phones = std::move(clean);
  return out;
}

}  // namespace viaface::frontend
