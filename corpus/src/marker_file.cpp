#include "viaface/corpus/marker_file.h"

#include <algorithm>
#include <cctype>
#include <fstream>

#include "viaface/base/error.h"
#include "viaface/corpus/c3d.h"
#include "viaface/corpus/marker_csv.h"
#include "viaface/corpus/mocha_ema.h"
#include "viaface/corpus/qualisys_tsv.h"

namespace viaface::corpus {
namespace {

std::string LowerExtension(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension;
}

}  // namespace

std::string_view ToString(MarkerFileFormat format) {
  switch (format) {
    case MarkerFileFormat::kCsv: return "csv";
    case MarkerFileFormat::kTsv: return "tsv";
    case MarkerFileFormat::kQualisysTsv: return "qualisys-tsv";
    case MarkerFileFormat::kC3d: return "c3d";
    case MarkerFileFormat::kMochaEma: return "mocha-ema";
  }
  return "csv";
}

MarkerFileFormat DetectMarkerFileFormat(const std::filesystem::path& path) {
  {
    std::ifstream stream(path, std::ios::binary);
    char head[2] = {0, 0};
    // A C3D file opens with the parameter block number (≥ 2) and the key 0x50 ('P'). A block
    // number below 32 that is not a tab or line end keeps a text file starting "xP" from matching.
    if (stream.read(head, 2) && head[1] == 0x50 && head[0] >= 2 && head[0] < 32 && head[0] != '\t' && head[0] != '\n' &&
        head[0] != '\r') {
      return MarkerFileFormat::kC3d;
    }
  }
  if (LooksLikeQualisysTsv(path)) return MarkerFileFormat::kQualisysTsv;
  const std::string extension = LowerExtension(path);
  if (extension == ".c3d") return MarkerFileFormat::kC3d;
  if (extension == ".ema") return MarkerFileFormat::kMochaEma;
  if (extension == ".tsv") return MarkerFileFormat::kTsv;
  return MarkerFileFormat::kCsv;
}

MarkerTrack ReadMarkerFile(const std::filesystem::path& path, const MarkerFileOptions& options) {
  switch (DetectMarkerFileFormat(path)) {
    case MarkerFileFormat::kC3d: return ReadC3d(path, {.head_markers = options.head_markers});
    case MarkerFileFormat::kQualisysTsv:
      return ReadQualisysTsv(path, {.head_markers = options.head_markers, .zero_is_gap = options.qualisys_zero_is_gap});
    case MarkerFileFormat::kMochaEma: {
      MarkerTrack track = ReadMochaEma(path).track;
      for (const auto& name : options.head_markers) {
        const int index = track.IndexOf(name);
        if (index < 0) throw InputError(path.string(), "", "head marker '" + name + "' is not a MOCHA coil name");
        track.markers[index].role = MarkerRole::kHead;
      }
      return track;
    }
    case MarkerFileFormat::kCsv:
    case MarkerFileFormat::kTsv: return ReadMarkerCsv(path, {.head_markers = options.head_markers});
  }
  return ReadMarkerCsv(path, {.head_markers = options.head_markers});
}

void WriteMarkerFile(const std::filesystem::path& path, const MarkerTrack& track) {
  if (LowerExtension(path) == ".c3d") {
    WriteC3d(path, track);
  } else {
    WriteMarkerCsv(path, track);
  }
}

}  // namespace viaface::corpus
