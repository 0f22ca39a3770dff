// Writes a small seed corpus for each fuzz target (SEED_DIR/<target>/…) with the project's own
// writers, so no third-party file is needed or committed. Run by tools/fuzz.sh.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <utility>
#include <string>
#include <vector>

#include "viaface/codex/codex_file.h"
#include "viaface/codex/viapoint_stream.h"
#include "viaface/corpus/audio.h"
#include "viaface/corpus/c3d.h"
#include "viaface/corpus/htk_lab.h"
#include "viaface/corpus/labels_json.h"
#include "viaface/corpus/textgrid.h"

namespace fs = std::filesystem;
using namespace viaface::corpus;

namespace {

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

Labels ExampleLabels() {
  Labels labels;
  labels.end_s = 1.5;
  labels.tiers.push_back({"phones", {{0, 0.4, "sil"}, {0.4, 0.95, "a\"b"}, {0.95, 1.5, "桃"}}});
  labels.tiers.push_back({"words", {{0, 1.5, "two words"}}});
  return labels;
}

void WriteBytes(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  WriteBytes(path, std::string(bytes.begin(), bytes.end()));
}

/// A small codex: a marker basis of 3 channels without a map and without a corpus seed, or a
/// coefficient basis with a map, head motion and a seed.
viaface::codex::Codex SeedCodex(int channels, bool head_motion) {
  namespace codex = viaface::codex;
  codex::CodexContents c;
  c.phones = {"pau", "b", "aa", "N"};
  c.channels.basis = channels == 3 ? codex::ChannelBasis::kMarkers : codex::ChannelBasis::kFaceCoefficients;
  c.channels.model_name = "seed";
  for (int k = 0; k < channels; ++k) c.channels.channel_names.push_back("c" + std::to_string(k + 1));
  c.channels.marker_names = {"LIP_LOWER"};
  if (channels != 3) {
    c.channels.output_map = Eigen::MatrixXd::Constant(3, channels, 0.5);
    c.channels.output_offset = Eigen::Vector3d(0, -30, 90);
  }
  c.channels.neutral_markers = Eigen::Vector3d(0, -31, 91);
  codex::CodexUtterance u;
  u.id = "u1";
  u.text = "seed \"quoted\" 桃";
  u.phones = {{0, 10.0, 10.1}, {1, 10.1, 10.25}, {2, 10.25, 10.5}, {3, 10.5, 10.6}, {0, 10.6, 10.8}};
  u.via.times = {10.0, 10.2, 10.4, 10.8};
  u.via.positions = Eigen::MatrixXd::Random(4, channels);
  c.utterances.push_back(u);
  u.id = "u2";
  u.phones = {{0, 0.0, 0.2}, {2, 0.2, 0.4}};
  u.via.times = {0.0, 0.1, 0.4};
  u.via.positions = Eigen::MatrixXd::Random(3, channels);
  c.utterances.push_back(u);
  if (head_motion) c.head_motion.pose = Eigen::MatrixXd::Random(3, 6);
  c.provenance.corpus_kind = "simulated";
  if (head_motion) c.provenance.corpus_seed = 7;
  return codex::Codex::FromContents(std::move(c));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_fuzz_seeds SEED_DIR\n");
    return 2;
  }
  const fs::path root = argv[1];
  for (const char* target : {"textgrid", "lab", "labels_json", "wav", "c3d", "vpt", "codex"}) {
    fs::create_directories(root / target);
  }

  const Labels labels = ExampleLabels();
  WriteBytes(root / "textgrid" / "long.TextGrid", FormatTextGrid(labels));
  WriteBytes(root / "textgrid" / "short.TextGrid", FormatTextGrid(labels, {.short_form = true}));
  WriteBytes(root / "textgrid" / "point.TextGrid",
             "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n0\n1\n<exists>\n1\n\"TextTier\"\n\"t\"\n0\n1\n1\n"
             "0.5\n\"H*\"\n");
  WriteBytes(root / "lab" / "seconds.lab", "0 0.25 sil\n0.25 0.28 breath\n0.28 0.35 dh\n");
  WriteBytes(root / "lab" / "htk.lab", "0 2500000 sil\n2500000 2800000 b -53.2\n");
  WriteBytes(root / "labels_json" / "labels.json", FormatLabelsJson(labels));

