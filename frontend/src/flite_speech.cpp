#include "viaface/frontend/flite_speech.h"

#include <algorithm>
#include <cstdlib>
#include <mutex>
#include <set>

#include "viaface/base/error.h"

extern "C" {
#include <flite/flite.h>
cst_voice* register_cmu_us_slt(const char* voxdir);
}

namespace viaface::frontend {
namespace {

// flite keeps global state (lexicon, voice registry): initialise once, synthesise one at a time.
std::mutex flite_mutex;

cst_voice* Voice() {
  static cst_voice* voice = [] {
    flite_init();
    return register_cmu_us_slt(nullptr);
  }();
  return voice;
}

// Runs one of the voice's synthesis modules (as flite's own apply_synth_method does), falling
// back to flite's default when the voice does not set it.
cst_utterance* ApplyModule(cst_utterance* utterance, const char* name, cst_uttfunc fallback) {
  const cst_val* value = feat_val(utterance->features, name);
  cst_uttfunc function = value != nullptr ? val_uttfunc(value) : fallback;
  return function != nullptr ? function(utterance) : utterance;
}

const cst_lexicon* Lexicon(cst_voice* voice) {
  const cst_val* value = feat_val(voice->features, "lexicon");
  if (value == nullptr) throw InputError("flite", "", "the cmu_us_slt voice has no lexicon");
  return val_lexicon(value);
}

// A lexicon or letter-to-sound phone without its stress digit ("aa1" → "aa").
std::string WithoutStress(std::string phone) {
  while (!phone.empty() && phone.back() >= '0' && phone.back() <= '9') phone.pop_back();
  return phone;
}

}  // namespace

std::vector<std::string> FlitePhoneInventory() {
  std::lock_guard lock(flite_mutex);
  cst_voice* voice = Voice();
  if (voice == nullptr) throw InputError("flite", "", "cannot load the cmu_us_slt voice");
  const cst_lexicon* lexicon = Lexicon(voice);
  const cst_val* phoneset_value = feat_val(voice->features, "phoneset");
  if (phoneset_value == nullptr) throw InputError("flite", "", "the cmu_us_slt voice has no phone set");
  const cst_phoneset* phoneset = val_phoneset(phoneset_value);
  std::set<std::string> phones{phoneset->silence};
  // Epsilon entries ("_epsilon_", "epsilon") mean "no phone" in flite's tables.
  const auto add = [&](const char* name) {
    std::string text(name);
    if (text.find("epsilon") != std::string::npos) return;
    // Letter-to-sound outputs may be several phones joined by '-' ("w-ey1", "k-s").
    for (size_t start = 0; start <= text.size();) {
      const size_t end = std::min(text.find('-', start), text.size());
      if (end > start) phones.insert(WithoutStress(text.substr(start, end - start)));
      start = end + 1;
    }
  };
  for (int i = 0; lexicon->phone_table != nullptr && lexicon->phone_table[i] != nullptr; ++i) add(lexicon->phone_table[i]);
  if (lexicon->lts_rule_set != nullptr)
    for (int i = 0; lexicon->lts_rule_set->phone_table[i] != nullptr; ++i) add(lexicon->lts_rule_set->phone_table[i]);
  for (int i = 0; lexicon->addenda != nullptr && lexicon->addenda[i] != nullptr; ++i)
    for (int j = 1; lexicon->addenda[i][j] != nullptr; ++j) add(lexicon->addenda[i][j]);
  // (flite's phone_id returns 0, not -1, for an unknown name: compare the names themselves.)
  const std::set<std::string> voice_phones(phoneset->phonenames, phoneset->phonenames + phoneset->num_phones);
  for (const std::string& phone : phones)
    if (!voice_phones.count(phone))
      throw InputError("flite", "phone '" + phone + "'", "the lexicon uses a phone the voice's phone set lacks");
  return {phones.begin(), phones.end()};
}

bool InFliteLexicon(const std::string& word) {
  std::lock_guard lock(flite_mutex);
  cst_voice* voice = Voice();
  if (voice == nullptr) throw InputError("flite", "", "cannot load the cmu_us_slt voice");
  return in_lex(Lexicon(voice), word.c_str(), nullptr, nullptr) != 0;
}

std::vector<std::string> TranscribeWithFlite(const std::string& text) {
  std::vector<std::string> phones;
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) return phones;
  std::lock_guard lock(flite_mutex);
  cst_voice* voice = Voice();
  if (voice == nullptr) throw InputError("flite", "", "cannot load the cmu_us_slt voice");
  cst_utterance* utterance = new_utterance();
  utt_set_input_text(utterance, text.c_str());
  utt_init(utterance, voice);
  // flite's text synth method (cst_synth.c, synth_method_text) up to the post-lexical rules;
  // intonation, durations and the waveform are skipped.
  const std::pair<const char*, cst_uttfunc> modules[] = {
      {"tokenizer_func", default_tokenization},    {"textanalysis_func", default_textanalysis},
      {"pos_tagger_func", default_pos_tagger},     {"phrasing_func", default_phrasing},
      {"lexical_insertion_func", default_lexical_insertion},
      {"pause_insertion_func", default_pause_insertion}, {"postlex_func", nullptr}};
  for (const auto& [name, fallback] : modules) {
    utterance = ApplyModule(utterance, name, fallback);
    if (utterance == nullptr) throw InputError("flite", "", "could not transcribe '" + text.substr(0, 60) + "'");
  }
  for (cst_item* s = relation_head(utt_relation(utterance, "Segment")); s != nullptr; s = item_next(s))
    phones.emplace_back(item_feat_string(s, "name"));
  delete_utterance(utterance);
  return phones;
}

