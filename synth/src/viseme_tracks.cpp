#include "viaface/synth/viseme_tracks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>

#include "viaface/frontend/viseme_tables.h"

namespace viaface::synth {
namespace {

using frontend::PhoneSegment;

constexpr int kSil = 0, kPP = 1, kAa = 10;   // OVRLipSync indices
constexpr double kEvidencePrior = 0.3;       // share of PP / aa kept whatever the lips do
constexpr double kMinApertureRange_mm = 1.0;  // below this the motion says nothing about the lips
constexpr int kRhubarbMinCue_cs = 7;          // Rhubarb's minShapeDuration (timingOptimization.cpp)
constexpr std::string_view kAnyShape = "ABCDEFGHX";

int MarkerIndex(const FaceMotion& motion, std::string_view name) {
  for (size_t i = 0; i < motion.marker_names.size(); ++i)
    if (motion.marker_names[i] == name) return static_cast<int>(i);
  return -1;
}

/// The value at quantile q of the finite entries (NaN when none).
double Quantile(const Eigen::VectorXd& values, double q) {
  std::vector<double> finite;
  for (double v : values) if (std::isfinite(v)) finite.push_back(v);
  if (finite.empty()) return std::nan("");
  std::sort(finite.begin(), finite.end());
  return finite[static_cast<size_t>(std::lround(q * (finite.size() - 1)))];
}

/// F × 15: each viseme's largest raised-cosine activation over its phones (no normalisation).
Eigen::MatrixXd RawActivations(const std::vector<PhoneSegment>& phones, const std::string& language,
                               int frames, double fps) {
  Eigen::MatrixXd raw = Eigen::MatrixXd::Zero(frames, frontend::kOculusVisemeCount);
  for (const PhoneSegment& phone : phones) {
    const int viseme = frontend::OculusViseme(phone.phone, language);  // throws for unknown phones
    const double centre = 0.5 * (phone.start_s + phone.end_s);
    const double reach = 0.5 * std::max(0.0, phone.end_s - phone.start_s) + kOculusOverlap_s;
    const int first = std::max(0, static_cast<int>(std::ceil((centre - reach) * fps)));
    const int last = std::min(frames - 1, static_cast<int>(std::floor((centre + reach) * fps)));
    for (int f = first; f <= last; ++f) {
      const double x = (f / fps - centre) / reach;
      if (std::abs(x) >= 1) continue;
      raw(f, viseme) = std::max(raw(f, viseme), 0.5 * (1 + std::cos(std::numbers::pi * x)));
    }
  }
  return raw;
}

/// Scales PP by the closure and aa by the opening the motion shows; what is taken goes to sil.
void ApplyLipEvidence(const FaceMotion& motion, Eigen::MatrixXd& weights) {
  const Eigen::VectorXd aperture = LipAperture_mm(motion);
  const double closed = Quantile(aperture, 0.05), open = Quantile(aperture, 0.95);
  if (!std::isfinite(closed) || !(open - closed >= kMinApertureRange_mm)) return;
  for (int f = 0; f < weights.rows(); ++f) {
    if (!std::isfinite(aperture(f))) continue;
    const double openness = std::clamp((aperture(f) - closed) / (open - closed), 0.0, 1.0);
    const double pp = weights(f, kPP) * (kEvidencePrior + (1 - kEvidencePrior) * (1 - openness));
    const double aa = weights(f, kAa) * (kEvidencePrior + (1 - kEvidencePrior) * openness);
    weights(f, kSil) += (weights(f, kPP) - pp) + (weights(f, kAa) - aa);
    weights(f, kPP) = pp;
    weights(f, kAa) = aa;
  }
}

std::string Fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

long long Milliseconds(double t_s) { return std::llround(t_s * 1000.0); }

/// Rhubarb's seconds: centiseconds as "S.CC".
std::string RhubarbTime(int cs) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%d.%02d", cs / 100, cs % 100);
  return buffer;
}

int Centiseconds(double t_s) { return static_cast<int>(std::floor(t_s * 100.0 + 1e-6)); }

/// The shape a rule's set gives: kept from the previous cue if allowed, else the next phone's
/// first choice if allowed, else the set's first; "any" sets anticipate the next phone.
char ChooseShape(std::string_view shapes, char previous, char next) {
  if (shapes == kAnyShape) return next != 0 ? next : previous;
  if (shapes.find(previous) != std::string_view::npos) return previous;
  if (next != 0 && shapes.find(next) != std::string_view::npos) return next;
  return shapes.front();
}

/// The first choice of the first phone from `i` on whose rule is not "any" (0 if none).
char NextFirstChoice(const std::vector<PhoneSegment>& phones, size_t i, std::string_view language) {
  for (; i < phones.size(); ++i) {
    const auto rule = frontend::RhubarbShapes(phones[i].phone, language, phones[i].end_s - phones[i].start_s);
    if (rule.shapes != kAnyShape) return rule.shapes.front();
  }
  return 0;
}

/// Appends a cue, X-filling any gap since the last one and joining an equal neighbour.
void Paint(std::vector<RhubarbCue>& cues, int start, int end, char shape) {
  const int cursor = cues.empty() ? 0 : cues.back().end_cs;
  start = std::max(start, cursor);
  if (end <= start) return;
  if (start > cursor) Paint(cues, cursor, start, 'X');
  if (!cues.empty() && cues.back().shape == shape) {
    cues.back().end_cs = end;
  } else {
    cues.push_back({start, end, shape});
  }
}

void JoinEqualNeighbours(std::vector<RhubarbCue>& cues) {
  std::vector<RhubarbCue> joined;
  for (const RhubarbCue& cue : cues) {
    if (!joined.empty() && joined.back().shape == cue.shape) joined.back().end_cs = cue.end_cs;
    else joined.push_back(cue);
  }
  cues = std::move(joined);
}

/// Gives every cue shorter than Rhubarb's minimum (except closures, A) to its longer neighbour,
/// shortest first.
void AbsorbShortCues(std::vector<RhubarbCue>& cues) {
  while (cues.size() > 1) {
    size_t shortest = cues.size();
    for (size_t i = 0; i < cues.size(); ++i) {
      const int length = cues[i].end_cs - cues[i].start_cs;
      if (cues[i].shape != 'A' && length < kRhubarbMinCue_cs &&
          (shortest == cues.size() || length < cues[shortest].end_cs - cues[shortest].start_cs))
        shortest = i;
    }
    if (shortest == cues.size()) return;
    const auto length = [&](size_t i) { return cues[i].end_cs - cues[i].start_cs; };
    const bool to_previous = shortest > 0 && (shortest + 1 == cues.size() || length(shortest - 1) >= length(shortest + 1));
    if (to_previous) cues[shortest - 1].end_cs = cues[shortest].end_cs;
    else cues[shortest + 1].start_cs = cues[shortest].start_cs;
    cues.erase(cues.begin() + static_cast<long>(shortest));
    JoinEqualNeighbours(cues);
  }
}

}  // namespace

