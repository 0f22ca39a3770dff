// Noises for speech-in-noise material (white, speech-shaped, multi-talker babble), and speech
// mixed with a noise at a signal-to-noise ratio defined on the P.56 active speech level.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace viaface::acoustics {

/// The RMS of WhiteNoise (expected) and of SpeechShapedNoise (exact): −20 dB re full scale, so
/// that Gaussian peaks (about 5 σ in 10^6 samples) stay inside [−1, 1].
constexpr double kNoiseRms = 0.1;
/// The active level (dB, as ActiveSpeechLevel) to which Babble brings every talker: P.56's
/// customary −26 dB re full scale, which leaves room for the sum of a few talkers.
constexpr double kBabbleTalkerLevelDb = -26.0;

/// `samples` independent Gaussian samples of mean 0 and standard deviation kNoiseRms, the same
/// for the same seed on every standard library: Box–Muller (Box & Muller 1958) on 53-bit
/// uniforms from std::mt19937_64, whose output the standard fixes (std::normal_distribution's
/// algorithm it does not). Only libm's log, sin and cos could make two platforms differ.
std::vector<float> WhiteNoise(std::size_t samples, std::uint64_t seed);

/// Noise with the long-term average spectrum (LTAS) of `speech`: the Welch average (Welch 1967)
/// of |FFT|² over 1024-sample periodic-Hann frames with 50 % overlap, over all the signals
/// together (a signal shorter than a frame is one zero-padded frame; a tail shorter than a
/// frame is left out). Made in one long FFT: Gaussian white noise of length N, the first power of
/// two ≥ max(samples, 1024), is transformed (uniformly random phases, Rayleigh magnitudes), each
/// bin multiplied by √LTAS at its frequency (linear in power between the 513 Welch bins),
/// transformed back, and its first `samples` kept: a circular filtering, so the result is
/// stationary from its first sample, with no overlap-add seams and no filter start-up. Scaled
/// to RMS kNoiseRms exactly. The signals share one sample rate, which the noise then has.
/// Deterministic for a seed. Throws InputError when there are no samples, a sample is not
/// finite or the speech is silent.
std::vector<float> SpeechShapedNoise(const std::vector<std::vector<float>>& speech, std::size_t samples,
                                     std::uint64_t seed);

/// Multi-talker babble and how it was made: talker i contributes
/// gains[i] · talkers[i][(offsets[i] + n) mod size_i], n = 0 … samples − 1.
struct BabbleNoise {
  std::vector<float> samples;
  std::vector<std::size_t> offsets;  // per talker: its sample at the babble's first sample
  std::vector<double> gains;         // per talker: the linear gain applied
};

/// The talkers' waveforms (at rate_hz, > 0), each looped to `samples` from a random (seeded)
/// starting sample and scaled so that its contribution (the looped excerpt itself, so a short
/// excerpt of a long talker is measured as it sounds) has active level kBabbleTalkerLevelDb,
/// then summed (not rescaled: N talkers give about −26 + 10 log10(N · activity) dB RMS).
/// Deterministic for a seed. Throws InputError for no talkers, an empty or non-finite talker,
/// or an excerpt with no active speech (naming the talker).
BabbleNoise Babble(const std::vector<std::vector<float>>& talkers, double rate_hz, std::size_t samples,
                   std::uint64_t seed);

/// Speech plus noise at a requested SNR.
struct SpeechInNoise {
  std::vector<float> mixed;       // scale · (speech + noise_gain · noise), speech's length
  double achieved_snr_db = 0.0;   // measured on the scaled speech and scaled noise, as requested
  double noise_gain = 1.0;        // linear gain on the noise before `scale`
  double scale = 1.0;             // < 1 when the mixture would have clipped (peak > 1)
  bool scaled = false;            // scale < 1
};

/// speech + g · noise with g such that SNR = speech active level (ActiveSpeechLevel, P.56) −
/// noise long-term level (10 log10 of its mean square over the speech's span, its first
/// speech.size() samples) = snr_db: the usual speech-in-noise definition (noise level = active
/// speech level − SNR), which does not let the speech's pauses dilute its level. When the
/// mixture's peak would exceed 1 both are scaled by 1 / peak, which leaves the SNR as it is.
/// achieved_snr_db is measured again on the two scaled signals; P.56's thresholds are fixed, so
/// it can differ from snr_db by the meter's small departure from scale invariance. rate_hz: the
/// speech's sample rate. Throws InputError when the noise is shorter than the speech or silent
/// over its span, a sample is not finite, snr_db is not finite or the speech has no active speech.
SpeechInNoise MixAtSnr(std::span<const float> speech, std::span<const float> noise, double rate_hz, double snr_db);

}  // namespace viaface::acoustics
