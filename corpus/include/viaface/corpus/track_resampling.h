// Changes the sampling rate of a marker track (e.g. 60 Hz recording → 25 or 30 fps video) by
// interpolating the trajectories, instead of dropping or repeating frames.
#pragma once

#include "viaface/corpus/marker_track.h"

namespace viaface::corpus {

/// The track at rate_hz (> 0), same start time and duration: round(F · rate_hz / track.rate_hz)
/// frames (at least 1). Each coordinate follows a natural cubic spline through each run of
/// consecutive present samples (so a gap never bends the curve beside it; a run of 2 is a line).
/// A new frame that falls between two samples of which either is missing stays a gap; one that
/// falls on a sample takes it. New frames after the last sample (less than one old frame period)
/// hold the last sample. Aborts if rate_hz ≤ 0.
MarkerTrack ResampleTrack(const MarkerTrack& track, double rate_hz);

}  // namespace viaface::corpus
