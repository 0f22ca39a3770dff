// Corpora and face motion to the face-to-acoustics model and back to speech (face_acoustics.h).
#include "viaface/synth/face_acoustics.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "viaface/base/cached_artefact.h"
#include "viaface/base/error.h"
#include "viaface/corpus/corpus_stats.h"
#include "viaface/corpus/track_resampling.h"
#include "viaface/synth/codex_training.h"
#include "viaface/synth/corpus_simulation.h"
#include "viaface/synth/viapoint_coding.h"

namespace viaface::synth {
namespace {

using nlohmann::json;

std::string UtterancePlace(const corpus::Corpus& corpus, int index) { return "utterance " + corpus.entry(index).id; }

// A deterministic shuffle (Fisher–Yates on std::mt19937_64's raw output), so the split of a
// seed is the same with every standard library (std::shuffle's use of the engine is not fixed).
void Shuffle(std::vector<int>& items, std::uint64_t seed) {
  std::uint64_t state = seed;
  // splitmix64 (Steele, Lea & Flood 2014): a well-mixed stream from any seed, 0 included.
  auto next = [&state] {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  };
  for (std::size_t i = items.size(); i > 1; --i) std::swap(items[i - 1], items[next() % i]);
}

json AnalysisToJson(const acoustics::AnalysisOptions& a) {
  return {{"analysis_rate_hz", a.analysis_rate_hz}, {"lpc_order", a.lpc_order},     {"pre_emphasis", a.pre_emphasis},
          {"window_s", a.window_s},                 {"min_lsp_gap", a.min_lsp_gap}, {"lag_window_hz", a.lag_window_hz},
          {"log_rms_floor", a.log_rms_floor}};
}
acoustics::AnalysisOptions AnalysisFromJson(const json& j) {
  acoustics::AnalysisOptions a;
  a.analysis_rate_hz = j.value("analysis_rate_hz", a.analysis_rate_hz);
  a.lpc_order = j.value("lpc_order", a.lpc_order);
  a.pre_emphasis = j.value("pre_emphasis", a.pre_emphasis);
  a.window_s = j.value("window_s", a.window_s);
  a.min_lsp_gap = j.value("min_lsp_gap", a.min_lsp_gap);
  a.lag_window_hz = j.value("lag_window_hz", a.lag_window_hz);
  a.log_rms_floor = j.value("log_rms_floor", a.log_rms_floor);
  return a;
}

json Metadata(const acoustics::FaceAcousticModel& model, const std::string& name) {
  if (model.metadata_json.empty()) return json::object();
  try {
    return json::parse(model.metadata_json);
  } catch (const json::exception& e) {
    throw InputError(name, "metadata", std::string("the model's metadata is not JSON: ") + e.what());
  }
}

// Rows of `m` at the times of `count` frames of rate `to_rate`, linearly interpolated from frames
// at `from_rate` (both starting at time 0; the edge rows held beyond the ends).
Eigen::MatrixXd ResampleRows(const Eigen::MatrixXd& m, double from_rate, double to_rate, int count) {
  Eigen::MatrixXd out(count, m.cols());
  const int last = static_cast<int>(m.rows()) - 1;
  for (int i = 0; i < count; ++i) {
    const double x = std::clamp(i * from_rate / to_rate, 0.0, static_cast<double>(std::max(last, 0)));
    const int a = std::min(static_cast<int>(std::floor(x)), last), b = std::min(a + 1, last);
    const double w = x - a;
    out.row(i) = w == 0 ? Eigen::RowVectorXd(m.row(a)) : Eigen::RowVectorXd((1 - w) * m.row(a) + w * m.row(b));
  }
  return out;
}

struct HeldOutPart {
  std::string id;
  int begin = 0, end = -1;  // frames; end −1: to the end
};

std::vector<double> VoicedF0(const acoustics::PitchTrack& pitch, int begin, int end) {
  std::vector<double> f0;
  for (int f = begin; f < end && f < static_cast<int>(pitch.f0_hz.size()); ++f)
    if (pitch.voiced[f] && pitch.f0_hz[f] > 0) f0.push_back(pitch.f0_hz[f]);
  return f0;
}

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  return values[static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * (values.size() - 1))];
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool IsPausePhone(const std::string& p) {
  return p.empty() || p == "pau" || p == "sil" || p == "sp" || p == "breath" || p == "#" || p == "h#";
}

// Phone name without ARPAbet stress digits (case kept: Japanese N and Q are capitals).
std::string Bare(const std::string& phone) {
  std::string s = phone;
  while (!s.empty() && std::isdigit(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s;
}

bool IsVowel(const std::string& phone, const std::string& language) {
  static const std::set<std::string> kArpabet = {"aa", "ae", "ah", "ao", "aw", "ax", "axr", "ay", "eh", "er",
                                                 "ey", "ih", "ix", "iy", "ow", "oy", "uh", "uw", "ux"};
  const std::string p = language == "ja" ? Bare(phone) : Lower(Bare(phone));
  if (language == "ja") return !p.empty() && std::string("aiueo").find(p[0]) != std::string::npos &&
                               (p.size() == 1 || p == std::string(1, p[0]) + ":");
  return kArpabet.count(p) > 0;
}

// Function words of English that carry no pitch accent in neutral reading style (closed-class
// words: articles, prepositions, pronouns, auxiliaries, conjunctions).
bool IsFunctionWord(const std::string& word) {
  static const std::set<std::string> kWords = {
      "a",    "an",   "the",  "of",   "to",   "in",   "on",   "at",    "by",   "for",  "with", "from", "and",
      "or",   "but",  "if",   "as",   "is",   "are",  "was",  "were",  "be",   "been", "am",   "it",   "its",
      "he",   "she",  "they", "we",   "you",  "i",    "his",  "her",   "their", "our", "your", "my",   "me",
      "him",  "them", "us",   "that", "this", "these", "those", "has", "have", "had",  "do",   "does", "did",
      "will", "would", "can", "could", "shall", "should", "may", "might", "must", "not", "so", "than", "then",
      "into", "onto", "up",   "out",  "off",  "over", "there"};
  std::string w;
  for (char c : Lower(word))
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '\'') w += c;
  return kWords.count(w) > 0;
}

}  // namespace

std::string ToString(FaceAcousticBasis basis) {
  return basis == FaceAcousticBasis::kMarkers ? "markers" : "coefficients";
}
FaceAcousticBasis FaceAcousticBasisFromString(const std::string& text) {
  if (text == "markers") return FaceAcousticBasis::kMarkers;
  if (text == "coefficients") return FaceAcousticBasis::kCoefficients;
  throw UsageError("basis '" + text + "': expected markers or coefficients");
}

FaceInputs FaceInputsFromTrack(const corpus::MarkerTrack& source, const std::string& track_name,
                               const FaceAcousticInputs& inputs, double frame_rate_hz) {
  if (inputs.basis == FaceAcousticBasis::kCoefficients && inputs.model == nullptr)
    throw UsageError("the coefficient basis needs a face model");
  const bool resample = frame_rate_hz > 0 && std::abs(frame_rate_hz - source.rate_hz) > 1e-9;
  const corpus::MarkerTrack resampled = resample ? corpus::ResampleTrack(source, frame_rate_hz) : corpus::MarkerTrack{};
  const corpus::MarkerTrack& track = resample ? resampled : source;
  ViaPointChannelOptions channel_options;
  channel_options.basis = inputs.basis == FaceAcousticBasis::kMarkers ? codex::ChannelBasis::kMarkers
                                                                      : codex::ChannelBasis::kFaceCoefficients;
  channel_options.model = inputs.model;
  channel_options.markers = inputs.markers;
  // A list that names exactly the model's face markers, in its order, is read through the model
  // when the track fits it: registered into the model's fixed frame, the same for every
  // utterance. Taken by role instead, head motion is removed relative to each track's own first
  // frame, which leaves a different rigid offset (up to a few mm) in every utterance — as large
  // as the lip motion, and invisible to a linear map (FaceAcousticsPlantedTest.HeadMotion…).
  ViaPointChannels channels;
  bool through_model = false;
  if (inputs.model != nullptr && inputs.basis == FaceAcousticBasis::kMarkers && !inputs.markers.empty() &&
      inputs.markers == FaceMarkerNames(*inputs.model)) {
    ViaPointChannelOptions by_model = channel_options;
    by_model.markers.clear();
    try {
      channels = ChannelsFromTrack(track, track_name, by_model);
      through_model = channels.marker_names == inputs.markers;
    } catch (const InputError&) {
      through_model = false;  // the track does not fit the model: by role, as asked
    }
  }
  if (!through_model) channels = ChannelsFromTrack(track, track_name, channel_options);
  FaceInputs out;
  out.inputs = channels.channels;
  out.names = channels.header.channel_names;
  out.frame_rate_hz = channels.rate_hz;
  out.start_time_s = channels.start_time_s;
  if (inputs.basis == FaceAcousticBasis::kCoefficients) out.face_fingerprint = FaceModelFingerprint(*inputs.model);
  return out;
}

LoadedFaceAcousticUtterance LoadFaceAcousticUtterance(const corpus::Corpus& corpus, int index,
                                                      const FaceAcousticCorpusOptions& options) {
  const std::string file = corpus.dir().string(), place = UtterancePlace(corpus, index);
  corpus::UtteranceLoadOptions load;
  load.labels = false;
  if (!corpus.AudioPath(index)) throw InputError(file, place, "the utterance has no audio (needed for the acoustics)");
  if (!corpus.MarkersPath(index)) throw InputError(file, place, "the utterance has no marker track");
  corpus::Utterance utterance = corpus.LoadUtterance(index, load);
  if (!utterance.markers) throw InputError(file, place, "the utterance has no marker track");
  if (!utterance.audio) throw InputError(file, place, "the utterance has no audio (needed for the acoustics)");
  const FaceInputs face = FaceInputsFromTrack(*utterance.markers, file + ": " + place, options.inputs, options.frame_rate_hz);

  const std::string audio_name = corpus.AudioPath(index)->string();
  const corpus::Audio& audio = *utterance.audio;
  const int frames = static_cast<int>(face.inputs.rows());
  const double marker_end = face.start_time_s + frames / face.frame_rate_hz;
  if (audio.duration_s() + options.max_audio_shortfall_s < marker_end) {
    std::ostringstream cause;
    cause.precision(3);
    cause << std::fixed << "the audio lasts " << audio.duration_s() << " s but the markers " << marker_end
          << " s: more than " << options.max_audio_shortfall_s << " s short";
    throw InputError(audio_name, place, cause.str());
  }

  acoustics::AnalysisOptions analysis = options.analysis;
  analysis.frame_rate_hz = face.frame_rate_hz;
  analysis.start_time_s = face.start_time_s;
  acoustics::SpeechParameters speech = acoustics::AnalyseSpeech(audio, frames, audio_name, analysis);

  LoadedFaceAcousticUtterance out;
  out.data.id = utterance.id;
  out.data.inputs = face.inputs;
  out.data.outputs = std::move(speech.frames);
  out.pitch = std::move(speech.pitch);
  out.input_names = face.names;
  out.output_names = acoustics::SpeechParameterNames(analysis.lpc_order);
  out.frame_rate_hz = face.frame_rate_hz;
  out.start_time_s = face.start_time_s;
  out.face_fingerprint = face.face_fingerprint;
  for (Eigen::Index f = 0; f < out.data.inputs.rows(); ++f)
    if (!out.data.inputs.row(f).allFinite()) ++out.gap_frames;
  return out;
}

FaceAcousticTrainingResult TrainFaceAcoustics(const corpus::Corpus& corpus, const FaceAcousticCorpusOptions& options) {
  const std::string file = corpus.dir().string();
  if (!(options.holdout_fraction >= 0 && options.holdout_fraction < 1))
    throw UsageError("held-out fraction " + std::to_string(options.holdout_fraction) + ": expected in [0, 1)");
  FaceAcousticTrainingResult result;

  std::vector<int> order;
  for (int i = 0; i < corpus.utterance_count(); ++i) {
    if (!corpus.AudioPath(i) || !corpus.MarkersPath(i)) {
      ++result.skipped_utterances;
      result.notes.push_back(UtterancePlace(corpus, i) + ": skipped (needs markers and audio)");
      continue;
    }
    order.push_back(i);
  }
  if (order.empty()) throw InputError(file, "", "no utterance has both markers and audio");
  if (options.split == FaceAcousticSplit::kUtterances) Shuffle(order, options.seed);
  if (options.max_utterances > 0 && static_cast<int>(order.size()) > options.max_utterances)
    order.resize(static_cast<std::size_t>(options.max_utterances));

  // Load (in the shuffled order; the split is then the first held-out count of the usable ones).
  std::vector<LoadedFaceAcousticUtterance> loaded;
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (options.progress) options.progress("load", static_cast<int>(k), static_cast<int>(order.size()));
    try {
      loaded.push_back(LoadFaceAcousticUtterance(corpus, order[k], options));
    } catch (const InputError& e) {
      ++result.skipped_utterances;
      result.notes.push_back(std::string(e.what()) + " (skipped)");
    }
  }
  if (options.progress) options.progress("load", static_cast<int>(order.size()), static_cast<int>(order.size()));
  if (loaded.empty()) throw InputError(file, "", "no utterance could be loaded: " + result.notes.front());
  const std::vector<std::string> input_names = loaded.front().input_names, output_names = loaded.front().output_names;
  for (const auto& u : loaded)
    if (u.input_names != input_names)
      throw InputError(file, "utterance " + u.data.id, "its face inputs differ from those of utterance " + loaded.front().data.id);

