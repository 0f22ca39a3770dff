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

#include "viaface/codex/codex.h"
#include "viaface/codex/unit_selection.h"
#include "viaface/corpus/marker_track.h"
#include "viaface/synth/animate.h"
#include "viaface/synth/face_model.h"
#include "viaface/synth/front_end.h"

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

struct SayOptions {
  Language language = Language::kEnglish;  // the caller resolves auto with DetectLanguage
  FrontEndOptions front_end;               // rate; waveform set from audio
  SayAudio audio = SayAudio::kTts;
  HeadMode head;                           // natural: the codex's head motion, looped back and forth
  double fps = 60.0;
  render::RenderOptions render;
  std::string x264_preset = "veryfast";
  int crf = 20;
  codex::SelectionOptions selection;
  std::string phone_mapping_file;          // optional (front_end.h CheckPhoneMapping)
  SayAlso also;
  int chunk_words = 40;
  bool explain = false;                    // collect ExplainSelection lines
  /// Called after each rendered frame with the chunk and frame counters (total frames are known
  /// only chunk by chunk: total_chunks is exact, frames are of the current chunk).
  std::function<void(int chunk, int total_chunks, int frame, int chunk_frames)> progress;
};

struct SaySummary {
  int chunks = 0, phones = 0, frames = 0;
  double duration_s = 0;            // of the movie (= frames / fps)
  double audio_duration_s = 0;      // of the audio stream (0 when none)
  int backoff_counts[4] = {0, 0, 0, 0};  // per codex::BackoffLevel
  std::vector<std::string> fallbacks;    // phone-mapping fallbacks used
  std::string explanation;               // when options.explain
};

/// The whole pipeline into `output` (.mp4 / .mkv / .mov, atomic). --audio face throws
/// UsageError until the face-to-acoustics model exists. Throws InputError for text with
/// nothing to say, a phone the codex cannot express, unreadable text.
SaySummary SayToMovie(const FaceModel& model, const codex::Codex& codex, const std::string& codex_name,
                      const std::string& text, const std::filesystem::path& output, const SayOptions& options);

/// The face-marker trajectories of one timed phone sequence (codex phone names), without
/// rendering: unit selection, minimum-jerk spline, output map, retargeted onto `model`'s rest
/// markers when model is given. F = round(duration · fps) frames from the first phone's start;
/// markers in the codex's marker order (or the model's face-marker order when retargeted).
struct PhoneTrajectory {
  corpus::MarkerTrack markers;      // face markers only, head fixed, mm
  codex::Selection selection;
  Eigen::MatrixXd channels;         // F × C, the spline in channel units
};
PhoneTrajectory SynthesiseTrajectory(const codex::Codex& codex, const std::vector<codex::TargetPhone>& phones,
                                     double fps, const codex::SelectionOptions& selection = {},
                                     const FaceModel* retarget_to = nullptr);

}  // namespace viaface::synth
