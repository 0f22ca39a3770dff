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
  int output_rate_hz = 16000;    // the movie's audio rate
  int synthesis_rate_hz = 10000; // the filter runs at the analysis rate, then resampled
  double pre_emphasis = 0.97;    // undone by de-emphasis
  double subframe_s = 0.005;     // LSPs interpolated and converted every subframe
  double min_lsp_gap = 0.01;
  std::uint64_t noise_seed = 1;  // deterministic noise
};

/// Per frame excitation control. voicing in [0, 1]: 1 pulses only, 0 noise only, between: mixed
/// (voiced fricatives).
struct ExcitationTrack {
  double frame_rate_hz = 60.0, start_time_s = 0.0;
  std::vector<double> f0_hz;     // > 0 where voicing > 0
  std::vector<double> voicing;
};

/// frames F × (p + 1) as SpeechParameters::frames ([LSP…, log RMS]); the result lasts
/// F / frame_rate_hz seconds at output_rate_hz. Out-of-range parameters (NaN, LSPs out of order,
/// huge gains) are stabilised, never NaN or unstable.
corpus::Audio SynthesiseSpeech(const Eigen::MatrixXd& frames, const ExcitationTrack& excitation,
                               const SynthesisOptions& options = {});

/// All-pole filtering y[n] = g x[n] − Σ a_k y[n−k] with state carried in *memory (size p).
void AllPoleFilter(const Eigen::VectorXd& lpc, double gain, const float* input, float* output, int count,
                   std::vector<double>* memory);

/// A declination-plus-accent F0 contour in the spirit of Fujisaki (1984): a phrase component
/// (log F0 declining from the phrase start) plus accent commands on stressed / accented
/// syllables, from a base F0 and ranges (corpus statistics when available).
struct ContourOptions {
  double base_f0_hz = 200.0;       // the speaker's base (slt: ≈ 170–200 Hz)
  double phrase_amplitude = 0.5;   // Ap
  double accent_amplitude = 0.3;   // Aa
  double alpha = 3.0, beta = 20.0; // phrase and accent control-mechanism constants (1/s)
};
struct AccentCommand {
  double start_s = 0, end_s = 0;
};
/// f0 per frame (Hz), frame f at start + f / rate; phrase commands at each phrase start.
std::vector<double> FujisakiContour(int frame_count, double frame_rate_hz, double start_time_s,
                                    const std::vector<double>& phrase_starts_s,
                                    const std::vector<AccentCommand>& accents, const ContourOptions& options = {});

}  // namespace viaface::acoustics