  std::vector<acoustics::FaceAcousticUtterance> train, test;
  std::vector<HeldOutPart> heldout_parts;
  std::vector<double> f0;
  auto add_f0 = [&f0](const acoustics::PitchTrack& p, int b, int e) {
    const auto v = VoicedF0(p, b, e);
    f0.insert(f0.end(), v.begin(), v.end());
  };
  if (options.split == FaceAcousticSplit::kUtterances) {
    int holdout = static_cast<int>(std::lround(options.holdout_fraction * loaded.size()));
    if (options.holdout_fraction > 0 && holdout == 0 && loaded.size() >= 2) holdout = 1;
    if (holdout >= static_cast<int>(loaded.size()))
      throw InputError(file, "", "too few usable utterances (" + std::to_string(loaded.size()) +
                                     ") to hold some out: use --split time or --holdout 0");
    for (int k = 0; k < static_cast<int>(loaded.size()); ++k) {
      const auto& u = loaded[static_cast<std::size_t>(k)];
      if (k < holdout) {
        test.push_back(u.data);
        heldout_parts.push_back({u.data.id, 0, -1});
        result.heldout_ids.push_back(u.data.id);
      } else {
        train.push_back(u.data);
        result.train_ids.push_back(u.data.id);
        add_f0(u.pitch, 0, u.data.inputs.rows());
      }
    }
    std::sort(result.heldout_ids.begin(), result.heldout_ids.end());
    std::sort(result.train_ids.begin(), result.train_ids.end());
  } else {
    for (const auto& u : loaded) {
      const int frames = static_cast<int>(u.data.inputs.rows());
      const int cut = static_cast<int>(std::lround((1 - options.holdout_fraction) * frames));
      const std::string range = "[0:" + std::to_string(cut) + "]";
      acoustics::FaceAcousticUtterance a{u.data.id + range, u.data.inputs.topRows(cut), u.data.outputs.topRows(cut)};
      train.push_back(a);
      result.train_ids.push_back(a.id);
      add_f0(u.pitch, 0, cut);
      if (cut < frames) {
        acoustics::FaceAcousticUtterance b{u.data.id + "[" + std::to_string(cut) + ":" + std::to_string(frames) + "]",
                                           u.data.inputs.bottomRows(frames - cut), u.data.outputs.bottomRows(frames - cut)};
        test.push_back(b);
        result.heldout_ids.push_back(b.id);
        heldout_parts.push_back({u.data.id, cut, frames});
      }
    }
  }

