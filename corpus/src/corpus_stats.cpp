#include "viaface/corpus/corpus_stats.h"

#include <algorithm>
#include <cctype>
#include <set>

#include "viaface/corpus/marker_file.h"

namespace viaface::corpus {
namespace {

std::string Lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

std::string NormalisePhone(std::string phone, const PhoneNormalisation& options) {
  if (options.fold_case) phone = Lower(std::move(phone));
  if (options.strip_stress_digits) {
    while (phone.size() > 1 && std::isdigit(static_cast<unsigned char>(phone.back()))) phone.pop_back();
  }
  return phone;
}

bool IsSilence(const std::string& normalised, const PhoneNormalisation& options) {
  if (normalised.empty()) return true;  // an unlabelled stretch
  for (const std::string& silence : options.silence_labels) {
    if ((options.fold_case ? Lower(silence) : silence) == normalised) return true;
  }
  return false;
}

const LabelTier* FindTierNamed(const Labels& labels, std::initializer_list<const char*> names) {
  for (const LabelTier& tier : labels.tiers) {
    const std::string name = Lower(tier.name);
    for (const char* candidate : names) {
      if (name == candidate) return &tier;
    }
  }
  return nullptr;
}

constexpr std::initializer_list<const char*> kWordTierNames = {"words", "word", "wrd"};

}  // namespace

std::vector<std::vector<std::string>> NormalisePhones(const std::vector<std::string>& phones,
                                                      const PhoneNormalisation& options) {
  std::vector<std::vector<std::string>> runs;
  std::vector<std::string> run;
  for (const std::string& raw : phones) {
    std::string phone = NormalisePhone(raw, options);
    if (IsSilence(phone, options)) {
      if (!run.empty()) runs.push_back(std::move(run));
      run.clear();
      continue;
    }
    run.push_back(std::move(phone));
  }
  if (!run.empty()) runs.push_back(std::move(run));
  return runs;
}

const LabelTier* FindPhoneTier(const Labels& labels) {
  if (const LabelTier* tier = FindTierNamed(labels, {"phones", "phone", "phonemes", "segments", "phn"})) return tier;
  if (labels.tiers.size() == 1) return &labels.tiers.front();
  for (const LabelTier& tier : labels.tiers) {
    const std::string name = Lower(tier.name);
    if (std::find_if(kWordTierNames.begin(), kWordTierNames.end(), [&](const char* w) { return name == w; }) ==
        kWordTierNames.end()) {
      return &tier;
    }
  }
  return nullptr;
}

const LabelTier* FindWordTier(const Labels& labels) { return FindTierNamed(labels, kWordTierNames); }

void AddPhoneSequence(CorpusStats& stats, const std::vector<std::string>& phones, const PhoneNormalisation& options) {
  for (const std::string& raw : phones) {
    if (IsSilence(NormalisePhone(raw, options), options)) ++stats.silence_tokens;
  }
  for (const std::vector<std::string>& run : NormalisePhones(phones, options)) {
    for (size_t i = 0; i < run.size(); ++i) {
      ++stats.phone_tokens;
      ++stats.phone_counts[run[i]];
      if (i + 1 < run.size()) ++stats.diphone_counts[run[i] + " " + run[i + 1]];
      if (i + 2 < run.size()) ++stats.triphone_counts[run[i] + " " + run[i + 1] + " " + run[i + 2]];
    }
  }
}

CorpusStats ComputeCorpusStats(const Corpus& corpus, const PhoneNormalisation& options) {
  CorpusStats stats;
  stats.utterances = corpus.utterance_count();
  for (int i = 0; i < corpus.utterance_count(); ++i) {
    UtteranceLoadOptions load;
    load.markers = load.audio = false;
    const Utterance utterance = corpus.LoadUtterance(i, load);
    double duration_s = -1;
    if (auto path = corpus.AudioPath(i)) {
      const double audio_s = ReadAudio(*path).duration_s();
      stats.audio_duration_s += audio_s;
      duration_s = audio_s;
    }
    if (auto path = corpus.MarkersPath(i)) {
      const double marker_s = ReadMarkerFile(*path).duration_s();
      stats.marker_duration_s += marker_s;
      if (duration_s < 0) duration_s = marker_s;
    }
    if (utterance.labels) {
      const LabelTier* tier = FindPhoneTier(*utterance.labels);
      if (tier != nullptr) {
        ++stats.utterances_with_labels;
        std::vector<std::string> phones;
        for (const Label& label : tier->labels) phones.push_back(label.text);
        AddPhoneSequence(stats, phones, options);
        if (duration_s < 0 && !tier->labels.empty()) duration_s = tier->labels.back().end_s;
      }
    }
    if (duration_s > 0) stats.total_duration_s += duration_s;
  }
  return stats;
}

double TriphoneTokenCoverage(const CorpusStats& stats, const std::vector<std::vector<std::string>>& phone_sequences,
                             const PhoneNormalisation& options) {
  long tokens = 0, covered = 0;
  for (const std::vector<std::string>& sequence : phone_sequences) {
    for (const std::vector<std::string>& run : NormalisePhones(sequence, options)) {
      for (size_t i = 0; i + 2 < run.size(); ++i) {
        ++tokens;
        if (stats.triphone_counts.count(run[i] + " " + run[i + 1] + " " + run[i + 2]) != 0) ++covered;
      }
    }
  }
  return tokens == 0 ? 1.0 : static_cast<double>(covered) / tokens;
}

}  // namespace viaface::corpus
