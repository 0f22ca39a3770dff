// Internal to `say`: the five steps of SayToMovie — plan the text, check what can be refused,
// open the outputs, render chunk by chunk, commit — each with the one job say.h describes.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "say_via_sequence.h"
#include "viaface/codex/codex.h"
#include "viaface/codex/unit_selection.h"
#include "viaface/corpus/audio.h"
#include "viaface/corpus/labels.h"
#include "viaface/corpus/marker_csv.h"
#include "viaface/frontend/spoken_chunk.h"
#include "viaface/render/movie_writer.h"
#include "viaface/synth/animate.h"
#include "viaface/synth/face_acoustics.h"
#include "viaface/synth/face_motion.h"
#include "viaface/synth/phone_mapping.h"
#include "viaface/synth/say.h"
#include "viaface/synth/voice_head_motion.h"

namespace viaface::synth::detail {

// 1. Plan -------------------------------------------------------------------------------------

/// The options that are wrong whatever the text (UsageError), checked before anything else.
void CheckSayOptions(const SayOptions& options);

/// The text's chunks, each through the front end once (phones only, no waveform), so bad input
/// fails before any frame and the frame total for the progress bar is known.
struct SayPlan {
  std::vector<std::string> chunks;  // the chunks with something to say, in order
  std::vector<long> chunk_frames;   // estimated frames of each
  /// Estimated frames of the chunks after chunk k (k + 1 … the last).
  std::vector<long> FramesAfter() const;
};
/// Chunks of punctuation only are dropped and noted in `summary`. Throws InputError for text
/// with nothing to say, or that the front end cannot read.
SayPlan PlanSay(const std::string& text, const SayOptions& options, SaySummary& summary);

// 2. Check ------------------------------------------------------------------------------------

/// --audio face: speech from a chunk's codex face markers (the frame of the face the codex, and
/// the model, were made for), read as the model reads them.
class FaceSpeech {
 public:
  /// Throws InputError when the codex has no neutral markers or the model cannot read the
  /// codex's markers (probed with a one-frame track of the neutral markers).
  FaceSpeech(const codex::Codex& codex, const std::string& codex_name, const face::FaceModel* identity_model,
             const SayOptions& options);
  /// The speech (at rate_hz) of chunk `index` (0-based) from its codex markers (F × 3M) and its
  /// phones and words.
  std::vector<float> Speak(const Eigen::MatrixXd& codex_markers, const frontend::SpokenChunk& spoken, int index,
                           int rate_hz) const;

 private:
  const codex::Codex& codex_;
  const acoustics::FaceAcousticModel& model_;
  double fps_;
  std::string language_code_;
  FaceAcousticCorpusOptions corpus_options_;
  ExcitationOptions excitation_;
};

/// Everything about the codex, the face and the acoustic model, checked before any output exists.
struct SayInputs {
  PhoneMapping mapping;
  MarkerRetarget retarget;
  double closed_aperture_mm = 0;         // CodexClosedLipAperture, when closing bilabials
  std::optional<FaceSpeech> face_speech = std::nullopt;  // --audio face
};
/// In this order: the phone mapping, the retarget, then --audio face. Notes and fallbacks go to
/// `summary`.
SayInputs CheckSayInputs(const face::FaceModel& model, const codex::Codex& codex, const std::string& codex_name,
                         const SayOptions& options, SaySummary& summary);

/// The first chunk's speech, made before the outputs open: with tts its audio rate is the movie's.
struct FirstSpeech {
  frontend::FrontEndOptions speak;  // how every chunk is spoken (waveform for tts, and for the head with none)
  frontend::SpokenChunk spoken;
  int audio_rate_hz = 0;            // of the movie's audio; 0 for none
};
/// Throws InputError when the speech synthesiser gives no audio for tts.
FirstSpeech SpeakFirstChunk(const SayPlan& plan, const SayOptions& options, SaySummary& summary);

// 3. Open outputs -----------------------------------------------------------------------------

/// The movie and the streamed side files (--also wav, csv), under temporary names until Finish.
class SayOutputs {
 public:
  SayOutputs(const std::filesystem::path& output, const SayOptions& options, int audio_rate_hz,
             const std::vector<std::string>& marker_names);
  /// A rendered frame, and its face markers (3Mf, mm) at time_s to the CSV.
  void AddFrame(const render::Image& frame, double time_s, const Eigen::VectorXd& markers);
  void AddAudio(const float* samples, std::size_t count);
  /// Closes the side files, finishes the movie (renamed into place), then renames the side files.
  void Finish();

