#include "viaface/acoustics/forced_aligner.h"

#include <pocketsphinx.h>
#include <sphinxbase/fsg_model.h>
#include <sphinxbase/logmath.h>

#include <algorithm>
#include <cassert>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <sstream>

#include "viaface/base/error.h"
#include "viaface/corpus/audio_resampling.h"

namespace viaface::acoustics {
namespace {

constexpr int kModelRateHz = 16000;
constexpr const char* kSearchName = "viaface_align";
constexpr const char* kSilenceWord = "<sil>";
constexpr const char* kPhoneWordPrefix = "ph_";
// The 39 phones of the CMU dictionary and the en-us acoustic model (stress-free ARPAbet).
constexpr const char* kCmuPhones[] = {"AA", "AE", "AH", "AO", "AW", "AY", "B",  "CH", "D",  "DH",
                                      "EH", "ER", "EY", "F",  "G",  "HH", "IH", "IY", "JH", "K",
                                      "L",  "M",  "N",  "NG", "OW", "OY", "P",  "R",  "S",  "SH",
                                      "T",  "TH", "UH", "UW", "V",  "W",  "Y",  "Z",  "ZH"};

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::vector<std::string> SplitSpaces(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

bool IsCmuPhone(const std::string& upper) {
  return std::find_if(std::begin(kCmuPhones), std::end(kCmuPhones),
                      [&](const char* p) { return upper == p; }) != std::end(kCmuPhones);
}

}  // namespace

struct ForcedAligner::Impl {
  AlignmentOptions options;
  ps_decoder_t* ps = nullptr;
  // Extra pronunciations, lower-case word → lower-case phones.
  std::map<std::string, std::vector<std::string>> extra;

