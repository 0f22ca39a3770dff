// The .vpt bitstream (docs/vpt.md): a little-endian header, the via-point arrays as adaptive
// arithmetic-coded prediction residuals, a CRC-32 trailer; and quantisation to and from it.
#include "viaface/codex/viapoint_stream.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <set>
#include <stdexcept>

#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"
#include "viaface/codex/arithmetic_coder.h"

namespace viaface::codex {

namespace {

// 0x89 first, as PNG does: a file mangled by a 7-bit or text-mode transfer fails the magic.
constexpr std::uint8_t kMagic[4] = {0x89, 'V', 'P', 'T'};
constexpr std::uint16_t kVersion = 1;
constexpr std::size_t kCrcBytes = 4;
constexpr std::size_t kStringLengthBytes = 2;
constexpr std::size_t kMaxStringBytes = 0xFFFF;

/// At most this many binary decisions per code byte: every adaptively coded bit narrows the
/// range by at least the factor 1 − kMinP0/kOne (a raw bit by 1/2), and each code byte the
/// decoder reads stands for a narrowing by 2^8, so a decision costs ≥ −log2(1 − 64/32768) ≈
/// 0.00282 bits and a byte holds ≤ 2837 of them. An array takes ≥ C + 1 decisions (one zero
/// flag per value and one for the tick step), which bounds the array count by the bytes left.
constexpr double kMaxDecisionsPerByte = 2900.0;

// ---------------------------------------------------------------------------------------------
// Prediction of a value from the arrays before it (docs/vpt.md, "Prediction"): the previous
// array's value (0 for the first array). Linear extrapolation from the two previous arrays was
// measured and costs more bits on realistic streams (via points sit near turning points of the
// motion, where extrapolation overshoots).

std::int64_t Predict(const Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic>& values, int array,
                     int channel) {
  return array == 0 ? 0 : values(array - 1, channel);
}

// ---------------------------------------------------------------------------------------------
// Little-endian writing

void PutU8(std::vector<std::uint8_t>& out, std::uint8_t v) { out.push_back(v); }
void PutU16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
}
void PutU32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void PutF64(std::vector<std::uint8_t>& out, double v) {
  const auto bits = std::bit_cast<std::uint64_t>(v);
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
}
void PutString(std::vector<std::uint8_t>& out, const std::string& s) {
  PutU16(out, static_cast<std::uint16_t>(s.size()));
  out.insert(out.end(), s.begin(), s.end());
}

// ---------------------------------------------------------------------------------------------
// Checks shared by encoder and decoder: each returns the cause, empty when fine.

std::string StringProblem(const std::string& s, const char* what, bool may_be_empty) {
  if (s.size() > kMaxStringBytes) return std::string(what) + " is longer than 65535 bytes";
  if (s.empty() && !may_be_empty) return std::string(what) + " is empty";
  for (unsigned char ch : s) {
    if (ch < 0x20 || ch == 0x7F) return std::string(what) + " '" + s + "' holds a control character";
  }
  return {};
}

std::string TickRateProblem(double rate_hz) {
  if (!std::isfinite(rate_hz) || rate_hz <= 0 || rate_hz > kMaxTickRateHz) {
    return "tick rate " + std::to_string(rate_hz) + " Hz is not in (0, 1e6]";
  }
  return {};
}
std::string StartTimeProblem(double start_s) {
  if (!std::isfinite(start_s) || std::abs(start_s) > kMaxStartTimeS) {
    return "start time " + std::to_string(start_s) + " s is not finite or beyond ±1e9 s";
  }
  return {};
}
std::string DurationProblem(double duration_s, double rate_hz) {
  if (!std::isfinite(duration_s) || duration_s < 0) {
    return "duration " + std::to_string(duration_s) + " s is not a finite non-negative number";
  }
  if (duration_s * rate_hz > kMaxStreamTicks) {
    return "duration " + std::to_string(duration_s) + " s at " + std::to_string(rate_hz) +
           " Hz exceeds the format's 2^30 - 1 ticks";
  }
  return {};
}
std::string StepProblem(double step, const std::string& channel) {
  if (!std::isfinite(step) || step <= 0 || step > kMaxQuantiserStep) {
    return "quantiser step " + std::to_string(step) + " of channel '" + channel + "' is not in (0, 1e6]";
  }
  return {};
}

/// The last tick a stream of this duration may hold (times within half a tick of the end).
double MaxTick(const ViaPointStreamHeader& header) { return header.duration_s * header.tick_rate_hz + 0.5; }

void ValidateForEncoding(const ViaPointStream& stream) {
  const ViaPointStreamHeader& h = stream.header;
  auto fail = [](const std::string& cause) { throw std::invalid_argument("EncodeViaPointStream: " + cause); };
  const auto channels = static_cast<Eigen::Index>(h.channel_names.size());
  if (channels < 1 || channels > kMaxStreamChannels) {
    fail("the channel count " + std::to_string(channels) + " is not in 1…4096");
  }
  if (h.quantiser_steps.size() != channels) fail("quantiser_steps and channel_names differ in size");
  if (stream.values.cols() != channels) fail("values has a column count other than the channel count");
  if (stream.values.rows() != static_cast<Eigen::Index>(stream.ticks.size())) fail("values and ticks differ in length");
  if (static_cast<std::int64_t>(stream.ticks.size()) > kMaxStreamArrays) fail("more than 10^7 arrays");
  for (const std::string* text : {&h.model_name, &h.model_fingerprint}) {
    if (auto p = StringProblem(*text, text == &h.model_name ? "the model name" : "the model fingerprint", true);
        !p.empty()) {
      fail(p);
    }
  }
  std::set<std::string> seen;
  for (Eigen::Index c = 0; c < channels; ++c) {
    const std::string& name = h.channel_names[c];
    if (auto p = StringProblem(name, "a channel name", false); !p.empty()) fail(p);
    if (!seen.insert(name).second) fail("channel name '" + name + "' appears twice");
    if (auto p = StepProblem(h.quantiser_steps[c], name); !p.empty()) fail(p);
  }
  for (const std::string& p : {TickRateProblem(h.tick_rate_hz), StartTimeProblem(h.start_time_s)}) {
    if (!p.empty()) fail(p);
  }
  if (auto p = DurationProblem(h.duration_s, h.tick_rate_hz); !p.empty()) fail(p);
  std::int64_t previous = -1;
  for (std::size_t i = 0; i < stream.ticks.size(); ++i) {
    const std::int64_t tick = stream.ticks[i];
    if (tick <= previous) fail("ticks are not strictly increasing from 0 at array " + std::to_string(i));
    if (static_cast<double>(tick) > MaxTick(h)) fail("tick " + std::to_string(tick) + " lies beyond the duration");
    previous = tick;
  }
  for (Eigen::Index i = 0; i < stream.values.size(); ++i) {
    const std::int64_t q = stream.values.data()[i];
    if (q < -kMaxQuantisedValue || q > kMaxQuantisedValue) fail("a value beyond ±(2^28 - 1) steps");
  }
}

// ---------------------------------------------------------------------------------------------
// Reading, with every problem an InputError at a byte offset.

class Reader {
 public:
  /// Reads bytes; stream_size is the whole stream's (for the place of a truncation).
  Reader(std::span<const std::uint8_t> bytes, std::size_t stream_size, const std::string& name)
      : bytes_(bytes), stream_size_(stream_size), name_(name) {}

