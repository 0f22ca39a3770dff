// The glue between corpora, face motion and acoustics: training utterances of the linear
// face-to-acoustics model from a corpus (markers with head motion removed → speech parameters of
// the utterance's audio), training with a recorded held-out split, the cached default model, and
// speech from face markers with an excitation from phone labels (text) or a pitch track
// (resynthesis). The model and the DSP are in acoustics/; this file only wires them to corpora.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "viaface/acoustics/face_acoustic_model.h"
#include "viaface/acoustics/pitch_tracker.h"
#include "viaface/acoustics/speech_analysis.h"
#include "viaface/acoustics/speech_synthesis.h"
#include "viaface/corpus/audio.h"
#include "viaface/corpus/corpus_manifest.h"
#include "viaface/face/face_model.h"
#include "viaface/frontend/speech.h"

namespace viaface::synth {

/// Bumped whenever a model trained from the same corpus and options changes (cache key).
inline constexpr const char* kFaceAcousticsBuilderVersion = "4";
/// The training range of each output recorded in a model ("output_low", "output_high"): these
/// quantiles of the training frames (1 − q and q).
inline constexpr double kOutputRangeQuantile = 0.999;

/// Which face inputs the model reads.
enum class FaceAcousticBasis {
  kMarkers,       // x, y, z (mm) of each face marker, head motion removed ("NAME.x" …)
  kCoefficients,  // the face model's coefficients of those markers ("c1" …); needs a model
};
std::string ToString(FaceAcousticBasis basis);                // "markers" | "coefficients"
FaceAcousticBasis FaceAcousticBasisFromString(const std::string& text);  // UsageError otherwise

struct FaceAcousticInputs {
  FaceAcousticBasis basis = FaceAcousticBasis::kMarkers;
  /// Required for the coefficient basis. With the marker basis and a model, a track that holds
  /// all of the model's face markers is registered into the model's frame in the model's marker
  /// order (synth::ChannelsFromTrack), which is what `say` produces; without one (--face none),
  /// head motion is removed by marker role and the track's own face markers are kept (MOCHA).
  const face::FaceModel* model = nullptr;
  /// Marker basis: the face markers to use, in this order (empty: every face marker), e.g.
  /// {"UL", "LL", "LI"} for the lip and jaw coils of MOCHA-TIMIT. With a model, a list that is
  /// exactly FaceMarkerNames(model) is read through the model like the empty list (when the
  /// track fits it), so the head frame is the model's, not each track's first frame.
  std::vector<std::string> markers;
};

/// How training and evaluation data are split.
enum class FaceAcousticSplit {
  kUtterances,  // a seeded random choice of whole utterances is held out
  kTime,        // every utterance: the first (1 − holdout) of its frames train, the rest test
                // (for corpora of one or two utterances, e.g. the MOCHA-TIMIT sample)
};

struct FaceAcousticCorpusOptions {
  FaceAcousticInputs inputs;
  acoustics::AnalysisOptions analysis;  // frame_rate_hz and start_time_s are set from the markers
  acoustics::FaceAcousticOptions model;
  /// Markers resampled to this rate first (natural cubic spline, gaps kept); 0: the corpus's rate.
  double frame_rate_hz = 0;
  FaceAcousticSplit split = FaceAcousticSplit::kUtterances;
  double holdout_fraction = 0.2;  // in [0, 1); kUtterances: at least one utterance when > 0
  std::uint64_t seed = 1;
  /// Audio shorter than the markers by more than this is refused; shorter by less, the
  /// analysis sees zeros past its end (AnalyseSpeech).
  double max_audio_shortfall_s = 0.5;
  /// Only the first N usable utterances (after the split's shuffle is drawn); 0: all.
  int max_utterances = 0;
  std::function<void(const std::string& stage, int done, int total)> progress;  // "load", "train", "eval"
};

/// One corpus utterance as the model sees it.
struct LoadedFaceAcousticUtterance {
  acoustics::FaceAcousticUtterance data;  // inputs F × D (NaN gaps), outputs F × (p + 1)
  acoustics::PitchTrack pitch;            // of the same frames (measured F0 for resynthesis)
  std::vector<std::string> input_names;   // D
  std::vector<std::string> output_names;  // "lsp1" … "lspP", "log_rms"
  double frame_rate_hz = 60, start_time_s = 0;
  int gap_frames = 0;  // frames with a NaN input (dropped by training with their context)
  std::string face_fingerprint;  // FaceModelFingerprint of the model used for coefficients, else ""
};

/// The model inputs of a marker track (FaceAcousticInputs; resampled to frame_rate_hz first
/// when > 0 and different): F × D, NaN gaps, with their names. Throws InputError naming
/// track_name (ChannelsFromTrack's errors: missing or unknown markers, …).
struct FaceInputs {
  Eigen::MatrixXd inputs;
  std::vector<std::string> names;
  double frame_rate_hz = 60, start_time_s = 0;
  std::string face_fingerprint;  // coefficient basis: FaceModelFingerprint of the model, else ""
};
FaceInputs FaceInputsFromTrack(const corpus::MarkerTrack& track, const std::string& track_name,
                               const FaceAcousticInputs& inputs, double frame_rate_hz = 0);

/// Utterance `index` of the corpus: inputs from its markers (FaceAcousticInputs), outputs from
/// AnalyseSpeech of its audio over the marker frame count. Throws InputError naming the corpus
/// and the utterance for no markers, no audio, audio shorter than the markers by more than
/// max_audio_shortfall_s (both durations in the message), and the analysis' own errors (silent,
/// clipped, too short for one window: their message names the audio file).
LoadedFaceAcousticUtterance LoadFaceAcousticUtterance(const corpus::Corpus& corpus, int index,
                                                      const FaceAcousticCorpusOptions& options);

/// What TrainFaceAcoustics did.
struct FaceAcousticTrainingResult {
  acoustics::FaceAcousticModel model;
  std::vector<std::string> train_ids, heldout_ids;  // kTime: "<id>[0:n]" / "<id>[n:F]"
  int dropped_frames = 0;                           // by training (gaps in the context window)
  int skipped_utterances = 0;                       // not loadable (see notes)
  std::vector<std::string> notes;
  acoustics::VarianceExplained heldout;             // frames 0 when nothing is held out
};

/// Splits (by options.seed), loads, trains and evaluates on the held-out part. The model's
/// metadata_json records: corpus folder and provenance, basis, marker names, face fingerprint,
/// output_low and output_high (the training range of each output, kOutputRangeQuantile),
/// frame rate, analysis options, split kind, seed, holdout fraction, train and held-out ids,
/// and F0 statistics of the training speech (f0_base_hz: 10th percentile of voiced F0;
/// f0_median_hz) for ExcitationFromPhones. Utterances that cannot be loaded are skipped with a
/// note; none usable is an InputError.
FaceAcousticTrainingResult TrainFaceAcoustics(const corpus::Corpus& corpus, const FaceAcousticCorpusOptions& options);

/// Evaluation of a model on utterances of a corpus: the held-out ids recorded in the model
/// (`ids` empty and all == false), the ids given, or every utterance (all). The inputs are
/// read as the model was trained (basis, markers, rate, analysis options from metadata_json);
/// `face` must be given for a coefficient model (and must match its fingerprint).
acoustics::VarianceExplained EvaluateFaceAcoustics(const acoustics::FaceAcousticModel& model, const corpus::Corpus& corpus,
                                                   const std::vector<std::string>& ids, bool all,
                                                   const face::FaceModel* face, int* utterances = nullptr);

/// The options a model was trained with, rebuilt from its metadata_json (inputs.model = face).
FaceAcousticCorpusOptions CorpusOptionsOfModel(const acoustics::FaceAcousticModel& model, const face::FaceModel* face);

/// The language of the corpus the model was trained on (metadata), "en" when unknown.
std::string LanguageOfModel(const acoustics::FaceAcousticModel& model);

/// Refuses (InputError naming model_name, the first differing input and both marker sets) a
/// model whose inputs are not `input_names`, or a coefficient model of another face
/// (fingerprint in metadata_json ≠ face_fingerprint, when both are known).
void CheckModelInputs(const acoustics::FaceAcousticModel& model, const std::vector<std::string>& input_names,
                      const std::string& model_name, const std::string& face_fingerprint = "");

/// The model's input names for the marker basis of a face model: "NAME.x/.y/.z" of
/// FaceMarkerNames(model), the column order of say's and animate's face markers.
std::vector<std::string> FaceMarkerInputNames(const face::FaceModel& model);

/// Speech from face markers (F × 3M, mm, in the model's input order, at fps): the model's
/// prediction (markers resampled linearly to the model's frame rate when fps differs, the
/// parameters back to fps), each predicted parameter held inside the model's training range
/// ("output_low" … "output_high"; a model without one: unbounded, LSPs only stabilised),
/// then SynthesiseSpeech with the excitation (F entries at fps).
/// Lasts F / fps seconds at output_rate_hz. Throws InputError for a column count that is not
/// the model's or an excitation of another length.
corpus::Audio SpeechFromFaceMarkers(const acoustics::FaceAcousticModel& model, const Eigen::MatrixXd& face_markers,
                                    double fps, const acoustics::ExcitationTrack& excitation, int output_rate_hz);

struct ExcitationOptions {
  /// base F0 (Fujisaki's Fb, Hz); 0: 200 Hz, or the model's f0_base_hz via ContourOptionsOfModel.
  acoustics::ContourOptions contour;
  double phrase_pause_s = 0.15;   // a pause at least this long starts a new phrase
  double phrase_lead_s = 0.1;     // the phrase command precedes the phrase's first phone by this
  double accent_lead_s = 0.03;    // an accent command starts this much before its vowel
  double voiced_fricative_mix = 0.5;
};
/// Contour options from a model's F0 statistics (base F0 from the corpus), else the defaults.
acoustics::ContourOptions ContourOptionsOfModel(const acoustics::FaceAcousticModel& model);

/// 1 for a voiced phone (vowels, nasals, liquids, glides, voiced stops), voiced_fricative_mix for
/// v z zh dh jh (flite ARPAbet) and z j (Japanese), 0 for voiceless phones and pauses (pau sil
/// sp breath, empty). ARPAbet as flite writes it (lower case, stress digits ignored) and the
/// Japanese front end's phonemes (a i u e o, long vowels "a:", N, ky, …; Q is a silent closure).
double PhoneVoicing(const std::string& phone, const std::string& language, double voiced_fricative_mix = 0.5);

/// Voicing from the phone labels (frame f at f / fps takes the phone covering it; frames past
/// the last phone are unvoiced) and F0 from acoustics::FujisakiContour: a phrase command
/// before the first phone and after each pause ≥ phrase_pause_s; an accent command on the first
/// vowel of each content word (a word not in a short function-word list; English), or lacking
/// words (or for Japanese) on every 3rd vowel. language "en" | "ja".
acoustics::ExcitationTrack ExcitationFromPhones(const std::vector<frontend::PhoneSegment>& phones, const std::string& language,
                                                const std::vector<frontend::PhoneSegment>& words, int frame_count, double fps,
                                                const ExcitationOptions& options = {});

/// Excitation without labels (speech from measured markers alone): a plain declination contour
/// (one Fujisaki phrase command at 0, no accents), voiced where the predicted log RMS is within
/// voiced_range (natural log; 2.3 = 20 dB) of its 95th percentile, unvoiced elsewhere.
acoustics::ExcitationTrack ExcitationFromLogRms(const Eigen::VectorXd& log_rms, double fps,
                                                const acoustics::ContourOptions& contour = {},
                                                double voiced_range = 2.3);

/// The tracker's F0 and voicing as excitation (resynthesis: the analysis–synthesis ceiling).
acoustics::ExcitationTrack ExcitationFromPitch(const acoustics::PitchTrack& pitch);

struct DefaultAcousticModel {
  std::filesystem::path path;     // cache file, e.g. …/acoustics/default-en-<key>.acm
  bool generated = false;         // this call trained the model
  bool corpus_generated = false;  // this call made the default corpus it was trained on
};
/// The options of the default models: marker basis of `model` (FaceMarkerInputNames order, read
/// through the model so every utterance is in the model's head frame), ±8 context frames, no PCA
/// (every stacked input; ridge regularises), utterance split with seed 1 and 0.2 held out, every
/// utterance of the corpus (about 25 s on one core for the 762 English ones). Chosen by the
/// sweep in docs/acoustics.md.
FaceAcousticCorpusOptions DefaultFaceAcousticOptions(const face::FaceModel& model);

/// The default model of a language ("en" | "ja"; UsageError otherwise) for this face model:
/// trained on EnsureDefaultCorpus's corpus of the language on first use, cached in
/// base::CacheDir("acoustics") as default-<language>-<key>.acm, key = the first 16 hex digits of
/// SHA-256 over the corpus root's name, the language, kFaceAcousticsBuilderVersion,
/// acoustics::kFaceAcousticModelFileVersion, FaceModelFingerprint(model) and the options. Made by base::EnsureCachedArtefact (atomic, locked:
/// built once however many processes ask). progress: "corpus", then TrainFaceAcoustics's stages,
/// kWaitingStage while another process makes the corpus or the model.
DefaultAcousticModel EnsureDefaultAcousticModel(
    const face::FaceModel& model, const std::string& language,
    const std::function<void(const std::string& stage, int done, int total)>& progress = {});

}  // namespace viaface::synth
