// The noises of `batch`'s speech-in-noise items, made from text-to-speech of the corpus script.
#include <fstream>
#include <map>
#include <mutex>

#include "viaface/acoustics/noise.h"
#include "viaface/base/error.h"
#include "viaface/base/project_data.h"
#include "viaface/frontend/flite_speech.h"
#include "viaface/synth/batch_item.h"

namespace viaface::synth {
namespace {

// Sentences of the English recording script (data/corpus/script_en.txt), the text the default
// corpus speaks: speech-shaped noise takes the long-term spectrum of its speech, babble its talkers.
std::vector<std::string> ScriptSentences(std::size_t count, std::size_t first) {
  const auto path = base::ProjectDataDir() / "corpus" / "script_en.txt";
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "", "cannot open the corpus script (noise for batch)");
  std::vector<std::string> all;
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') all.push_back(line);
  if (all.empty()) throw InputError(path.string(), "", "the corpus script has no sentences");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < count; ++i) out.push_back(all[(first + i) % all.size()]);
  return out;
}

// flite's speech at its own rate (16 kHz), resampled by linear interpolation when the item's
// rate differs: the noise's spectrum above a few kHz matters little against speech at 16 kHz.
std::vector<float> AtRate(const corpus::Audio& audio, int rate_hz) {
  if (audio.rate_hz == rate_hz) return audio.samples;
  const double step = double(audio.rate_hz) / rate_hz;
  const auto n = static_cast<std::size_t>(double(audio.samples.size()) / step);
  std::vector<float> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = double(i) * step;
    const auto k = static_cast<std::size_t>(t);
    const double f = t - double(k);
    const float a = audio.samples[std::min(k, audio.samples.size() - 1)];
    const float b = audio.samples[std::min(k + 1, audio.samples.size() - 1)];
    out[i] = float(a + f * (b - a));
  }
  return out;
}

// Cached per process: 20 sentences of speech for the long-term spectrum.
const std::vector<std::vector<float>>& SpectrumSpeech(int rate_hz) {
  static std::mutex mutex;
  static std::map<int, std::vector<std::vector<float>>> cache;
  std::lock_guard lock(mutex);
  auto& speech = cache[rate_hz];
  if (speech.empty())
    for (const auto& s : ScriptSentences(20, 0)) speech.push_back(AtRate(frontend::SpeakWithFlite(s).audio, rate_hz));
  return speech;
}

// Talker t: six consecutive script sentences from a place of its own, at a rate of its own
// (flite has one voice: the talkers differ in text and tempo).
std::vector<std::vector<float>> BabbleTalkers(int talkers, int rate_hz) {
  std::vector<std::vector<float>> out;
  for (int t = 0; t < talkers; ++t) {
    std::vector<float> voice;
    const double tempo = 0.85 + 0.3 * double(t % 5) / 4.0;
    for (const auto& s : ScriptSentences(6, 100 + 37 * std::size_t(t))) {
      const auto part = AtRate(frontend::SpeakWithFlite(s, tempo).audio, rate_hz);
      voice.insert(voice.end(), part.begin(), part.end());
    }
    out.push_back(std::move(voice));
  }
  return out;
}

}  // namespace

corpus::Audio AddNoise(const corpus::Audio& speech, NoiseKind kind, double snr_db, int talkers, std::uint64_t seed,
                       double* achieved_snr_db, double* scale) {
  std::vector<float> noise;
  const std::size_t n = speech.samples.size();
  switch (kind) {
    case NoiseKind::kWhite: noise = acoustics::WhiteNoise(n, seed); break;
    case NoiseKind::kSpeechShaped: noise = acoustics::SpeechShapedNoise(SpectrumSpeech(speech.rate_hz), n, seed); break;
    case NoiseKind::kBabble: noise = acoustics::Babble(BabbleTalkers(talkers, speech.rate_hz), speech.rate_hz, n, seed).samples; break;
  }
  const acoustics::SpeechInNoise mixed = acoustics::MixAtSnr(speech.samples, noise, speech.rate_hz, snr_db);
  if (achieved_snr_db != nullptr) *achieved_snr_db = mixed.achieved_snr_db;
  if (scale != nullptr) *scale = mixed.scale;
  corpus::Audio out;
  out.rate_hz = speech.rate_hz;
  out.samples = mixed.mixed;
  return out;
}

}  // namespace viaface::synth
