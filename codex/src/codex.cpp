// The codex (codex.h): validation of its contents, the token and triphone indexes, per-phone
// duration statistics, and tokens as self-contained via-point trajectories in normalised time.
#include "viaface/codex/codex.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <stdexcept>

#include "viaface/base/error.h"
#include "viaface/codex/min_jerk_spline.h"
#include "viaface/codex/phone_classes.h"

namespace viaface::codex {

namespace {

/// Phones are contiguous when one ends where the next starts to within this (s): far below a
/// sample period, loose enough for times that went through a decimal text format.
constexpr double kContiguityToleranceS = 1e-9;

/// An interior via point this close (in normalised time) to a token's edge point is dropped:
/// the edge point already holds the spline's value there, and two points that close would
/// make a near-singular spline segment.
constexpr double kEdgeMergeU = 1e-6;

std::string Num(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

bool AllFinite(const Eigen::MatrixXd& m) { return m.allFinite(); }
bool AllFinite(const Eigen::VectorXd& v) { return v.allFinite(); }

void CheckChannels(const CodexChannels& ch, const std::string& name) {
  auto fail = [&](const std::string& cause) { throw InputError(name, "channels", cause); };
  const auto c = static_cast<Eigen::Index>(ch.channel_names.size());
  if (c < 1) fail("there are no channels");
  std::set<std::string> seen;
  for (const std::string& n : ch.channel_names) {
    if (n.empty()) fail("a channel name is empty");
    if (!seen.insert(n).second) fail("channel '" + n + "' appears twice");
  }
  seen.clear();
  for (const std::string& n : ch.marker_names) {
    if (n.empty()) fail("a marker name is empty");
    if (!seen.insert(n).second) fail("marker '" + n + "' appears twice");
  }
  const auto rows = static_cast<Eigen::Index>(3 * ch.marker_names.size());
  if (ch.output_map.size() != 0) {
    if (ch.output_map.rows() != rows || ch.output_map.cols() != c) {
      fail("the output map is " + std::to_string(ch.output_map.rows()) + " x " + std::to_string(ch.output_map.cols()) +
           ", expected " + std::to_string(rows) + " x " + std::to_string(c) + " (3 x markers by channels)");
    }
    if (!AllFinite(ch.output_map)) fail("the output map holds a non-finite value");
    if (ch.output_offset.size() != 0 && ch.output_offset.size() != rows) {
      fail("the output offset has " + std::to_string(ch.output_offset.size()) + " values, expected " +
           std::to_string(rows));
    }
  } else {
    if (ch.output_offset.size() != 0) fail("an output offset without an output map");
    if (!ch.marker_names.empty() && rows != c) {
      fail("without an output map the channels are the markers, but there are " + std::to_string(c) + " channels for " +
           std::to_string(ch.marker_names.size()) + " markers");
    }
  }
  if (!AllFinite(ch.output_offset)) fail("the output offset holds a non-finite value");
  if (ch.neutral_markers.size() != 0 && ch.neutral_markers.size() != rows) {
    fail("the neutral markers have " + std::to_string(ch.neutral_markers.size()) + " values, expected " +
         std::to_string(rows));
  }
  if (!AllFinite(ch.neutral_markers)) fail("the neutral markers hold a non-finite value");
  if (!std::isfinite(ch.rate_hz) || ch.rate_hz <= 0)
    fail("the via-point rate " + Num(ch.rate_hz) + " Hz is not positive");
  if (!std::isfinite(ch.error_bound_mm) || ch.error_bound_mm < 0) {
    fail("the error bound " + Num(ch.error_bound_mm) + " mm is not a non-negative number");
  }
}

void CheckUtterance(const CodexUtterance& u, int phone_count, Eigen::Index channels, double rate_hz,
                    const std::string& name) {
  const std::string place = "utterance " + u.id;
  auto fail = [&](const std::string& cause) { throw InputError(name, place, cause); };
  if (u.phones.empty()) fail("has no phones");
  for (std::size_t i = 0; i < u.phones.size(); ++i) {
    const CodexPhone& p = u.phones[i];
    const std::string which = "phone " + std::to_string(i + 1);
    if (p.phone < 0 || p.phone >= phone_count) {
      fail(which + " has index " + std::to_string(p.phone) + ", outside the phone set of " +
           std::to_string(phone_count));
    }
    if (!std::isfinite(p.start_s) || !std::isfinite(p.end_s) || !(p.end_s > p.start_s)) {
      fail(which + " spans " + Num(p.start_s) + " to " + Num(p.end_s) + " s: not a positive duration");
    }
    if (i > 0 && std::abs(p.start_s - u.phones[i - 1].end_s) > kContiguityToleranceS) {
      fail(which + " starts at " + Num(p.start_s) + " s but the phone before ends at " + Num(u.phones[i - 1].end_s) +
           " s (phones must be contiguous)");
    }
  }
  const ViaPointArrays& via = u.via;
  const int n = via.via_point_count();
  if (n < 1) fail("has no via points");
  if (via.positions.rows() != n || via.positions.cols() != channels) {
    fail("via-point positions are " + std::to_string(via.positions.rows()) + " x " +
         std::to_string(via.positions.cols()) + ", expected " + std::to_string(n) + " x " + std::to_string(channels));
  }
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(via.times[i])) fail("via point " + std::to_string(i + 1) + " has a non-finite time");
    if (i > 0 && !(via.times[i] > via.times[i - 1])) {
      fail("via-point times are not strictly increasing at via point " + std::to_string(i + 1) + " (" +
           Num(via.times[i]) + " s)");
    }
  }
  if (!AllFinite(via.positions)) fail("a via-point position is not finite");
  // Outside its via points the spline holds still, so via points that stop short of the phones
  // would freeze the face there; one frame of slack allows for labels between two samples.
  const double frame_s = 1.0 / rate_hz;
  const double tolerance = frame_s * (1 + 1e-9);
  if (via.times.front() > u.phones.front().start_s + tolerance) {
    fail("the first via point (" + Num(via.times.front()) +
         " s) is more than one frame after the first phone's start (" + Num(u.phones.front().start_s) + " s)");
  }
  if (via.times.back() < u.phones.back().end_s - tolerance) {
    fail("the last via point (" + Num(via.times.back()) + " s) is more than one frame before the last phone's end (" +
         Num(u.phones.back().end_s) + " s)");
  }
}

void CheckHeadMotion(const CodexHeadMotion& h, const std::string& name) {
  auto fail = [&](const std::string& cause) { throw InputError(name, "head motion", cause); };
  if (h.pose.size() != 0 && h.pose.cols() != 6) fail("has " + std::to_string(h.pose.cols()) + " columns, expected 6");
  if (!AllFinite(h.pose)) fail("holds a non-finite value");
  if (!std::isfinite(h.rate_hz) || h.rate_hz <= 0) fail("rate " + Num(h.rate_hz) + " Hz is not positive");
}

/// Normalised time of t within the token's span (see NormalisedTokenViaPoints): each phone's
/// boundaries map to consecutive integers, linearly inside; a time on a boundary belongs to the
/// later phone. bounds: the span's phone boundaries (2, 3 or 4 times), first_u: u of bounds[0].
double NormalisedTime(double t, const std::vector<double>& bounds, double first_u) {
  std::size_t k = 0;
  while (k + 2 < bounds.size() && t >= bounds[k + 1]) ++k;
  return first_u + static_cast<double>(k) + (t - bounds[k]) / (bounds[k + 1] - bounds[k]);
}

}  // namespace