 private:
  render::MovieWriter movie_;
  std::unique_ptr<corpus::AudioWriter> wav_;
  std::unique_ptr<corpus::MarkerCsvWriter> csv_;
};

// 4. Render chunk by chunk --------------------------------------------------------------------

/// A chunk spoken and selected, on the movie's clock: it starts on a frame boundary (the frame
/// count so far / fps) and lasts round(duration · fps) frames.
struct SayChunk {
  int index = 0;
  frontend::SpokenChunk spoken;
  std::vector<codex::TargetPhone> targets;
  codex::Selection selection;
  long first_frame = 0;
  int frames = 0;
};

/// The chunks in order, spoken and selected one ahead of the one being rendered (so its spline
/// sees the next chunk's first via points): each chunk's phones become codex phones on the
/// movie's clock, units, bilabial closures, and via points appended to the sequence. The speech
/// of the chunk after that is made on a second thread while the caller renders: the speech
/// synthesiser is the slowest part after rendering, and only that thread uses it then. Chunks
/// without phones (the front end's choice) are passed over.
class ChunkStream {
 public:
  ChunkStream(const codex::Codex& codex, const SayPlan& plan, const SayInputs& inputs, const SayOptions& options,
              FirstSpeech first, ViaSequence& via, SaySummary& summary);
  ChunkStream(const ChunkStream&) = delete;
  ChunkStream& operator=(const ChunkStream&) = delete;

  /// The first chunk with phones, from frame 0; nothing when no chunk has any.
  std::optional<SayChunk> First();
  /// The chunk after `current`, from the frame where current ends; nothing after the last.
  std::optional<SayChunk> After(const SayChunk& current);

 private:
  using Spoken = std::optional<std::pair<int, frontend::SpokenChunk>>;  // chunk index, speech
  Spoken SpeakFrom(int k);  // the first chunk at or after k with phones
  SayChunk Select(int k, frontend::SpokenChunk spoken, long first_frame);

  const codex::Codex& codex_;
  const SayPlan& plan_;
  const SayInputs& inputs_;
  const SayOptions& options_;
  frontend::FrontEndOptions speak_;
  std::optional<frontend::SpokenChunk> first_;
  ViaSequence& via_;
  SaySummary& summary_;
  std::future<Spoken> ahead_;
};

/// Renders chunk after chunk into the outputs: the spline through the chunk's window of the via
/// sequence, face markers, labels on the movie's clock, audio kept in sync with the frames
/// (the audio written always round(frames · rate / fps) samples), the head moved by the chunk's
/// voice (VoiceHeadMotion, continuous across chunks), frames and progress.
class ChunkRenderer {
 public:
  ChunkRenderer(const face::FaceModel& model, const codex::Codex& codex, const SayPlan& plan,
                const SayInputs& inputs, const SayOptions& options, int audio_rate_hz, SayOutputs& outputs,
                SaySummary& summary);
  void Render(SayChunk& chunk, ViaSequence& via);
  /// The run's totals into the summary, and its labels (phones and words tiers, for
  /// --also textgrid and the exports). Throws InputError when no chunk gave a frame.
  corpus::Labels Finish();
  /// The motion rendered, with the labels' phones and words and (for glb and web) the audio;
  /// empty unless options.exports asks for something. Call once, after Finish.
  FaceMotion TakeMotion(const corpus::Labels& labels);

 private:
  void AddLabels(const SayChunk& chunk);
  std::vector<float> ChunkAudio(SayChunk& chunk, const Eigen::MatrixXd& codex_markers) const;
  void WriteFrames(const Eigen::MatrixXd& markers, const std::vector<float>& audio,
                   const std::vector<Eigen::Matrix4f>& head_poses);

  const codex::Codex& codex_;
  const SayInputs& inputs_;
  const SayOptions& options_;
  const int audio_rate_hz_;
  SayOutputs& outputs_;
  SaySummary& summary_;
  FaceFrameRenderer faces_;
  VoiceHeadMotion head_;
  std::vector<long> frames_after_;  // estimated frames of the chunks after chunk k
  SayProgress progress_;
  long frames_done_ = 0;             // the movie's clock: frames_done_ / fps
  std::size_t samples_done_ = 0;     // audio written: always round(frames_done_ · rate / fps) samples
  corpus::LabelTier phone_tier_{"phones", {}}, word_tier_{"words", {}};
  std::optional<FaceMotionRecorder> recorder_;  // when options.exports.any()
  bool record_audio_ = false;                    // glb and web carry the sound
};

// 5. Commit -----------------------------------------------------------------------------------

/// The side files made in full as temporaries (TextGrid, .vpt), then the movie finished, then
/// every rename.
void CommitSay(SayOutputs& outputs, const corpus::Labels& labels, const ViaSequence& via, const codex::Codex& codex,
               const SayOptions& options, const SaySummary& summary);

}  // namespace viaface::synth::detail
