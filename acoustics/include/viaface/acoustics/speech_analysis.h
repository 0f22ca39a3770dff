// Speech analysis on frames aligned with the marker samples: resample (10 kHz, the paper's
// rate), pre-emphasise, LPC on windows centred on each frame, LSPs, log RMS energy, F0 and voicing.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "viaface/acoustics/pitch_tracker.h"
#include "viaface/corpus/audio.h"

namespace viaface::acoustics {

struct AnalysisOptions {
  int analysis_rate_hz = 10000;   // audio resampled to this first
  int lpc_order = 12;
  double pre_emphasis = 0.97;
  double window_s = 0.025;        // Hann window centred on each frame time
  double frame_rate_hz = 60.0;    // = the marker rate
  double start_time_s = 0.0;      // frame f at start + f / frame_rate_hz
  double min_lsp_gap = 0.01;      // rad
  double lag_window_hz = 60.0;    // Gaussian lag window of the LPC (LpcAutocorrelation); 0: none
  double log_rms_floor = -12.0;   // natural log of RMS (full scale 1), floor for silence
  PitchOptions pitch;             // frame rate and start are set from the fields above
};

/// Per frame: [LSP_1 … LSP_p, log RMS] (p = lpc_order), F0 and voicing.
struct SpeechParameters {
  double frame_rate_hz = 60.0, start_time_s = 0.0;
  int lpc_order = 12;
  Eigen::MatrixXd frames;        // F × (p + 1): LSPs (rad, increasing, gap ≥ min) then log RMS
  PitchTrack pitch;
  int frame_count() const { return static_cast<int>(frames.rows()); }
};

/// frame_count frames (e.g. the marker track's). Each frame: the window_s samples (at
/// analysis_rate_hz) centred on the frame time, zeros beyond the ends of the audio; LPC of the
/// pre-emphasised frame (LpcAutocorrelation, which applies the Hann window), its LSPs through
/// StabiliseLsp(min_lsp_gap), so every row is a stable filter; log RMS of the un-emphasised
/// frame under the same Hann window, normalised by the window's power (a steady sinusoid of
/// amplitude A gives log(A/√2)), floored at log_rms_floor. Pitch by TrackPitch on the
/// analysis-rate audio (on the original or 8 kHz audio when the analysis rate is below 8 kHz).
/// Throws InputError(name, …) for audio that is empty, shorter than one window, silent
/// throughout (all frames at the floor), clipped (more than 1 % of samples at ±1: the LPC of
/// clipped speech is wrong — the message says so) or holding a NaN or infinite sample (the
/// place names it). Aborts on options out of range (lpc_order ≥ 1, (p + 1) · min_lsp_gap < π).
SpeechParameters AnalyseSpeech(const corpus::Audio& audio, int frame_count, const std::string& name,
                               const AnalysisOptions& options = {});

/// Names of the parameters: "lsp1" … "lspP", "log_rms".
std::vector<std::string> SpeechParameterNames(int lpc_order);

}  // namespace viaface::acoustics