  if (options.progress) options.progress("train", 0, 1);
  result.model = acoustics::FaceAcousticModel::Train(train, input_names, output_names, options.model, &result.dropped_frames);
  if (options.progress) options.progress("train", 1, 1);

  json meta;
  const auto& manifest = corpus.manifest();
  meta["builder"] = std::string("viaface acoustics train ") + kFaceAcousticsBuilderVersion;
  meta["corpus"] = {{"folder", corpus.dir().filename().empty() ? corpus.dir().parent_path().filename().string()
                                                              : corpus.dir().filename().string()},
                    {"speaker", manifest.speaker},
                    {"language", manifest.language},
                    {"kind", std::string(corpus::ToString(manifest.provenance.kind))},
                    {"generator", manifest.provenance.generator},
                    {"version", manifest.provenance.version},
                    {"source", manifest.provenance.source}};
  if (manifest.provenance.seed) meta["corpus"]["seed"] = *manifest.provenance.seed;
  meta["basis"] = ToString(options.inputs.basis);
  meta["markers"] = options.inputs.markers;
  meta["face_fingerprint"] = loaded.front().face_fingerprint;
  meta["frame_rate_hz"] = loaded.front().frame_rate_hz;
  meta["resample_hz"] = options.frame_rate_hz;
  meta["analysis"] = AnalysisToJson(options.analysis);
  meta["split"] = options.split == FaceAcousticSplit::kUtterances ? "utterances" : "time";
  meta["seed"] = options.seed;
  meta["holdout_fraction"] = options.holdout_fraction;
  meta["max_utterances"] = options.max_utterances;
  meta["train_ids"] = result.train_ids;
  json parts = json::array();
  for (const auto& p : heldout_parts) parts.push_back({{"id", p.id}, {"begin", p.begin}, {"end", p.end}});
  meta["heldout"] = parts;
  meta["heldout_ids"] = result.heldout_ids;
  // The range of each output over the training frames: predictions are held inside it
  // (SpeechFromFaceMarkers), since a linear map extrapolates past it for a mouth opened wider,
  // or moved faster, than any it saw.
  {
    const auto p = static_cast<Eigen::Index>(output_names.size());
    std::vector<double> low(static_cast<std::size_t>(p)), high(static_cast<std::size_t>(p));
    for (Eigen::Index j = 0; j < p; ++j) {
      std::vector<double> values;
      for (const auto& u : train)
        for (Eigen::Index f = 0; f < u.outputs.rows(); ++f)
          if (std::isfinite(u.outputs(f, j))) values.push_back(u.outputs(f, j));
      low[static_cast<std::size_t>(j)] = Quantile(values, 1 - kOutputRangeQuantile);
      high[static_cast<std::size_t>(j)] = Quantile(std::move(values), kOutputRangeQuantile);
    }
    meta["output_low"] = low;
    meta["output_high"] = high;
  }
  meta["f0_base_hz"] = Quantile(f0, 0.1);
  meta["f0_median_hz"] = Quantile(f0, 0.5);
  meta["dropped_frames"] = result.dropped_frames;
  meta["skipped_utterances"] = result.skipped_utterances;
  result.model.metadata_json = meta.dump();