Speech SpeakWithFlite(const std::string& text, double rate) {
  std::lock_guard lock(flite_mutex);
  cst_voice* voice = Voice();
  if (voice == nullptr) throw InputError("flite", "", "cannot load the cmu_us_slt voice");
  // duration_stretch > 1 slows speech down.
  feat_set_float(voice->features, "duration_stretch", static_cast<float>(1.0 / rate));
  // flite draws the noise of its excitation from the C library's rand(): seeded here, every
  // call gives the same waveform for the same text, however many came before it in the process.
  std::srand(1);
  cst_utterance* utterance = flite_synth_text(text.c_str(), voice);
  if (utterance == nullptr) throw InputError("flite", "", "could not synthesise '" + text + "'");
  Speech speech;
  cst_wave* wave = utt_wave(utterance);
  if (wave == nullptr || cst_wave_num_samples(wave) == 0) {
    delete_utterance(utterance);
    throw InputError("flite", "", "no speech for '" + text + "'");
  }
  speech.audio.rate_hz = cst_wave_sample_rate(wave);
  const int channels = cst_wave_num_channels(wave);
  const int samples = cst_wave_num_samples(wave);
  speech.audio.samples.resize(samples);
  for (int i = 0; i < samples; ++i) speech.audio.samples[i] = cst_wave_samples(wave)[i * channels] / 32768.0f;
  double start = 0.0;
  const cst_item* current_word = nullptr;
  for (cst_item* s = relation_head(utt_relation(utterance, "Segment")); s != nullptr; s = item_next(s)) {
    const double end = item_feat_float(s, "end");
    speech.phones.push_back({item_feat_string(s, "name"), start, end});
    // Segment → SylStructure (syllable → word): consecutive segments of one word form it.
    const cst_item* in_structure = item_as(s, "SylStructure");
    const cst_item* word = in_structure != nullptr ? item_parent(item_parent(in_structure)) : nullptr;
    if (word != nullptr && word == current_word) {
      speech.words.back().end_s = end;
    } else if (word != nullptr) {
      speech.words.push_back({item_feat_string(word, "name"), start, end});
    }
    current_word = word;
    start = end;
  }
  delete_utterance(utterance);
  // flite's last segment may end a few ms past the last sample: the labels end with the audio.
  const double audio_end_s = speech.audio.duration_s();
  for (PhoneSegment& p : speech.phones) {
    p.start_s = std::min(p.start_s, audio_end_s);
    p.end_s = std::min(p.end_s, audio_end_s);
  }
  if (!speech.phones.empty()) speech.phones.back().end_s = audio_end_s;
  for (PhoneSegment& w : speech.words) w.end_s = std::min(w.end_s, audio_end_s);
  return speech;
}

}  // namespace viaface::frontend
