// F0 and voicing per frame: YIN (de Cheveigné & Kawahara 2002) candidates smoothed by dynamic
// programming over frames (a Viterbi path that penalises octave jumps and voicing flips).
#pragma once

#include <vector>

#include "viaface/corpus/audio.h"

namespace viaface::acoustics {

struct PitchOptions {
  double min_f0_hz = 60.0, max_f0_hz = 400.0;
  double frame_rate_hz = 60.0;      // one value per frame, frame f centred at start + f / rate
  double start_time_s = 0.0;
  double window_s = 0.04;           // analysis window (≥ 2 periods of min_f0 is ideal)
  double yin_threshold = 0.15;      // cumulative mean normalised difference threshold
  double silence_db = -50.0;        // frames below this RMS (dBFS) are unvoiced
  double octave_jump_cost = 2.0, voicing_flip_cost = 1.0;  // DP smoothing
};

struct PitchTrack {
  double frame_rate_hz = 60.0, start_time_s = 0.0;
  std::vector<double> f0_hz;        // 0 where unvoiced
  std::vector<bool> voiced;
  std::vector<double> periodicity;  // 1 − YIN dip value, in [0, 1]
};

/// frame_count frames. Deterministic; any sample rate ≥ 8 kHz.
PitchTrack TrackPitch(const corpus::Audio& audio, int frame_count, const PitchOptions& options = {});

}  // namespace viaface::acoustics
