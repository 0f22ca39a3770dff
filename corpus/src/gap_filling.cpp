#include "viaface/corpus/gap_filling.h"

#include <cassert>
#include <cmath>

namespace viaface::corpus {
namespace {

// Cubic Hermite basis on s ∈ [0, 1] between p0 (tangent m0) and p1 (tangent m1), tangents in
// units per frame scaled by the interval length h (frames).
Eigen::Vector3d Hermite(const Eigen::Vector3d& p0, const Eigen::Vector3d& m0, const Eigen::Vector3d& p1,
                        const Eigen::Vector3d& m1, double h, double s) {
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * h * m0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * h * m1;
}

}  // namespace

std::vector<bool> UsableFrames(const MarkerTrack& track) {
  const std::vector<int> face = track.IndicesWithRole(MarkerRole::kFace);
  std::vector<bool> usable(track.frame_count(), true);
  for (int f = 0; f < track.frame_count(); ++f) {
    for (int m : face) {
      if (!track.IsPresent(f, m)) {
        usable[f] = false;
        break;
      }
    }
  }
  return usable;
}

GapFillingResult FillShortGaps(const MarkerTrack& track, double max_gap_s) {
  assert(max_gap_s >= 0 && "FillShortGaps: max_gap_s must be >= 0");
  GapFillingResult result;
  result.track = track;
  const int frames = track.frame_count();
  const int markers = track.marker_count();
  result.filled.setConstant(frames, markers, false);
  // A small epsilon so that 0.1 s at 60 Hz allows 6 frames despite rounding.
  const int max_frames = static_cast<int>(std::floor(max_gap_s * track.rate_hz + 1e-9));

  for (int m = 0; m < markers; ++m) {
    int f = 0;
    while (f < frames) {
      if (track.IsPresent(f, m)) {
        ++f;
        continue;
      }
      const int gap_begin = f;
      while (f < frames && !track.IsPresent(f, m)) ++f;
      const int gap_end = f;  // first present frame after the gap, or frames
      const int length = gap_end - gap_begin;
      if (gap_begin == 0 || gap_end == frames || length > max_frames) {
        ++result.remaining_gaps;
        continue;
      }
      const int a = gap_begin - 1, b = gap_end;  // bounding present samples
      const Eigen::Vector3d pa = track.Position(a, m), pb = track.Position(b, m);
      const double h = b - a;
      const Eigen::Vector3d chord = (pb - pa) / h;
      // Tangents (per frame) from the present samples outside the gap: the second-order
      // one-sided difference (3 p0 − 4 p1 + p2) / 2, exact for quadratics, when two neighbours are
      // present; else the mean of the one-sided difference and the chord; else the chord, so a
      // lone sample between gaps gives a straight line.
      auto present = [&](int frame) { return frame >= 0 && frame < frames && track.IsPresent(frame, m); };
      Eigen::Vector3d ma = chord, mb = chord;
      if (present(a - 1) && present(a - 2)) {
        ma = 0.5 * (3 * pa - 4 * track.Position(a - 1, m) + track.Position(a - 2, m));
      } else if (present(a - 1)) {
        ma = 0.5 * ((pa - track.Position(a - 1, m)) + chord);
      }
      if (present(b + 1) && present(b + 2)) {
        mb = -0.5 * (3 * pb - 4 * track.Position(b + 1, m) + track.Position(b + 2, m));
      } else if (present(b + 1)) {
        mb = 0.5 * ((track.Position(b + 1, m) - pb) + chord);
      }
      for (int g = gap_begin; g < gap_end; ++g) {
        result.track.SetPosition(g, m, Hermite(pa, ma, pb, mb, h, (g - a) / h));
        result.filled(g, m) = true;
        ++result.filled_samples;
      }
    }
  }
  result.usable = UsableFrames(result.track);
  return result;
}

}  // namespace viaface::corpus
