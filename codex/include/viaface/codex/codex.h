// The codex: phone-labelled utterances reduced to via-point arrays, viewed as triphone-sized
// tokens (each phone with its left and right neighbour, times normalised to the phone
// boundaries), with per-phone duration statistics and the provenance of the corpus it came from.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "viaface/codex/via_points.h"
#include "viaface/codex/viapoint_stream.h"

namespace viaface::codex {

/// The left or right context of a phone at the start or end of an utterance.
inline constexpr const char* kEdgePhone = "#";

struct CodexPhone {
  int phone = 0;  // index into Codex::phones()
  double start_s = 0, end_s = 0;
};

/// One source utterance: its phones (contiguous, increasing, each of positive duration) and its
/// via points (times in s from the start of the recording, strictly increasing; positions in
/// channel units). The via points cover [phones.front().start_s, phones.back().end_s] to within
/// one frame (1 / channels.rate_hz) at each end: outside its via points the spline holds still,
/// so a shorter span would freeze the face at the ends; the slack allows for labels that fall
/// between two samples.
struct CodexUtterance {
  std::string id;
  std::string text;
  std::vector<CodexPhone> phones;
  ViaPointArrays via;
};

/// A token: phone `phone` of utterance `utterance`, seen with its neighbours.
struct CodexToken {
  int utterance = 0;
  int phone = 0;
};

struct PhoneDurationStats {
  int count = 0;
  double mean_s = 0, sd_s = 0, min_s = 0, max_s = 0;
};

/// Where the codex came from (copied from the corpus manifest, plus how it was built).
struct CodexProvenance {
  std::string corpus_kind;       // "recorded" | "simulated" (corpus::ProvenanceKind)
  std::string corpus_generator;  // e.g. "viaface corpus simulate"
  std::string corpus_version;
  std::optional<std::uint64_t> corpus_seed;
  std::string corpus_source;     // free text (lab, folder, cache key)
  std::string speaker;
  std::string language;          // "en" | "ja" | …
  std::string builder;           // e.g. "viaface codex build 1"
  std::string build_options;     // free text: error bound, basis, refinement …
};

/// What the channels are and how to get face markers (mm) from them:
/// markers = output_offset + output_map · channels (empty map: channels are the markers).
struct CodexChannels {
  ChannelBasis basis = ChannelBasis::kFaceCoefficients;
  std::string model_name;                  // face model (coefficients) or marker set name
  std::string model_fingerprint;           // as in .vpt streams (synth/viapoint_coding.h)
  std::vector<std::string> channel_names;  // C
  std::vector<std::string> marker_names;   // M face markers, order of output rows / 3
  Eigen::MatrixXd output_map;              // 3M × C, or empty (marker basis)
  Eigen::VectorXd output_offset;           // 3M, or empty
  /// 3M: the speaker's face markers at rest (the mean over the corpus's pause frames), in mm.
  /// Retargeting to another face adds (markers − neutral_markers) to that face's rest markers.
  Eigen::VectorXd neutral_markers;
  double rate_hz = 60.0;                   // the rate the via points were extracted at
  double error_bound_mm = 0.5;             // extraction bound (worst-marker RMS), for the record
};

/// A short stretch of natural head motion from the corpus, to restore at synthesis
/// (--head natural): per frame the rotation vector (rad) and translation (mm) of the head,
/// relative to its mean pose. Empty when the corpus had no head markers.
struct CodexHeadMotion {
  double rate_hz = 60.0;
  Eigen::MatrixXd pose;  // F × 6: rx ry rz tx ty tz
};

/// Everything a codex holds; Codex checks it and indexes it.
struct CodexContents {
  std::vector<std::string> phones;  // the phone set (unique names; kEdgePhone not among them)
  CodexChannels channels;
  std::vector<CodexUtterance> utterances;
  CodexHeadMotion head_motion;
  CodexProvenance provenance;
};

/// Key of a triphone: phone indices, -1 for the utterance edge (kEdgePhone).
struct TriphoneKey {
  int left = -1, centre = -1, right = -1;
  auto operator<=>(const TriphoneKey&) const = default;
};

/// The codex. Invariant: the phone names are unique and non-empty; every utterance has a unique
/// id and at least one phone; its phones index the phone set, are contiguous (to 1e-9 s) and
/// increasing; its via points have strictly increasing times, C channels, finite values, and
/// cover the phones to within one frame (see CodexUtterance); the channel maps have the sizes
/// CodexChannels documents; the indexes below agree with the utterances.
class Codex {
 public:
  /// Throws InputError(name, "utterance ID", cause) when an utterance breaks the invariant
  /// (place "phones", "channels" or "head motion" for the rest of the contents).
  static Codex FromContents(CodexContents contents, const std::string& name = "codex");

