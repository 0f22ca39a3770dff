// The steps of `say` (say_steps.h), in the order SayToMovie takes them.
#include "say_steps.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <tuple>

#include "say_markers.h"
#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"
#include "viaface/codex/min_jerk_spline.h"
#include "viaface/corpus/textgrid.h"
#include "viaface/frontend/text_chunking.h"

namespace viaface::synth::detail {
namespace {

std::string Quoted(std::string_view text, std::size_t limit = 40) {
  std::string s(text.substr(0, limit));
  if (text.size() > limit) s += "…";
  return "'" + s + "'";
}

// Whether a chunk holds anything a front end could read aloud: an ASCII letter or digit, or any
// non-ASCII character (kana, accented letters; the front end judges those). A chunk of
// punctuation and spaces only is dropped rather than refused, so "Wait... — no!" still speaks.
bool HasSpeakableCharacter(std::string_view text) {
  for (unsigned char c : text)
    if (c >= 0x80 || std::isalnum(c)) return true;
  return false;
}

render::MovieOptions MovieOptionsOf(const SayOptions& options, int audio_rate_hz) {
  render::MovieOptions movie;
  movie.width = options.render.width;
  movie.height = options.render.height;
  std::tie(movie.fps_num, movie.fps_den) = FrameRateAsRational(options.fps);
  movie.x264_preset = options.x264_preset;
  movie.crf = options.crf;
  movie.audio_rate_hz = audio_rate_hz;
  return movie;
}

}  // namespace

// 1. Plan -------------------------------------------------------------------------------------

void CheckSayOptions(const SayOptions& options) {
  if (options.audio == SayAudio::kFace && options.acoustic_model == nullptr)
    throw UsageError("--audio face needs a face-to-acoustics model");
  if (options.audio == SayAudio::kFace && !(options.face_audio_rate_hz >= 8000))
    throw UsageError("the face audio rate must be at least 8000 Hz");
  if (!options.also.wav.empty() && options.audio == SayAudio::kNone)
    throw UsageError("--also wav needs speech to write: use --audio tts or face");
  if (!(options.fps > 0)) throw UsageError("--fps must be positive");
}

std::vector<long> SayPlan::FramesAfter() const {
  const auto total = static_cast<int>(chunks.size());
  std::vector<long> frames_after(total + 1, 0);
  for (int k = total - 1; k > 0; --k) frames_after[k - 1] = frames_after[k] + chunk_frames[k];
  return frames_after;
}

SayPlan PlanSay(const std::string& text, const SayOptions& options, SaySummary& summary) {
  SayPlan plan;
  frontend::FrontEndOptions quick = options.front_end;
  quick.waveform = false;
  const std::vector<std::string> pieces = frontend::SplitIntoChunks(text, options.chunk_words);
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    if (!HasSpeakableCharacter(pieces[k])) {
      ++summary.skipped_chunks;
      summary.notes.push_back("skipped chunk " + std::to_string(k + 1) + " (punctuation only): " + Quoted(pieces[k]));
      continue;
    }
    const frontend::SpokenChunk spoken = frontend::SpeakChunk(pieces[k], options.language, quick);
    plan.chunks.push_back(pieces[k]);
    plan.chunk_frames.push_back(spoken.phones.empty() ? 0 : std::lround(spoken.phones.back().end_s * options.fps));
  }
  if (plan.chunks.empty())
    throw InputError("text", "", "nothing to say: the text has no words (" + Quoted(text) + ")");
  return plan;
}

// 2. Check ------------------------------------------------------------------------------------