  if (!test.empty()) {
    if (options.progress) options.progress("eval", 0, 1);
    std::vector<Eigen::MatrixXd> predicted, actual;
    for (const auto& t : test) {
      predicted.push_back(result.model.Predict(t.inputs));
      actual.push_back(t.outputs);
    }
    result.heldout = acoustics::EvaluatePrediction(predicted, actual, output_names);
    if (options.progress) options.progress("eval", 1, 1);
  }
  return result;
}

FaceAcousticCorpusOptions CorpusOptionsOfModel(const acoustics::FaceAcousticModel& model, const face::FaceModel* face) {
  const json meta = Metadata(model, "model");
  FaceAcousticCorpusOptions options;
  options.inputs.basis = FaceAcousticBasisFromString(meta.value("basis", std::string("markers")));
  options.inputs.model = face;
  options.inputs.markers = meta.value("markers", std::vector<std::string>{});
  options.frame_rate_hz = meta.value("resample_hz", 0.0);
  if (meta.contains("analysis")) options.analysis = AnalysisFromJson(meta["analysis"]);
  options.split = meta.value("split", std::string("utterances")) == "time" ? FaceAcousticSplit::kTime
                                                                           : FaceAcousticSplit::kUtterances;
  options.seed = meta.value("seed", std::uint64_t{1});
  options.holdout_fraction = meta.value("holdout_fraction", 0.2);
  options.model = model.options();
  return options;
}

