#include "viaface/corpus/corpus_check.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "viaface/base/error.h"
#include "viaface/base/utf8.h"
#include "viaface/corpus/absolute_orientation.h"
#include "viaface/corpus/corpus_manifest.h"
#include "viaface/corpus/corpus_stats.h"
#include "viaface/corpus/marker_file.h"

namespace viaface::corpus {
namespace {

std::string Seconds(double t) {
  char text[48];
  std::snprintf(text, sizeof text, "%.3f s", t);
  return text;
}

std::string FrameRange(const MarkerTrack& track, int begin, int end_inclusive) {
  char text[96];
  std::snprintf(text, sizeof text, "frames %d-%d (t = %.3f-%.3f s)", begin, end_inclusive, track.time_of_frame(begin),
                track.time_of_frame(end_inclusive));
  return text;
}

std::string Format(double value) {
  char text[48];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

// Words of a sentence for comparison with a word tier: lower case, letters, digits and inner
// apostrophes kept, everything else a separator.
std::vector<std::string> Words(const std::string& text) {
  std::vector<std::string> words;
  std::string word;
  auto flush = [&] {
    if (!word.empty()) words.push_back(word);
    word.clear();
  };
  // Apostrophes split words ("zoe's" → zoe s), as front ends and aligners differ on them;
  // CJK punctuation and the full-width space (U+3000–U+303F, U+FF01–U+FF0F, U+FF1A–U+FF20,
  // U+FF5B–U+FF65) separate words like ASCII punctuation does.
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      if (std::isalnum(c)) word += static_cast<char>(std::tolower(c));
      else flush();
      ++i;
      continue;
    }
    // Invalid bytes (the label readers refuse them; a transcript may hold some) count as one letter.
    const base::Utf8CodePoint decoded = base::DecodeUtf8(text, i);
    const std::size_t length = decoded.length > 0 ? static_cast<std::size_t>(decoded.length) : 1;
    const char32_t code = decoded.code;
    const bool separator = (code >= 0x3000 && code <= 0x303F) || (code >= 0xFF01 && code <= 0xFF0F) ||
                           (code >= 0xFF1A && code <= 0xFF20) || (code >= 0xFF5B && code <= 0xFF65);
    if (separator) flush();
    else word.append(text, i, length);
    i += length;
  }
  flush();
  return words;
}

// The letters (UTF-8 code points) of the words, in order, without the breaks between them.
std::vector<std::string> Letters(const std::vector<std::string>& words) {
  std::vector<std::string> letters;
  for (const auto& word : words)
    for (std::size_t i = 0; i < word.size();) {
      const int decoded = base::DecodeUtf8(word, i).length;
      const std::size_t length = decoded > 0 ? static_cast<std::size_t>(decoded) : 1;
      letters.push_back(word.substr(i, length));
      i += length;
    }
  return letters;
}

std::vector<std::string> Flatten(const std::vector<std::vector<std::string>>& runs) {
  std::vector<std::string> all;
  for (const auto& run : runs) all.insert(all.end(), run.begin(), run.end());
  return all;
}

std::string Joined(const std::vector<std::string>& tokens, size_t limit = 12) {
  std::string text;
  for (size_t i = 0; i < tokens.size() && i < limit; ++i) text += (i ? " " : "") + tokens[i];
  if (tokens.size() > limit) text += " …";
  return text;
}

class Checker {
 public:
  Checker(const Corpus& corpus, const CorpusCheckOptions& options, std::vector<CorpusProblem>& problems)
      : corpus_(corpus), options_(options), problems_(problems) {}

  void Utterance(int index);

 private:
  void Add(Severity severity, std::string file, std::string place, std::string message) {
    problems_.push_back({severity, std::move(file), std::move(place), std::move(message)});
  }
  void AddReadError(const std::string& file, const InputError& error) {
    Add(Severity::kFatal, file, error.place(), error.cause().empty() ? error.what() : error.cause());
  }
  bool Exists(const std::string& file, const std::optional<std::filesystem::path>& path, const std::string& id,
              const char* what) {
    std::error_code error;
    if (std::filesystem::is_regular_file(*path, error)) return true;
    Add(Severity::kFatal, file, "utterance '" + id + "'", std::string(what) + " file is missing");
    return false;
  }
  void Markers(const std::string& file, const MarkerTrack& track);
  void HeadMarkers(const std::string& file, const MarkerTrack& track);
  void LabelTiers(const std::string& file, const Labels& labels, std::optional<double> end_s, const char* end_what);
  void TextAgainstLabels(const std::string& file, const UtteranceEntry& entry, const Labels& labels);

