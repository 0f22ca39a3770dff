// Encode-only throughput of the movie writer, for the coordinator's benchmark runs.
#pragma once

#include "viaface/render/movie_writer.h"

namespace viaface::render {

/// Encodes `frames` synthetic frames (a moving colour bar over a gradient, options.width ×
/// options.height; plus a tone if options.audio_rate_hz > 0) to a temporary .mp4 (or .mkv for
/// PCM audio), which is then removed. Returns frames per second of wall time, from opening the
/// writer to the end of Finish.
double BenchmarkEncode(const MovieOptions& options, int frames);

}  // namespace viaface::render