std::string LanguageOfModel(const acoustics::FaceAcousticModel& model) {
  try {
    const json meta = Metadata(model, "model");
    if (meta.contains("corpus") && meta["corpus"].value("language", std::string()) == "ja") return "ja";
  } catch (const InputError&) {
  }
  return "en";
}

void CheckModelInputs(const acoustics::FaceAcousticModel& model, const std::vector<std::string>& input_names,
                      const std::string& model_name, const std::string& face_fingerprint) {
  auto join = [](const std::vector<std::string>& names) {
    // Marker names (the part before ".x"), once each: the sets people recognise.
    std::vector<std::string> markers;
    for (const auto& n : names) {
      const std::string m = n.substr(0, n.rfind('.'));
      if (markers.empty() || markers.back() != m) markers.push_back(m);
    }
    std::string out;
    for (std::size_t i = 0; i < markers.size() && i < 24; ++i) out += (i ? "," : "") + markers[i];
    return markers.size() > 24 ? out + ",…" : out;
  };
  const auto& expected = model.input_names();
  if (expected != input_names) {
    std::string first;
    for (std::size_t i = 0; i < std::max(expected.size(), input_names.size()); ++i) {
      const std::string a = i < expected.size() ? expected[i] : "(none)", b = i < input_names.size() ? input_names[i] : "(none)";
      if (a != b) {
        first = "input " + std::to_string(i + 1) + " is '" + b + "', the model expects '" + a + "'";
        break;
      }
    }
    throw InputError(model_name, "inputs",
                     "the model was trained on another marker set (" + join(expected) + ") than given (" +
                         join(input_names) + "): " + first);
  }
  if (!face_fingerprint.empty()) {
    const json meta = Metadata(model, model_name);
    const std::string own = meta.value("face_fingerprint", std::string());
    if (!own.empty() && own != face_fingerprint)
      throw InputError(model_name, "inputs",
                       "the model reads the coefficients of another face model (fingerprint " + own + ", given " +
                           face_fingerprint + ")");
  }
}