  const Corpus& corpus_;
  const CorpusCheckOptions& options_;
  std::vector<CorpusProblem>& problems_;
};

void Checker::Utterance(int index) {
  const UtteranceEntry& entry = corpus_.entry(index);
  const std::string place = "utterance '" + entry.id + "'";
  if (entry.files.markers.empty() && entry.files.audio.empty()) {
    Add(Severity::kFatal, kCorpusManifestName, place, "names neither a marker file nor an audio file");
  }

  std::optional<double> marker_end_s, audio_end_s;
  if (auto path = corpus_.MarkersPath(index)) {
    const std::string file = entry.files.markers.generic_string();
    if (Exists(file, path, entry.id, "marker")) {
      try {
        UtteranceLoadOptions load;
        load.audio = load.labels = false;
        const MarkerTrack track = *corpus_.LoadUtterance(index, load).markers;
        marker_end_s = track.start_time_s + track.duration_s();
        Markers(file, track);
      } catch (const InputError& error) {
        AddReadError(file, error);
      }
    }
  }
  if (auto path = corpus_.AudioPath(index)) {
    const std::string file = entry.files.audio.generic_string();
    if (Exists(file, path, entry.id, "audio")) {
      try {
        const Audio audio = ReadAudio(*path);
        audio_end_s = audio.duration_s();
        const int expected = corpus_.manifest().audio_rate_hz;
        if (std::abs(audio.rate_hz - expected) > options_.rate_tolerance * expected) {
          Add(Severity::kFatal, file, "header",
              "audio rate " + std::to_string(audio.rate_hz) + " Hz does not match the manifest's " +
                  std::to_string(expected) + " Hz");
        }
      } catch (const InputError& error) {
        AddReadError(file, error);
      }
    }
  }
  if (auto path = corpus_.LabelsPath(index)) {
    const std::string file = entry.files.labels.generic_string();
    if (Exists(file, path, entry.id, "labels")) {
      try {
        const Labels labels = ReadLabels(*path);
        if (audio_end_s) LabelTiers(file, labels, audio_end_s, "audio");
        else LabelTiers(file, labels, marker_end_s, "marker data");
        TextAgainstLabels(file, entry, labels);
      } catch (const InputError& error) {
        AddReadError(file, error);
      }
    }
  }
}

void Checker::Markers(const std::string& file, const MarkerTrack& track) {
  const double expected = corpus_.manifest().marker_rate_hz;
  if (std::abs(track.rate_hz - expected) > options_.rate_tolerance * expected) {
    Add(Severity::kFatal, file, "header",
        "marker rate " + Format(track.rate_hz) + " Hz does not match the manifest's " + Format(expected) + " Hz");
  }
  for (const MarkerInfo& listed : corpus_.manifest().markers) {
    if (track.IndexOf(listed.name) < 0) {
      Add(Severity::kFatal, file, "marker '" + listed.name + "'",
          "marker listed in the manifest is not in the file (it has no sample at all)");
    }
  }
  for (int m = 0; m < track.marker_count(); ++m) {
    bool any = false;
    for (int f = 0; f < track.frame_count() && !any; ++f) any = track.IsPresent(f, m);
    if (!any) {
      Add(Severity::kFatal, file, "marker '" + track.markers[m].name + "'",
          "marker is missing in every frame (no sample at all)");
    }
  }
  // Stretches where every face marker is missing: no face data at all there.
  const std::vector<int> face = track.IndicesWithRole(MarkerRole::kFace);
  if (!face.empty()) {
    const int min_frames = std::max(1, static_cast<int>(std::ceil(options_.all_missing_min_s * track.rate_hz - 1e-9)));
    int f = 0;
    while (f < track.frame_count()) {
      auto all_missing = [&](int frame) {
        return std::none_of(face.begin(), face.end(), [&](int m) { return track.IsPresent(frame, m); });
      };
      if (!all_missing(f)) {
        ++f;
        continue;
      }
      const int begin = f;
      while (f < track.frame_count() && all_missing(f)) ++f;
      if (f - begin >= min_frames && f - begin < track.frame_count()) {
        Add(Severity::kWarning, file, FrameRange(track, begin, f - 1),
            "every face marker is missing (" + std::to_string(f - begin) + " frames; excluded from training)");
      }
    }
  }
  HeadMarkers(file, track);
}

void Checker::HeadMarkers(const std::string& file, const MarkerTrack& track) {
  const std::vector<int> head = track.IndicesWithRole(MarkerRole::kHead);
  if (head.empty()) {
    Add(Severity::kWarning, file, "head markers", "no head markers: head motion cannot be measured or removed");
    return;
  }
  std::string names;
  for (int m : head) names += (names.empty() ? "" : " ") + track.markers[m].name;
  if (head.size() < 3) {
    Add(Severity::kFatal, file, "head markers",
        "only " + std::to_string(head.size()) + " head marker(s) (" + names +
            "); rigid head motion needs at least 3 non-collinear ones");
    return;
  }
  // The frame where most head markers are present is the best chance for a pose.
  int best_frame = -1, best_count = 0;
  for (int f = 0; f < track.frame_count(); ++f) {
    const int count = static_cast<int>(std::count_if(head.begin(), head.end(), [&](int m) { return track.IsPresent(f, m); }));
    if (count > best_count) best_count = count, best_frame = f;
  }
  if (best_count < 3) {
    Add(Severity::kFatal, file, "head markers",
        "no frame has 3 head markers present (at most " + std::to_string(best_count) + " of " + names + ")");
    return;
  }
  Eigen::Matrix3Xd points(3, best_count);
  int column = 0;
  for (int m : head) {
    if (track.IsPresent(best_frame, m)) points.col(column++) = track.Position(best_frame, m);
  }
  const Eigen::Matrix3Xd centred = points.colwise() - points.rowwise().mean();
  // Largest distance of a marker from the best-fit line through them (the principal axis).
  const Eigen::Vector3d axis = PrincipalAxesOf(points).directions.col(0);
  double max_distance_mm = 0;
  for (int c = 0; c < centred.cols(); ++c) {
    max_distance_mm = std::max(max_distance_mm, (centred.col(c) - axis * axis.dot(centred.col(c))).norm());
  }
  if (max_distance_mm < options_.collinear_tolerance_mm) {
    Add(Severity::kFatal, file, "frame " + std::to_string(best_frame) + " (t = " + Seconds(track.time_of_frame(best_frame)) + ")",
        "head markers " + names + " are collinear (largest distance from their common line " + Format(max_distance_mm) +
            " mm < " + Format(options_.collinear_tolerance_mm) + " mm): head pose is undetermined");
  }
}

void Checker::LabelTiers(const std::string& file, const Labels& labels, std::optional<double> end_s, const char* end_what) {
  for (const LabelTier& tier : labels.tiers) {
    const std::string tier_name = "tier '" + tier.name + "'";
    for (size_t i = 0; i < tier.labels.size(); ++i) {
      const Label& label = tier.labels[i];
      const std::string where = tier_name + ", label " + std::to_string(i + 1) + " '" + label.text + "' at t = " + Seconds(label.start_s);
      if (label.end_s < label.start_s) {
        Add(Severity::kFatal, file, where, "label ends (" + Seconds(label.end_s) + ") before it starts");
      }
      if (i > 0) {
        const Label& previous = tier.labels[i - 1];
        if (label.start_s < previous.start_s) {
          Add(Severity::kFatal, file, where, "labels are not sorted: starts before the previous label '" + previous.text +
                                                 "' (t = " + Seconds(previous.start_s) + ")");
        } else if (label.start_s < previous.end_s - 1e-6) {
          Add(Severity::kFatal, file, where, "overlaps the previous label '" + previous.text + "' which ends at t = " +
                                                 Seconds(previous.end_s));
        }
      }
      if (end_s && label.end_s > *end_s + options_.label_end_tolerance_s) {
        Add(Severity::kFatal, file, tier_name + ", label " + std::to_string(i + 1) + " '" + label.text + "' at t = " + Seconds(label.end_s),
            std::string("label ends after the end of the ") + end_what + " (" + Seconds(*end_s) + ")");
      }
    }
  }
}

void Checker::TextAgainstLabels(const std::string& file, const UtteranceEntry& entry, const Labels& labels) {
  if (entry.text.empty()) return;
  const PhoneNormalisation normalisation;
  if (const LabelTier* words_tier = FindWordTier(labels)) {
    std::vector<std::string> label_words;
    for (const Label& label : words_tier->labels) {
      for (std::string& word : Words(label.text)) {
        if (!NormalisePhones({word}, normalisation).empty()) label_words.push_back(std::move(word));
      }
    }
    const std::vector<std::string> text_words = Words(entry.text);
    // Compared letter by letter with the word breaks removed: front ends split or join
    // contractions differently ("zoe's" → zoe s, "don't" → dont) without disagreeing.
    const std::vector<std::string> label_letters = Letters(label_words), text_letters = Letters(text_words);
    const int distance = EditDistance(label_letters, text_letters);
    const size_t longer = std::max(label_letters.size(), text_letters.size());
    if (longer > 0 && distance > options_.max_word_error_rate * longer) {
      Add(Severity::kFatal, file, "tier '" + words_tier->name + "'",
          "text and word labels disagree (" + std::to_string(distance) + " letter edits of " +
              std::to_string(longer) + "): text \"" + Joined(text_words) + "\", labels \"" + Joined(label_words) +
              "\"");
    }
  }
  if (!options_.transcriber) return;
  const LabelTier* phone_tier = FindPhoneTier(labels);
  if (phone_tier == nullptr || phone_tier == FindWordTier(labels)) return;
  const std::optional<std::vector<std::string>> expected_raw = options_.transcriber(entry.text);
  if (!expected_raw) {
    Add(Severity::kWarning, kCorpusManifestName, "utterance '" + entry.id + "'",
        "text could not be transcribed to phones; text-vs-labels check skipped");
    return;
  }
  std::vector<std::string> label_raw;
  for (const Label& label : phone_tier->labels) label_raw.push_back(label.text);
  const std::vector<std::string> label_phones = Flatten(NormalisePhones(label_raw, normalisation));
  const std::vector<std::string> expected = Flatten(NormalisePhones(*expected_raw, normalisation));
  const int distance = EditDistance(label_phones, expected);
  const size_t longer = std::max(label_phones.size(), expected.size());
  if (longer > 0 && distance > options_.max_phone_error_rate * longer) {
    Add(Severity::kFatal, file, "tier '" + phone_tier->name + "'",
        "text and phone labels disagree (" + std::to_string(distance) + " phone edits of " + std::to_string(longer) +
            "): text gives \"" + Joined(expected) + "\", labels have \"" + Joined(label_phones) + "\"");
  }
}

}  // namespace