  Audio audio;
  audio.rate_hz = 16000;
  for (int i = 0; i < 64; ++i) audio.samples.push_back(static_cast<float>(0.5 * std::sin(0.3 * i)));
  WriteWav(root / "wav" / "mono16.wav", audio);
  WriteFlac(root / "wav" / "mono16.flac", audio);

  MarkerTrack track;
  track.rate_hz = 60.0;
  track.markers = {{"LIP_UPPER", MarkerRole::kFace}, {"HEAD_L", MarkerRole::kHead}};
  track.positions.resize(4, 6);
  for (int f = 0; f < 4; ++f) {
    for (int c = 0; c < 6; ++c) track.positions(f, c) = 10.0 * c + f;
  }
  track.positions.block(2, 0, 1, 3).setConstant(std::numeric_limits<double>::quiet_NaN());  // a gap
  for (const auto& [name, scale] : {std::pair{"float.c3d", -0.1}, std::pair{"integer.c3d", 0.05}}) {
    const std::vector<std::uint8_t> bytes = EncodeC3d(track, {.scale = scale});
    WriteBytes(root / "c3d" / name, std::string(bytes.begin(), bytes.end()));
  }

  // .vpt: a marker stream with small and extreme values, a coefficient stream, an empty one.
  namespace codex = viaface::codex;
  codex::ViaPointStream vpt;
  vpt.header.model_name = "builtin";
  vpt.header.model_fingerprint = "sha256:00ff";
  vpt.header.channel_names = {"LIP_UPPER.x", "LIP_UPPER.y", "LIP_UPPER.z"};
  vpt.header.duration_s = 2.0;
  vpt.header.quantiser_steps = Eigen::Vector3d(0.1, 0.2, 0.5);
  vpt.ticks = {0, 9, 30, 31, 120};
  vpt.values.resize(5, 3);
  vpt.values << 10, -20, 300, 12, -18, 290, 12, -25, 310, 5, 0, 0, -1, codex::kMaxQuantisedValue, -(1 << 20);
  auto write_vpt = [&](const char* name, const codex::ViaPointStream& stream) {
    const std::vector<std::uint8_t> bytes = codex::EncodeViaPointStream(stream);
    WriteBytes(root / "vpt" / name, std::string(bytes.begin(), bytes.end()));
  };
  write_vpt("markers.vpt", vpt);
  codex::ViaPointStream coefficients;
  coefficients.header.basis = codex::ChannelBasis::kFaceCoefficients;
  coefficients.header.channel_names = {"c1", "c2"};
  coefficients.header.tick_rate_hz = 1000.0;
  coefficients.header.start_time_s = 1.5;
  coefficients.header.duration_s = 0.5;
  coefficients.header.quantiser_steps = Eigen::Vector2d(0.01, 0.02);
  coefficients.values.resize(40, 2);
  for (int i = 0; i < 40; ++i) {
    coefficients.ticks.push_back(12 * i + i % 3);
    coefficients.values(i, 0) = static_cast<std::int64_t>(100 * std::sin(0.4 * i));
    coefficients.values(i, 1) = static_cast<std::int64_t>(60 * std::cos(0.3 * i));
  }
  write_vpt("coefficients.vpt", coefficients);
  codex::ViaPointStream empty = coefficients;
  empty.ticks.clear();
  empty.values.resize(0, 2);
  write_vpt("empty.vpt", empty);

  WriteBytes(root / "codex" / "markers.codex", codex::EncodeCodex(SeedCodex(3, false)));
  WriteBytes(root / "codex" / "coefficients.codex", codex::EncodeCodex(SeedCodex(2, true)));
  return 0;
}
