// Building a codex (codex_building.h): phone labels normalised and made contiguous, via points
// extracted per utterance in parallel, the phone set and the neutral markers gathered, and the
// result checked and indexed by Codex::FromContents.
#include "viaface/codex/codex_building.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include "viaface/base/error.h"

namespace viaface::codex {

namespace {

std::string Num(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

/// Labels closer than this (s) are taken as touching: no "pau" is put between them.
constexpr double kTouchingS = 1e-9;

struct NamedPhone {
  std::string phone;
  double start_s = 0, end_s = 0;
};

/// What one utterance gives the codex, kept until every utterance is done (a few via points
/// per second, never the channel samples).
struct UtteranceResult {
  bool skipped = false;
  std::string note;          // "ID: cause" when skipped or when the bound was not reached
  CodexUtterance utterance;  // phones' indices filled in later
  std::vector<NamedPhone> phones;
  double worst_error_mm = 0;
  Eigen::VectorXd neutral_sum;  // 3M: summed marker positions over pause frames
  long long neutral_frames = 0;
};

bool HasLower(const std::vector<TrainingPhone>& labels) {
  for (const TrainingPhone& l : labels) {
    for (char c : l.phone) {
      if (std::islower(static_cast<unsigned char>(c))) return true;
    }
  }
  return false;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// The labels as codex phones: names normalised, checked against the frames' span (first to last
/// frame with a sample) and clipped to it, gaps filled with "pau", adjacent pauses merged.
std::vector<NamedPhone> PreparePhones(const TrainingUtterance& u, double first_s, double last_s,
                                      const CodexBuildOptions& options) {
  auto fail = [&](const std::string& cause) { throw InputError(u.id, "phone labels", cause); };
  // Labels in upper case only (CMU / HTK ARPAbet: "AA1", "N") are folded whole, so their "N" is
  // the alveolar n; mixed-case labels keep the Japanese "N" and "Q" (NormalisePhoneName).
  const bool fold = options.normalise_phone_names && !HasLower(u.phones);
  const double frame_s = 1.0 / u.rate_hz;
  const double slack = frame_s * (1 + 1e-9);
  const double span_start = u.start_time_s;
  const double span_end = u.start_time_s + static_cast<double>(u.channels.rows() - 1) / u.rate_hz;
  std::vector<NamedPhone> labels;
  for (std::size_t i = 0; i < u.phones.size(); ++i) {
    const TrainingPhone& l = u.phones[i];
    const std::string which = "label " + std::to_string(i + 1) + " '" + l.phone + "'";
    if (!std::isfinite(l.start_s) || !std::isfinite(l.end_s) || l.end_s < l.start_s) {
      fail(which + " runs from " + Num(l.start_s) + " to " + Num(l.end_s) + " s");
    }
    if (!labels.empty() && l.start_s < labels.back().end_s - kTouchingS) {
      fail(which + " starts at " + Num(l.start_s) + " s, before the label before it ends (" + Num(labels.back().end_s) +
           " s)");
    }
    std::string name = l.phone;
    if (options.normalise_phone_names) name = NormalisePhoneName(fold ? Lower(name) : name);
    if (name.empty()) fail(which + " has no name");
    if (name == kEdgePhone) fail(which + ": '#' is the utterance edge, not a phone");
    // A pause may run past the markers (a label tier often covers the audio to its end): it is
    // clipped. Any other phone that far outside means labels and markers do not belong together.
    if (name != "pau" && (l.start_s < span_start - slack || l.end_s > span_end + slack)) {
      fail(which + " (" + Num(l.start_s) + " to " + Num(l.end_s) +
           " s) lies more than one frame outside the markers (" + Num(span_start) + " to " + Num(span_end) + " s)");
    }
    labels.push_back({name, l.start_s, l.end_s});
  }
  std::vector<NamedPhone> out;
  for (NamedPhone l : labels) {
    l.start_s = std::max(l.start_s, first_s);
    l.end_s = std::min(l.end_s, last_s);
    if (!(l.end_s - l.start_s > kTouchingS)) continue;  // empty, or clipped away
    if (!out.empty()) {
      if (l.start_s - out.back().end_s > kTouchingS) {
        out.push_back({"pau", out.back().end_s, l.start_s});
      } else {
        l.start_s = out.back().end_s;  // touching: share the boundary exactly
      }
      if (l.phone == "pau" && out.back().phone == "pau") {
        out.back().end_s = l.end_s;
        continue;
      }
    }
    out.push_back(std::move(l));
  }
  return out;
}

UtteranceResult BuildOne(const TrainingUtterance& u, const CodexChannels& channels, const CodexBuildOptions& options) {
  UtteranceResult r;
  r.utterance.id = u.id;
  r.utterance.text = u.text;
  auto skip = [&](const std::string& cause) {
    r.skipped = true;
    r.note = u.id + ": " + cause;
    return r;
  };
  const auto c = static_cast<Eigen::Index>(channels.channel_names.size());
  if (u.id.empty()) throw InputError("codex build", "", "a training utterance has no id");
  if (u.channels.cols() != c) {
    throw InputError(u.id, "channels",
                     "has " + std::to_string(u.channels.cols()) + " channels, the codex " + std::to_string(c));
  }
  if (!std::isfinite(u.rate_hz) || u.rate_hz <= 0) throw InputError(u.id, "channels", "rate " + Num(u.rate_hz) + " Hz");
  if (!std::isfinite(u.start_time_s)) throw InputError(u.id, "channels", "the start time is not finite");
  if (u.phones.empty()) return skip("no phone labels");
  if (u.channels.rows() < 2) return skip("fewer than 2 frames of channels");
  // The frames with any sample: extraction's first and last via points sit on them.
  Eigen::Index first = -1, last = -1;
  for (Eigen::Index f = 0; f < u.channels.rows(); ++f) {
    if (u.channels.row(f).array().isFinite().any()) {
      if (first < 0) first = f;
      last = f;
    }
  }
  if (first < 0 || last == first) return skip("fewer than 2 frames with a sample");
  const double first_s = u.start_time_s + static_cast<double>(first) / u.rate_hz;
  const double last_s = u.start_time_s + static_cast<double>(last) / u.rate_hz;
  r.phones = PreparePhones(u, first_s, last_s, options);
  if (r.phones.empty()) return skip("no phone label inside the frames with samples");

  ExtractionOptions extraction;
  extraction.error_bound = options.error_bound_mm;
  extraction.error.measure = ErrorMeasure::kRms;
  extraction.error.output_map = channels.output_map;
  const Eigen::Index outputs = channels.output_map.size() != 0 ? channels.output_map.rows() : c;
  extraction.error.channels_per_point = outputs % 3 == 0 ? 3 : 1;  // markers: distance in mm
  extraction.refine_times = options.refine_times;
  extraction.prune = true;
  extraction.min_interval_s = options.min_interval_s;
  ExtractionResult extracted = ExtractViaPoints(u.channels, u.rate_hz, u.start_time_s, extraction);
  r.utterance.via = std::move(extracted.via);
  r.worst_error_mm = extracted.error.worst;
  if (!extracted.within_bound) {
    r.note = u.id + ": via points reach " + Num(extracted.error.worst) + " mm, above the bound " +
             Num(options.error_bound_mm) + " mm";
  }

  // The rest pose: marker positions over the frames inside pauses (complete frames only).
  const auto rows = static_cast<Eigen::Index>(3 * channels.marker_names.size());
  if (channels.neutral_markers.size() == 0 && rows > 0) {
    r.neutral_sum = Eigen::VectorXd::Zero(rows);
    std::size_t k = 0;
    for (Eigen::Index f = first; f <= last; ++f) {
      const double t = u.start_time_s + static_cast<double>(f) / u.rate_hz;
      // Each phone holds [start, end); the last also its end, where the last frame may sit.
      while (k + 1 < r.phones.size() && t >= r.phones[k].end_s) ++k;
      if (t > r.phones[k].end_s) break;
      if (t < r.phones[k].start_s || r.phones[k].phone != "pau") continue;
      const Eigen::VectorXd x = u.channels.row(f).transpose();
      if (!x.allFinite()) continue;
      if (channels.output_map.size() != 0) {
        Eigen::VectorXd m = channels.output_map * x;
        if (channels.output_offset.size() != 0) m += channels.output_offset;
        r.neutral_sum += m;
      } else {
        r.neutral_sum += x;
      }
      ++r.neutral_frames;
    }
  }
  return r;
}

}  // namespace

std::string NormalisePhoneName(std::string_view phone) {
  // The Japanese front end's moraic nasal and geminate differ from "n" and "q" only by case.
  if (phone == "N" || phone == "Q") return std::string(phone);
  std::string out;
  for (char c : phone) {
    if (!std::isspace(static_cast<unsigned char>(c)))
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  // ARPAbet stress digits ("aa1"); a name of digits alone is kept.
  while (out.size() > 1 && std::isdigit(static_cast<unsigned char>(out.back()))) out.pop_back();
  if (out.empty() || out == "sil" || out == "sp" || out == "h#" || out == "#" || out == "pau") return "pau";
  return out;
}

Codex BuildCodex(int utterance_count, const TrainingSource& source, CodexChannels channels, CodexHeadMotion head_motion,
                 CodexProvenance provenance, const CodexBuildOptions& options, CodexBuildSummary* summary) {
  if (utterance_count < 0) throw std::invalid_argument("BuildCodex: negative utterance count");
  if (!(options.error_bound_mm > 0)) throw std::invalid_argument("BuildCodex: the error bound must be positive");
  if (channels.channel_names.empty()) throw std::invalid_argument("BuildCodex: no channels");

  std::vector<std::optional<UtteranceResult>> results(static_cast<std::size_t>(utterance_count));
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(utterance_count));
  std::vector<double> rates(static_cast<std::size_t>(utterance_count), 0.0);
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::mutex progress_mutex;
  int done = 0;
  auto work = [&] {
    for (;;) {
      if (failed.load()) return;  // every index below a failure was taken already: see below
      const int i = next.fetch_add(1);
      if (i >= utterance_count) return;
      try {
        const TrainingUtterance u = source(i);
        rates[static_cast<std::size_t>(i)] = u.rate_hz;
        results[static_cast<std::size_t>(i)] = BuildOne(u, channels, options);
      } catch (...) {
        errors[static_cast<std::size_t>(i)] = std::current_exception();
        failed.store(true);
      }
      std::lock_guard<std::mutex> lock(progress_mutex);
      ++done;
      if (options.progress) options.progress(done, utterance_count);
    }
  };
  const int threads = std::clamp(options.threads, 1, std::max(1, utterance_count));
  if (threads == 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(work);
    for (std::thread& t : pool) t.join();
  }
  // Indices are taken in increasing order, so every index below the first failure was processed:
  // the lowest failing utterance is the same for any thread count.
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }

  CodexBuildSummary local;
  CodexBuildSummary& s = summary != nullptr ? *summary : local;
  s = {};
  std::set<std::string> names;
  double rate_hz = 0;
  std::string rate_from;
  for (int i = 0; i < utterance_count; ++i) {
    const UtteranceResult& r = *results[static_cast<std::size_t>(i)];
    if (!r.note.empty()) s.notes.push_back(r.note);
    if (r.skipped) {
      ++s.skipped;
      continue;
    }
    const double rate = rates[static_cast<std::size_t>(i)];
    if (rate_from.empty()) {
      rate_hz = rate, rate_from = r.utterance.id;
    } else if (std::abs(rate - rate_hz) > 1e-9 * rate_hz) {
      throw InputError(
          r.utterance.id, "channels",
          "rate " + Num(rate) + " Hz differs from " + rate_from + "'s " + Num(rate_hz) + " Hz (one codex, one rate)");
    }
    for (const NamedPhone& p : r.phones) names.insert(p.phone);
  }
  if (rate_from.empty()) {
    throw InputError("codex build", "",
                     "none of the " + std::to_string(utterance_count) +
                         " utterances has phone labels and frames to build from" +
                         (s.notes.empty() ? "" : " (" + s.notes.front() + ")"));
  }

  CodexContents contents;
  contents.phones.assign(names.begin(), names.end());  // sorted: the same for any input order
  std::map<std::string, int> index;
  for (int p = 0; p < static_cast<int>(contents.phones.size()); ++p) index[contents.phones[p]] = p;
  const auto rows = static_cast<Eigen::Index>(3 * channels.marker_names.size());
  Eigen::VectorXd neutral_sum = Eigen::VectorXd::Zero(rows);
  long long neutral_frames = 0;
  for (int i = 0; i < utterance_count; ++i) {
    UtteranceResult& r = *results[static_cast<std::size_t>(i)];
    if (r.skipped) continue;
    for (const NamedPhone& p : r.phones) r.utterance.phones.push_back({index.at(p.phone), p.start_s, p.end_s});
    ++s.utterances;
    s.via_points += r.utterance.via.via_point_count();
    s.seconds_of_speech += r.phones.back().end_s - r.phones.front().start_s;
    s.worst_error_mm = std::max(s.worst_error_mm, r.worst_error_mm);
    // Summed in utterance order, so the mean is the same for any thread count.
    if (r.neutral_frames > 0) neutral_sum += r.neutral_sum, neutral_frames += r.neutral_frames;
    contents.utterances.push_back(std::move(r.utterance));
  }
  results.clear();
  if (channels.neutral_markers.size() == 0 && neutral_frames > 0) {
    channels.neutral_markers = neutral_sum / static_cast<double>(neutral_frames);
  }
  channels.rate_hz = rate_hz;
  channels.error_bound_mm = options.error_bound_mm;
  contents.channels = std::move(channels);
  contents.head_motion = std::move(head_motion);
  contents.provenance = std::move(provenance);
  return Codex::FromContents(std::move(contents), "codex build");
}

}  // namespace viaface::codex
