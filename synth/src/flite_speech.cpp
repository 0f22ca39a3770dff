#include "viaface/synth/flite_speech.h"

#include <mutex>

#include "viaface/corpus/error.h"

extern "C" {
#include <flite/flite.h>
cst_voice* register_cmu_us_slt(const char* voxdir);
}

namespace viaface::synth {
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

}  // namespace

Speech SpeakWithFlite(const std::string& text, double rate) {
  std::lock_guard lock(flite_mutex);
  cst_voice* voice = Voice();
  if (voice == nullptr) throw InputError("flite", "", "cannot load the cmu_us_slt voice");
  // duration_stretch > 1 slows speech down.
  feat_set_float(voice->features, "duration_stretch", static_cast<float>(1.0 / rate));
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
  for (cst_item* s = relation_head(utt_relation(utterance, "Segment")); s != nullptr; s = item_next(s)) {
    const double end = item_feat_float(s, "end");
    speech.phones.push_back({item_feat_string(s, "name"), start, end});
    start = end;
  }
  delete_utterance(utterance);
  return speech;
}

}  // namespace viaface::synth