// --audio face speaks from the codex's own markers (the frame of the face it was built for, as
// the acoustic model of that face was trained), before any retargeting: the sound follows the
// motion, whichever face shows it. The model must read those markers: a one-frame track of the
// codex's neutral markers through the model's own input path says what its inputs are.
FaceSpeech::FaceSpeech(const codex::Codex& codex, const std::string& codex_name, const face::FaceModel* identity_model,
                       const SayOptions& options)
    : codex_(codex),
      model_(*options.acoustic_model),
      fps_(options.fps),
      language_code_(frontend::ToString(options.language)),
      corpus_options_(CorpusOptionsOfModel(model_, identity_model)) {
  const Eigen::VectorXd& neutral = codex.channels().neutral_markers;
  if (neutral.size() != static_cast<Eigen::Index>(3 * codex.channels().marker_names.size()))
    throw InputError(codex_name, "channels", "the codex has no neutral markers for --audio face");
  FaceInputs probe;
  try {
    probe = FaceInputsFromTrack(CodexMarkerTrack(codex, fps_, neutral.transpose()), "codex", corpus_options_.inputs,
                                corpus_options_.frame_rate_hz);
  } catch (const InputError& e) {  // e.g. a model of another marker set, whose markers the codex lacks
    throw InputError(options.acoustic_model_name, "inputs",
                     "the model cannot read the markers of the codex " + codex_name + ": " + e.cause());
  }
  CheckModelInputs(model_, probe.names, options.acoustic_model_name, probe.face_fingerprint);
  excitation_.contour = ContourOptionsOfModel(model_);
}

std::vector<float> FaceSpeech::Speak(const Eigen::MatrixXd& codex_markers, const frontend::SpokenChunk& spoken,
                                     int index, int rate_hz) const {
  const std::string name = "chunk " + std::to_string(index + 1);
  const FaceInputs inputs = FaceInputsFromTrack(CodexMarkerTrack(codex_, fps_, codex_markers), name,
                                                corpus_options_.inputs, corpus_options_.frame_rate_hz);
  const acoustics::ExcitationTrack excitation =
      ExcitationFromPhones(spoken.phones, language_code_, spoken.words, static_cast<int>(inputs.inputs.rows()),
                           inputs.frame_rate_hz, excitation_);
  return SpeechFromFaceMarkers(model_, inputs.inputs, inputs.frame_rate_hz, excitation, rate_hz).samples;
}

SayInputs CheckSayInputs(const face::FaceModel& model, const codex::Codex& codex, const std::string& codex_name,
                         const SayOptions& options, SaySummary& summary) {
  SayInputs inputs{.mapping = CheckPhoneMapping(codex, codex_name, options.language, options.phone_mapping_file),
                   .retarget = RetargetToModel(codex, model, codex_name)};
  summary.fallbacks = inputs.mapping.fallbacks;
  if (!inputs.retarget.identity)
    summary.notes.push_back("markers retargeted onto face '" + model.name() + "' (rest: " + inputs.retarget.rest + ")");
  inputs.closed_aperture_mm = options.close_bilabials ? CodexClosedLipAperture(codex) : 0.0;
  if (options.audio == SayAudio::kFace)
    inputs.face_speech.emplace(codex, codex_name, inputs.retarget.identity ? &model : nullptr, options);
  return inputs;
}

FirstSpeech SpeakFirstChunk(const SayPlan& plan, const SayOptions& options, SaySummary& summary) {
  FirstSpeech first;
  first.speak = options.front_end;
  // A silent movie's head still follows the voice: the waveform is made, not written.
  first.speak.waveform = options.audio == SayAudio::kTts ||
                         (options.audio == SayAudio::kNone && options.head.kind != HeadMode::Kind::kFixed);
  first.spoken = frontend::SpeakChunk(plan.chunks[0], options.language, first.speak);
  first.audio_rate_hz = options.audio == SayAudio::kFace ? options.face_audio_rate_hz : 0;
  if (options.audio == SayAudio::kTts) {
    if (!first.spoken.audio || first.spoken.audio->rate_hz <= 0)
      throw InputError("text", "chunk 1", "the speech synthesiser gave no audio for " + Quoted(plan.chunks[0]));
    first.audio_rate_hz = first.spoken.audio->rate_hz;
  }
  summary.audio_rate_hz = first.audio_rate_hz;
  return first;
}

// 3. Open outputs -----------------------------------------------------------------------------

