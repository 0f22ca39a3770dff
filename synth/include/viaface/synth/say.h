// `viaface say`: text → front end → unit selection over the codex → minimum-jerk marker
// trajectories → face → rendered frames, muxed with text-to-speech audio; streamed chunk by
// chunk so memory stays bounded whatever the length of the text.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "viaface/acoustics/face_acoustic_model.h"
#include "viaface/codex/codex.h"
#include "viaface/codex/unit_selection.h"
#include "viaface/corpus/marker_track.h"
#include "viaface/face/face_model.h"
#include "viaface/frontend/language.h"
#include "viaface/frontend/spoken_chunk.h"
#include "viaface/synth/animate.h"
#include "viaface/synth/motion_exports.h"

namespace viaface::synth {

enum class SayAudio { kTts, kFace, kNone };
SayAudio SayAudioFromString(std::string_view text);  // "tts" | "face" | "none"; UsageError otherwise

/// Side files written beside the movie (--also), each atomically.
struct SayAlso {
  std::filesystem::path wav;       // the audio (tts) as 16-bit WAV
  std::filesystem::path csv;       // face markers (viaface CSV, mm, head fixed) at the movie's fps
  std::filesystem::path textgrid;  // phones and words tiers
  std::filesystem::path vpt;       // the concatenated via points as a .vpt stream
};

/// Where a say run is: chunks are exact; the frame total is an estimate from the front end's
/// timing without speech (exact for English, close for Japanese, whose spoken timing comes from
/// espeak-ng), corrected as each chunk is synthesised; it never falls below frames_done.
struct SayProgress {
  int chunk = 0, total_chunks = 0;   // 1-based current chunk
  long frames_done = 0, frames_total = 0;
};

struct SayOptions {
  frontend::Language language = frontend::Language::kEnglish;  // the caller resolves auto with DetectLanguage
  frontend::FrontEndOptions front_end;               // rate; waveform set from audio
  SayAudio audio = SayAudio::kTts;
  /// natural: driven by the voice (VoiceHeadMotion: F0 nods, a slow seeded drift); scaled:K; fixed.
  /// With --audio none the voice is still made (flite / espeak-ng), for the head only.
  HeadMode head;
  double fps = 60.0;
  render::RenderOptions render;
  Framing framing = Framing::kHead;        // the camera (framing.h)
  EyeMotionOptions eyes;                   // blinks and gaze (eye_motion.h)
  std::uint64_t seed = kDefaultSeed;       // of the blinks, the gaze and the head's drift
  std::string x264_preset = "veryfast";
  int crf = 20;
  codex::SelectionOptions selection;
  std::string phone_mapping_file;          // optional (phone_mapping.h CheckPhoneMapping)
  SayAlso also;
  /// --also arkit, visemes, glb, web: made from the whole motion after the movie (motion_exports.h);
  /// the motion is then kept in memory (about 0.5 kB a frame, plus the audio for glb and web).
  MotionExports exports;
  /// --audio face: the face-to-acoustics model (synth/face_acoustics.h) of the codex's face
  /// markers; its name in errors; the rate of the speech it makes.
  const acoustics::FaceAcousticModel* acoustic_model = nullptr;
  std::string acoustic_model_name = "acoustic model";
  int face_audio_rate_hz = 16000;
  int chunk_words = 40;
  bool explain = false;                    // collect ExplainSelection lines
  bool close_bilabials = true;             // EnforceBilabialClosure on every chunk
  /// Called after each rendered frame (see SayProgress), may be empty.
  std::function<void(const SayProgress&)> progress;
};

struct SaySummary {
  int chunks = 0, phones = 0, frames = 0;
  double duration_s = 0;            // of the movie (= frames / fps)
  double audio_duration_s = 0;      // of the audio stream (0 when none)
  int backoff_counts[4] = {0, 0, 0, 0};  // per codex::BackoffLevel
  std::vector<std::string> fallbacks;    // phone-mapping fallbacks used
  std::string explanation;               // when options.explain
  int audio_rate_hz = 0;                 // of the audio stream (0 when none)
  /// What the run decided on its own, for the record: "skipped chunk 3 (punctuation only): '…'", "markers retargeted onto face
  /// 'ict' (rest: relaxed posture)".
  std::vector<std::string> notes;
  int skipped_chunks = 0;                // chunks of punctuation only, dropped
  int bilabials = 0, closures_enforced = 0;  // see EnforceBilabialClosure
  ExportOutcome exports;                 // what options.exports wrote, and what failed
};

/// The whole pipeline into `output` (.mp4 / .mkv / .mov, atomic). Throws InputError for text with
/// nothing to say, a phone the codex cannot express, unreadable text, an acoustic model for
/// other inputs than this face's markers (CheckModelInputs); UsageError for --audio face without
/// a model.
///
/// Audio: tts, the speech synthesiser's waveform of each chunk (its phone timing drives the
/// face); face, speech synthesised from each chunk's rendered face markers alone by the linear
/// face-to-acoustics model (SpeechFromFaceMarkers) from each chunk's face markers as the codex
/// gives them, before retargeting (the frame of the face the codex, and the model, were made
/// for), read as the model reads them (FaceInputsFromTrack); excitation from the front end's
/// phones and words (ExcitationFromPhones, F0 from the model's corpus statistics). Sound and face
/// come from the same motion; the movie's audio is as long as its video, as with tts. none.
/// A chunk is spoken (the front end, and flite or espeak-ng for tts) on a second thread while
/// the chunk before it is rendered.
///
/// Looks: the camera framed as options.framing says (FrameFace); the head moved by each chunk's
/// voice (VoiceHeadMotion: the movie's audio, or with --audio none a text-to-speech waveform made
/// for the head alone, so a silent movie's phone timing is tts's), continuous across chunks;
/// blinks and gaze from the seeded EyeMotion on the movie's clock.
///
/// The whole text goes through the front end (phones only, no waveform) before anything is
/// rendered, so bad input fails at once and the progress total is known; chunks of punctuation
/// only are dropped (noted). Then chunk by chunk: speech, unit selection, bilabial closures
/// (EnforceBilabialClosure), spline, frames. Every chunk starts at a frame boundary (the running
/// frame count / fps) and lasts round(duration · fps) frames; the audio written so far always
/// equals round(frames · rate / fps) samples (each chunk's speech padded with silence or trimmed
/// at its end), so sound and face stay in sync over any length. The via points of all chunks
/// form one sequence on the movie's clock; a chunk is spoken and selected one ahead of the one
/// being rendered, whose spline runs through its own via points and 8 of each neighbour's, so
/// chunks join as smoothly as if spoken in one piece (the face is at rest there: each chunk
/// starts and ends with a pause) and the .vpt side file decodes to the movie's motion. Memory:
/// two chunks at a time, plus the labels (for --also textgrid) and via points (--also vpt).
/// The movie and the side files appear together at the end (temporary files renamed once
/// everything is written); a failure leaves none of them and no existing file is touched.
SaySummary SayToMovie(const face::FaceModel& model, const codex::Codex& codex, const std::string& codex_name,
                      const std::string& text, const std::filesystem::path& output, const SayOptions& options);

/// The lips meet in every /p b m/ (a stop needs the closure); minimum-jerk splines through
/// sparse via points round a brief closure off, and a joined unit may carry a weak one, so
/// SynthesiseTrajectory and SayToMovie make sure of it in the via points themselves (the .vpt
/// side file then holds the closures too):
///
/// For each bilabial target phone (codex::VisemeClass) whose lip aperture (|LIP_UPPER −
/// LIP_LOWER|) on the spline stays above the codex's closed aperture, the closure is put on the
/// output frames (frame f at frame_start_s + f / frame_rate_hz): two frames inside the phone,
/// 1/60 s or one frame apart (whichever is longer), around its instant of smallest aperture (one
/// frame when it holds a single one, that instant when it holds none) get via points, replacing
/// any within 1/60 s of them. Each
/// is the spline's value at its time moved by the smallest change of the channels, in the face
/// markers it moves (min ‖W Δc‖² with W the output map, or the identity for the marker basis),
/// that shrinks the lip gap vector along its own direction to the closed aperture — a linear
/// constraint J Δc = r with J the rows of W for LIP_UPPER minus those for LIP_LOWER, so
/// Δc = M⁻¹Jᵀ(J M⁻¹Jᵀ)⁻¹ r, M = WᵀW (ridge 1e-9 of its mean diagonal). The spline passes through
/// its via points, so the lips meet on those frames.
///
/// The closed aperture is the codex's own: the 10th percentile, over the bilabial phones of its
/// utterances, of the smallest aperture at the via points inside each (the speaker's firm
/// closures; computed when closed_aperture_mm < 0, pass CodexClosedLipAperture's value to save
/// the pass over the codex). A codex without LIP_UPPER and LIP_LOWER, or without bilabial via
/// points, is left alone (enforced 0).
struct ClosureSummary {
  int bilabials = 0;  // bilabial target phones seen
  int enforced = 0;   // of them, closed by moving or adding a via point
  double closed_aperture_mm = 0;
};
ClosureSummary EnforceBilabialClosure(const codex::Codex& codex, const std::vector<codex::TargetPhone>& phones,
                                      codex::ViaPointArrays& via, double frame_rate_hz, double frame_start_s,
                                      double closed_aperture_mm = -1);
/// The codex's closed lip aperture (mm) as EnforceBilabialClosure defines it; NaN when it has none.
double CodexClosedLipAperture(const codex::Codex& codex);

/// The face-marker trajectories of one timed phone sequence (codex phone names), without
/// rendering: unit selection, minimum-jerk spline, output map, retargeted onto `model`'s rest
/// markers when model is given. F = round(duration · fps) frames (at least 1) from the first
/// phone's start; markers in the codex's marker order (or the model's face-marker order when
/// retargeted: a model face marker the codex lacks is a gap; a codex marker the model lacks is
/// an InputError naming both).
///
/// Retargeting (see RetargetToModel): a codex made for this very model (coefficient basis, the
/// same FaceModelFingerprint) needs none; otherwise markers = rest + (markers − neutral_markers),
/// rest the model's "relaxed" posture (what the codex's neutral, the mean over pause frames,
/// is: the mouth closed at ease), or its face-marker mean when it has no posture of that name.
struct PhoneTrajectory {
  corpus::MarkerTrack markers;      // face markers only, head fixed, mm
  codex::Selection selection;       // its via points with the bilabial closures made sure of
  Eigen::MatrixXd channels;         // F × C, the spline in channel units
  ClosureSummary closures;
};
PhoneTrajectory SynthesiseTrajectory(const codex::Codex& codex, const std::vector<codex::TargetPhone>& phones,
                                     double fps, const codex::SelectionOptions& selection = {},
                                     const face::FaceModel* retarget_to = nullptr, bool close_bilabials = true);

/// How codex face markers become a model's face markers: model row j takes codex marker
/// source[j] (−1: none, a gap), plus offset (3Mf, zero when identity).
struct MarkerRetarget {
  std::vector<int> source;       // Mf, into codex.channels().marker_names
  Eigen::VectorXd offset;        // 3Mf: rest − neutral (mm)
  bool identity = false;         // the codex belongs to this model: offset zero
  std::string rest;              // "relaxed posture" | "face-marker mean" | "" (identity)
  std::vector<std::string> names;  // Mf model face-marker names
};
/// Throws InputError(codex name, "markers", …) naming the codex marker the model lacks and the model.
MarkerRetarget RetargetToModel(const codex::Codex& codex, const face::FaceModel& model,
                               const std::string& codex_name = "codex");

}  // namespace viaface::synth
