// Changes the sampling rate of speech (e.g. 44.1 kHz recordings → the corpus rate, or 16 kHz →
// the 10 kHz of the acoustic analysis) with FFmpeg's libswresample.
#pragma once

#include "viaface/corpus/audio.h"

namespace viaface::corpus {

/// The audio at rate_hz (> 0): about samples · rate_hz / audio.rate_hz samples (libswresample's
/// default windowed-sinc filter, with its delay compensated and its tail flushed, so the output
/// is aligned in time with the input). The same rate returns a copy. Throws InputError when
/// libswresample fails; aborts if rate_hz ≤ 0 or audio.rate_hz ≤ 0.
Audio ResampleAudio(const Audio& audio, int rate_hz);

}  // namespace viaface::corpus