std::string_view ToString(Severity severity) { return severity == Severity::kFatal ? "fatal" : "warning"; }

std::string ToString(const CorpusProblem& problem) {
  std::string text(ToString(problem.severity));
  text += ": ";
  if (!problem.file.empty()) text += problem.file + ": ";
  if (!problem.place.empty()) text += problem.place + ": ";
  return text + problem.message;
}

int EditDistance(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  std::vector<int> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    int diagonal = row[0];
    row[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j) {
      const int above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::vector<CorpusProblem> CheckCorpus(const std::filesystem::path& dir, const CorpusCheckOptions& options) {
  std::vector<CorpusProblem> problems;
  std::optional<Corpus> corpus;
  try {
    corpus = LoadCorpus(dir);
  } catch (const InputError& error) {
    problems.push_back({Severity::kFatal, error.file(), error.place(), error.cause()});
    return problems;
  }
  Checker checker(*corpus, options, problems);
  for (int i = 0; i < corpus->utterance_count(); ++i) checker.Utterance(i);
  return problems;
}

bool HasFatalProblem(const std::vector<CorpusProblem>& problems) {
  return std::any_of(problems.begin(), problems.end(), [](const CorpusProblem& p) { return p.severity == Severity::kFatal; });
}

int CheckExitCode(const std::vector<CorpusProblem>& problems) { return HasFatalProblem(problems) ? 1 : 0; }

}  // namespace viaface::corpus