acoustics::VarianceExplained EvaluateFaceAcoustics(const acoustics::FaceAcousticModel& model, const corpus::Corpus& corpus,
                                                   const std::vector<std::string>& ids, bool all, const face::FaceModel* face,
                                                   int* utterances) {
  const json meta = Metadata(model, "model");
  const FaceAcousticCorpusOptions options = CorpusOptionsOfModel(model, face);
  if (options.inputs.basis == FaceAcousticBasis::kCoefficients && face == nullptr)
    throw UsageError("the model reads face coefficients: give the face model it was trained with (--face)");
  std::vector<HeldOutPart> parts;
  if (all) {
    for (int i = 0; i < corpus.utterance_count(); ++i) parts.push_back({corpus.entry(i).id, 0, -1});
  } else if (!ids.empty()) {
    for (const auto& id : ids) parts.push_back({id, 0, -1});
  } else {
    if (!meta.contains("heldout") || meta["heldout"].empty())
      throw InputError("model", "metadata", "the model records no held-out utterances: give --all or ids");
    for (const auto& p : meta["heldout"]) parts.push_back({p.at("id").get<std::string>(), p.at("begin").get<int>(), p.at("end").get<int>()});
  }
  std::vector<Eigen::MatrixXd> predicted, actual;
  for (const auto& part : parts) {
    const int index = corpus.IndexOf(part.id);
    if (index < 0) throw InputError(corpus.dir().string(), "utterance " + part.id, "no such utterance in the corpus");
    const LoadedFaceAcousticUtterance u = LoadFaceAcousticUtterance(corpus, index, options);
    CheckModelInputs(model, u.input_names, "model", u.face_fingerprint);
    const int frames = static_cast<int>(u.data.inputs.rows());
    const int begin = std::clamp(part.begin, 0, frames), end = part.end < 0 ? frames : std::clamp(part.end, begin, frames);
    if (end <= begin) continue;
    predicted.push_back(model.Predict(u.data.inputs.middleRows(begin, end - begin)));
    actual.push_back(u.data.outputs.middleRows(begin, end - begin));
  }
  if (utterances) *utterances = static_cast<int>(predicted.size());
  return acoustics::EvaluatePrediction(predicted, actual, model.output_names());
}

std::vector<std::string> FaceMarkerInputNames(const face::FaceModel& model) {
  std::vector<std::string> names;
  for (const auto& m : FaceMarkerNames(model))
    for (const char* axis : {".x", ".y", ".z"}) names.push_back(m + axis);
  return names;
}

corpus::Audio SpeechFromFaceMarkers(const acoustics::FaceAcousticModel& model, const Eigen::MatrixXd& face_markers,
                                    double fps, const acoustics::ExcitationTrack& excitation, int output_rate_hz) {
  if (face_markers.cols() != static_cast<Eigen::Index>(model.input_names().size()))
    throw InputError("face markers", "",
                     std::to_string(face_markers.cols()) + " columns, the model reads " +
                         std::to_string(model.input_names().size()));
  if (!(fps > 0)) throw InputError("face markers", "", "frame rate must be > 0");
  const int frames = static_cast<int>(face_markers.rows());
  if (static_cast<int>(excitation.voicing.size()) != frames || static_cast<int>(excitation.f0_hz.size()) != frames)
    throw InputError("excitation", "", std::to_string(excitation.voicing.size()) + " frames, the markers have " +
                                           std::to_string(frames));
  const json meta = Metadata(model, "model");
  const double model_rate = meta.value("frame_rate_hz", 60.0);
  Eigen::MatrixXd params;
  if (std::abs(model_rate - fps) < 1e-9 || frames == 0) {
    params = model.Predict(face_markers);
  } else {
    // The context window spans frames of the model's rate: predict there, then come back.
    const int model_frames = std::max(1, static_cast<int>(std::lround(frames * model_rate / fps)));
    params = ResampleRows(model.Predict(ResampleRows(face_markers, fps, model_rate, model_frames)), model_rate, fps, frames);
  }
  acoustics::SynthesisOptions synthesis;
  synthesis.output_rate_hz = output_rate_hz;
  if (meta.contains("analysis")) {
    const acoustics::AnalysisOptions a = AnalysisFromJson(meta["analysis"]);
    synthesis.synthesis_rate_hz = a.analysis_rate_hz;
    synthesis.pre_emphasis = a.pre_emphasis;
    synthesis.min_lsp_gap = a.min_lsp_gap;
  }
  // Held inside the training range of every parameter: a mouth opened wider than any in the
  // corpus (a codex's extreme via points, a retargeted face) is extrapolated linearly to levels
  // that clip and to LSPs below 0 that, once put back in order, crowd into sharp resonances
  // (measured: 3,810 samples at full scale in 17.7 s of say --audio face before this).
  if (meta.contains("output_low") && meta.contains("output_high")) {
    std::vector<double> low, high;
    try {
      low = meta["output_low"].get<std::vector<double>>();
      high = meta["output_high"].get<std::vector<double>>();
    } catch (const json::exception&) {
      throw InputError("model", "metadata", "output_low / output_high are not arrays of numbers");
    }
    if (static_cast<Eigen::Index>(low.size()) == params.cols() && static_cast<Eigen::Index>(high.size()) == params.cols())
      for (Eigen::Index j = 0; j < params.cols(); ++j)
        for (Eigen::Index f = 0; f < params.rows(); ++f)
          if (std::isfinite(params(f, j)))
            params(f, j) = std::clamp(params(f, j), low[static_cast<std::size_t>(j)],
                                      std::max(low[static_cast<std::size_t>(j)], high[static_cast<std::size_t>(j)]));
  }
  acoustics::ExcitationTrack track = excitation;
  track.frame_rate_hz = fps;
  return acoustics::SynthesiseSpeech(params, track, synthesis);
}