Codex Codex::FromContents(CodexContents contents, const std::string& name) {
  {
    std::set<std::string> seen;
    for (const std::string& p : contents.phones) {
      if (p.empty()) throw InputError(name, "phones", "a phone name is empty");
      if (p == kEdgePhone) throw InputError(name, "phones", "'#' is the utterance edge, not a phone");
      if (!seen.insert(p).second) throw InputError(name, "phones", "phone '" + p + "' appears twice");
    }
  }
  CheckChannels(contents.channels, name);
  CheckHeadMotion(contents.head_motion, name);
  const int phone_count = static_cast<int>(contents.phones.size());
  const auto channels = static_cast<Eigen::Index>(contents.channels.channel_names.size());
  {
    std::set<std::string> ids;
    for (const CodexUtterance& u : contents.utterances) {
      if (u.id.empty()) throw InputError(name, "utterances", "an utterance has an empty id");
      if (!ids.insert(u.id).second) throw InputError(name, "utterance " + u.id, "the id appears twice");
      CheckUtterance(u, phone_count, channels, contents.channels.rate_hz, name);
    }
  }

  Codex codex;
  codex.contents_ = std::move(contents);
  const std::vector<CodexUtterance>& utterances = codex.contents_.utterances;
  codex.by_phone_.resize(phone_count);
  std::vector<std::vector<double>> phone_durations(phone_count);
  codex.boundary_values_.reserve(utterances.size());
  for (int ui = 0; ui < static_cast<int>(utterances.size()); ++ui) {
    const CodexUtterance& u = utterances[ui];
    const int n = static_cast<int>(u.phones.size());
    for (int pi = 0; pi < n; ++pi) {
      const int token = static_cast<int>(codex.tokens_.size());
      codex.tokens_.push_back({ui, pi});
      codex.by_triphone_[codex.KeyOf(codex.tokens_.back())].push_back(token);
      codex.by_phone_[u.phones[pi].phone].push_back(token);
      phone_durations[u.phones[pi].phone].push_back(u.phones[pi].end_s - u.phones[pi].start_s);
    }
    // The spline at every phone boundary: phone starts, then the last phone's end.
    Eigen::VectorXd bounds(n + 1);
    for (int pi = 0; pi < n; ++pi) bounds[pi] = u.phones[pi].start_s;
    bounds[n] = u.phones.back().end_s;
    const Eigen::MatrixXd values = MinJerkSpline(u.via).Evaluate(bounds);
    std::vector<Eigen::VectorXd> rows(n + 1);
    for (int b = 0; b <= n; ++b) rows[b] = values.row(b).transpose();
    codex.boundary_values_.push_back(std::move(rows));
  }
  codex.durations_.resize(phone_count);
  for (int p = 0; p < phone_count; ++p) {
    const std::vector<double>& d = phone_durations[p];
    PhoneDurationStats& s = codex.durations_[p];
    s.count = static_cast<int>(d.size());
    if (d.empty()) continue;
    double sum = 0;
    for (double x : d) sum += x;
    s.mean_s = sum / static_cast<double>(d.size());
    double squares = 0;
    for (double x : d) squares += (x - s.mean_s) * (x - s.mean_s);
    // Sample standard deviation (n − 1); 0 for a single token.
    s.sd_s = d.size() > 1 ? std::sqrt(squares / static_cast<double>(d.size() - 1)) : 0.0;
    s.min_s = *std::min_element(d.begin(), d.end());
    s.max_s = *std::max_element(d.begin(), d.end());
  }
  return codex;
}