SayOutputs::SayOutputs(const std::filesystem::path& output, const SayOptions& options, int audio_rate_hz,
                       const std::vector<std::string>& marker_names)
    : movie_(output, MovieOptionsOf(options, audio_rate_hz)) {
  if (!options.also.wav.empty()) wav_ = std::make_unique<corpus::AudioWriter>(options.also.wav, audio_rate_hz);
  if (!options.also.csv.empty()) {
    std::vector<corpus::MarkerInfo> markers;
    for (const auto& name : marker_names) markers.push_back({name, corpus::MarkerRole::kFace});
    csv_ = std::make_unique<corpus::MarkerCsvWriter>(
        options.also.csv, markers, options.fps,
        std::vector<std::string>{"made by viaface say: face markers in the face model's frame, head fixed"});
  }
}

void SayOutputs::AddFrame(const render::Image& frame, double time_s, const Eigen::VectorXd& markers) {
  movie_.AddFrame(frame);
  if (csv_) csv_->Add(time_s, markers);
}

void SayOutputs::AddAudio(const float* samples, std::size_t count) {
  movie_.AddAudio(samples, count);
  if (wav_) wav_->Add(samples, count);
}

void SayOutputs::Finish() {
  if (wav_) wav_->Close();
  if (csv_) csv_->Close();
  movie_.Finish();
  if (wav_) wav_->Commit();
  if (csv_) csv_->Commit();
}

// 4. Render chunk by chunk --------------------------------------------------------------------

ChunkStream::ChunkStream(const codex::Codex& codex, const SayPlan& plan, const SayInputs& inputs,
                         const SayOptions& options, FirstSpeech first, ViaSequence& via, SaySummary& summary)
    : codex_(codex),
      plan_(plan),
      inputs_(inputs),
      options_(options),
      speak_(first.speak),
      first_(std::move(first.spoken)),
      via_(via),
      summary_(summary) {}

std::optional<SayChunk> ChunkStream::First() {
  Spoken spoken = SpeakFrom(0);
  if (!spoken) return std::nullopt;
  SayChunk chunk = Select(spoken->first, std::move(spoken->second), 0);
  ahead_ = std::async(std::launch::async, &ChunkStream::SpeakFrom, this, chunk.index + 1);
  return chunk;
}

std::optional<SayChunk> ChunkStream::After(const SayChunk& current) {
  Spoken spoken = ahead_.get();
  if (!spoken) return std::nullopt;
  SayChunk chunk = Select(spoken->first, std::move(spoken->second), current.first_frame + current.frames);
  ahead_ = std::async(std::launch::async, &ChunkStream::SpeakFrom, this, chunk.index + 1);
  return chunk;
}

// On the second thread for k > 0: it reads only the plan, the options and speak_.
ChunkStream::Spoken ChunkStream::SpeakFrom(int k) {
  for (; k < static_cast<int>(plan_.chunks.size()); ++k) {
    frontend::SpokenChunk spoken =
        k == 0 ? std::move(*first_) : frontend::SpeakChunk(plan_.chunks[k], options_.language, speak_);
    if (!spoken.phones.empty()) return std::make_pair(k, std::move(spoken));
  }
  return std::nullopt;
}

SayChunk ChunkStream::Select(int k, frontend::SpokenChunk spoken, long first_frame) {
  SayChunk c;
  c.index = k;
  c.first_frame = first_frame;
  const double offset = first_frame / options_.fps;
  c.targets.reserve(spoken.phones.size());
  for (const auto& ph : spoken.phones)
    c.targets.push_back({inputs_.mapping.Map(ph.phone), ph.start_s + offset, ph.end_s + offset});
  try {
    c.selection = codex::SelectUnits(codex_, c.targets, options_.selection);
  } catch (const InputError& e) {
    throw InputError(e.file(), e.place(),
                     e.cause() + " (in chunk " + std::to_string(k + 1) + ": " + Quoted(plan_.chunks[k]) + ")");
  }
  if (options_.close_bilabials) {
    const ClosureSummary closures = EnforceBilabialClosure(codex_, c.targets, c.selection.via, options_.fps, offset,
                                                           inputs_.closed_aperture_mm);
    summary_.bilabials += closures.bilabials;
    summary_.closures_enforced += closures.enforced;
  }
  c.frames = std::max(
      1, static_cast<int>(std::lround((c.targets.back().end_s - c.targets.front().start_s) * options_.fps)));
  c.spoken = std::move(spoken);
  via_.Append(c.selection.via, options_.selection.join_guard_s);
  return c;
}

