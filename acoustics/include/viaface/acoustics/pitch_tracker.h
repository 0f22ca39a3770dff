// F0 and voicing per frame: YIN (de Cheveigné & Kawahara 2002) candidates smoothed by dynamic
// programming over frames (a Viterbi path that penalises octave jumps and voicing flips).
#pragma once

#include <vector>

#include "viaface/corpus/audio.h"

namespace viaface::acoustics {

/// The smoothing costs are in units of voicing_threshold: a voiced candidate whose YIN dip d′
/// (the cumulative mean normalised difference at its lag) equals it costs 1 in its frame, as does
/// the unvoiced state; a dip of 0 (perfectly periodic) costs 0. Two thresholds, because they do
/// different jobs: yin_threshold picks among the dips of one frame (YIN's step 4: the first dip
/// under it is the period, not its multiples), voicing_threshold weighs voiced against unvoiced.
/// Vowels of real and flite speech have d′ ≈ 0.05–0.2 under a 40 ms window (F0 changes within
/// it), fricatives and noise 0.5–1, so 0.35 sits between them.
struct PitchOptions {
  double min_f0_hz = 60.0, max_f0_hz = 400.0;
  double frame_rate_hz = 60.0;      // one value per frame, frame f centred at start + f / rate
  double start_time_s = 0.0;
  double window_s = 0.04;           // YIN integration window (≥ 2 periods of min_f0 is ideal)
  double yin_threshold = 0.15;      // YIN's absolute threshold on d′ (choice of period)
  double voicing_threshold = 0.35;  // d′ at which voiced and unvoiced cost the same
  double silence_db = -50.0;        // frames below this RMS (dBFS) are unvoiced
  double octave_jump_cost = 2.0;    // per octave of F0 change between consecutive voiced frames
  double voicing_flip_cost = 1.0;   // per change voiced ↔ unvoiced
  double candidate_cost = 0.5;      // per octave away from YIN's own pick (the first dip under the
                                    // threshold, else the deepest): keeps subharmonics at bay
  int candidates = 4;               // deepest dips kept per frame (besides the unvoiced state)
};

struct PitchTrack {
  double frame_rate_hz = 60.0, start_time_s = 0.0;
  std::vector<double> f0_hz;        // 0 where unvoiced
  std::vector<bool> voiced;
  std::vector<double> periodicity;  // 1 − YIN dip value, in [0, 1] (of the best dip when unvoiced)
};

/// frame_count frames. Deterministic; any sample rate ≥ 8 kHz (aborts below, or on options out
/// of range: 0 < min_f0 < max_f0, window and rates positive). Samples beyond the ends of the
/// audio count as zeros, so frames outside it are unvoiced.
PitchTrack TrackPitch(const corpus::Audio& audio, int frame_count, const PitchOptions& options = {});

}  // namespace viaface::acoustics
