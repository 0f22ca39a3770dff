// Writes a small seed corpus for each fuzz target (SEED_DIR/<target>/…) with the project's own
// writers, so no third-party file is needed or committed. Run by tools/fuzz.sh.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <utility>
#include <string>
#include <vector>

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

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_fuzz_seeds SEED_DIR\n");
    return 2;
  }
  const fs::path root = argv[1];
  for (const char* target : {"textgrid", "lab", "labels_json", "wav", "c3d"}) fs::create_directories(root / target);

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
  return 0;
}
