// Adaptive binary arithmetic coding (range coder over adaptive bit probabilities) and an
// adaptive code for signed integers on top of it: the entropy coder of the .vpt bitstream and
// of the MPEG-4-FAP-style baseline. The scheme, bit for bit, is in docs/vpt.md.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace viaface::codex {

/// Probability that the next bit is 0, adapted after every coded bit. The adaptation rate
/// starts fast and slows down as bits are seen (p += (target − p) / 2^shift, shift growing
/// from 1 to kMaxShift with the count), so a model learns from its first few bits — via-point
/// streams are short — yet settles to a low-noise estimate on long runs.
struct AdaptiveBitModel {
  static constexpr int kBits = 15;                       // p0 is of 1 << kBits
  static constexpr std::uint16_t kOne = 1u << kBits;
  static constexpr int kMaxShift = 7;
  /// p0 stays within [kMinP0, kOne − kMinP0], so no bit ever costs more than
  /// log2(kOne / kMinP0) = 9 bits and none less than about 0.0028 bits.
  static constexpr std::uint16_t kMinP0 = 64;

  std::uint16_t p0 = kOne / 2;
  std::uint8_t count = 0;  // bits seen, saturating (selects the adaptation shift)

  void Update(int bit);
};

/// Range coder after LZMA's (Igor Pavlov, LZMA SDK, LzmaEnc.c RangeEnc_*): 32-bit range,
/// 64-bit low with carry propagation through a cached byte and a run of 0xFF bytes, byte-wise
/// normalisation when the range falls below 2^24. Differences from LZMA: 15-bit probabilities,
/// the adaptation above, LZMA's always-zero first byte is not written, and the flush writes
/// only the top byte of a code value whose three lower bytes are zero (the decoder supplies
/// those three bytes as implicit zeros).
class ArithmeticEncoder {
 public:
  void EncodeBit(int bit, AdaptiveBitModel& model);
  /// count (0…32) equiprobable bits of value, most significant first.
  void EncodeRawBits(std::uint32_t value, int count);
  /// Flushes and returns the code bytes; the encoder is then spent (further calls throw
  /// std::logic_error).
  std::vector<std::uint8_t> Finish();

 private:
  void ShiftLow();
  void Normalise();

  std::uint64_t low_ = 0;  // 33 bits used: bit 32 is the carry into the cached byte
  std::uint32_t range_ = 0xFFFFFFFFu;
  std::uint8_t cache_ = 0;
  std::uint64_t cache_size_ = 1;  // the cached byte plus the 0xFF bytes waiting behind it
  bool first_byte_ = true;        // LZMA's leading zero byte, dropped
  std::vector<std::uint8_t> bytes_;
  bool finished_ = false;
};

/// Decodes what ArithmeticEncoder wrote, given the same sequence of models. Reading past the
/// end of the data yields zeros; beyond the three implicit zero bytes of the flush it sets
/// overrun(), so a truncated code is detected by the caller (never undefined behaviour).
class ArithmeticDecoder {
 public:
  explicit ArithmeticDecoder(std::span<const std::uint8_t> bytes);
  int DecodeBit(AdaptiveBitModel& model);
  std::uint32_t DecodeRawBits(int count);
  /// True once the decoder needed a byte the code does not have: the code was truncated (or the
  /// models used differ from the encoder's).
  bool overrun() const { return overrun_; }
  /// Bytes read so far, the implicit zeros included (≤ size + 3 without overrun).
  std::size_t bytes_consumed() const { return position_; }

  static constexpr std::size_t kImplicitZeroBytes = 3;

 private:
  std::uint8_t NextByte();
  void Normalise();

  std::span<const std::uint8_t> bytes_;
  std::size_t position_ = 0;
  std::uint32_t code_ = 0, range_ = 0xFFFFFFFFu;
  bool overrun_ = false;
};

/// Signed integers by an adaptive Exp-Golomb binarisation: a zero flag, a sign, the exponent
/// k = ⌊log2 |v|⌋ in unary and the k mantissa bits below the leading one — every flag, sign and
/// exponent bit with its own adaptive model (exponent bits by position), the first mantissa
/// bit with a model per exponent, the rest raw. One model per kind of value (e.g. per channel)
/// keeps the statistics apart. Values are limited to |v| < 2^30 (kLimit).
class AdaptiveIntegerModel {
 public:
  static constexpr std::int64_t kLimit = std::int64_t{1} << 30;
  static constexpr int kMaxExponent = 29;

  /// Throws std::invalid_argument when |value| ≥ kLimit.
  void Encode(ArithmeticEncoder& encoder, std::int64_t value);
  /// Returns false when the decoded code is impossible (exponent above kMaxExponent), so the
  /// caller can report the stream as corrupt; value is then 0. Never throws.
  bool Decode(ArithmeticDecoder& decoder, std::int64_t& value);

 private:
  AdaptiveBitModel zero_, sign_;
  AdaptiveBitModel exponent_[kMaxExponent + 1];
  AdaptiveBitModel mantissa_[kMaxExponent + 1];
};

}  // namespace viaface::codex