int Codex::PhoneIndex(std::string_view phone) const {
  const auto& phones = contents_.phones;
  const auto it = std::find(phones.begin(), phones.end(), phone);
  return it == phones.end() ? -1 : static_cast<int>(it - phones.begin());
}

const std::vector<int>& Codex::TokensOfTriphone(const TriphoneKey& key) const {
  static const std::vector<int> kNone;
  const auto it = by_triphone_.find(key);
  return it == by_triphone_.end() ? kNone : it->second;
}

const std::vector<int>& Codex::TokensOfPhone(int centre) const {
  static const std::vector<int> kNone;
  if (centre < 0 || centre >= static_cast<int>(by_phone_.size())) return kNone;
  return by_phone_[centre];
}

TriphoneKey Codex::KeyOf(const CodexToken& token) const {
  const std::vector<CodexPhone>& phones = contents_.utterances.at(token.utterance).phones;
  const int n = static_cast<int>(phones.size());
  TriphoneKey key;
  key.centre = phones.at(token.phone).phone;
  key.left = token.phone > 0 ? phones[token.phone - 1].phone : -1;
  key.right = token.phone + 1 < n ? phones[token.phone + 1].phone : -1;
  return key;
}

ViaPointArrays Codex::NormalisedTokenViaPoints(const CodexToken& token) const {
  const CodexUtterance& u = contents_.utterances.at(token.utterance);
  const int n = static_cast<int>(u.phones.size());
  const int p = token.phone;
  if (p < 0 || p >= n) throw std::out_of_range("Codex::NormalisedTokenViaPoints: no such phone");
  // Boundary indices b (phone b's start; n = the last phone's end) of the span's two ends.
  const int first_b = p > 0 ? p - 1 : p;
  const int last_b = p + 1 < n ? p + 2 : p + 1;
  std::vector<double> bounds;
  for (int b = first_b; b <= last_b; ++b) bounds.push_back(b < n ? u.phones[b].start_s : u.phones.back().end_s);
  const double first_u = p > 0 ? -1.0 : 0.0;
  const double last_u = first_u + static_cast<double>(last_b - first_b);
  const double t0 = bounds.front(), t3 = bounds.back();

  std::vector<int> inside;
  std::vector<double> u_inside;
  for (int i = 0; i < u.via.via_point_count(); ++i) {
    const double t = u.via.times[i];
    if (t < t0 || t >= t3) continue;  // on the span's end: belongs to the phone after
    const double uu = NormalisedTime(t, bounds, first_u);
    if (uu - first_u <= kEdgeMergeU || last_u - uu <= kEdgeMergeU) continue;
    if (!u_inside.empty() && uu - u_inside.back() <= kEdgeMergeU) continue;  // only in absurd timings
    inside.push_back(i);
    u_inside.push_back(uu);
  }
  ViaPointArrays out;
  const auto c = u.via.positions.cols();
  out.positions.resize(static_cast<Eigen::Index>(inside.size()) + 2, c);
  out.times.reserve(inside.size() + 2);
  out.times.push_back(first_u);
  out.positions.row(0) = boundary_values_[token.utterance][first_b].transpose();
  for (std::size_t k = 0; k < inside.size(); ++k) {
    out.times.push_back(u_inside[k]);
    out.positions.row(static_cast<Eigen::Index>(k) + 1) = u.via.positions.row(inside[k]);
  }
  out.times.push_back(last_u);
  out.positions.row(out.positions.rows() - 1) = boundary_values_[token.utterance][last_b].transpose();
  return out;
}

