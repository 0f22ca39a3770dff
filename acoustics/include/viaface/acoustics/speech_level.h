// Active speech level (ITU-T P.56 method B, the speech voltmeter of the ITU-T G.191 STL's sv56):
// the level of speech over the time it is active, so that pauses do not lower it.
#pragma once

#include <span>

namespace viaface::acoustics {

/// Levels in dB re the mean square of a full-scale (amplitude 1) square wave, i.e. 10 log10 of
/// a mean square: a sine of amplitude A measures 20 log10(A / √2) (−3.01 dB at full scale).
struct SpeechLevel {
  double active_level_db = 0.0;     // 10 log10(Σ x² / active samples) (P.56's "active speech level")
  double long_term_level_db = 0.0;  // 10 log10(Σ x² / all samples)
  double activity = 0.0;            // active fraction, 0–1 (P.56 "activity factor")
};

/// ITU-T P.56 (12/2011) method B (its Annex B). The envelope is |x| smoothed twice by the one-pole filter
/// y[n] = g y[n−1] + (1 − g) u[n], g = exp(−1 / (fs · 0.03 s)); it is compared with the
/// thresholds c_j = 2^j, j = −15 … 0 (those of a 16-bit meter, in float full scale; extended
/// upwards to the first power of two above the peak when samples exceed 1), each with a hangover
/// of 0.2 s: a sample counts as active at c_j when the envelope is ≥ c_j or was within the last
/// round(0.2 fs) samples. With a_j such counts and s = Σ x², A_j = 10 log10(s / a_j) and
/// C_j = 20 log10(c_j); the active level is where A_j − C_j falls to the margin M = 15.9 dB,
/// found by linear interpolation of (A, A − C) between the last threshold above M and the first
/// at or below it (the exact root of the linear interpolant, as S. Voran's svp56 (NTIA/ITS)
/// does, rather than sv56's bin_interp, a bisection on the same segment that stops once A − C
/// is within 0.5 dB of M: the two agree within that tolerance, and the root has none). The
/// activity is 10^((long-term − active) / 10). No DC removal and no filtering: sv56 does neither.
/// rate_hz: the sample rate (Hz), > 0. Throws InputError for an empty or non-finite input, a
/// non-positive rate, and "no active speech" when the signal is silent, too quiet for the lowest
/// threshold (active level below about −74 dB, P.56's floor for 16 bits) or never crosses M.
SpeechLevel ActiveSpeechLevel(std::span<const float> samples, double rate_hz);

}  // namespace viaface::acoustics