Eigen::VectorXd LipAperture_mm(const FaceMotion& motion) {
  Eigen::VectorXd aperture = Eigen::VectorXd::Constant(motion.frames(), std::nan(""));
  const int upper = MarkerIndex(motion, "LIP_UPPER"), lower = MarkerIndex(motion, "LIP_LOWER");
  if (upper < 0 || lower < 0 || motion.face_markers.cols() < 3 * std::max(upper, lower) + 3) return aperture;
  for (int f = 0; f < motion.frames(); ++f)
    aperture(f) = (motion.face_markers.block<1, 3>(f, 3 * upper) - motion.face_markers.block<1, 3>(f, 3 * lower)).norm();
  return aperture;  // NaN propagates from gaps
}

Eigen::MatrixXd OculusVisemeWeights(const FaceMotion& motion) {
  const auto phones = frontend::ResolveGeminates(motion.phones, motion.language);
  Eigen::MatrixXd weights = RawActivations(phones, motion.language, motion.frames(), motion.fps);
  for (int f = 0; f < weights.rows(); ++f) {
    const double sum = weights.row(f).sum();
    if (sum > 0) weights.row(f) /= sum;
    else weights(f, kSil) = 1;
  }
  ApplyLipEvidence(motion, weights);
  return weights;
}

std::string FormatOculusCsv(const FaceMotion& motion, const Eigen::MatrixXd& weights) {
  if (weights.rows() != motion.frames() || weights.cols() != frontend::kOculusVisemeCount)
    throw std::invalid_argument("FormatOculusCsv: weights must be frames × 15");
  std::string out = "time_s";
  for (std::string_view name : frontend::OculusVisemeNames()) out.append(",").append(name);
  out += '\n';
  for (int f = 0; f < weights.rows(); ++f) {
    out += Fixed(f / motion.fps, 4);
    for (int v = 0; v < weights.cols(); ++v) out.append(",").append(Fixed(weights(f, v), 4));
    out += '\n';
  }
  return out;
}

std::string FormatAzureVisemes(const std::vector<PhoneSegment>& phones, std::string_view language) {
  const auto resolved = frontend::ResolveGeminates(phones, language);
  std::string out = "[";
  for (size_t i = 0; i < resolved.size(); ++i) {
    const PhoneSegment& phone = resolved[i];
    const int id = frontend::AzureVisemeId(phone.phone, language);
    out += (i ? ",\n  " : "\n  ");
    out += "{\"audioOffset\": " + std::to_string(std::llround(phone.start_s * 1e7)) +
           ", \"audioOffsetMs\": " + std::to_string(Milliseconds(phone.start_s)) +
           ", \"visemeId\": " + std::to_string(id) + "}";
  }
  out += resolved.empty() ? "]\n" : "\n]\n";
  return out;
}

