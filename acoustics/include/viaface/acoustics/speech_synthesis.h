// Speech from parameters: excitation (pulses at F0 when voiced, noise when not, mixed at voiced
// fricatives), LSPs interpolated between frames and converted per sub-frame, the all-pole
// filter, de-emphasis, gain from the predicted log RMS; and an F0 contour when none is measured.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "viaface/corpus/audio.h"

namespace viaface::acoustics {

struct SynthesisOptions {
  int output_rate_hz = 16000;     // the movie's audio rate
  int synthesis_rate_hz = 10000;  // the filter runs at the analysis rate, then resampled
  double pre_emphasis = 0.97;     // undone by de-emphasis (0: none)
  double subframe_s = 0.005;      // LSPs interpolated and converted every subframe
  double min_lsp_gap = 0.01;      // rad
  /// Corner of a 2nd-order Butterworth high-pass after the de-emphasis (0: none). De-emphasis
  /// multiplies the power below ~100 Hz by up to 1/(1 − k)² ≈ 1100, where the all-pole fit of
  /// pre-emphasised speech is least accurate; left in, that rumble takes the RMS the gain allows.
  double high_pass_hz = 50.0;
  std::uint64_t noise_seed = 1;  // deterministic noise (std::mt19937_64, own Box–Muller)
};

/// Per frame excitation control. voicing in [0, 1]: 1 pulses only, 0 noise only, between: mixed
/// (voiced fricatives).
struct ExcitationTrack {
  double frame_rate_hz = 60.0, start_time_s = 0.0;
  std::vector<double> f0_hz;  // > 0 where voicing > 0
  std::vector<double> voicing;
};

/// frames F × (p + 1) as SpeechParameters::frames ([LSP…, log RMS]), at the excitation's frame
/// rate; the result lasts F / frame_rate_hz seconds at output_rate_hz, sample 0 at the time of
/// frame 0 (frame f at f / frame_rate_hz), so a resynthesis lines up with the analysed audio.
/// The gain makes the RMS of the output (after de-emphasis and the high-pass), over a stretch
/// of constant parameters, exp(log RMS): it is computed from the filter chain's frequency
/// response and the excitation's spectrum (docs/acoustics.md). The excitation track must have F
/// entries. Out-of-range parameters (NaN, LSPs out of order, huge gains) are stabilised, never
/// NaN or unstable: LSPs through StabiliseLsp, NaN log RMS as silence (−12), log RMS clamped to
/// [−30, 0], NaN voicing as 0, F0 ≤ 0 or NaN as unvoiced, F0 clamped to [30, 1000] Hz; the
/// output is soft-limited: unchanged up to 0.9 in magnitude, compressed smoothly above (0.9 +
/// 0.1 u / (1 + u), u the excess in units of 0.1), so it stays inside (−1, 1) without a hard clip. Throws InputError for inconsistent sizes or options.
corpus::Audio SynthesiseSpeech(const Eigen::MatrixXd& frames, const ExcitationTrack& excitation,
                               const SynthesisOptions& options = {});

/// All-pole filtering y[n] = (g x[n] − Σ a_k y[n−k]) / a_0 (a_0 is 1 for LspToLpc's output),
/// with state carried in *memory (y[n−1] … y[n−p]; resized to p with zeros if its size differs;
/// null: zero state). input and output may be the same array.
void AllPoleFilter(const Eigen::VectorXd& lpc, double gain, const float* input, float* output, int count,
                   std::vector<double>* memory);

/// A declination-plus-accent F0 contour in the spirit of Fujisaki (1984): a phrase component
/// (log F0 declining from the phrase start) plus accent commands on stressed / accented
/// syllables, from a base F0 and ranges (corpus statistics when available).
struct ContourOptions {
  double base_f0_hz = 200.0;        // the speaker's base (slt: ≈ 170–200 Hz)
  double phrase_amplitude = 0.5;    // Ap
  double accent_amplitude = 0.3;    // Aa
  double alpha = 3.0, beta = 20.0;  // phrase and accent control-mechanism constants (1/s)
  double accent_ceiling = 0.9;      // γ, the accent response's ceiling (Fujisaki & Hirose 1984)
};
struct AccentCommand {
  double start_s = 0, end_s = 0;
};
/// f0 per frame (Hz), frame f at start + f / rate; phrase commands at each phrase start:
///   ln F0(t) = ln Fb + Ap Σ_i Gp(t − T0_i) + Aa Σ_j [Ga(t − T1_j) − Ga(t − T2_j)],
///   Gp(t) = α² t e^(−αt), Ga(t) = min(1 − (1 + βt) e^(−βt), γ) for t ≥ 0, both 0 before
/// (Fujisaki & Hirose 1984). NaN command times are ignored; an accent with end < start is
/// taken with its ends swapped. Throws InputError for base_f0_hz or frame_rate_hz not > 0.
std::vector<double> FujisakiContour(int frame_count, double frame_rate_hz, double start_time_s,
                                    const std::vector<double>& phrase_starts_s,
                                    const std::vector<AccentCommand>& accents, const ContourOptions& options = {});

}  // namespace viaface::acoustics
