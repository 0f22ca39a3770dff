// The .vpt bitstream: quantisation, encode → decode identity, a golden stream checked byte by
// byte against docs/vpt.md, and a decoder that rejects every corruption and truncation.
#include "viaface/codex/viapoint_stream.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_assets.h"
#include "viaface/base/error.h"
#include "viaface/codex/arithmetic_coder.h"

namespace viaface::codex {
namespace {

using Bytes = std::vector<std::uint8_t>;

ViaPointStreamHeader SmallHeader(int channels) {
  ViaPointStreamHeader h;
  h.basis = ChannelBasis::kMarkers;
  h.model_name = "builtin";
  h.model_fingerprint = "sha256:0123abcd";
  for (int c = 0; c < channels; ++c) h.channel_names.push_back(std::string("M").append(std::to_string(c / 3)) + "." + "xyz"[c % 3]);
  h.tick_rate_hz = 60.0;
  h.start_time_s = 0.25;
  h.duration_s = 2.0;
  h.quantiser_steps = Eigen::VectorXd::LinSpaced(channels, 0.05, 0.2);
  return h;
}

ViaPointStream SmallStream() {
  ViaPointStream s;
  s.header = SmallHeader(3);
  s.ticks = {0, 7, 19, 40, 120};
  s.values.resize(5, 3);
  s.values << 10, -20, 300, 12, -18, 290, 12, -25, 310, 5, 0, 0, -1, 1, -(1 << 20);
  return s;
}

/// A random stream: any basis, 1–40 channels, 0–150 arrays, tick steps from 1 to thousands,
/// values as random walks with occasional jumps to the format's extremes.
ViaPointStream RandomStream(std::mt19937& rng) {
  std::uniform_int_distribution<int> channel_count(1, 40), array_count(0, 150);
  ViaPointStream s;
  ViaPointStreamHeader& h = s.header;
  h.basis = rng() % 2 ? ChannelBasis::kMarkers : ChannelBasis::kFaceCoefficients;
  h.model_name = rng() % 3 ? "face " + std::to_string(rng() % 100) : "";
  h.model_fingerprint = std::string(rng() % 70, 'f');
  const int channels = channel_count(rng);
  for (int c = 0; c < channels; ++c) h.channel_names.push_back(std::string("c").append(std::to_string(c + 1)));
  h.tick_rate_hz = std::vector<double>{60.0, 100.0, 1000.0, 7.5}[rng() % 4];
  h.start_time_s = std::uniform_real_distribution<double>(-5.0, 100.0)(rng);
  h.quantiser_steps.resize(channels);
  for (double& step : h.quantiser_steps) step = std::uniform_real_distribution<double>(1e-3, 5.0)(rng);
  const int n = array_count(rng);
  s.values.resize(n, channels);
  std::int64_t tick = static_cast<std::int64_t>(rng() % 50);
  for (int i = 0; i < n; ++i) {
    s.ticks.push_back(tick);
    tick += rng() % 10 == 0 ? 1 + rng() % 5000 : 1 + rng() % 30;
    for (int c = 0; c < channels; ++c) {
      const std::int64_t previous = i == 0 ? 0 : s.values(i - 1, c);
      std::int64_t v = previous + static_cast<std::int64_t>(rng() % 61) - 30;
      if (rng() % 50 == 0) v = static_cast<std::int64_t>(rng() % (2 * kMaxQuantisedValue + 1)) - kMaxQuantisedValue;
      if (rng() % 200 == 0) v = rng() % 2 ? kMaxQuantisedValue : -kMaxQuantisedValue;
      s.values(i, c) = std::clamp(v, -kMaxQuantisedValue, kMaxQuantisedValue);
    }
  }
  h.duration_s = (n == 0 ? 0.0 : static_cast<double>(s.ticks.back()) / h.tick_rate_hz) + (rng() % 2 ? 0.0 : 1.5);
  return s;
}

void ExpectSameStream(const ViaPointStream& a, const ViaPointStream& b) {
  EXPECT_EQ(a.header.basis, b.header.basis);
  EXPECT_EQ(a.header.model_name, b.header.model_name);
  EXPECT_EQ(a.header.model_fingerprint, b.header.model_fingerprint);
  EXPECT_EQ(a.header.channel_names, b.header.channel_names);
  // Doubles travel as their IEEE bits: equal, not close.
  EXPECT_EQ(a.header.tick_rate_hz, b.header.tick_rate_hz);
  EXPECT_EQ(a.header.start_time_s, b.header.start_time_s);
  EXPECT_EQ(a.header.duration_s, b.header.duration_s);
  EXPECT_EQ(a.header.quantiser_steps, b.header.quantiser_steps);
  EXPECT_EQ(a.ticks, b.ticks);
  EXPECT_EQ(a.values, b.values);
}

void PutU32(Bytes& bytes, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) bytes[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
/// Recomputes the CRC trailer, so that a test reaches the checks behind it.
void FixCrc(Bytes& bytes) { PutU32(bytes, bytes.size() - 4, base::Crc32(std::span(bytes).first(bytes.size() - 4))); }

std::string DecodeError(const Bytes& bytes) {
  try {
    DecodeViaPointStream(bytes, "s.vpt");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// Offsets in SmallStream's bytes (docs/vpt.md): magic 0, version 4, flags 6, basis 8, model
// name 9 (2 + 7), fingerprint 18 (2 + 15), tick rate 35, start 43, duration 51, channel count
// 59, channels from 61 (each 2 + 4 name bytes + 8), array count 103, payload 107.
constexpr std::size_t kTickRateAt = 35, kDurationAt = 51, kChannelCountAt = 59, kFirstStepAt = 67,
                      kArrayCountAt = 103, kPayloadAt = 107;

// ---------------------------------------------------------------------------------------------

TEST(ViaPointStream, QuantiseAndDequantiseErrIsWithinHalfAStepAndHalfATick) {
  std::mt19937 rng(1);
  ViaPointStreamHeader h = SmallHeader(6);
  h.tick_rate_hz = 100.0;
  h.duration_s = 3.0;
  ViaPointArrays via;
  via.positions.resize(40, 6);
  for (int i = 0; i < 40; ++i) {
    via.times.push_back(h.start_time_s + 0.075 * i + std::uniform_real_distribution<double>(-0.004, 0.004)(rng));
    for (int c = 0; c < 6; ++c) via.positions(i, c) = std::normal_distribution<double>(0.0, 20.0)(rng);
  }
  via.times.front() = h.start_time_s;
  const ViaPointStream stream = Quantise(via, h);
  const ViaPointArrays back = Dequantise(stream);
  ASSERT_EQ(back.via_point_count(), 40);
  for (int i = 0; i < 40; ++i) {
    EXPECT_LE(std::abs(back.times[i] - via.times[i]), 0.5 / h.tick_rate_hz + 1e-12) << i;
    for (int c = 0; c < 6; ++c) {
      EXPECT_LE(std::abs(back.positions(i, c) - via.positions(i, c)), 0.5 * h.quantiser_steps[c] + 1e-12);
    }
  }
  EXPECT_EQ(stream.ticks.front(), 0);
  EXPECT_EQ(stream.ticks[1], std::llround((via.times[1] - h.start_time_s) * 100.0));
  // Quantised values survive a second round unchanged.
  const ViaPointStream again = Quantise(back, h);
  EXPECT_EQ(again.ticks, stream.ticks);
  EXPECT_EQ(again.values, stream.values);
}

TEST(ViaPointStream, QuantiseRefusesWhatTheFormatCannotHold) {
  const ViaPointStreamHeader h = SmallHeader(3);
  ViaPointArrays via;
  via.times = {0.25, 0.255};  // 5 ms apart: the same 60 Hz tick
  via.positions = Eigen::MatrixXd::Zero(2, 3);
  EXPECT_THROW(Quantise(via, h), std::invalid_argument);
  via.times = {0.25, 0.25 + 2.0 + 0.005};  // rounds to the last tick (120): allowed
  EXPECT_NO_THROW(Quantise(via, h));
  via.times = {0.25, 0.25 + 2.1};  // after the end
  EXPECT_THROW(Quantise(via, h), std::invalid_argument);
  via.times = {0.2, 1.0};  // before the start
  EXPECT_THROW(Quantise(via, h), std::invalid_argument);
  via.times = {0.25, 1.0};
  via.positions(1, 2) = std::nan("");
  EXPECT_THROW(Quantise(via, h), std::invalid_argument);
  via.positions(1, 2) = 1e9;  // 5·10^9 steps of 0.2
  EXPECT_THROW(Quantise(via, h), std::invalid_argument);
  via.positions = Eigen::MatrixXd::Zero(2, 4);  // a channel more than the header names
  EXPECT_THROW(Quantise(via, h), std::invalid_argument);
}

TEST(ViaPointStream, RandomStreamsDecodeToExactlyWhatWasEncoded) {
  std::mt19937 rng(2024);
  for (int trial = 0; trial < 60; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const ViaPointStream stream = RandomStream(rng);
    StreamSize encoded_size, decoded_size;
    const Bytes bytes = EncodeViaPointStream(stream, &encoded_size);
    const ViaPointStream back = DecodeViaPointStream(bytes, "random.vpt", &decoded_size);
    ExpectSameStream(stream, back);
    EXPECT_EQ(encoded_size.total_bits(), 8 * static_cast<std::int64_t>(bytes.size()));
    EXPECT_EQ(encoded_size.header_bits, decoded_size.header_bits);
    EXPECT_EQ(encoded_size.payload_bits, decoded_size.payload_bits);
    EXPECT_EQ(EncodeViaPointStream(back), bytes);  // deterministic
  }
}

TEST(ViaPointStream, EncoderRefusesInconsistentStreams) {
  ViaPointStream s = SmallStream();
  s.ticks[2] = s.ticks[1];
  EXPECT_THROW(EncodeViaPointStream(s), std::invalid_argument);
  s = SmallStream();
  s.ticks.back() = 121;  // 2 s at 60 Hz is tick 120 (+ half a tick)
  EXPECT_THROW(EncodeViaPointStream(s), std::invalid_argument);
  s = SmallStream();
  s.values(0, 0) = kMaxQuantisedValue + 1;
  EXPECT_THROW(EncodeViaPointStream(s), std::invalid_argument);
  s = SmallStream();
  s.header.channel_names[1] = s.header.channel_names[0];
  EXPECT_THROW(EncodeViaPointStream(s), std::invalid_argument);
  s = SmallStream();
  s.header.quantiser_steps[0] = 0.0;
  EXPECT_THROW(EncodeViaPointStream(s), std::invalid_argument);
  s = SmallStream();
  s.header.tick_rate_hz = std::nan("");
  EXPECT_THROW(EncodeViaPointStream(s), std::invalid_argument);
  s = SmallStream();
  s.values.conservativeResize(4, 3);
  EXPECT_THROW(EncodeViaPointStream(s), std::invalid_argument);
}

TEST(ViaPointStream, GoldenStreamHasTheDocumentedBytes) {
  // One channel "x" of step 0.5 (model "m", fingerprint "f"), 60 Hz ticks, start 0, duration
  // 1 s; arrays at ticks 0, 30, 60 with values 2, −1, −1.
  ViaPointStream s;
  s.header.model_name = "m";
  s.header.model_fingerprint = "f";
  s.header.channel_names = {"x"};
  s.header.tick_rate_hz = 60.0;
  s.header.start_time_s = 0.0;
  s.header.duration_s = 1.0;
  s.header.quantiser_steps = Eigen::VectorXd::Constant(1, 0.5);
  s.ticks = {0, 30, 60};
  s.values.resize(3, 1);
  s.values << 2, -1, -1;
  StreamSize size;
  const Bytes bytes = EncodeViaPointStream(s, &size);

  const Bytes header = {
      0x89, 'V', 'P', 'T',                              // magic
      0x01, 0x00,                                       // version 1
      0x00, 0x00,                                       // flags
      0x00,                                             // basis: markers
      0x01, 0x00, 'm',                                  // model name
      0x01, 0x00, 'f',                                  // model fingerprint
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x4E, 0x40,   // tick rate 60.0
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,   // start 0.0
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xF0, 0x3F,   // duration 1.0
      0x01, 0x00,                                       // 1 channel
      0x01, 0x00, 'x',                                  // its name
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xE0, 0x3F,   // its step 0.5
      0x03, 0x00, 0x00, 0x00,                           // 3 arrays
  };
  ASSERT_GT(bytes.size(), header.size() + 4);
  EXPECT_EQ(Bytes(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(header.size())), header);
  EXPECT_EQ(size.header_bits, 8 * static_cast<std::int64_t>(header.size() + 4));

  // The payload, read symbol by symbol with the coder and the binarisation of docs/vpt.md
  // (fresh models: one for tick steps, one for the channel; each integer as zero flag, sign,
  // unary exponent, first mantissa bit by exponent, raw rest).
  const std::span<const std::uint8_t> payload =
      std::span(bytes).subspan(header.size(), bytes.size() - header.size() - 4);
  EXPECT_EQ(size.payload_bits, 8 * static_cast<std::int64_t>(payload.size()));
  ArithmeticDecoder decoder(payload);
  struct Models {
    AdaptiveBitModel zero, sign, exponent[30], mantissa[30];
  } tick, x;
  auto bits = [&](Models& m, std::vector<int> expected_flags_and_exponent, int mantissa_exponent,
                  int expected_first_mantissa, int raw_count, std::uint32_t expected_raw) {
    // expected_flags_and_exponent: zero flag, then (if nonzero) sign and the unary exponent bits.
    ASSERT_EQ(decoder.DecodeBit(m.zero), expected_flags_and_exponent[0]);
    if (expected_flags_and_exponent[0] == 0) return;
    ASSERT_EQ(decoder.DecodeBit(m.sign), expected_flags_and_exponent[1]);
    for (std::size_t i = 2; i < expected_flags_and_exponent.size(); ++i) {
      ASSERT_EQ(decoder.DecodeBit(m.exponent[i - 2]), expected_flags_and_exponent[i]);
    }
    if (mantissa_exponent >= 1) {
      ASSERT_EQ(decoder.DecodeBit(m.mantissa[mantissa_exponent]), expected_first_mantissa);
      ASSERT_EQ(decoder.DecodeRawBits(raw_count), expected_raw);
    }
  };
  bits(tick, {0}, 0, 0, 0, 0);                       // array 0: tick 0 − (−1) − 1 = 0
  bits(x, {1, 0, 1, 0}, 1, 0, 0, 0);                 //   2 − 0 = 2 = 0b10: exponent 1
  bits(tick, {1, 0, 1, 1, 1, 1, 0}, 4, 1, 3, 0b101);  // array 1: 30 − 0 − 1 = 29 = 0b11101
  bits(x, {1, 1, 1, 0}, 1, 1, 0, 0);                 //   −1 − 2 = −3 = −0b11
  bits(tick, {1, 0, 1, 1, 1, 1, 0}, 4, 1, 3, 0b101);  // array 2: 29 again
  bits(x, {0}, 0, 0, 0, 0);                          //   −1 − (−1) = 0
  EXPECT_FALSE(decoder.overrun());
  EXPECT_EQ(decoder.bytes_consumed(), payload.size() + 3);

  std::uint32_t crc = 0;
  for (int i = 3; i >= 0; --i) crc = (crc << 8) | bytes[bytes.size() - 4 + i];
  EXPECT_EQ(crc, base::Crc32(std::span(bytes).first(bytes.size() - 4)));

  // And the whole stream frozen, so that any change of the format shows here.
  const Bytes golden = {0x89, 0x56, 0x50, 0x54, 0x01, 0x00, 0x00, 0x00, 0x00, 0x01, 0x00, 0x6d, 0x01, 0x00,
                        0x66, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x4e, 0x40, 0x00, 0x00, 0x00, 0x00, 0x00,
                        0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f, 0x01, 0x00, 0x01,
                        0x00, 0x78, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xe0, 0x3f, 0x03, 0x00, 0x00, 0x00,
                        0x53, 0x7b, 0x3d, 0x5e, 0xf8,   // payload: 5 bytes (+ 3 implicit zeros) for 3 arrays
                        0x81, 0x01, 0x3e, 0xc4};        // CRC-32
  EXPECT_EQ(bytes, golden) << "payload + CRC now: " << [&] {
    std::string hex;
    char buffer[8];
    for (std::size_t i = header.size(); i < bytes.size(); ++i) {
      std::snprintf(buffer, sizeof buffer, "0x%02x, ", bytes[i]);
      hex += buffer;
    }
    return hex;
  }();
}

TEST(ViaPointStream, EverySingleByteCorruptionIsRejected) {
  const ViaPointStream stream = SmallStream();
  const Bytes bytes = EncodeViaPointStream(stream);
  int rejected = 0;
  for (std::size_t at = 0; at < bytes.size(); ++at) {
    for (std::uint8_t mask : {0x01, 0x10, 0x80, 0xFF}) {
      Bytes corrupt = bytes;
      corrupt[at] ^= mask;
      try {
        const ViaPointStream back = DecodeViaPointStream(corrupt, "corrupt.vpt");
        // Only acceptable if it means the same (a CRC makes that impossible for one byte).
        ExpectSameStream(stream, back);
        ADD_FAILURE() << "byte " << at << " ^ " << int(mask) << " was accepted";
      } catch (const InputError& e) {
        EXPECT_EQ(e.file(), "corrupt.vpt");
        EXPECT_EQ(e.place().rfind("byte ", 0), 0u) << e.what();
        ++rejected;
      }
    }
  }
  EXPECT_EQ(rejected, static_cast<int>(4 * bytes.size()));
}

TEST(ViaPointStream, EveryTruncationIsRejectedNamingTheFile) {
  const Bytes bytes = EncodeViaPointStream(SmallStream());
  for (std::size_t length = 0; length < bytes.size(); ++length) {
    const Bytes cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(length));
    try {
      DecodeViaPointStream(cut, "cut.vpt");
      ADD_FAILURE() << "a stream cut to " << length << " bytes was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("cut.vpt: byte ", 0), 0u) << e.what();
    }
  }
  EXPECT_NE(DecodeError(Bytes(bytes.begin(), bytes.begin() + 20)).find("truncated"), std::string::npos);
}

TEST(ViaPointStream, ANewerVersionIsRefusedWithBothVersionNumbers) {
  Bytes bytes = EncodeViaPointStream(SmallStream());
  bytes[4] = 2;
  FixCrc(bytes);
  EXPECT_EQ(DecodeError(bytes), "s.vpt: byte 4: format version 2 is newer than this reader, which reads version 1");
  bytes[4] = 0;
  EXPECT_NE(DecodeError(bytes).find("version 0 does not exist"), std::string::npos);
  // A newer version is named even when the rest is cut short (its layout may differ).
  EXPECT_NE(DecodeError({0x89, 'V', 'P', 'T', 7, 1}).find("version 263"), std::string::npos);
}

TEST(ViaPointStream, HeaderProblemsAreNamedAtTheirByte) {
  const Bytes good = EncodeViaPointStream(SmallStream());
  auto with = [&](std::size_t at, std::vector<std::uint8_t> patch) {
    Bytes b = good;
    std::copy(patch.begin(), patch.end(), b.begin() + static_cast<std::ptrdiff_t>(at));
    FixCrc(b);  // so that the header check, not the CRC, speaks
    return DecodeError(b);
  };
  auto f64 = [](double v) {
    std::vector<std::uint8_t> b(8);
    const auto bits = std::bit_cast<std::uint64_t>(v);
    for (int i = 0; i < 8; ++i) b[i] = static_cast<std::uint8_t>(bits >> (8 * i));
    return b;
  };
  EXPECT_EQ(DecodeError({'R', 'I', 'F', 'F', 0, 0, 0, 0}), "s.vpt: byte 0: not a .vpt stream (no \\x89VPT magic)");
  EXPECT_EQ(with(6, {1, 0}), "s.vpt: byte 6: unknown flags 1 (version 1 defines none)");
  EXPECT_EQ(with(8, {2}), "s.vpt: byte 8: unknown channel basis code 2 (0 markers, 1 coefficients)");
  EXPECT_NE(with(9, {0xFF, 0xFF}).find("byte 9: the length 65535 of the model name exceeds the"), std::string::npos);
  EXPECT_NE(with(12, {'\n'}).find("byte 9: the model name 'b\niltin' holds a control character"), std::string::npos);
  EXPECT_NE(with(kTickRateAt, f64(0.0)).find("byte 35: tick rate 0.000000 Hz is not in (0, 1e6]"), std::string::npos);
  EXPECT_NE(with(kTickRateAt, f64(INFINITY)).find("byte 35: tick rate"), std::string::npos);
  EXPECT_NE(with(kDurationAt, f64(-1.0)).find("byte 51: duration"), std::string::npos);
  EXPECT_NE(with(kDurationAt, f64(1e300)).find("exceeds the format's 2^30 - 1 ticks"), std::string::npos);
  EXPECT_NE(with(kChannelCountAt, {0, 0}).find("byte 59: channel count 0 is not in 1…4096"), std::string::npos);
  EXPECT_NE(with(kChannelCountAt, {0x01, 0x10}).find("channel count 4097"), std::string::npos);
  EXPECT_NE(with(kChannelCountAt, {200, 0}).find("byte 59: channel count 200 cannot fit"), std::string::npos);
  EXPECT_NE(with(kFirstStepAt, f64(-0.5)).find("byte 67: quantiser step -0.500000 of channel 'M0.x'"),
            std::string::npos);
  EXPECT_NE(with(kFirstStepAt, f64(NAN)).find("byte 67: quantiser step"), std::string::npos);
  EXPECT_NE(with(61 + 14 + 5, {'x'}).find("byte 75: channel name 'M0.x' appears twice"), std::string::npos);
  EXPECT_NE(with(kArrayCountAt, {0x81, 0x96, 0x98, 0x00}).find("byte 103: array count 10000001 exceeds"),
            std::string::npos);
  EXPECT_NE(with(kArrayCountAt, {0x00, 0x00, 0x01, 0x00}).find("array count 65536 of 3 channels cannot be coded"),
            std::string::npos);
  Bytes bad_crc = good;
  bad_crc.back() ^= 1;
  EXPECT_NE(DecodeError(bad_crc).find("CRC-32 mismatch"), std::string::npos);
}

TEST(ViaPointStream, PayloadProblemsBehindAGoodCrcAreNamedAtTheirArray) {
  const ViaPointStream stream = SmallStream();
  const Bytes good = EncodeViaPointStream(stream);

  // A shorter duration than the last tick (120 at 60 Hz): array 4 lies beyond it.
  Bytes b = good;
  const auto duration = std::bit_cast<std::uint64_t>(1.0);
  for (int i = 0; i < 8; ++i) b[kDurationAt + i] = static_cast<std::uint8_t>(duration >> (8 * i));
  FixCrc(b);
  EXPECT_EQ(DecodeError(b), "s.vpt: array 4: tick 120 lies beyond the duration of 1.000000 s");

  // More arrays announced than coded: the arithmetic code runs out (a long duration, so that
  // the zeros decoded past the end give no tick beyond it first).
  const auto long_duration = std::bit_cast<std::uint64_t>(100.0);
  Bytes long_good = good;
  for (int i = 0; i < 8; ++i) long_good[kDurationAt + i] = static_cast<std::uint8_t>(long_duration >> (8 * i));
  b = long_good;
  b[kArrayCountAt] = 40;
  FixCrc(b);
  const std::string overrun = DecodeError(b);
  EXPECT_NE(overrun.find("truncated: the arithmetic code ends inside this array"), std::string::npos) << overrun;
  EXPECT_EQ(overrun.rfind("s.vpt: array ", 0), 0u) << overrun;

  // Payload bytes cut, CRC made good: still truncated.
  b = long_good;
  b.erase(b.end() - 6, b.end() - 4);
  FixCrc(b);
  EXPECT_NE(DecodeError(b).find("truncated: the arithmetic code ends inside this array"), std::string::npos);

  // Fewer arrays announced than coded, or bytes appended to the code: left-over bytes.
  b = good;
  b[kArrayCountAt] = 2;
  FixCrc(b);
  EXPECT_NE(DecodeError(b).find("unexpected bytes after the last array's code"), std::string::npos);
  b = good;
  b.insert(b.end() - 4, {0x00, 0x00});
  FixCrc(b);
  EXPECT_NE(DecodeError(b).find("unexpected bytes after the last array's code"), std::string::npos);
}

TEST(ViaPointStream, TheCheapestPossibleStreamPassesTheArrayCountBound) {
  // Every decision as predictable as the models allow: 2 · 10^5 arrays of one constant channel
  // at every tick. The decoder's bound on arrays per payload byte (docs/vpt.md, "Bounds") must
  // still admit it — and it comes within a few percent of the bound, so the bound is tight.
  ViaPointStream s;
  s.header.channel_names = {"c1"};
  s.header.tick_rate_hz = 1000.0;
  const int n = 200000;
  s.header.duration_s = n / 1000.0;
  s.header.quantiser_steps = Eigen::VectorXd::Constant(1, 0.01);
  for (int i = 0; i < n; ++i) s.ticks.push_back(i);
  s.values = Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic>::Zero(n, 1);
  StreamSize size;
  const Bytes bytes = EncodeViaPointStream(s, &size);
  const double decisions_per_byte = 2.0 * n / (static_cast<double>(size.payload_bits) / 8 + 4);
  EXPECT_GT(decisions_per_byte, 2500.0);
  EXPECT_LT(decisions_per_byte, 2900.0);
  const ViaPointStream back = DecodeViaPointStream(bytes, "constant.vpt");
  EXPECT_EQ(back.ticks, s.ticks);
  EXPECT_EQ(back.values, s.values);
}

TEST(ViaPointStream, FilesRoundTripAndAFailedWriteLeavesTheOldFile) {
  const auto dir = testing::ScratchDir("vpt");
  const auto path = dir / "a.vpt";
  const ViaPointStream stream = SmallStream();
  WriteViaPointFile(path, stream);
  StreamSize size;
  ExpectSameStream(ReadViaPointFile(path, &size), stream);
  EXPECT_EQ(size.total_bits(), 8 * static_cast<std::int64_t>(std::filesystem::file_size(path)));

  ViaPointStream bad = stream;
  bad.ticks[1] = 0;
  EXPECT_THROW(WriteViaPointFile(path, bad), std::invalid_argument);
  ExpectSameStream(ReadViaPointFile(path), stream);
  EXPECT_THROW(ReadViaPointFile(dir / "missing.vpt"), InputError);
  std::filesystem::remove_all(dir);
}

/// Via points as extraction gives them on speech-like motion: arrays every 70–250 ms (at 60 Hz
/// ticks), 18 markers driven by three articulatory gestures (jaw 4 mm, rounding and spreading
/// 2 mm, swinging to a new target at each via point) through per-marker mobilities (0.05–1: the
/// chin moves, the nose hardly) and a little independent motion, quantised at 0.1 mm.
ViaPointStream SpeechLikeStream(int arrays, std::uint32_t seed) {
  std::mt19937 rng(seed);
  const int channels = 54;
  ViaPointStream s;
  s.header = SmallHeader(channels);
  s.header.start_time_s = 0.0;
  s.header.quantiser_steps = Eigen::VectorXd::Constant(channels, 0.1);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> mobility(0.05, 1.0);
  Eigen::MatrixXd loadings(channels, 3);
  for (int m = 0; m < 18; ++m) {
    const double k = mobility(rng);
    for (int axis = 0; axis < 3; ++axis) {
      for (int g = 0; g < 3; ++g) loadings(3 * m + axis, g) = k * normal(rng) * (axis == 1 ? 1.0 : 0.4);
    }
  }
  Eigen::VectorXd rest(channels);
  for (double& v : rest) v = 40.0 * normal(rng);
  std::uniform_int_distribution<int> gap(4, 15);  // ticks between via points
  const Eigen::Vector3d spread(4.0, 2.0, 2.0);
  std::int64_t tick = 0;
  s.values.resize(arrays, channels);
  for (int i = 0; i < arrays; ++i) {
    s.ticks.push_back(tick);
    tick += gap(rng);
    Eigen::Vector3d gesture;
    for (int g = 0; g < 3; ++g) gesture[g] = spread[g] * normal(rng);
    for (int c = 0; c < channels; ++c) {
      const double x = rest[c] + loadings.row(c).dot(gesture) + 0.05 * normal(rng);
      s.values(i, c) = std::llround(x / 0.1);
    }
  }
  s.header.duration_s = static_cast<double>(s.ticks.back()) / 60.0;
  return s;
}

TEST(ViaPointStream, SpeechLikeArraysCodeNearTheirResidualEntropy) {
  const ViaPointStream stream = SpeechLikeStream(300, 5);
  const int n = stream.array_count();
  StreamSize size;
  EncodeViaPointStream(stream, &size);
  // The cost of an ideal coder that knew each channel's residual spread in advance: a discretised
  // Gaussian of standard deviation σ (in steps, σ ≫ 1) costs ½·log2(2πe·σ²) bits a value.
  double ideal_bits = 0.0;
  for (int c = 0; c < 54; ++c) {
    Eigen::VectorXd residuals(n - 1);
    for (int i = 1; i < n; ++i) residuals[i - 1] = static_cast<double>(stream.values(i, c) - stream.values(i - 1, c));
    const double sigma = std::sqrt((residuals.array() - residuals.mean()).square().mean());
    ideal_bits += (n - 1) * 0.5 * std::log2(2 * M_PI * M_E * sigma * sigma);
  }
  const double bits_per_array = static_cast<double>(size.payload_bits) / n;
  std::printf("speech-like: 54 channels, %d arrays in %.1f s: %.1f bits per array (%.2f per value; ideal %.2f), "
              "header %lld bits\n",
              n, stream.header.duration_s, bits_per_array, bits_per_array / 54, ideal_bits / (n - 1) / 54,
              static_cast<long long>(size.header_bits));
  // Adaptive, with no prior knowledge, the code is within 10 % of the ideal.
  EXPECT_LT(static_cast<double>(size.payload_bits), 1.10 * ideal_bits);
  EXPECT_GT(static_cast<double>(size.payload_bits), 0.90 * ideal_bits);
}

}  // namespace
}  // namespace viaface::codex
