// Small synthetic corpora built in scratch folders, for the manifest, check, stats and import
// tests: each test starts from a valid one-utterance corpus and breaks one thing.
#pragma once

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "viaface/corpus/audio.h"
#include "viaface/corpus/corpus_manifest.h"
#include "viaface/corpus/labels.h"
#include "viaface/corpus/marker_csv.h"

namespace viaface::testing {

/// A 1 s utterance "this": 4 face markers moving smoothly and 3 head markers (a rigid,
/// non-collinear triangle), 60 Hz; 16 kHz audio; phone labels sil dh ih s sil.
struct FixtureUtterance {
  std::string id = "u01";
  std::string text = "this";
  corpus::MarkerTrack track;
  corpus::Audio audio;
  corpus::Labels labels;
  std::string labels_name = "u01.lab";
};

inline corpus::MarkerTrack FixtureTrack(int frames = 60, double rate_hz = 60.0) {
  corpus::MarkerTrack track;
  track.rate_hz = rate_hz;
  const char* face[] = {"LIP_UPPER", "LIP_LOWER", "MOUTH_L", "MOUTH_R"};
  for (const char* name : face) track.markers.push_back({name, corpus::MarkerRole::kFace});
  const char* head[] = {"HEAD_L", "HEAD_R", "HEAD_F"};
  for (const char* name : head) track.markers.push_back({name, corpus::MarkerRole::kHead});
  track.positions.resize(frames, 3 * 7);
  for (int f = 0; f < frames; ++f) {
    const double t = f / rate_hz;
    for (int m = 0; m < 4; ++m) {
      track.SetPosition(f, m, Eigen::Vector3d(10.0 * m + 2.0 * std::sin(6.0 * t + m), -30.0 + 3.0 * std::cos(5.0 * t), 90.0));
    }
    track.SetPosition(f, 4, Eigen::Vector3d(-70, 40, 0));
    track.SetPosition(f, 5, Eigen::Vector3d(70, 40, 0));
    track.SetPosition(f, 6, Eigen::Vector3d(0, 80, 60));
  }
  return track;
}

inline corpus::Labels PhoneLabels(const std::vector<std::pair<std::string, double>>& phones_with_ends) {
  corpus::Labels labels;
  corpus::LabelTier tier{"phones", {}};
  double start = 0;
  for (const auto& [phone, end] : phones_with_ends) {
    tier.labels.push_back({start, end, phone});
    start = end;
  }
  labels.end_s = start;
  labels.tiers.push_back(tier);
  return labels;
}

inline FixtureUtterance DefaultUtterance(const std::string& id = "u01") {
  FixtureUtterance u;
  u.id = id;
  u.labels_name = id + ".lab";
  u.track = FixtureTrack();
  u.audio.rate_hz = 16000;
  u.audio.samples.resize(16000);
  for (size_t i = 0; i < u.audio.samples.size(); ++i) u.audio.samples[i] = 0.3f * std::sin(2 * M_PI * 220.0 * i / 16000.0);
  u.labels = PhoneLabels({{"sil", 0.2}, {"dh", 0.3}, {"ih", 0.4}, {"s", 0.6}, {"sil", 1.0}});
  return u;
}

inline corpus::CorpusManifest FixtureManifest() {
  corpus::CorpusManifest manifest;
  manifest.speaker = "test";
  manifest.language = "en";
  manifest.markers = FixtureTrack(1).markers;
  manifest.marker_rate_hz = 60;
  manifest.audio_rate_hz = 16000;
  manifest.provenance.kind = corpus::ProvenanceKind::kSimulated;
  manifest.provenance.generator = "corpus_test";
  manifest.provenance.version = "1";
  manifest.provenance.seed = 7;
  return manifest;
}

/// Writes the utterances (markers/ID.csv, audio/ID.wav, labels/NAME) and the manifest into dir.
inline void WriteFixtureCorpus(const std::filesystem::path& dir, const std::vector<FixtureUtterance>& utterances,
                               corpus::CorpusManifest manifest = FixtureManifest()) {
  std::filesystem::create_directories(dir / "markers");
  std::filesystem::create_directories(dir / "audio");
  std::filesystem::create_directories(dir / "labels");
  for (const FixtureUtterance& u : utterances) {
    corpus::UtteranceEntry entry;
    entry.id = u.id;
    entry.text = u.text;
    entry.files.markers = std::filesystem::path("markers") / (u.id + ".csv");
    entry.files.audio = std::filesystem::path("audio") / (u.id + ".wav");
    entry.files.labels = std::filesystem::path("labels") / u.labels_name;
    corpus::WriteMarkerCsv(dir / entry.files.markers, u.track);
    corpus::WriteWav(dir / entry.files.audio, u.audio);
    corpus::WriteLabels(dir / entry.files.labels, u.labels);
    manifest.utterances.push_back(entry);
  }
  corpus::WriteCorpusManifest(dir, manifest);
}

}  // namespace viaface::testing
