// Viseme tracks from a movie's phones and motion, in the layouts lip-sync tools read: Oculus/Meta
// 15-viseme weights per frame, Azure viseme events, Amazon Polly speech marks, Rhubarb Lip Sync
// mouth cues (TSV and JSON). Tables: frontend/viseme_tables.h; layouts and choices: docs/visemes.md.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "viaface/frontend/speech.h"
#include "viaface/synth/face_motion.h"

namespace viaface::synth {

/// Inner-lip aperture per frame in mm: the distance LIP_UPPER–LIP_LOWER of motion.face_markers
/// (F values; NaN where either marker is a gap, all NaN when the face has no such markers).
Eigen::VectorXd LipAperture_mm(const FaceMotion& motion);

/// F × 15 Oculus viseme weights (columns in frontend::OculusVisemeNames() order) at frame times
/// f / fps, from motion.phones (language motion.language) and the lip aperture:
/// 1. Each phone's viseme rises and falls around the phone's centre as a raised cosine,
///    a(t) = ½(1 + cos(π (t − c) / R)) for |t − c| < R, with c the centre and R = half the phone's
///    length + kOculusOverlap_s (0.04 s): 1 at the centre, about ½ at the boundaries, reaching
///    into the neighbours (coarticulation). A viseme takes the largest activation of its phones;
///    before the first and after the last phone, and in pauses, sil.
/// 2. The row is normalised to sum 1 (a distribution, as OVRLipSync's per-frame visemes).
/// 3. The motion's evidence: with the movie's aperture scaled to open ∈ [0, 1] between its 5th
///    and 95th percentiles, PP is multiplied by 0.3 + 0.7 (1 − open) and aa by 0.3 + 0.7 open;
///    the weight taken away goes to sil. No scaling where the aperture is a gap, or when the face
///    has no lip markers or its aperture varies by less than 1 mm over the movie.
/// Weights lie in [0, 1] and every row sums to 1.
Eigen::MatrixXd OculusVisemeWeights(const FaceMotion& motion);
inline constexpr double kOculusOverlap_s = 0.04;

/// CSV: header "time_s,sil,PP,…,U", then one line a frame: time (s, 4 decimals) and the 15
/// weights (4 decimals). weights: F × 15 as from OculusVisemeWeights.
std::string FormatOculusCsv(const FaceMotion& motion, const Eigen::MatrixXd& weights);

/// Azure viseme events as JSON, one event a phone in order, named after the Speech SDK's
/// VisemeReceived event fields: [{"audioOffset": ticks (100 ns, the SDK's unit), "audioOffsetMs":
/// ms, "visemeId": 0..21}, …] at each phone's start (Japanese "Q" resolved first).
std::string FormatAzureVisemes(const std::vector<frontend::PhoneSegment>& phones, std::string_view language);

/// Polly speech marks, JSON lines exactly as Polly writes them: {"time":125,"type":"viseme",
/// "value":"p"} a phone (its start, ms rounded), pauses as "sil". With words: a word mark
/// {"time":…,"type":"word","start":…,"end":…,"value":"word"} before the visemes of the same
/// time; start/end are byte offsets into the words joined by single spaces (viaface keeps no
/// offsets into the original text). Marks in time order.
std::string FormatPollySpeechMarks(const std::vector<frontend::PhoneSegment>& phones,
                                   const std::vector<frontend::PhoneSegment>& words, std::string_view language);

/// One Rhubarb mouth cue, times in centiseconds (Rhubarb's unit; times truncated to it).
struct RhubarbCue {
  int start_cs = 0, end_cs = 0;
  char shape = 'X';
};
/// The cues tiling [0, duration_s] (truncated to 0.01 s), Rhubarb's shapes A–H and X (extended
/// shapes G H X on, Rhubarb's default): each phone's shape from its rule (frontend::RhubarbShapes),
/// the previous cue's shape when the rule allows it, else the next phone's first choice when
/// allowed, else the rule's first; "any" rules (hh) take the next phone's shape; diphthongs
/// change shape at 60 %; pauses and the time outside the phones X; equal neighbours joined; a cue
/// shorter than 7 cs (Rhubarb's minimum shape duration) other than A (a closure must show) is
/// given to its longer neighbour.
std::vector<RhubarbCue> RhubarbCues(const std::vector<frontend::PhoneSegment>& phones, std::string_view language,
                                    double duration_s);
/// Rhubarb's TSV: "0.00\tX" a cue (its start), then the end time with X (Rhubarb's final line).
std::string FormatRhubarbTsv(const std::vector<frontend::PhoneSegment>& phones, std::string_view language,
                             double duration_s);
/// Rhubarb's JSON, in the layout Rhubarb prints: metadata {soundFile, duration} and mouthCues
/// [{ "start", "end", "value" }]. Rhubarb writes the sound file's absolute path; this writes
/// sound_file as given.
std::string FormatRhubarbJson(const std::vector<frontend::PhoneSegment>& phones, std::string_view language,
                              const std::string& sound_file, double duration_s);

/// All five files' contents for a movie (language motion.language; duration motion.duration_s(),
/// or the last phone's end when the motion has no frames). The caller writes them as
/// OUT.oculus.csv, OUT.azure.json, OUT.polly.jsonl, OUT.rhubarb.tsv, OUT.rhubarb.json.
struct VisemeFiles {
  std::string oculus_csv, azure_json, polly_jsonl, rhubarb_tsv, rhubarb_json;
};
VisemeFiles FormatVisemeTracks(const FaceMotion& motion, const std::string& sound_file_name);

}  // namespace viaface::synth