ChunkRenderer::ChunkRenderer(const face::FaceModel& model, const codex::Codex& codex, const SayPlan& plan,
                             const SayInputs& inputs, const SayOptions& options, int audio_rate_hz,
                             SayOutputs& outputs, SaySummary& summary)
    : codex_(codex),
      inputs_(inputs),
      options_(options),
      audio_rate_hz_(audio_rate_hz),
      outputs_(outputs),
      summary_(summary),
      faces_(model, {.render = options.render, .framing = options.framing, .eyes = options.eyes, .seed = options.seed}),
      head_({.mode = options.head, .fps = options.fps, .seed = options.seed, .pivot = faces_.landmarks().neck_pivot}),
      frames_after_(plan.FramesAfter()),
      progress_{0, static_cast<int>(plan.chunks.size()), 0, frames_after_[0] + plan.chunk_frames[0]} {
  if (options.exports.any()) {
    recorder_.emplace(model, options.fps);
    faces_.RecordInto(&*recorder_);
    record_audio_ = options.exports.glb || options.exports.web;
    if (audio_rate_hz > 0) recorder_->motion().audio.rate_hz = audio_rate_hz;
  }
}

void ChunkRenderer::Render(SayChunk& c, ViaSequence& via) {
  const double fps = options_.fps;
  const double t0 = c.first_frame / fps;
  const codex::MinJerkSpline spline(via.Window(t0, (c.first_frame + c.frames - 1) / fps));
  const Eigen::MatrixXd codex_markers = CodexMarkersOfChannels(codex_.channels(), spline.Sample(fps, t0, c.frames));
  const Eigen::MatrixXd markers = ApplyRetarget(inputs_.retarget, codex_markers);
  progress_.chunk = c.index + 1;
  progress_.frames_total = frames_done_ + c.frames + frames_after_[c.index];
  AddLabels(c);
  for (const auto& unit : c.selection.units) ++summary_.backoff_counts[static_cast<int>(unit.level)];
  if (options_.explain) summary_.explanation += codex::ExplainSelection(codex_, c.targets, c.selection);
  summary_.phones += static_cast<int>(c.targets.size());
  const std::vector<float> audio = ChunkAudio(c, codex_markers);
  // The head follows the chunk's voice: the movie's audio, or with --audio none the waveform
  // made for it alone.
  corpus::Audio voice;
  if (audio_rate_hz_ > 0) voice = {audio_rate_hz_, audio};
  else if (c.spoken.audio) voice = std::move(*c.spoken.audio);
  WriteFrames(markers, audio, head_.Next(voice, c.frames));
  frames_done_ += c.frames;
  samples_done_ += audio.size();
  ++summary_.chunks;
}

// Labels on the movie's clock (kept only for the TextGrid); the chunk's last pause is stretched
// or cut to the frame boundary where the next chunk starts, so the phone tier tiles the movie.
void ChunkRenderer::AddLabels(const SayChunk& c) {
  if (options_.also.textgrid.empty() && !recorder_) return;
  const double t0 = c.first_frame / options_.fps;
  const double chunk_end = (frames_done_ + c.frames) / options_.fps;
  const auto& phones = c.spoken.phones;
  for (std::size_t i = 0; i < phones.size(); ++i) {
    const double end = i + 1 == phones.size() ? chunk_end : std::min(phones[i].end_s + t0, chunk_end);
    phone_tier_.labels.push_back({std::min(phones[i].start_s + t0, end), end, phones[i].phone});
  }
  for (const auto& w : c.spoken.words)
    word_tier_.labels.push_back({std::min(w.start_s + t0, chunk_end), std::min(w.end_s + t0, chunk_end), w.phone});
}

