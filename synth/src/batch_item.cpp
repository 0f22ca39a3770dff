#include "viaface/synth/batch_item.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "viaface/acoustics/speech_level.h"
#include "viaface/base/checksum.h"
#include "viaface/base/error.h"
#include "viaface/corpus/labels.h"
#include "viaface/corpus/marker_file.h"
#include "viaface/render/movie_writer.h"
#include "viaface/synth/gestural_model.h"

namespace viaface::synth {
namespace fs = std::filesystem;

namespace {

// `audio` padded with silence or trimmed to `seconds` (the start of both stays aligned).
corpus::Audio FitToDuration(corpus::Audio audio, double seconds) {
  audio.samples.resize(static_cast<std::size_t>(std::llround(seconds * audio.rate_hz)), 0.0f);
  return audio;
}

// The final movie: the source's pictures (copied, or its first frame held for `still`), with
// `sound` or none.
void WriteStimulusMovie(const fs::path& source, const render::MovieInfo& info, const fs::path& output,
                        const corpus::Audio* sound, bool still) {
  render::MovieOptions options;
  if (sound != nullptr) options.audio_rate_hz = sound->rate_hz;
  if (still) {
    options.width = info.width, options.height = info.height;
    options.fps_num = int(std::lround(info.fps * 1000)), options.fps_den = 1000;
    if (std::abs(info.fps - std::round(info.fps)) < 1e-9) options.fps_num = int(std::lround(info.fps)), options.fps_den = 1;
    options.keyframe_interval = std::max(1, info.video_frames);  // one keyframe: the still never changes
  } else {
    options.video_source = source;
  }
  render::MovieWriter writer(output, options);
  if (sound != nullptr) writer.AddAudio(sound->samples.data(), sound->samples.size());
  if (still) {
    const render::Image first = render::DecodeMovieFrame(source, 0);
    for (int f = 0; f < info.video_frames; ++f) writer.AddFrame(first);
  }
  writer.Finish();
}

// Every item's speech at the same active level (P.56's customary −26 dB re full scale), measured
// on the whole recording before it is fitted to the movie, so an item and an incongruent partner
// play it identically, and conditions and SNRs differ in the noise only.
corpus::Audio AtStimulusLevel(corpus::Audio audio) {
  const double level = acoustics::ActiveSpeechLevel(audio.samples, audio.rate_hz).active_level_db;
  const float gain = float(std::pow(10.0, (kStimulusSpeechLevelDb - level) / 20.0));
  for (float& x : audio.samples) x *= gain;
  return audio;
}

StimulusFile Describe(const fs::path& dir, const std::string& name) {
  StimulusFile file;
  file.path = name;
  file.sha256 = base::Sha256OfFile(dir / name);
  file.bytes = fs::file_size(dir / name);
  return file;
}

// `audio` delayed by `shift_s` (leading silence added, or the start cut when negative).
corpus::Audio Shifted(corpus::Audio audio, double shift_s) {
  const auto n = static_cast<std::ptrdiff_t>(std::llround(std::abs(shift_s) * audio.rate_hz));
  if (shift_s > 0) {
    audio.samples.insert(audio.samples.begin(), std::size_t(n), 0.0f);
  } else if (n > 0) {
    audio.samples.erase(audio.samples.begin(), audio.samples.begin() + std::min<std::ptrdiff_t>(n, std::ptrdiff_t(audio.samples.size())));
  }
  return audio;
}

// The speech phones of a label file, as (start, end).
std::vector<std::pair<double, double>> SpeechPhones(const fs::path& file) {
  const corpus::Labels labels = corpus::ReadLabels(file);
  const corpus::LabelTier* tier = labels.Find(corpus::kPhoneTierName);
  if (tier == nullptr) throw InputError(file.string(), "", "no phones tier to align by");
  std::vector<std::pair<double, double>> out;
  for (const auto& l : tier->labels)
    if (!l.text.empty() && l.text != "pau" && l.text != "sil" && l.text != "sp") out.emplace_back(l.start_s, l.end_s);
  if (out.empty()) throw InputError(file.string(), "", "no speech phones to align by");
  return out;
}

}  // namespace

double PhoneAlignmentShift(const fs::path& face_labels, const fs::path& partner_labels) {
  const auto face = SpeechPhones(face_labels), partner = SpeechPhones(partner_labels);
  if (face.size() != partner.size()) return face.front().first - partner.front().first;
  double sum = 0;
  for (std::size_t i = 0; i < face.size(); ++i)
    sum += (face[i].first - partner[i].first) + (face[i].second - partner[i].second);
  return sum / double(2 * face.size());
}

double AudioFaceLink(const corpus::Audio& sound, const fs::path& markers) {
  const corpus::MarkerTrack track = corpus::ReadMarkerFile(markers);
  if (track.IndexOf("LIP_UPPER") < 0 || track.IndexOf("LIP_LOWER") < 0) return std::nan("");
  const Eigen::VectorXd aperture = LipAperture(track);
  const double fps = track.rate_hz;
  std::vector<double> a, l;
  for (int f = 0; f < aperture.size(); ++f) {
    const auto begin = static_cast<std::size_t>(std::llround(f * sound.rate_hz / fps));
    const auto end = std::min(sound.samples.size(), static_cast<std::size_t>(std::llround((f + 1) * sound.rate_hz / fps)));
    if (end <= begin || !std::isfinite(aperture[f])) continue;
    double energy = 0;
    for (std::size_t i = begin; i < end; ++i) energy += double(sound.samples[i]) * sound.samples[i];
    a.push_back(aperture[f]);
    l.push_back(0.5 * std::log(energy / double(end - begin) + 1e-10));
  }
  const std::size_t n = a.size();
  if (n < 3) return std::nan("");
  double ma = 0, ml = 0;
  for (std::size_t i = 0; i < n; ++i) ma += a[i], ml += l[i];
  ma /= double(n), ml /= double(n);
  double saa = 0, sll = 0, sal = 0;
  for (std::size_t i = 0; i < n; ++i) {
    saa += (a[i] - ma) * (a[i] - ma), sll += (l[i] - ml) * (l[i] - ml), sal += (a[i] - ma) * (l[i] - ml);
  }
  if (saa <= 1e-12 * double(n) || sll <= 1e-12 * double(n)) return std::nan("");  // constant: no correlation
  return sal / std::sqrt(saa * sll);
}

StimulusRecord MakeStimulus(const BatchItem& item, const std::vector<BatchItem>& plan, const fs::path& batch_dir,
                            const fs::path& work, const SourceRenderer& render) {
  StimulusRecord record;
  record.id = item.id;
  record.row = item.row;
  record.parameters = BatchItemParameters(item);
  record.noise_seed = NoiseSeed(item);

  const RenderedSource source = render(item, work / "source", false);
  const render::MovieInfo info = render::ProbeMovie(source.movie);
  const double duration = info.video_frames / info.fps;
  record.duration_s = duration;

  // The speech the item plays, before noise: its own, or (incongruent) its partner's.
  std::optional<corpus::Audio> speech;
  if (item.condition == StimulusCondition::kIncongruent) {
    const auto partner = std::find_if(plan.begin(), plan.end(), [&](const BatchItem& b) { return b.id == item.audio_from; });
    if (partner == plan.end()) throw InputError(item.id, "audio_from", "no item '" + item.audio_from + "' in the plan");
    const RenderedSource other = render(*partner, work / "partner", true);
    if (!other.sound) throw InputError(item.id, "audio_from", "item '" + item.audio_from + "' has no sound");
    corpus::Audio placed = AtStimulusLevel(*other.sound);
    if (item.align == "phones") {
      if (source.labels.empty() || other.labels.empty())
        throw InputError(item.id, "align", "align phones needs the phones of both items (text items, or labels)");
      record.audio_shift_s = PhoneAlignmentShift(source.labels, other.labels);
      placed = Shifted(std::move(placed), record.audio_shift_s);
    }
    speech = FitToDuration(std::move(placed), duration);
  } else if (item.condition != StimulusCondition::kVideo) {
    if (!source.sound) throw InputError(item.id, "condition", std::string(ToString(item.condition)) + " needs sound, and the source has none (give audio)");
    speech = FitToDuration(AtStimulusLevel(*source.sound), duration);
  }
  if (speech && !source.markers.empty()) {
    const double r = AudioFaceLink(*speech, source.markers);
    if (std::isfinite(r)) record.link_r = r;
  }
  std::optional<corpus::Audio> sound = speech;
  if (sound && item.snr_db) {
    double achieved = 0, scale = 1;
    sound = AddNoise(*speech, item.noise, *item.snr_db, item.talkers, record.noise_seed, &achieved, &scale);
    record.snr_db_achieved = achieved;
    record.mix_scale = scale;
  }

  // Everything is made in the work folder first, then renamed into the batch folder together.
  const std::string movie_name = item.id + ".mp4";
  WriteStimulusMovie(source.movie, info, work / movie_name, sound ? &*sound : nullptr,
                     item.condition == StimulusCondition::kAudio);
  std::vector<std::string> names = {movie_name};
  if (sound) {
    corpus::WriteWav(work / (item.id + ".wav"), *sound);
    names.push_back(item.id + ".wav");
    record.audio_duration_s = sound->duration_s();
  }
  for (const auto& side : source.side_files) {
    const std::string name = item.id + side.extension().string();
    fs::copy_file(side, work / name, fs::copy_options::overwrite_existing);  // the source may be shared
    names.push_back(name);
  }
  for (const auto& name : names) fs::rename(work / name, batch_dir / name);
  for (const auto& name : names) record.files.push_back(Describe(batch_dir, name));
  record.ok = true;
  return record;
}

std::string FormatStimulusRecord(const StimulusRecord& r) {
  nlohmann::ordered_json j;
  j["id"] = r.id;
  j["row"] = r.row;
  j["status"] = r.ok ? "ok" : "failed";
  if (!r.ok) j["error"] = r.error;
  j["parameters"] = nlohmann::json::parse(r.parameters);
  j["version"] = "viaface 0.1.0";
  j["seeds"] = {{"face", j["parameters"]["seed"]}, {"noise", r.noise_seed}};
  nlohmann::ordered_json files = nlohmann::ordered_json::array();
  for (const auto& f : r.files) files.push_back({{"path", f.path}, {"sha256", f.sha256}, {"bytes", f.bytes}});
  j["files"] = files;
  auto rounded = [](double x, double step) { return std::round(x * (1 / step)) / (1 / step); };
  j["duration_s"] = rounded(r.duration_s, 1e-4);
  j["audio_duration_s"] = rounded(r.audio_duration_s, 1e-4);
  j["snr_db_requested"] = j["parameters"].contains("snr_db") ? j["parameters"]["snr_db"] : nlohmann::ordered_json();
  j["snr_db_achieved"] = r.snr_db_achieved ? nlohmann::ordered_json(rounded(*r.snr_db_achieved, 1e-3)) : nlohmann::ordered_json();
  j["mix_scale"] = rounded(r.mix_scale, 1e-4);
  j["link_r"] = r.link_r ? nlohmann::ordered_json(rounded(*r.link_r, 1e-4)) : nlohmann::ordered_json();
  if (r.audio_shift_s != 0) j["audio_shift_s"] = rounded(r.audio_shift_s, 1e-5);
  return j.dump();
}

std::string FormatConditionsCsv(const std::vector<StimulusRecord>& records) {
  std::string csv = "id,movie,sound,condition,snr_db,noise,text,face,duration_s\n";
  for (const auto& r : records) {
    if (!r.ok) continue;
    const auto p = nlohmann::json::parse(r.parameters);
    std::string movie, sound;
    for (const auto& f : r.files) {
      if (f.path.size() > 4 && f.path.compare(f.path.size() - 4, 4, ".mp4") == 0) movie = f.path;
      if (f.path == r.id + ".wav") sound = f.path;
    }
    char duration[32];
    std::snprintf(duration, sizeof duration, "%.4f", r.duration_s);
    auto text_of = [&](const char* key) { return p.contains(key) ? (p[key].is_string() ? p[key].get<std::string>() : p[key].dump()) : std::string(); };
    csv += QuoteCsvField(r.id) + "," + QuoteCsvField(movie) + "," + QuoteCsvField(sound) + "," + text_of("condition") + "," +
           text_of("snr_db") + "," + text_of("noise") + "," + QuoteCsvField(text_of("text")) + "," + QuoteCsvField(text_of("face")) +
           "," + duration + "\n";
  }
  return csv;
}

StimulusRecord ParseStimulusRecord(const std::string& line, const std::string& place) {
  StimulusRecord r;
  try {
    const auto j = nlohmann::json::parse(line);
    r.id = j.at("id").get<std::string>();
    r.row = j.at("row").get<int>();
    r.ok = j.at("status").get<std::string>() == "ok";
    if (j.contains("error")) r.error = j["error"].get<std::string>();
    r.parameters = j.at("parameters").dump();
    r.noise_seed = j.at("seeds").at("noise").get<std::uint64_t>();
    for (const auto& f : j.at("files")) r.files.push_back({f.at("path").get<std::string>(), f.at("sha256").get<std::string>(), f.at("bytes").get<std::uintmax_t>()});
    r.duration_s = j.at("duration_s").get<double>();
    r.audio_duration_s = j.at("audio_duration_s").get<double>();
    if (!j.at("snr_db_achieved").is_null()) r.snr_db_achieved = j["snr_db_achieved"].get<double>();
    r.mix_scale = j.at("mix_scale").get<double>();
    if (!j.at("link_r").is_null()) r.link_r = j["link_r"].get<double>();
    if (j.contains("audio_shift_s")) r.audio_shift_s = j["audio_shift_s"].get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(place, "", std::string("not a batch record: ") + e.what());
  }
  return r;
}

}  // namespace viaface::synth