acoustics::ContourOptions ContourOptionsOfModel(const acoustics::FaceAcousticModel& model) {
  acoustics::ContourOptions contour;
  json meta;
  try {
    meta = Metadata(model, "model");
  } catch (const InputError&) {
    return contour;
  }
  const double base = meta.value("f0_base_hz", 0.0);
  if (base > 30 && base < 1000) contour.base_f0_hz = base;
  return contour;
}

double PhoneVoicing(const std::string& phone, const std::string& language, double voiced_fricative_mix) {
  const std::string p = language == "ja" ? Bare(phone) : Lower(Bare(phone));
  if (IsPausePhone(p)) return 0;
  if (language == "ja") {
    if (IsVowel(p, "ja") || p == "N") return 1;
    if (p == "Q" || p == ":") return 0;
    if (p == "z" || p == "j") return voiced_fricative_mix;
    // Voiceless onsets of Japanese morae (with their palatalised forms ky, sh, ch, ts, …).
    static const std::set<std::string> kVoiceless = {"k", "ky", "s", "sh", "t", "ch", "ts", "h", "hy", "f", "p", "py"};
    return kVoiceless.count(p) ? 0.0 : 1.0;  // b d g m n r w y (and palatalised) are voiced
  }
  if (p == "v" || p == "z" || p == "zh" || p == "dh" || p == "jh") return voiced_fricative_mix;
  static const std::set<std::string> kVoiced = {"b", "d", "g", "m", "n", "ng", "l", "r", "w", "y",
                                                "dx", "el", "em", "en", "nx"};
  if (IsVowel(p, "en") || kVoiced.count(p)) return 1;
  return 0;  // p t k f th s sh ch hh and anything unknown
}

acoustics::ExcitationTrack ExcitationFromPhones(const std::vector<frontend::PhoneSegment>& phones, const std::string& language,
                                                const std::vector<frontend::PhoneSegment>& words, int frame_count, double fps,
                                                const ExcitationOptions& options) {
  if (!(fps > 0)) throw InputError("excitation", "", "frame rate must be > 0");
  acoustics::ExcitationTrack track;
  track.frame_rate_hz = fps;
  track.voicing.assign(static_cast<std::size_t>(std::max(frame_count, 0)), 0.0);
  std::size_t k = 0;
  for (int f = 0; f < frame_count; ++f) {
    const double t = f / fps;
    while (k < phones.size() && phones[k].end_s <= t) ++k;
    if (k < phones.size() && phones[k].start_s <= t)
      track.voicing[f] = PhoneVoicing(phones[k].phone, language, options.voiced_fricative_mix);
  }

  // Phrase commands: before the first phone and after each long pause.
  std::vector<double> phrase_starts;
  bool in_pause = true;
  double pause_start = 0;
  for (std::size_t i = 0; i < phones.size(); ++i) {
    const bool pause = IsPausePhone(Lower(Bare(phones[i].phone)));
    if (pause && !in_pause) {
      in_pause = true;
      pause_start = phones[i].start_s;
    } else if (!pause && in_pause) {
      if (phrase_starts.empty() || phones[i].start_s - pause_start >= options.phrase_pause_s)
        phrase_starts.push_back(std::max(0.0, phones[i].start_s - options.phrase_lead_s));
      in_pause = false;
    }
  }
  // Accent commands: the first vowel of each content word, else every 3rd vowel.
  std::vector<acoustics::AccentCommand> accents;
  auto accent_on = [&](const frontend::PhoneSegment& v) {
    accents.push_back({std::max(0.0, v.start_s - options.accent_lead_s), v.end_s});
  };
  if (!words.empty() && language != "ja") {
    for (const auto& w : words) {
      if (IsFunctionWord(w.phone)) continue;
      for (const auto& p : phones)
        if (p.start_s >= w.start_s - 1e-6 && p.end_s <= w.end_s + 1e-6 && IsVowel(p.phone, language)) {
          accent_on(p);
          break;
        }
    }
  } else {
    int vowels = 0;
    for (const auto& p : phones)
      if (IsVowel(p.phone, language) && vowels++ % 3 == 0) accent_on(p);
  }
  acoustics::ContourOptions contour = options.contour;
  if (!(contour.base_f0_hz > 0)) contour.base_f0_hz = 200;
  track.f0_hz = acoustics::FujisakiContour(std::max(frame_count, 0), fps, 0.0, phrase_starts, accents, contour);
  return track;
}