// The chunk's audio, padded with silence or trimmed so the running total stays in sync.
std::vector<float> ChunkRenderer::ChunkAudio(SayChunk& c, const Eigen::MatrixXd& codex_markers) const {
  std::vector<float> audio;
  if (inputs_.face_speech) {
    audio = inputs_.face_speech->Speak(codex_markers, c.spoken, c.index, audio_rate_hz_);
  } else if (audio_rate_hz_ > 0) {
    if (!c.spoken.audio || c.spoken.audio->rate_hz != audio_rate_hz_)
      throw InputError("text", "chunk " + std::to_string(c.index + 1),
                       "the speech synthesiser changed its sample rate or gave no audio");
    audio = std::move(c.spoken.audio->samples);
  } else {
    return audio;
  }
  const auto until = static_cast<std::size_t>(std::llround((frames_done_ + c.frames) * audio_rate_hz_ / options_.fps));
  audio.resize(until - samples_done_, 0.0f);
  return audio;
}

// Each frame with its span of audio, so the muxer never waits long.
void ChunkRenderer::WriteFrames(const Eigen::MatrixXd& markers, const std::vector<float>& audio,
                                const std::vector<Eigen::Matrix4f>& head_poses) {
  const double fps = options_.fps;
  std::size_t audio_pushed = 0;
  for (int f = 0; f < static_cast<int>(markers.rows()); ++f) {
    const Eigen::VectorXd row = markers.row(f).transpose();
    const double time_s = (frames_done_ + f) / fps;
    outputs_.AddFrame(faces_.Render(row, head_poses[f], time_s), time_s, row);
    if (audio_rate_hz_ > 0) {
      const auto until = std::min(
          audio.size(),
          static_cast<std::size_t>(std::llround((frames_done_ + f + 1) * audio_rate_hz_ / fps)) - samples_done_);
      if (until > audio_pushed) outputs_.AddAudio(audio.data() + audio_pushed, until - audio_pushed);
      audio_pushed = std::max(audio_pushed, until);
    }
    if (options_.progress) {
      progress_.frames_done = frames_done_ + f + 1;
      options_.progress(progress_);
    }
  }
  if (audio_pushed < audio.size()) outputs_.AddAudio(audio.data() + audio_pushed, audio.size() - audio_pushed);
  if (record_audio_) {
    auto& kept = recorder_->motion().audio.samples;
    kept.insert(kept.end(), audio.begin(), audio.end());
  }
}

corpus::Labels ChunkRenderer::Finish() {
  if (frames_done_ == 0) throw InputError("text", "", "nothing to say: the text gave no phones");
  summary_.frames = static_cast<int>(frames_done_);
  summary_.duration_s = frames_done_ / options_.fps;
  summary_.audio_duration_s = audio_rate_hz_ > 0 ? static_cast<double>(samples_done_) / audio_rate_hz_ : 0.0;
  corpus::Labels labels;
  labels.start_s = 0;
  labels.end_s = summary_.duration_s;
  labels.tiers = {std::move(phone_tier_), std::move(word_tier_)};
  return labels;
}

FaceMotion ChunkRenderer::TakeMotion(const corpus::Labels& labels) {
  if (!recorder_) return {};
  FaceMotion motion = recorder_->Finish();
  motion.language = std::string(frontend::ToString(options_.language));
  for (const auto& tier : labels.tiers) {
    auto& segments = tier.name == "phones" ? motion.phones : motion.words;
    for (const auto& l : tier.labels) segments.push_back({l.text, l.start_s, l.end_s});
  }
  return motion;
}

// 5. Commit -----------------------------------------------------------------------------------

void CommitSay(SayOutputs& outputs, const corpus::Labels& labels, const ViaSequence& via, const codex::Codex& codex,
               const SayOptions& options, const SaySummary& summary) {
  std::optional<base::PendingFile> textgrid, vpt;
  if (!options.also.textgrid.empty()) textgrid.emplace(options.also.textgrid, corpus::FormatTextGrid(labels));
  if (!options.also.vpt.empty())
    vpt.emplace(options.also.vpt, EncodeSayViaPoints(via, codex, options.fps, summary.duration_s));
  outputs.Finish();
  if (textgrid) textgrid->Commit();
  if (vpt) vpt->Commit();
}

}  // namespace viaface::synth::detail
