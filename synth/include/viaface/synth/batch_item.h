// One stimulus of a batch: the item's source rendered (by the caller: say or animate), then its
// condition made — noise at the requested SNR, another item's sound, a still frame or silence —
// into the final movie and WAV, with the record the manifest keeps of it.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "viaface/corpus/audio.h"
#include "viaface/synth/batch_plan.h"

namespace viaface::synth {

/// The active speech level (ITU-T P.56, dB re full scale) of every stimulus's speech, clean or
/// in noise: the customary −26 dB, which leaves room for noise at −10 dB SNR without clipping.
constexpr double kStimulusSpeechLevelDb = -26.0;

/// What rendering an item's source gave, in a work folder: the movie with the source's own sound
/// (or none), that sound as audio, and the face markers the movie shows (for the link figure).
struct RenderedSource {
  std::filesystem::path movie;
  std::optional<corpus::Audio> sound;     // the clean speech, as long as the movie (none: silent source)
  std::filesystem::path markers;          // marker file of the face (say --also csv, or the item's own markers)
  std::filesystem::path labels;           // its phones (say --also textgrid, or the item's labels), if any
  std::vector<std::filesystem::path> side_files;  // --also files to keep beside the stimulus
};

/// Renders `item`'s source into `work` (a fresh folder). sound_only: only the sound is needed
/// (an incongruent item's partner): the caller may render small and fast.
using SourceRenderer = std::function<RenderedSource(const BatchItem& item, const std::filesystem::path& work, bool sound_only)>;

struct StimulusFile {
  std::string path;    // relative to the batch folder
  std::string sha256;
  std::uintmax_t bytes = 0;
};

/// The manifest's record of one item (a JSON object a line in manifest.jsonl).
struct StimulusRecord {
  std::string id;
  int row = 0;
  std::string parameters;   // BatchItemParameters
  bool ok = false;
  std::string error;        // when !ok
  std::vector<StimulusFile> files;
  double duration_s = 0;    // of the movie
  double audio_duration_s = 0;
  std::optional<double> snr_db_achieved;
  double mix_scale = 1;     // < 1: the mixture was scaled down to stay below full scale
  std::optional<double> link_r;  // face ↔ sound: Pearson r of frame log RMS and lip aperture
  std::uint64_t noise_seed = 0;
  double audio_shift_s = 0;  // incongruent: the partner's speech delayed by this (align)
};
std::string FormatStimulusRecord(const StimulusRecord& record);  // one line of JSON, no newline
/// Parses a manifest line; throws InputError naming `place`.
StimulusRecord ParseStimulusRecord(const std::string& line, const std::string& place);

/// PsychoPy's conditions file (a loop's conditionsFile) of the items made: a header (id, movie,
/// sound, condition, snr_db, noise, text, face, duration_s) and a row per ok record, the files
/// relative to the batch folder.
std::string FormatConditionsCsv(const std::vector<StimulusRecord>& records);

/// Makes `item` into `batch_dir` (ID.mp4, ID.wav when it has sound, its --also side files), each
/// file written atomically; `plan` gives incongruent partners. Throws on failure (nothing of
/// the item is then left under its names).
StimulusRecord MakeStimulus(const BatchItem& item, const std::vector<BatchItem>& plan,
                            const std::filesystem::path& batch_dir, const std::filesystem::path& work,
                            const SourceRenderer& render);

/// align phones: how far to delay `partner`'s speech so that its speech phones (not pau, sil, sp
/// or empty) line up with `face`'s — the mean difference of the phone boundaries when both have
/// as many speech phones, else the difference of the first speech phone's onsets. Throws
/// InputError when either has no phones tier or no speech phone.
double PhoneAlignmentShift(const std::filesystem::path& face_labels, const std::filesystem::path& partner_labels);

/// Pearson r between the log RMS of each frame of `sound` (frame f: samples of [f, f+1) / fps)
/// and the lip aperture (LIP_UPPER–LIP_LOWER, mm) of `markers`; frames where either is missing
/// are left out. NaN when fewer than 3 frames remain or either is constant.
double AudioFaceLink(const corpus::Audio& sound, const std::filesystem::path& markers);

/// The sound `speech` with noise at `snr_db` (the speech's ITU-T P.56 active level against the
/// noise's RMS): white, speech-shaped (the long-term spectrum of text-to-speech of the corpus
/// script) or babble (`talkers` text-to-speech talkers), seeded. *achieved_snr_db and *scale
/// receive what the mixture has.
corpus::Audio AddNoise(const corpus::Audio& speech, NoiseKind kind, double snr_db, int talkers,
                            std::uint64_t seed, double* achieved_snr_db, double* scale);

}  // namespace viaface::synth