Eigen::Vector3d Codex::TokenPhoneDurations(const CodexToken& token) const {
  const std::vector<CodexPhone>& phones = contents_.utterances.at(token.utterance).phones;
  const int n = static_cast<int>(phones.size());
  auto duration = [&](int i) { return i >= 0 && i < n ? phones[i].end_s - phones[i].start_s : 0.0; };
  if (token.phone < 0 || token.phone >= n) throw std::out_of_range("Codex::TokenPhoneDurations: no such phone");
  return {duration(token.phone - 1), duration(token.phone), duration(token.phone + 1)};
}

CodexCoverage MeasureCodexCoverage(const Codex& codex, const std::vector<std::string>& phones) {
  CodexCoverage coverage;
  const int n = static_cast<int>(phones.size());
  std::vector<int> index(n);
  std::set<std::string> missing;
  for (int i = 0; i < n; ++i) {
    index[i] = codex.PhoneIndex(phones[i]);
    if (index[i] < 0 && missing.insert(phones[i]).second) coverage.missing_phones.push_back(phones[i]);
  }
  coverage.triphone_tokens = n;
  coverage.phone_tokens = n;
  for (int i = 0; i < n; ++i) {
    if (index[i] < 0) continue;
    if (!codex.TokensOfPhone(index[i]).empty()) ++coverage.covered_phones;
    const int left = i > 0 ? index[i - 1] : -1;
    const int right = i + 1 < n ? index[i + 1] : -1;
    // A neighbour the codex lacks cannot match (it is not the edge either).
    if ((i > 0 && left < 0) || (i + 1 < n && right < 0)) continue;
    if (!codex.TokensOfTriphone({left, index[i], right}).empty()) ++coverage.covered_triphones;
  }
  return coverage;
}