std::string FormatPollySpeechMarks(const std::vector<PhoneSegment>& phones, const std::vector<PhoneSegment>& words,
                                   std::string_view language) {
  struct Mark {
    long long time_ms;
    int order;  // word marks first at equal times, as Polly writes them
    std::string line;
  };
  std::vector<Mark> marks;
  size_t offset = 0;
  for (const PhoneSegment& word : words) {
    const size_t end = offset + word.phone.size();
    marks.push_back({Milliseconds(word.start_s), 0,
                     "{\"time\":" + std::to_string(Milliseconds(word.start_s)) + ",\"type\":\"word\",\"start\":" +
                         std::to_string(offset) + ",\"end\":" + std::to_string(end) +
                         ",\"value\":" + nlohmann::json(word.phone).dump() + "}"});
    offset = end + 1;  // the joining space
  }
  for (const PhoneSegment& phone : frontend::ResolveGeminates(phones, language)) {
    const std::string value(frontend::PollyViseme(phone.phone, language));
    marks.push_back({Milliseconds(phone.start_s), 1,
                     "{\"time\":" + std::to_string(Milliseconds(phone.start_s)) +
                         ",\"type\":\"viseme\",\"value\":\"" + value + "\"}"});
  }
  std::stable_sort(marks.begin(), marks.end(), [](const Mark& a, const Mark& b) {
    return a.time_ms != b.time_ms ? a.time_ms < b.time_ms : a.order < b.order;
  });
  std::string out;
  for (const Mark& mark : marks) out += mark.line + "\n";
  return out;
}

std::vector<RhubarbCue> RhubarbCues(const std::vector<PhoneSegment>& input_phones, std::string_view language,
                                    double duration_s) {
  const int duration_cs = std::max(0, Centiseconds(duration_s));
  const auto phones = frontend::ResolveGeminates(input_phones, language);
  std::vector<RhubarbCue> cues;
  char previous = 'X';
  for (size_t i = 0; i < phones.size(); ++i) {
    const PhoneSegment& phone = phones[i];
    const auto rule = frontend::RhubarbShapes(phone.phone, language, phone.end_s - phone.start_s);
    const char next = NextFirstChoice(phones, i + 1, language);
    const int start = std::clamp(Centiseconds(phone.start_s), 0, duration_cs);
    const int end = std::clamp(Centiseconds(phone.end_s), 0, duration_cs);
    const char first = ChooseShape(rule.shapes, previous, rule.second_shapes.empty() ? next : 0);
    if (rule.second_shapes.empty()) {
      Paint(cues, start, end, first);
      previous = first;
    } else {
      const int split = start + static_cast<int>((end - start) * 0.6);  // Rhubarb's diphthong timing
      const char second = ChooseShape(rule.second_shapes, first, next);
      Paint(cues, start, split, first);
      Paint(cues, split, end, second);
      previous = second;
    }
  }
  Paint(cues, 0, duration_cs, 'X');  // X from the last phone's end to the end
  AbsorbShortCues(cues);
  return cues;
}

std::string FormatRhubarbTsv(const std::vector<PhoneSegment>& phones, std::string_view language, double duration_s) {
  std::string out;
  for (const RhubarbCue& cue : RhubarbCues(phones, language, duration_s))
    out += RhubarbTime(cue.start_cs) + "\t" + cue.shape + "\n";
  out += RhubarbTime(std::max(0, Centiseconds(duration_s))) + "\tX\n";
  return out;
}

std::string FormatRhubarbJson(const std::vector<PhoneSegment>& phones, std::string_view language,
                              const std::string& sound_file, double duration_s) {
  auto cues = RhubarbCues(phones, language, duration_s);
  if (cues.empty()) cues.push_back({0, 0, 'X'});  // Rhubarb's zero-length cue for an empty animation
  std::string out = "{\n  \"metadata\": {\n";
  out += "    \"soundFile\": " + nlohmann::json(sound_file).dump() + ",\n";
  out += "    \"duration\": " + RhubarbTime(std::max(0, Centiseconds(duration_s))) + "\n";
  out += "  },\n  \"mouthCues\": [\n";
  for (size_t i = 0; i < cues.size(); ++i) {
    if (i) out += ",\n";
    out += "    { \"start\": " + RhubarbTime(cues[i].start_cs) + ", \"end\": " + RhubarbTime(cues[i].end_cs) +
           ", \"value\": \"" + cues[i].shape + "\" }";
  }
  out += "\n  ]\n}\n";
  return out;
}

VisemeFiles FormatVisemeTracks(const FaceMotion& motion, const std::string& sound_file_name) {
  const double duration_s = motion.frames() > 0 ? motion.duration_s()
                            : motion.phones.empty() ? 0.0 : motion.phones.back().end_s;
  VisemeFiles files;
  files.oculus_csv = FormatOculusCsv(motion, OculusVisemeWeights(motion));
  files.azure_json = FormatAzureVisemes(motion.phones, motion.language);
  files.polly_jsonl = FormatPollySpeechMarks(motion.phones, motion.words, motion.language);
  files.rhubarb_tsv = FormatRhubarbTsv(motion.phones, motion.language, duration_s);
  files.rhubarb_json = FormatRhubarbJson(motion.phones, motion.language, sound_file_name, duration_s);
  return files;
}

}  // namespace viaface::synth
