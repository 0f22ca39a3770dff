// Internal to `say`: the via points of every chunk as one sequence on the movie's clock (each
// chunk's spline window is cut from it), and that sequence as the .vpt side file.
#pragma once

#include <string>
#include <vector>

#include "viaface/codex/codex.h"
#include "viaface/codex/via_points.h"

namespace viaface::synth::detail {

// The via points of every chunk, concatenated on the movie's clock, in small form: the one
// via-point sequence of the whole movie. Each chunk is sampled from the spline through its own
// points plus kViaMargin points of each neighbour, so the movie follows the spline through the
// whole sequence (a minimum-jerk spline's response to a distant via point decays geometrically,
// by about a factor 4 per via point) and the .vpt side file, which holds that sequence, decodes
// to the movie's motion; a chunk's face need not stop dead at its last via point either.
constexpr int kViaMargin = 8;

class ViaSequence {
 public:
  explicit ViaSequence(bool keep_all) : keep_all_(keep_all) {}

  /// Appends a chunk's points. A chunk ends and the next begins at rest, at nearly the same
  /// instant (within half a frame, where the chunk's frame count rounded its duration): the
  /// earlier chunk's points closer than `min_gap_s` to the next chunk's first are dropped, since
  /// two rest values a few ms apart would make the spline through both swing.
  void Append(const codex::ViaPointArrays& via, double min_gap_s);

  /// The points from kViaMargin before the first at or after t0 to kViaMargin after the last
  /// at or before t1. Forgets what lies before that window unless every point is kept.
  codex::ViaPointArrays Window(double t0, double t1);

  const std::vector<double>& times() const { return times_; }
  const std::vector<double>& values() const { return values_; }  // row-major, channels() per time
  int channels() const { return channels_; }

 private:
  bool keep_all_;
  std::vector<double> times_, values_;
  int channels_ = 0;
};

// The .vpt stream of the concatenated via points. Its header names the codex's channels (the
// codex's face model or marker set, not a retargeted face), so `viaface animate --viapoints`
// renders it with the face it belongs to. Ticks: 4 × the frame rate (a via point moves by at
// most 2 ms at 60 fps; at 1 × the frame rate, rounding the times cost 0.31 mm RMS against the
// movie's markers on the test sentence, at 4 × 0.12 mm, for 2 more bits per array), doubled until
// no two via points share a tick, up to 64 ×; beyond that the later of two on one tick is dropped.
std::string EncodeSayViaPoints(const ViaSequence& log, const codex::Codex& codex, double fps, double duration_s);

}  // namespace viaface::synth::detail