std::string DescribeCodex(const Codex& codex) {
  const CodexContents& c = codex.contents();
  const CodexProvenance& pv = c.provenance;
  const CodexChannels& ch = c.channels;
  std::ostringstream out;
  out << "corpus: " << (pv.corpus_kind.empty() ? "unknown" : pv.corpus_kind);
  if (!pv.corpus_generator.empty()) out << " (" << pv.corpus_generator;
  if (!pv.corpus_generator.empty() && !pv.corpus_version.empty()) out << " " << pv.corpus_version;
  if (!pv.corpus_generator.empty() && pv.corpus_seed) out << ", seed " << *pv.corpus_seed;
  if (!pv.corpus_generator.empty()) out << ")";
  out << "\n";
  if (pv.corpus_kind == "simulated") out << "note: built from a simulated corpus, not a recording\n";
  if (!pv.corpus_source.empty()) out << "source: " << pv.corpus_source << "\n";
  out << "speaker: " << (pv.speaker.empty() ? "-" : pv.speaker)
      << ", language: " << (pv.language.empty() ? "-" : pv.language) << "\n";
  if (!pv.builder.empty())
    out << "built by: " << pv.builder << (pv.build_options.empty() ? "" : " (" + pv.build_options + ")") << "\n";
  out << "channels: " << ch.channel_names.size() << " (" << ToString(ch.basis) << ")";
  if (!ch.model_name.empty()) out << ", model " << ch.model_name;
  if (!ch.model_fingerprint.empty()) out << " [" << ch.model_fingerprint << "]";
  out << ", " << ch.marker_names.size() << " markers\n";
  out << "via points extracted at " << Num(ch.rate_hz) << " Hz, bound " << Num(ch.error_bound_mm) << " mm RMS\n";

  double speech_s = 0;
  long long via_points = 0;
  for (const CodexUtterance& u : c.utterances) {
    speech_s += u.phones.back().end_s - u.phones.front().start_s;
    via_points += u.via.via_point_count();
  }
  char line[160];
  std::snprintf(line, sizeof line, "utterances: %zu, %.1f s of speech, %lld via points (%.2f per second)\n",
                c.utterances.size(), speech_s, via_points,
                speech_s > 0 ? static_cast<double>(via_points) / speech_s : 0.0);
  out << line;
  out << "phones: " << c.phones.size() << ", triphones: " << codex.triphone_count()
      << ", tokens: " << codex.tokens().size() << "\n";
  if (c.head_motion.pose.rows() > 0) {
    std::snprintf(line, sizeof line, "head motion: %.1f s at %s Hz\n",
                  static_cast<double>(c.head_motion.pose.rows()) / c.head_motion.rate_hz,
                  Num(c.head_motion.rate_hz).c_str());
    out << line;
  } else {
    out << "head motion: none\n";
  }
  out << "phone      class          tokens   mean ms     sd ms\n";
  for (int p = 0; p < static_cast<int>(c.phones.size()); ++p) {
    const PhoneDurationStats& s = codex.durations()[p];
    std::snprintf(line, sizeof line, "%-10s %-13s %7d %9.1f %9.1f\n", c.phones[p].c_str(),
                  VisemeClass(c.phones[p], pv.language).c_str(), s.count, 1000 * s.mean_s, 1000 * s.sd_s);
    out << line;
  }
  return out.str();
}

}  // namespace viaface::codex