acoustics::ExcitationTrack ExcitationFromLogRms(const Eigen::VectorXd& log_rms, double fps,
                                                const acoustics::ContourOptions& contour, double voiced_range) {
  if (!(fps > 0)) throw InputError("excitation", "", "frame rate must be > 0");
  const int frames = static_cast<int>(log_rms.size());
  std::vector<double> finite;
  for (int f = 0; f < frames; ++f)
    if (std::isfinite(log_rms(f))) finite.push_back(log_rms(f));
  const double top = Quantile(finite, 0.95);
  acoustics::ExcitationTrack track;
  track.frame_rate_hz = fps;
  track.voicing.resize(static_cast<std::size_t>(frames));
  for (int f = 0; f < frames; ++f)
    track.voicing[f] = std::isfinite(log_rms(f)) && log_rms(f) >= top - voiced_range ? 1.0 : 0.0;
  acoustics::ContourOptions c = contour;
  if (!(c.base_f0_hz > 0)) c.base_f0_hz = 200;
  track.f0_hz = acoustics::FujisakiContour(frames, fps, 0.0, {0.0}, {}, c);
  return track;
}

acoustics::ExcitationTrack ExcitationFromPitch(const acoustics::PitchTrack& pitch) {
  acoustics::ExcitationTrack track;
  track.frame_rate_hz = pitch.frame_rate_hz;
  track.start_time_s = pitch.start_time_s;
  track.f0_hz.resize(pitch.f0_hz.size());
  track.voicing.resize(pitch.f0_hz.size());
  for (std::size_t f = 0; f < pitch.f0_hz.size(); ++f) {
    const bool voiced = f < pitch.voiced.size() && pitch.voiced[f] && pitch.f0_hz[f] > 0;
    track.voicing[f] = voiced ? 1.0 : 0.0;
    track.f0_hz[f] = voiced ? pitch.f0_hz[f] : 0.0;
  }
  return track;
}

FaceAcousticCorpusOptions DefaultFaceAcousticOptions(const face::FaceModel& model) {
  FaceAcousticCorpusOptions options;
  options.inputs.basis = FaceAcousticBasis::kMarkers;
  options.inputs.model = &model;
  options.inputs.markers = FaceMarkerNames(model);  // read through the model (FaceInputsFromTrack)
  // From the sweep in docs/acoustics.md ("Choosing the defaults"): on the simulated English
  // corpus the held-out variance explained grows with context up to ±8 frames (±133 ms, which
  // spans the gestures' 60 ms anticipation and their settling) and falls with every PCA cut
  // (8 components: 17 %, all 918: 26 %); λ from the grid. All 762 utterances train in about 25 s.
  options.model.context_frames = 8;
  options.model.input_components = 0;
  options.split = FaceAcousticSplit::kUtterances;
  options.holdout_fraction = 0.2;
  options.seed = 1;
  options.max_utterances = 0;
  return options;
}

namespace {
std::string DescribeOptions(const FaceAcousticCorpusOptions& o) {
  json j = {{"basis", ToString(o.inputs.basis)},
            {"markers", o.inputs.markers},
            {"analysis", AnalysisToJson(o.analysis)},
            {"context", o.model.context_frames},
            {"components", o.model.input_components},
            {"ridge", o.model.ridge_grid},
            {"folds", o.model.folds},
            {"rate", o.frame_rate_hz},
            {"split", o.split == FaceAcousticSplit::kTime ? "time" : "utterances"},
            {"holdout", o.holdout_fraction},
            {"seed", o.seed},
            {"max", o.max_utterances}};
  return j.dump();
}
}  // namespace

DefaultAcousticModel EnsureDefaultAcousticModel(const face::FaceModel& model, const std::string& language,
                                                const std::function<void(const std::string&, int, int)>& progress) {
  if (language != "en" && language != "ja")
    throw UsageError("default acoustic model: language '" + language + "': expected en or ja");
  DefaultAcousticModel result;
  const DefaultCorpus corpora = EnsureDefaultCorpusWithProgress(model, progress);
  result.corpus_generated = corpora.generated;
  const std::filesystem::path corpus_dir = language == "en" ? corpora.en : corpora.ja;
  FaceAcousticCorpusOptions options = DefaultFaceAcousticOptions(model);
  const std::string key = std::string("viaface default acoustic model\n") + corpora.root.filename().string() + "\n" +
                          language + "\n" + kFaceAcousticsBuilderVersion + "\n" +
                          std::to_string(acoustics::kFaceAcousticModelFileVersion) + "\n" +
                          FaceModelFingerprint(model) + "\n" + DescribeOptions(options) + "\n";
  const std::filesystem::path path =
      base::CacheDir("acoustics") / ("default-" + language + "-" + base::KeyDigest(key) + ".acm");
  const base::CachedArtefact made = base::EnsureCachedArtefact(
      path,
      [&](const std::filesystem::path& temp) {
        options.progress = progress;
        TrainFaceAcoustics(corpus::LoadCorpus(corpus_dir), options).model.Save(temp);
      },
      WaitReportedTo(progress));
  result.path = made.path;
  result.generated = made.built;
  return result;
}

}  // namespace viaface::synth
