// The .vpt bitstream: quantised via-point arrays, entropy-coded, for low-bitrate transmission
// of face motion. Format in docs/vpt.md.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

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

/// Via-point arrays in quantised form: times as ticks, values as multiples of the steps.
struct ViaPointStream {
  ViaPointStreamHeader header;
  std::vector<std::int64_t> ticks;  // n, strictly increasing, from start_time_s
  Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic> values;  // n × C

  int array_count() const { return static_cast<int>(ticks.size()); }
};

/// Rounds times to ticks and values to steps. Two via points that round to the same tick are
/// refused (std::invalid_argument): the caller chooses a tick rate fine enough.
ViaPointStream Quantise(const ViaPointArrays& via, const ViaPointStreamHeader& header);
ViaPointArrays Dequantise(const ViaPointStream& stream);

struct StreamSize {
  std::int64_t header_bits = 0;   // sent once per session (names, steps, …)
  std::int64_t payload_bits = 0;  // the via-point arrays: what the bit rate is about
  std::int64_t total_bits() const { return header_bits + payload_bits; }
};

/// The file bytes: magic, version, header, payload (arithmetic-coded prediction residuals),
/// CRC-32. Deterministic.
std::vector<std::uint8_t> EncodeViaPointStream(const ViaPointStream& stream, StreamSize* size = nullptr);
/// Refuses a bad magic, a newer version, a truncated or corrupt stream, a CRC mismatch or
/// impossible contents with InputError(name, "byte N" or "array K", cause). Never crashes.
ViaPointStream DecodeViaPointStream(std::span<const std::uint8_t> bytes, const std::string& name,
                                    StreamSize* size = nullptr);

/// Atomic write (temporary file + rename; an existing file survives a failure).
void WriteViaPointFile(const std::filesystem::path& path, const ViaPointStream& stream);
ViaPointStream ReadViaPointFile(const std::filesystem::path& path, StreamSize* size = nullptr);

}  // namespace viaface::codex