  std::size_t position() const { return position_; }
  std::size_t left() const { return bytes_.size() - position_; }

  [[noreturn]] void Fail(std::size_t at, const std::string& cause) const {
    throw InputError(name_, "byte " + std::to_string(at), cause);
  }
  void Need(std::size_t count, const char* what) const {
    if (left() < count) Fail(stream_size_, std::string("truncated: the stream ends inside ") + what);
  }
  std::uint8_t U8(const char* what) {
    Need(1, what);
    return bytes_[position_++];
  }
  std::uint16_t U16(const char* what) {
    Need(2, what);
    const auto v = static_cast<std::uint16_t>(bytes_[position_] | (bytes_[position_ + 1] << 8));
    position_ += 2;
    return v;
  }
  std::uint32_t U32(const char* what) {
    Need(4, what);
    std::uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | bytes_[position_ + i];
    position_ += 4;
    return v;
  }
  double F64(const char* what) {
    Need(8, what);
    std::uint64_t v = 0;
    for (int i = 7; i >= 0; --i) v = (v << 8) | bytes_[position_ + i];
    position_ += 8;
    return std::bit_cast<double>(v);
  }
  std::string String(const char* what) {
    const std::size_t at = position_;
    const std::uint16_t length = U16(what);
    if (length > left()) {
      Fail(at, std::string("the length ") + std::to_string(length) + " of " + what + " exceeds the " +
                   std::to_string(left()) + " bytes left before the CRC (truncated or corrupt stream)");
    }
    std::string s(reinterpret_cast<const char*>(bytes_.data() + position_), length);
    position_ += length;
    return s;
  }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t stream_size_;
  const std::string& name_;
  std::size_t position_ = 0;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Quantisation

ViaPointStream Quantise(const ViaPointArrays& via, const ViaPointStreamHeader& header) {
  const int n = via.via_point_count();
  const int channels = via.channel_count();
  if (via.positions.rows() != n) throw std::invalid_argument("Quantise: positions and times differ in length");
  if (static_cast<int>(header.channel_names.size()) != channels || header.quantiser_steps.size() != channels) {
    throw std::invalid_argument("Quantise: the header's channel names and steps must match the arrays' " +
                                std::to_string(channels) + " channels");
  }
  ViaPointStream stream;
  stream.header = header;
  stream.ticks.resize(n);
  stream.values.resize(n, channels);
  for (int i = 0; i < n; ++i) {
    const double tick = std::round((via.times[i] - header.start_time_s) * header.tick_rate_hz);
    if (!std::isfinite(tick) || tick < 0 || tick > MaxTick(header)) {
      throw std::invalid_argument("Quantise: via point " + std::to_string(i) + " at " + std::to_string(via.times[i]) +
                                  " s lies outside the stream's time span");
    }
    stream.ticks[i] = static_cast<std::int64_t>(tick);
    if (i > 0 && stream.ticks[i] <= stream.ticks[i - 1]) {
      throw std::invalid_argument("Quantise: via points " + std::to_string(i - 1) + " and " + std::to_string(i) +
                                  " round to the same tick at " + std::to_string(header.tick_rate_hz) +
                                  " Hz; choose a finer tick rate");
    }
    for (int c = 0; c < channels; ++c) {
      const double q = std::round(via.positions(i, c) / header.quantiser_steps[c]);
      if (!std::isfinite(q) || std::abs(q) > static_cast<double>(kMaxQuantisedValue)) {
        throw std::invalid_argument("Quantise: via point " + std::to_string(i) + ", channel '" +
                                    header.channel_names[c] + "': value " + std::to_string(via.positions(i, c)) +
                                    " is not finite or beyond 2^28 steps");
      }
      stream.values(i, c) = static_cast<std::int64_t>(q);
    }
  }
  return stream;
}

ViaPointArrays Dequantise(const ViaPointStream& stream) {
  const ViaPointStreamHeader& h = stream.header;
  const int n = stream.array_count();
  const auto channels = stream.values.cols();
  if (stream.values.rows() != n || h.quantiser_steps.size() != channels) {
    throw std::invalid_argument("Dequantise: ticks, values and quantiser_steps do not match in size");
  }
  ViaPointArrays via;
  via.times.resize(n);
  via.positions.resize(n, channels);
  for (int i = 0; i < n; ++i) {
    via.times[i] = h.start_time_s + static_cast<double>(stream.ticks[i]) / h.tick_rate_hz;
    for (Eigen::Index c = 0; c < channels; ++c) {
      via.positions(i, c) = static_cast<double>(stream.values(i, c)) * h.quantiser_steps[c];
    }
  }
  return via;
}

// ---------------------------------------------------------------------------------------------
// Encoding

std::vector<std::uint8_t> EncodeViaPointStream(const ViaPointStream& stream, StreamSize* size) {
  ValidateForEncoding(stream);
  const ViaPointStreamHeader& h = stream.header;
  const int channels = static_cast<int>(h.channel_names.size());
  const int n = stream.array_count();

  std::vector<std::uint8_t> out(std::begin(kMagic), std::end(kMagic));
  PutU16(out, kVersion);
  PutU16(out, 0);  // flags: none defined in version 1
  PutU8(out, h.basis == ChannelBasis::kMarkers ? 0 : 1);
  PutString(out, h.model_name);
  PutString(out, h.model_fingerprint);
  PutF64(out, h.tick_rate_hz);
  PutF64(out, h.start_time_s);
  PutF64(out, h.duration_s);
  PutU16(out, static_cast<std::uint16_t>(channels));
  for (int c = 0; c < channels; ++c) {
    PutString(out, h.channel_names[c]);
    PutF64(out, h.quantiser_steps[c]);
  }
  PutU32(out, static_cast<std::uint32_t>(n));
  const std::size_t header_bytes = out.size();

  ArithmeticEncoder encoder;
  AdaptiveIntegerModel tick_model;
  std::vector<AdaptiveIntegerModel> value_models(channels);
  std::int64_t previous_tick = -1;
  for (int i = 0; i < n; ++i) {
    tick_model.Encode(encoder, stream.ticks[i] - previous_tick - 1);
    previous_tick = stream.ticks[i];
    for (int c = 0; c < channels; ++c) value_models[c].Encode(encoder, stream.values(i, c) - Predict(stream.values, i, c));
  }
  const std::vector<std::uint8_t> payload = encoder.Finish();
  out.insert(out.end(), payload.begin(), payload.end());
  PutU32(out, base::Crc32(out));
  if (size != nullptr) {
    size->header_bits = 8 * static_cast<std::int64_t>(header_bytes + kCrcBytes);
    size->payload_bits = 8 * static_cast<std::int64_t>(payload.size());
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Decoding

ViaPointStream DecodeViaPointStream(std::span<const std::uint8_t> bytes, const std::string& name, StreamSize* size) {
  // Magic and version first, on the whole stream, so that a foreign or newer file is named as
  // such whatever else it holds.
  if (bytes.size() < sizeof kMagic) {
    if (std::equal(bytes.begin(), bytes.end(), kMagic)) {
      throw InputError(name, "byte " + std::to_string(bytes.size()), "truncated: the stream ends inside its magic number");
    }
    throw InputError(name, "byte 0", "not a .vpt stream (no \\x89VPT magic)");
  }
  if (!std::equal(std::begin(kMagic), std::end(kMagic), bytes.begin())) {
    throw InputError(name, "byte 0", "not a .vpt stream (no \\x89VPT magic)");
  }
  if (bytes.size() >= 6) {
    const unsigned version = bytes[4] | (bytes[5] << 8);
    if (version == 0) throw InputError(name, "byte 4", "format version 0 does not exist");
    if (version > kVersion) {
      throw InputError(name, "byte 4", "format version " + std::to_string(version) +
                                           " is newer than this reader, which reads version " +
                                           std::to_string(kVersion));
    }
  }
  // The header is read from everything but the last four bytes (the CRC), so every length is
  // checked against what can really be there.
  const std::span<const std::uint8_t> body = bytes.size() >= sizeof kMagic + kCrcBytes
                                                 ? bytes.first(bytes.size() - kCrcBytes)
                                                 : bytes;
  Reader in(body, bytes.size(), name);
  in.U32("the magic number");
  in.U16("the format version");
  const std::size_t flags_at = in.position();
  if (const std::uint16_t flags = in.U16("the flags"); flags != 0) {
    in.Fail(flags_at, "unknown flags " + std::to_string(flags) + " (version 1 defines none)");
  }

  ViaPointStream stream;
  ViaPointStreamHeader& h = stream.header;
  const std::size_t basis_at = in.position();
  const std::uint8_t basis = in.U8("the channel basis");
  if (basis > 1) in.Fail(basis_at, "unknown channel basis code " + std::to_string(basis) + " (0 markers, 1 coefficients)");
  h.basis = basis == 0 ? ChannelBasis::kMarkers : ChannelBasis::kFaceCoefficients;

  std::size_t at = in.position();
  h.model_name = in.String("the model name");
  if (auto p = StringProblem(h.model_name, "the model name", true); !p.empty()) in.Fail(at, p);
  at = in.position();
  h.model_fingerprint = in.String("the model fingerprint");
  if (auto p = StringProblem(h.model_fingerprint, "the model fingerprint", true); !p.empty()) in.Fail(at, p);

  at = in.position();
  h.tick_rate_hz = in.F64("the tick rate");
  if (auto p = TickRateProblem(h.tick_rate_hz); !p.empty()) in.Fail(at, p);
  at = in.position();
  h.start_time_s = in.F64("the start time");
  if (auto p = StartTimeProblem(h.start_time_s); !p.empty()) in.Fail(at, p);
  at = in.position();
  h.duration_s = in.F64("the duration");
  if (auto p = DurationProblem(h.duration_s, h.tick_rate_hz); !p.empty()) in.Fail(at, p);

  at = in.position();
  const int channels = in.U16("the channel count");
  if (channels < 1 || channels > kMaxStreamChannels) {
    in.Fail(at, "channel count " + std::to_string(channels) + " is not in 1…4096");
  }
  // Each channel takes at least its name's length and its step.
  if (static_cast<std::size_t>(channels) * (kStringLengthBytes + 8) > in.left()) {
    in.Fail(at, "channel count " + std::to_string(channels) + " cannot fit in the " + std::to_string(in.left()) +
                    " bytes left before the CRC");
  }
  h.channel_names.resize(channels);
  h.quantiser_steps.resize(channels);
  std::set<std::string> seen;
  for (int c = 0; c < channels; ++c) {
    at = in.position();
    h.channel_names[c] = in.String("a channel name");
    if (auto p = StringProblem(h.channel_names[c], "a channel name", false); !p.empty()) in.Fail(at, p);
    if (!seen.insert(h.channel_names[c]).second) in.Fail(at, "channel name '" + h.channel_names[c] + "' appears twice");
    at = in.position();
    h.quantiser_steps[c] = in.F64("a quantiser step");
    if (auto p = StepProblem(h.quantiser_steps[c], h.channel_names[c]); !p.empty()) in.Fail(at, p);
  }

  at = in.position();
  const std::uint32_t count = in.U32("the array count");
  if (count > kMaxStreamArrays) in.Fail(at, "array count " + std::to_string(count) + " exceeds the format's 10^7");
  const std::size_t payload_at = in.position();
  const std::size_t payload_bytes = in.left();
  // The reader never went into the last four bytes, so they are there for the CRC.
  const double max_decisions = kMaxDecisionsPerByte * static_cast<double>(payload_bytes + 4);
  if (static_cast<double>(count) * (channels + 1) > max_decisions) {
    in.Fail(at, "array count " + std::to_string(count) + " of " + std::to_string(channels) +
                    " channels cannot be coded in the " + std::to_string(payload_bytes) + " payload bytes");
  }

  const std::size_t crc_at = bytes.size() - kCrcBytes;
  std::uint32_t stored_crc = 0;
  for (int i = 3; i >= 0; --i) stored_crc = (stored_crc << 8) | bytes[crc_at + i];
  const std::uint32_t crc = base::Crc32(bytes.first(crc_at));
  if (stored_crc != crc) {
    char text[128];
    std::snprintf(text, sizeof text, "CRC-32 mismatch (stored %08x, computed %08x): the stream is corrupt or truncated",
                  stored_crc, crc);
    in.Fail(crc_at, text);
  }

  // The payload. With a good CRC these checks only fail for a stream made by a faulty encoder
  // (or forged), but they keep the decoder total.
  const int n = static_cast<int>(count);
  stream.ticks.resize(n);
  stream.values.resize(n, channels);
  ArithmeticDecoder decoder(bytes.subspan(payload_at, payload_bytes));
  AdaptiveIntegerModel tick_model;
  std::vector<AdaptiveIntegerModel> value_models(channels);
  auto fail_array = [&](int i, const std::string& cause) { throw InputError(name, "array " + std::to_string(i), cause); };
  const double max_tick = MaxTick(h);
  std::int64_t previous_tick = -1;
  for (int i = 0; i < n; ++i) {
    std::int64_t step = 0;
    if (!tick_model.Decode(decoder, step)) fail_array(i, "impossible code for the tick step (corrupt stream)");
    if (step < 0) fail_array(i, "negative tick step (corrupt stream)");
    const std::int64_t tick = previous_tick + 1 + step;
    if (static_cast<double>(tick) > max_tick) {
      fail_array(i, "tick " + std::to_string(tick) + " lies beyond the duration of " + std::to_string(h.duration_s) + " s");
    }
    stream.ticks[i] = previous_tick = tick;
    for (int c = 0; c < channels; ++c) {
      std::int64_t residual = 0;
      if (!value_models[c].Decode(decoder, residual)) {
        fail_array(i, "impossible code for channel '" + h.channel_names[c] + "' (corrupt stream)");
      }
      const std::int64_t value = Predict(stream.values, i, c) + residual;
      if (value < -kMaxQuantisedValue || value > kMaxQuantisedValue) {
        fail_array(i, "channel '" + h.channel_names[c] + "': value beyond 2^28 steps (corrupt stream)");
      }
      stream.values(i, c) = value;
    }
    if (decoder.overrun()) fail_array(i, "truncated: the arithmetic code ends inside this array");
  }
  if (decoder.overrun()) in.Fail(crc_at, "truncated: the arithmetic code is shorter than its 1-byte minimum");
  // A good code is read exactly to its end plus the flush's implicit zero bytes.
  const std::size_t expected = payload_bytes + ArithmeticDecoder::kImplicitZeroBytes;
  if (decoder.bytes_consumed() < expected) {
    const std::size_t used = decoder.bytes_consumed() - std::min(decoder.bytes_consumed(), std::size_t{3});
    in.Fail(payload_at + used, std::to_string(payload_bytes - used) + " unexpected bytes after the last array's code");
  }
  if (size != nullptr) {
    size->header_bits = 8 * static_cast<std::int64_t>(payload_at + kCrcBytes);
    size->payload_bits = 8 * static_cast<std::int64_t>(payload_bytes);
  }
  return stream;
}

// ---------------------------------------------------------------------------------------------
// Files

void WriteViaPointFile(const std::filesystem::path& path, const ViaPointStream& stream) {
  const std::vector<std::uint8_t> bytes = EncodeViaPointStream(stream);
  base::AtomicOutputFile out(path);
  {
    std::ofstream file(out.temp_path(), std::ios::binary);
    file.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    file.close();
    if (!file) throw InputError(path.string(), "", "cannot write the .vpt file");
  }
  out.Commit();
}

ViaPointStream ReadViaPointFile(const std::filesystem::path& path, StreamSize* size) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw InputError(path.string(), "", "cannot open the .vpt file");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (file.bad()) throw InputError(path.string(), "", "cannot read the .vpt file");
  return DecodeViaPointStream(bytes, path.string(), size);
}

}  // namespace viaface::codex
