// PocketSphinx free recognition and word accuracy (speech_recogniser.h).
#include "viaface/acoustics/speech_recogniser.h"

#include <pocketsphinx.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "viaface/base/error.h"
#include "viaface/corpus/audio_resampling.h"

namespace viaface::acoustics {
namespace {
constexpr int kModelRateHz = 16000;
}  // namespace

struct SpeechRecogniser::Impl {
  ps_decoder_t* ps = nullptr;
  ~Impl() {
    if (ps != nullptr) ps_free(ps);
  }
};

SpeechRecogniser::SpeechRecogniser(const RecogniserOptions& options) : impl_(std::make_unique<Impl>()) {
  namespace fs = std::filesystem;
  if (!fs::is_regular_file(fs::path(options.acoustic_model_dir) / "mdef"))
    throw InputError(options.acoustic_model_dir, "", "not a PocketSphinx acoustic model folder (no mdef)");
  if (!fs::is_regular_file(options.language_model_path))
    throw InputError(options.language_model_path, "", "language model not found");
  if (!fs::is_regular_file(options.dictionary_path))
    throw InputError(options.dictionary_path, "", "pronunciation dictionary not found");
  const std::string log = options.log_path.empty() ? "/dev/null" : options.log_path;
  // The Debian 0.8 API (cmd_ln), as in forced_aligner.cpp. -remove_silence no keeps every frame
  // (the voice-activity detector can cut the quiet onsets of synthetic speech).
  cmd_ln_t* config = cmd_ln_init(nullptr, ps_args(), TRUE, "-hmm", options.acoustic_model_dir.c_str(), "-lm",
                                 options.language_model_path.c_str(), "-dict", options.dictionary_path.c_str(),
                                 "-logfn", log.c_str(), "-remove_silence", "no", "-samprate", "16000", nullptr);
  if (config == nullptr) throw InputError(options.acoustic_model_dir, "", "PocketSphinx rejected its configuration");
  impl_->ps = ps_init(config);
  cmd_ln_free_r(config);
  if (impl_->ps == nullptr)
    throw InputError(options.acoustic_model_dir, "",
                     "PocketSphinx could not load the model, " + options.language_model_path + " or " +
                         options.dictionary_path);
}

SpeechRecogniser::~SpeechRecogniser() = default;

std::vector<std::string> SpeechRecogniser::Recognise(const corpus::Audio& audio, const std::string& name) {
  if (audio.rate_hz <= 0 || audio.samples.empty()) throw InputError(name, "", "no audio to recognise");
  const corpus::Audio resampled = audio.rate_hz == kModelRateHz ? audio : corpus::ResampleAudio(audio, kModelRateHz);
  std::vector<int16> pcm(resampled.samples.size());
  for (std::size_t i = 0; i < pcm.size(); ++i)
    pcm[i] = static_cast<int16>(std::lround(std::clamp(resampled.samples[i], -1.0f, 1.0f) * 32767.0f));
  ps_decoder_t* ps = impl_->ps;
  if (ps_start_utt(ps) < 0 || ps_process_raw(ps, pcm.data(), pcm.size(), FALSE, TRUE) < 0 || ps_end_utt(ps) < 0)
    throw InputError(name, "", "PocketSphinx failed to decode the audio");
  std::vector<std::string> words;
  // Segments rather than the hypothesis string: fillers (<s>, </s>, <sil>, [NOISE]) are marked
  // there, and alternative pronunciations appear as "word(2)".
  for (ps_seg_t* seg = ps_seg_iter(ps); seg != nullptr; seg = ps_seg_next(seg)) {
    std::string word = ps_seg_word(seg);
    if (word.empty() || word[0] == '<' || word[0] == '[' || word[0] == '+') continue;
    if (const auto paren = word.find('('); paren != std::string::npos) word.erase(paren);
    for (char& c : word) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    words.push_back(word);
  }
  return words;
}

std::vector<std::string> NormaliseWords(const std::string& text) {
  std::vector<std::string> words;
  std::istringstream in(text);
  for (std::string token; in >> token;) {
    std::string w;
    for (char c : token) {
      const unsigned char u = static_cast<unsigned char>(c);
      if (std::isalnum(u) || u >= 0x80) w += static_cast<char>(std::tolower(u));
      else if (c == '\'' && !w.empty()) w += c;
    }
    while (!w.empty() && w.back() == '\'') w.pop_back();
    if (!w.empty()) words.push_back(w);
  }
  return words;
}

WordErrors AlignWords(const std::vector<std::string>& reference, const std::vector<std::string>& hypothesis) {
  // Levenshtein (1966) over words with unit costs; the backtrace prefers a match or
  // substitution, then a deletion, then an insertion, so the counts are deterministic.
  const std::size_t n = reference.size(), m = hypothesis.size();
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1, 0));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = static_cast<int>(i);
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j)
      d[i][j] = std::min({d[i - 1][j - 1] + (reference[i - 1] == hypothesis[j - 1] ? 0 : 1), d[i - 1][j] + 1,
                          d[i][j - 1] + 1});
  WordErrors errors;
  errors.reference_words = static_cast<int>(n);
  std::size_t i = n, j = m;
  while (i > 0 || j > 0) {
    if (i > 0 && j > 0 && d[i][j] == d[i - 1][j - 1] + (reference[i - 1] == hypothesis[j - 1] ? 0 : 1)) {
      if (reference[i - 1] != hypothesis[j - 1]) ++errors.substitutions;
      --i, --j;
    } else if (i > 0 && d[i][j] == d[i - 1][j] + 1) {
      ++errors.deletions;
      --i;
    } else {
      ++errors.insertions;
      --j;
    }
  }
  return errors;
}

double WordAccuracy(const std::string& reference, const std::string& hypothesis) {
  return AlignWords(NormaliseWords(reference), NormaliseWords(hypothesis)).accuracy();
}

}  // namespace viaface::acoustics