  ~Impl() {
    if (ps != nullptr) ps_free(ps);
  }
};

corpus::Labels AlignmentLabels(const Alignment& alignment) {
  corpus::Labels labels;
  labels.end_s = alignment.phones.labels.empty() ? 0.0 : alignment.phones.labels.back().end_s;
  labels.tiers = {alignment.phones, alignment.words};
  return labels;
}

ForcedAligner::ForcedAligner(const AlignmentOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  namespace fs = std::filesystem;
  if (!fs::is_regular_file(fs::path(options.acoustic_model_dir) / "mdef"))
    throw InputError(options.acoustic_model_dir, "", "not a PocketSphinx acoustic model folder (no mdef)");
  if (!fs::is_regular_file(options.dictionary_path))
    throw InputError(options.dictionary_path, "", "pronunciation dictionary not found");
  for (const auto& [word, phones] : options.extra_pronunciations) {
    std::vector<std::string> list = SplitSpaces(Lower(phones));
    if (list.empty()) throw InputError("", "extra pronunciation '" + word + "'", "has no phones");
    for (const auto& p : list)
      if (!IsCmuPhone(Upper(p)))
        throw InputError("", "extra pronunciation '" + word + "'", "'" + p + "' is not a CMU dictionary phone");
    impl_->extra[Lower(word)] = list;
  }
  const std::string log = options.log_path.empty() ? "/dev/null" : options.log_path;
  const std::string beam = std::to_string(options.beam), wbeam = std::to_string(options.word_beam);
  // -remove_silence no: the voice-activity detector would drop frames and shift every time.
  // -fsgusefiller no: silence is allowed only where the grammar puts it (between words).
  cmd_ln_t* config = cmd_ln_init(nullptr, ps_args(), TRUE, "-hmm", options.acoustic_model_dir.c_str(), "-dict",
                                 options.dictionary_path.c_str(), "-logfn", log.c_str(), "-remove_silence", "no",
                                 "-fsgusefiller", "no", "-fsgusealtpron", "no", "-beam", beam.c_str(), "-wbeam",
                                 wbeam.c_str(), "-pbeam", beam.c_str(), "-samprate", "16000", nullptr);
  if (config == nullptr) throw InputError(options.acoustic_model_dir, "", "PocketSphinx rejected its configuration");
  impl_->ps = ps_init(config);
  cmd_ln_free_r(config);
  if (impl_->ps == nullptr)
    throw InputError(options.acoustic_model_dir, "",
                     "PocketSphinx could not load the model or dictionary " + options.dictionary_path);
  // One dictionary "word" per phone: a grammar of these words forces the phone sequence, and
  // the word segmentation PocketSphinx reports is then the phone segmentation.
  const int n = static_cast<int>(std::size(kCmuPhones));
  for (int i = 0; i < n; ++i) {
    const std::string word = kPhoneWordPrefix + Lower(kCmuPhones[i]);
    if (ps_add_word(impl_->ps, word.c_str(), kCmuPhones[i], i == n - 1) < 0)
      throw InputError(options.dictionary_path, "", "PocketSphinx could not add phone word " + word);
  }
}

ForcedAligner::~ForcedAligner() = default;

std::vector<std::string> ForcedAligner::Words(const std::string& text) {
  std::string cleaned;
  for (char c : Lower(text)) {
    const bool keep = std::isalnum(static_cast<unsigned char>(c)) || c == '\'';
    cleaned += keep ? c : ' ';
  }
  std::vector<std::string> words;
  for (std::string w : SplitSpaces(cleaned)) {
    while (!w.empty() && w.front() == '\'') w.erase(w.begin());
    while (!w.empty() && w.back() == '\'') w.pop_back();
    if (!w.empty()) words.push_back(w);
  }
  return words;
}

std::vector<std::vector<std::string>> ForcedAligner::Pronunciations(const std::string& word) const {
  const std::string w = Lower(word);
  if (auto it = impl_->extra.find(w); it != impl_->extra.end()) return {it->second};
  std::vector<std::vector<std::string>> prons;
  // The CMU dictionary lists alternatives as "word(2)", "word(3)", …
  for (int k = 1;; ++k) {
    const std::string key = k == 1 ? w : w + "(" + std::to_string(k) + ")";
    char* phones = ps_lookup_word(impl_->ps, key.c_str());
    if (phones == nullptr) {
      if (k == 1) return {};
      break;
    }
    prons.push_back(SplitSpaces(Lower(phones)));
    std::free(phones);
  }
  return prons;
}

Alignment ForcedAligner::Align(const corpus::Audio& audio, const std::string& text) {
  assert(audio.rate_hz > 0);
  ps_decoder_t* ps = impl_->ps;
  const std::vector<std::string> words = Words(text);
  if (words.empty()) throw InputError("", "text '" + text + "'", "has no words to align");
  std::vector<std::vector<std::vector<std::string>>> prons(words.size());
  std::vector<std::string> unknown;
  for (size_t i = 0; i < words.size(); ++i) {
    prons[i] = Pronunciations(words[i]);
    if (prons[i].empty() && std::find(unknown.begin(), unknown.end(), words[i]) == unknown.end())
      unknown.push_back(words[i]);
  }
  if (!unknown.empty()) {
    std::string list;
    for (const auto& w : unknown) list += (list.empty() ? "" : ", ") + w;
    throw InputError("", "text '" + text + "'",
                     "words not in the pronunciation dictionary (give them in extra_pronunciations): " + list);
  }

  // Grammar: boundary states B0 … Bn around the n words; word i runs from B(i) to B(i+1)
  // along one chain of phone words per pronunciation; silence loops on the boundary states.
  int n_states = static_cast<int>(words.size()) + 1;
  for (const auto& word_prons : prons)
    for (const auto& p : word_prons) n_states += static_cast<int>(p.size()) - 1;
  logmath_t* lmath = ps_get_logmath(ps);
  fsg_model_t* fsg = fsg_model_init(kSearchName, lmath, 1.0f, n_states);
  fsg->start_state = 0;
  fsg->final_state = static_cast<int>(words.size());
  int next_state = static_cast<int>(words.size()) + 1;
  for (size_t i = 0; i < words.size(); ++i) {
    const int32 first_logp = logmath_log(lmath, 1.0 / prons[i].size());
    for (const auto& p : prons[i]) {
      int from = static_cast<int>(i);
      for (size_t k = 0; k < p.size(); ++k) {
        const int to = k + 1 == p.size() ? static_cast<int>(i + 1) : next_state++;
        const int wid = fsg_model_word_add(fsg, (kPhoneWordPrefix + p[k]).c_str());
        fsg_model_trans_add(fsg, from, to, k == 0 ? first_logp : 0, wid);
        from = to;
      }
    }
  }
  assert(next_state == n_states);
  if (impl_->options.optional_pauses)
    for (int b = 0; b <= static_cast<int>(words.size()); ++b) fsg_model_add_silence(fsg, kSilenceWord, b, 0.1f);
  const int set = ps_set_fsg(ps, kSearchName, fsg);
  fsg_model_free(fsg);  // the search holds its own reference
  if (set < 0 || ps_set_search(ps, kSearchName) < 0)
    throw InputError("", "text '" + text + "'", "PocketSphinx rejected the alignment grammar");

  const corpus::Audio resampled = corpus::ResampleAudio(audio, kModelRateHz);
  std::vector<int16> pcm(resampled.samples.size());
  for (size_t i = 0; i < pcm.size(); ++i)
    pcm[i] = static_cast<int16>(std::lround(std::clamp(resampled.samples[i], -1.0f, 1.0f) * 32767.0f));
  if (ps_start_utt(ps) < 0 ||
      ps_process_raw(ps, pcm.data(), pcm.size(), FALSE, TRUE) < 0 || ps_end_utt(ps) < 0)
    throw InputError("", "text '" + text + "'", "PocketSphinx failed to decode the audio");
  int32 score = 0;
  const char* hyp = ps_get_hyp(ps, &score);
  const int n_frames = ps_get_n_frames(ps);

  Alignment result;
  const double shift_s = result.frame_shift_s;
  const double duration_s = audio.duration_s();
  result.phones.name = std::string(corpus::kPhoneTierName);
  result.words.name = "words";
  struct Segment {
    std::string phone;  // lower case; "pau" for silence
    double start_s, end_s;
  };
  std::vector<Segment> segments;
  if (hyp != nullptr) {
    for (ps_seg_t* seg = ps_seg_iter(ps); seg != nullptr; seg = ps_seg_next(seg)) {
      std::string word = ps_seg_word(seg);
      int sf = 0, ef = 0;
      ps_seg_frames(seg, &sf, &ef);
      if (ef < sf) continue;
      std::string phone = word.rfind(kPhoneWordPrefix, 0) == 0 ? word.substr(3) : "pau";
      const double start_s = std::min(sf * shift_s, duration_s), end_s = std::min((ef + 1) * shift_s, duration_s);
      if (end_s <= start_s) continue;
      segments.push_back({phone, start_s, end_s});
    }
  }
  // Match the recognised phones against the words' pronunciations to recover word boundaries
  // (the grammar has exactly these paths, so a failure means the search ended off the final state).
  std::vector<size_t> speech;  // indices of non-pause segments
  for (size_t s = 0; s < segments.size(); ++s)
    if (segments[s].phone != "pau") speech.push_back(s);
  std::vector<std::pair<size_t, size_t>> word_spans(words.size());  // [first, last] into `speech`
  std::function<bool(size_t, size_t)> match = [&](size_t wi, size_t pos) -> bool {
    if (wi == words.size()) return pos == speech.size();
    for (const auto& p : prons[wi]) {
      if (pos + p.size() > speech.size()) continue;
      bool same = true;
      for (size_t k = 0; k < p.size() && same; ++k) same = segments[speech[pos + k]].phone == p[k];
      if (same && match(wi + 1, pos + p.size())) {
        word_spans[wi] = {pos, pos + p.size() - 1};
        return true;
      }
    }
    return false;
  };
  if (hyp == nullptr || segments.empty() || !match(0, 0))
    throw InputError("", "text '" + text + "'",
                     "no alignment path reaches the end of the text (audio of " + std::to_string(duration_s) +
                         " s too short, or not this text)");
  result.score = n_frames > 0 ? logmath_log_to_ln(lmath, score) / n_frames : 0.0;

  // Phone tier: contiguous over [0, duration]; gaps and silences become "pau", merged.
  auto push = [](corpus::LabelTier& tier, const std::string& text_, double start_s, double end_s) {
    if (end_s <= start_s) return;
    if (!tier.labels.empty() && tier.labels.back().text == "pau" && text_ == "pau") {
      tier.labels.back().end_s = end_s;
      return;
    }
    tier.labels.push_back({start_s, end_s, text_});
  };
  double t = 0;
  for (const auto& s : segments) {
    push(result.phones, "pau", t, s.start_s);
    push(result.phones, s.phone, std::max(t, s.start_s), s.end_s);
    t = std::max(t, s.end_s);
  }
  push(result.phones, "pau", t, duration_s);
  if (!result.phones.labels.empty()) result.phones.labels.back().end_s = duration_s;
  // Word tier from the phone spans, pauses between.
  t = 0;
  for (size_t wi = 0; wi < words.size(); ++wi) {
    const double start_s = segments[speech[word_spans[wi].first]].start_s;
    const double end_s = segments[speech[word_spans[wi].second]].end_s;
    push(result.words, "pau", t, start_s);
    push(result.words, words[wi], std::max(t, start_s), end_s);
    t = std::max(t, end_s);
  }
  push(result.words, "pau", t, duration_s);
  return result;
}

}  // namespace viaface::acoustics
