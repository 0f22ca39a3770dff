// The .vpt bitstream: quantised via-point arrays, entropy-coded, for low-bitrate transmission
// of face motion. Format in docs/vpt.md.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "viaface/base/checksum.h"  // the trailer checksum
#include "viaface/codex/via_points.h"

namespace viaface::codex {

/// What the channels are: face markers (x,y,z per marker, mm) or a face model's coefficients.
enum class ChannelBasis { kMarkers, kFaceCoefficients };
std::string_view ToString(ChannelBasis basis);             // "markers" | "coefficients"
ChannelBasis ChannelBasisFromString(std::string_view text);  // throws UsageError

struct ViaPointStreamHeader {
  ChannelBasis basis = ChannelBasis::kMarkers;
  /// The face model (coefficient basis) or marker set (marker basis) the stream belongs to:
  /// a name for messages and a fingerprint the decoder compares (see synth/viapoint_coding.h).
  std::string model_name;
  std::string model_fingerprint;
  std::vector<std::string> channel_names;  // C: "LLIP.x", … or "c1", …
  double tick_rate_hz = 60.0;   // the time quantum is 1 / tick_rate_hz
  double start_time_s = 0.0;
  double duration_s = 0.0;      // of the motion the stream describes
  Eigen::VectorXd quantiser_steps;  // C, channel units per quantiser step (> 0)
};

/// Limits of the format (docs/vpt.md); the encoder refuses, the decoder rejects, anything beyond.
inline constexpr int kMaxStreamChannels = 4096;
inline constexpr std::int64_t kMaxStreamArrays = 10'000'000;
/// |quantised value| < 2^28, so a prediction residual stays within the integer coder's 2^30.
inline constexpr std::int64_t kMaxQuantisedValue = (std::int64_t{1} << 28) - 1;
inline constexpr double kMaxTickRateHz = 1e6;
inline constexpr double kMaxQuantiserStep = 1e6;
/// duration_s · tick_rate_hz at most this, so every tick and tick step fits the integer coder.
inline constexpr double kMaxStreamTicks = (1 << 30) - 1;
inline constexpr double kMaxStartTimeS = 1e9;  // |start_time_s|

/// Via-point arrays in quantised form: times as ticks, values as multiples of the steps.
struct ViaPointStream {
  ViaPointStreamHeader header;
  std::vector<std::int64_t> ticks;  // n, strictly increasing, from start_time_s
  Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic> values;  // n × C

  int array_count() const { return static_cast<int>(ticks.size()); }
};

/// Rounds times to ticks, tick = round((t − start_time_s) · tick_rate_hz), and values to steps,
/// q = round(x / step): the error is at most half a tick and half a step. Refused with
/// std::invalid_argument: two via points that round to the same tick (the caller chooses a tick
/// rate fine enough), a time before the start or after start + duration (beyond half a tick), a
/// non-finite value or one beyond kMaxQuantisedValue steps, a header whose channel names or
/// steps do not match the arrays' channels (the other limits are checked when encoding).
ViaPointStream Quantise(const ViaPointArrays& via, const ViaPointStreamHeader& header);
/// t = start_time_s + tick / tick_rate_hz, x = q · step.
ViaPointArrays Dequantise(const ViaPointStream& stream);

struct StreamSize {
  std::int64_t header_bits = 0;   // sent once per session (names, steps, …)
  std::int64_t payload_bits = 0;  // the via-point arrays: what the bit rate is about
  std::int64_t total_bits() const { return header_bits + payload_bits; }
};

/// The file bytes: magic, version, header, payload (arithmetic-coded prediction residuals),
/// CRC-32. Deterministic. Throws std::invalid_argument for a stream the format cannot hold
/// (inconsistent sizes, ticks not strictly increasing or outside the duration, limits above).
std::vector<std::uint8_t> EncodeViaPointStream(const ViaPointStream& stream, StreamSize* size = nullptr);
/// Refuses a bad magic, a newer version, a truncated or corrupt stream, a CRC mismatch or
/// impossible contents with InputError(name, "byte N" or "array K", cause). Never crashes.
ViaPointStream DecodeViaPointStream(std::span<const std::uint8_t> bytes, const std::string& name,
                                    StreamSize* size = nullptr);

/// Atomic write (temporary file + rename; an existing file survives a failure).
void WriteViaPointFile(const std::filesystem::path& path, const ViaPointStream& stream);
ViaPointStream ReadViaPointFile(const std::filesystem::path& path, StreamSize* size = nullptr);

}  // namespace viaface::codex
