// Range coder after LZMA (Igor Pavlov, LZMA SDK: LzmaEnc.c RangeEnc_EncodeBit / RangeEnc_ShiftLow,
// LzmaDec.c NORMALIZE / IF_BIT_0), with 15-bit probabilities, a count-driven adaptation rate,
// and a shorter flush (see arithmetic_coder.h and docs/vpt.md).
#include "viaface/codex/arithmetic_coder.h"

#include <algorithm>
#include <bit>
#include <stdexcept>
#include <string>

namespace viaface::codex {

namespace {

constexpr std::uint32_t kTop = 1u << 24;  // normalise when the range falls below this

/// The adaptation shift after `count` bits: ⌊log2(count + 2)⌋, at most kMaxShift. Early bits
/// move the estimate by 1/2, 1/4, …, roughly as a count-based (Krichevsky–Trofimov-like)
/// estimate would; from 126 bits on the model is an exponential window of 2^7 bits.
int AdaptationShift(int count) {
  return std::min(AdaptiveBitModel::kMaxShift, static_cast<int>(std::bit_width(static_cast<unsigned>(count + 2))) - 1);
}

}  // namespace

void AdaptiveBitModel::Update(int bit) {
  const int shift = AdaptationShift(count);
  int p = p0;
  if (bit == 0) {
    p += (kOne - p) >> shift;
  } else {
    p -= p >> shift;
  }
  p0 = static_cast<std::uint16_t>(std::clamp<int>(p, kMinP0, kOne - kMinP0));
  if (count < 255) ++count;
}

// ---------------------------------------------------------------------------------------------
// Encoder

void ArithmeticEncoder::ShiftLow() {
  // The top byte of low is final unless it is 0xFF without a carry: then it may still become
  // 0x00 by a later carry, so it joins the run of pending 0xFF bytes behind the cached byte.
  if (static_cast<std::uint32_t>(low_) < 0xFF000000u || (low_ >> 32) != 0) {
    const auto carry = static_cast<std::uint8_t>(low_ >> 32);
    std::uint8_t byte = cache_;
    do {
      const auto out = static_cast<std::uint8_t>(byte + carry);
      if (first_byte_) {
        first_byte_ = false;  // LZMA's first byte, always 0: the code interval starts below 2^32
      } else {
        bytes_.push_back(out);
      }
      byte = 0xFF;
    } while (--cache_size_ != 0);
    cache_ = static_cast<std::uint8_t>(low_ >> 24);
  }
  ++cache_size_;
  low_ = (low_ & 0x00FFFFFFu) << 8;
}

void ArithmeticEncoder::Normalise() {
  while (range_ < kTop) {
    range_ <<= 8;
    ShiftLow();
  }
}

void ArithmeticEncoder::EncodeBit(int bit, AdaptiveBitModel& model) {
  if (finished_) throw std::logic_error("ArithmeticEncoder: EncodeBit after Finish");
  const std::uint32_t bound = (range_ >> AdaptiveBitModel::kBits) * model.p0;
  if (bit == 0) {
    range_ = bound;
  } else {
    low_ += bound;
    range_ -= bound;
  }
  model.Update(bit);
  Normalise();
}

void ArithmeticEncoder::EncodeRawBits(std::uint32_t value, int count) {
  if (finished_) throw std::logic_error("ArithmeticEncoder: EncodeRawBits after Finish");
  if (count < 0 || count > 32) throw std::invalid_argument("EncodeRawBits: count must be 0…32");
  for (int i = count - 1; i >= 0; --i) {
    range_ >>= 1;
    if ((value >> i) & 1u) low_ += range_;
    Normalise();
  }
}

std::vector<std::uint8_t> ArithmeticEncoder::Finish() {
  if (finished_) throw std::logic_error("ArithmeticEncoder: Finish called twice");
  finished_ = true;
  // Any value in [low, low + range) identifies the code. range ≥ 2^24, so the interval holds a
  // multiple of 2^24: its three low bytes are zero and left for the decoder to supply.
  low_ = (low_ + (kTop - 1)) & ~std::uint64_t{kTop - 1};
  ShiftLow();  // settles the pending bytes (and any carry); the top byte of the value is cached
  ShiftLow();  // writes it
  return std::move(bytes_);
}

// ---------------------------------------------------------------------------------------------
// Decoder

ArithmeticDecoder::ArithmeticDecoder(std::span<const std::uint8_t> bytes) : bytes_(bytes) {
  for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | NextByte();
}

std::uint8_t ArithmeticDecoder::NextByte() {
  const std::size_t at = position_++;
  if (at < bytes_.size()) return bytes_[at];
  if (at >= bytes_.size() + kImplicitZeroBytes) overrun_ = true;
  return 0;
}

void ArithmeticDecoder::Normalise() {
  while (range_ < kTop) {
    range_ <<= 8;
    code_ = (code_ << 8) | NextByte();
  }
}

int ArithmeticDecoder::DecodeBit(AdaptiveBitModel& model) {
  // A corrupt code may hold code ≥ range; unsigned arithmetic keeps that defined (it decodes
  // garbage, which the container's CRC and range checks catch).
  const std::uint32_t bound = (range_ >> AdaptiveBitModel::kBits) * model.p0;
  int bit;
  if (code_ < bound) {
    range_ = bound;
    bit = 0;
  } else {
    code_ -= bound;
    range_ -= bound;
    bit = 1;
  }
  model.Update(bit);
  Normalise();
  return bit;
}

std::uint32_t ArithmeticDecoder::DecodeRawBits(int count) {
  if (count < 0 || count > 32) throw std::invalid_argument("DecodeRawBits: count must be 0…32");
  std::uint32_t value = 0;
  for (int i = 0; i < count; ++i) {
    range_ >>= 1;
    std::uint32_t bit = 0;
    if (code_ >= range_) {
      code_ -= range_;
      bit = 1;
    }
    value = (value << 1) | bit;
    Normalise();
  }
  return value;
}

// ---------------------------------------------------------------------------------------------
// Integers

void AdaptiveIntegerModel::Encode(ArithmeticEncoder& encoder, std::int64_t value) {
  if (value <= -kLimit || value >= kLimit) {
    throw std::invalid_argument("AdaptiveIntegerModel: |value| must be below 2^30, got " + std::to_string(value));
  }
  encoder.EncodeBit(value != 0, zero_);
  if (value == 0) return;
  encoder.EncodeBit(value < 0, sign_);
  const auto magnitude = static_cast<std::uint32_t>(value < 0 ? -value : value);
  const int exponent = std::bit_width(magnitude) - 1;  // 0…29
  for (int i = 0; i < exponent; ++i) encoder.EncodeBit(1, exponent_[i]);
  encoder.EncodeBit(0, exponent_[exponent]);
  if (exponent >= 1) {
    encoder.EncodeBit((magnitude >> (exponent - 1)) & 1u, mantissa_[exponent]);
    encoder.EncodeRawBits(magnitude & ((1u << (exponent - 1)) - 1u), exponent - 1);
  }
}

bool AdaptiveIntegerModel::Decode(ArithmeticDecoder& decoder, std::int64_t& value) {
  value = 0;
  if (decoder.DecodeBit(zero_) == 0) return true;
  const bool negative = decoder.DecodeBit(sign_) != 0;
  int exponent = 0;
  while (decoder.DecodeBit(exponent_[exponent]) != 0) {
    if (++exponent > kMaxExponent) return false;
  }
  std::uint32_t magnitude = 1;
  if (exponent >= 1) {
    magnitude = (magnitude << 1) | static_cast<std::uint32_t>(decoder.DecodeBit(mantissa_[exponent]));
    magnitude = (magnitude << (exponent - 1)) | decoder.DecodeRawBits(exponent - 1);
  }
  value = negative ? -static_cast<std::int64_t>(magnitude) : static_cast<std::int64_t>(magnitude);
  return true;
}

}  // namespace viaface::codex
