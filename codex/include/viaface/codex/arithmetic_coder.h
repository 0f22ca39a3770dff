// Adaptive binary arithmetic coding (range coder over adaptive bit probabilities) and an
// adaptive code for signed integers on top of it: the entropy coder of the .vpt bitstream and
// of the MPEG-4-FAP-style baseline.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace viaface::codex {

/// Probability that the next bit is 0, adapted after every coded bit.
struct AdaptiveBitModel {
  std::uint16_t p0 = 1u << 11;  // of 1 << 12
};

class ArithmeticEncoder {
 public:
  void EncodeBit(int bit, AdaptiveBitModel& model);
  /// count (≤ 32) equiprobable bits, most significant first.
  void EncodeRawBits(std::uint32_t value, int count);
  /// Flushes and returns the code bytes; the encoder is then spent.
  std::vector<std::uint8_t> Finish();

 private:
  std::uint32_t low_ = 0, range_ = 0xFFFFFFFFu;
  std::vector<std::uint8_t> bytes_;
  // implementation state (carry handling) as the implementation needs
  std::uint64_t low64_ = 0;
  std::uint8_t cache_ = 0;
  std::uint64_t cache_size_ = 1;
  bool finished_ = false;
};

/// Decodes what ArithmeticEncoder wrote, given the same sequence of models. Reading past the
/// end of the data yields zeros and sets overrun(), so a truncated stream is detected by the
/// caller (never undefined behaviour).
class ArithmeticDecoder {
 public:
  explicit ArithmeticDecoder(std::span<const std::uint8_t> bytes);
  int DecodeBit(AdaptiveBitModel& model);
  std::uint32_t DecodeRawBits(int count);
  bool overrun() const { return overrun_; }
  std::size_t bytes_consumed() const { return position_; }

 private:
  std::uint8_t NextByte();
  std::span<const std::uint8_t> bytes_;
  std::size_t position_ = 0;
  std::uint32_t code_ = 0, range_ = 0xFFFFFFFFu;
  bool overrun_ = false;
};

/// Signed integers by an adaptive Exp-Golomb binarisation: a zero flag, a sign, the exponent
/// in unary and the mantissa, each bit with its own adaptive model (the exponent bits and the
/// top mantissa bits by position). One model per kind of value (e.g. per channel) keeps the
/// statistics apart. Values are limited to |v| < 2^30.
class AdaptiveIntegerModel {
 public:
  void Encode(ArithmeticEncoder& encoder, std::int64_t value);
  /// Throws viaface::InputError-free: returns false when the decoded code is impossible
  /// (exponent too long) so the caller can report the stream as corrupt.
  bool Decode(ArithmeticDecoder& decoder, std::int64_t& value);

 private:
  AdaptiveBitModel zero_, sign_;
  AdaptiveBitModel exponent_[32];
  AdaptiveBitModel mantissa_[32];
};

}  // namespace viaface::codex