  const CodexContents& contents() const { return contents_; }
  const std::vector<std::string>& phones() const { return contents_.phones; }
  const CodexChannels& channels() const { return contents_.channels; }
  const std::vector<CodexUtterance>& utterances() const { return contents_.utterances; }
  int channel_count() const { return static_cast<int>(contents_.channels.channel_names.size()); }

  /// Index of a phone name (exact, as the codex keeps it), or -1.
  int PhoneIndex(std::string_view phone) const;
  /// Every token (one per phone of every utterance), utterance-major.
  const std::vector<CodexToken>& tokens() const { return tokens_; }
  /// Tokens of an exact triphone (empty when none).
  const std::vector<int>& TokensOfTriphone(const TriphoneKey& key) const;
  /// Tokens whose centre phone is `centre` (indices into tokens()).
  const std::vector<int>& TokensOfPhone(int centre) const;
  /// The triphone of a token (left / right -1 at utterance edges).
  TriphoneKey KeyOf(const CodexToken& token) const;
  /// Distinct triphones present.
  int triphone_count() const { return static_cast<int>(by_triphone_.size()); }
  /// Duration statistics of each phone's tokens (phone index → stats).
  const std::vector<PhoneDurationStats>& durations() const { return durations_; }

  /// The token's via points in normalised time u: the left phone spans [-1, 0), the centre
  /// [0, 1), the right [1, 2] (each phone's own boundaries map to integers), so a token can be
  /// warped onto any target durations. Holds the utterance's via points inside the span plus
  /// two edge points, the utterance spline's value at the span's two ends (u = -1 and 2, or 0 / 1
  /// where there is no neighbour), so the token is a self-contained trajectory. A via point on a
  /// phone boundary belongs to the later phone (one on the span's end is outside the span); an
  /// interior point within 1e-6 (in u) of an edge point, or of the point kept before it, is
  /// dropped, so u strictly increases.
  ViaPointArrays NormalisedTokenViaPoints(const CodexToken& token) const;
  /// Durations (s) of the token's left, centre and right phones (0 where there is none).
  Eigen::Vector3d TokenPhoneDurations(const CodexToken& token) const;

 private:
  CodexContents contents_;
  std::vector<CodexToken> tokens_;
  std::map<TriphoneKey, std::vector<int>> by_triphone_;
  std::vector<std::vector<int>> by_phone_;
  std::vector<PhoneDurationStats> durations_;
  std::vector<std::vector<Eigen::VectorXd>> boundary_values_;  // [utterance][phone boundary] spline values
};

/// Token coverage of a phone sequence (codex phone names, looked up exactly): of its triphone
/// tokens (each phone with neighbours, pauses as phones, edges as kEdgePhone), how many the
/// codex has exactly; of its phones, how many the codex has tokens of. missing_phones in order
/// of first appearance.
struct CodexCoverage {
  int triphone_tokens = 0, covered_triphones = 0;
  int phone_tokens = 0, covered_phones = 0;
  std::vector<std::string> missing_phones;  // distinct phone names the codex lacks
};
CodexCoverage MeasureCodexCoverage(const Codex& codex, const std::vector<std::string>& phones);

/// What `viaface codex info` prints: provenance, channels, phones with token counts and mean
/// durations, triphones, tokens, via points per second. Lines end in '\n'.
std::string DescribeCodex(const Codex& codex);

}  // namespace viaface::codex
