#include "viaface/corpus/mocha_ema.h"

#include <cmath>
#include <fstream>
#include <limits>

#include "delimited_text.h"
#include "viaface/base/error.h"

namespace viaface::corpus {
namespace {

using detail::Line;
using detail::ParseFinite;
using detail::Quoted;
using detail::SplitWords;

constexpr int kCoils = 10;
constexpr double kUnitToMm = 0.01;  // the file holds hundredths of a millimetre
constexpr double kNominalRateHz = 500.0;

// Column (0-based, after time and flag) of coil c's x and y. The 20 values come in four blocks
// of five: x of coils 0–4, y of coils 0–4, x of coils 5–9, y of coils 5–9 (mocha_ema.h).
int XColumn(int coil) { return coil < 5 ? coil : coil + 5; }
int YColumn(int coil) { return coil < 5 ? coil + 5 : coil + 10; }

}  // namespace

MochaEma ReadMochaEma(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code error;
  if (!std::filesystem::exists(path, error)) throw InputError(file, "", "no such file");
  if (std::filesystem::is_directory(path, error)) throw InputError(file, "", "is a folder, not an .ema file");
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw InputError(file, "", "cannot open for reading");

  MochaEma out;
  std::vector<double> times, values;
  std::vector<int> row_lines;
  int line_number = 0;
  for (std::string line; std::getline(stream, line);) {
    ++line_number;
    const auto words = SplitWords(line);
    if (words.empty()) continue;
    if (words.size() != 2 + 2 * kCoils) {
      throw InputError(file, Line(line_number), "row has " + std::to_string(words.size()) +
                                                    " numbers, expected 22 (time, flag, 10 coils × x y)");
    }
    double number[2 + 2 * kCoils];
    for (size_t i = 0; i < words.size(); ++i) {
      if (!ParseFinite(words[i], number[i])) {
        throw InputError(file, Line(line_number) + ", field " + std::to_string(i + 1), Quoted(words[i]) + " is not a finite number");
      }
    }
    const int flag = static_cast<int>(number[1]);
    times.push_back(number[0]);
    row_lines.push_back(line_number);
    out.flags.push_back(flag);
    for (int coil = 0; coil < kCoils; ++coil) {
      const bool valid = flag == 1;
      const double nan = std::numeric_limits<double>::quiet_NaN();
      values.push_back(valid ? number[2 + XColumn(coil)] * kUnitToMm : nan);
      values.push_back(valid ? number[2 + YColumn(coil)] * kUnitToMm : nan);
      values.push_back(valid ? 0.0 : nan);
    }
  }
  if (stream.bad()) throw InputError(file, Line(line_number), "read error");
  if (times.empty()) throw InputError(file, "", "no samples");
  const double declared = times.size() == 1 ? kNominalRateHz : 0.0;
  double rate_hz = detail::UniformRateHz(times, row_lines, file, declared, row_lines.front());
  // Times are printed to 1 µs, so a 500 Hz file measures as 500 within rounding: keep it exact.
  if (std::abs(rate_hz - kNominalRateHz) < 1e-3 * kNominalRateHz) rate_hz = kNominalRateHz;

  MarkerTrack& track = out.track;
  track.rate_hz = rate_hz;
  track.start_time_s = times.front();
  for (int coil = 0; coil < kCoils; ++coil) {
    const std::string name(kMochaCoilNames[coil]);
    track.markers.push_back({name, IsMochaReferenceCoil(coil) ? MarkerRole::kHead : MarkerRole::kFace});
  }
  track.positions = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      values.data(), static_cast<Eigen::Index>(times.size()), 3 * kCoils);
  return out;
}

}  // namespace viaface::corpus
