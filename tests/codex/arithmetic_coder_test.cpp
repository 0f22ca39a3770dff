// The adaptive binary range coder and the adaptive Exp-Golomb integer code: round trips under
// skewed statistics, a hand-derived known answer, compression near the entropy, truncation.
#include "viaface/codex/arithmetic_coder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <vector>

namespace viaface::codex {
namespace {

TEST(ArithmeticCoder, RandomBitsUnderSkewedProbabilitiesRoundTrip) {
  const std::vector<double> p1 = {0.001, 0.05, 0.3, 0.5, 0.8, 0.999};
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(p1.size()));  // size(): a raw field
  std::uniform_int_distribution<int> width(0, 32);
  struct Symbol {
    int kind, bits;
    std::uint32_t value;
  };
  std::vector<Symbol> symbols;
  for (int i = 0; i < 20000; ++i) {
    const int kind = pick(rng);
    if (kind == static_cast<int>(p1.size())) {
      const int bits = width(rng);
      const std::uint32_t value = bits == 0 ? 0u : static_cast<std::uint32_t>(rng()) >> (32 - bits);
      symbols.push_back({kind, bits, value});
    } else {
      symbols.push_back({kind, 1, std::bernoulli_distribution(p1[kind])(rng) ? 1u : 0u});
    }
  }
  ArithmeticEncoder encoder;
  std::vector<AdaptiveBitModel> models(p1.size());
  for (const Symbol& s : symbols) {
    if (s.kind == static_cast<int>(p1.size())) {
      encoder.EncodeRawBits(s.value, s.bits);
    } else {
      encoder.EncodeBit(static_cast<int>(s.value), models[s.kind]);
    }
  }
  const std::vector<std::uint8_t> code = encoder.Finish();

  ArithmeticDecoder decoder(code);
  std::vector<AdaptiveBitModel> decoder_models(p1.size());
  for (std::size_t i = 0; i < symbols.size(); ++i) {
    const Symbol& s = symbols[i];
    const std::uint32_t got = s.kind == static_cast<int>(p1.size())
                                  ? decoder.DecodeRawBits(s.bits)
                                  : static_cast<std::uint32_t>(decoder.DecodeBit(decoder_models[s.kind]));
    ASSERT_EQ(got, s.value) << "symbol " << i;
  }
  EXPECT_FALSE(decoder.overrun());
  // The decoder reads the code exactly, plus the three zero bytes the flush leaves implicit.
  EXPECT_EQ(decoder.bytes_consumed(), code.size() + ArithmeticDecoder::kImplicitZeroBytes);
}

TEST(ArithmeticCoder, EightRawBitsGiveTheHandDerivedCode) {
  // Raw bits 1010 0101 halve the range eight times from 0xFFFFFFFF and add it for each 1:
  // low = 0x7FFFFFFF + 0x1FFFFFFF + 0x03FFFFFF + 0x00FFFFFF = 0xA4FFFFFC, range 0x00FFFFFF.
  // Normalising shifts out 0xA4 (cached); low = 0xFFFFFC00, range 0xFFFFFF00. The flush rounds
  // low up to a multiple of 2^24, 0x1'0000'0000: the carry makes the cached byte 0xA5, then the
  // top byte of the value, 0x00, follows (its three zero low bytes stay implicit).
  ArithmeticEncoder encoder;
  encoder.EncodeRawBits(0xA5, 8);
  EXPECT_EQ(encoder.Finish(), (std::vector<std::uint8_t>{0xA5, 0x00}));

  ArithmeticEncoder empty;
  EXPECT_EQ(empty.Finish(), std::vector<std::uint8_t>{0x00});
}

TEST(ArithmeticCoder, EncodingIsDeterministic) {
  auto encode = [] {
    std::mt19937 rng(3);
    ArithmeticEncoder encoder;
    AdaptiveIntegerModel a, b;
    std::geometric_distribution<int> geometric(0.2);
    for (int i = 0; i < 5000; ++i) {
      a.Encode(encoder, geometric(rng) * (i % 2 ? 1 : -1));
      b.Encode(encoder, static_cast<std::int64_t>(rng() % 1000) - 500);
    }
    return encoder.Finish();
  };
  const std::vector<std::uint8_t> first = encode();
  EXPECT_EQ(first, encode());
  EXPECT_GT(first.size(), 1000u);
}

TEST(ArithmeticCoder, SkewedBernoulliSourceCodesWithinFivePercentOfItsEntropy) {
  const int n = 100000;
  const double p = 0.05;
  std::mt19937 rng(11);
  std::bernoulli_distribution source(p);
  std::vector<int> bits(n);
  int ones = 0;
  for (int& bit : bits) ones += bit = source(rng) ? 1 : 0;
  ArithmeticEncoder encoder;
  AdaptiveBitModel model;
  for (int bit : bits) encoder.EncodeBit(bit, model);
  const std::vector<std::uint8_t> code = encoder.Finish();

  auto entropy = [](double q) { return -q * std::log2(q) - (1 - q) * std::log2(1 - q); };
  const double bound_bits = n * entropy(p);                                    // ≈ 28 640
  const double empirical_bits = n * entropy(static_cast<double>(ones) / n);    // what any code needs
  const double coded_bits = 8.0 * static_cast<double>(code.size());
  EXPECT_LT(coded_bits, 1.05 * bound_bits) << "n·H(p) = " << bound_bits;
  EXPECT_LT(coded_bits, 1.05 * empirical_bits);
  EXPECT_GT(coded_bits, 0.99 * empirical_bits) << "cannot beat the empirical entropy by much";
  std::printf("p = 0.05, n = 100000: %.0f coded bits, n·H(p) = %.0f, ratio %.4f\n", coded_bits, bound_bits,
              coded_bits / bound_bits);

  ArithmeticDecoder decoder(code);
  AdaptiveBitModel decoder_model;
  for (int i = 0; i < n; ++i) ASSERT_EQ(decoder.DecodeBit(decoder_model), bits[i]) << "bit " << i;
  EXPECT_FALSE(decoder.overrun());
}

TEST(ArithmeticCoder, TheFirstFewBitsAlreadyAdaptTheModel) {
  // Via-point streams are short: a model must learn within tens of bits, not hundreds.
  AdaptiveBitModel model;
  for (int i = 0; i < 20; ++i) model.Update(0);
  EXPECT_GT(model.p0, 0.9 * AdaptiveBitModel::kOne);
  // Bounded, so no bit is free and none costs more than 9 bits; at the slowest rate (shift 7)
  // an update stops moving p0 within 2^7 of the ends.
  for (int i = 0; i < 10000; ++i) model.Update(0);
  EXPECT_LE(model.p0, AdaptiveBitModel::kOne - AdaptiveBitModel::kMinP0);
  EXPECT_GT(model.p0, AdaptiveBitModel::kOne - 128);
  for (int i = 0; i < 10000; ++i) model.Update(1);
  EXPECT_GE(model.p0, AdaptiveBitModel::kMinP0);
  EXPECT_LT(model.p0, 128);
}

TEST(AdaptiveIntegerModel, IntegersOfSeveralDistributionsRoundTrip) {
  std::mt19937 rng(5);
  std::vector<std::vector<std::int64_t>> streams(5);
  const std::int64_t max = AdaptiveIntegerModel::kLimit - 1;
  streams[0] = {0, 1, -1, 0, 0, 2, -2, 3, -3, max, -max, std::int64_t{1} << 29, -(std::int64_t{1} << 29), 0};
  std::geometric_distribution<int> geometric(0.3);
  std::normal_distribution<double> wide(0.0, 1e6);
  std::uniform_int_distribution<std::int64_t> uniform(-max, max);
  for (int i = 0; i < 3000; ++i) {
    streams[1].push_back(geometric(rng) * (rng() % 2 ? 1 : -1));                 // Laplacian-like
    streams[2].push_back(static_cast<std::int64_t>(std::llround(wide(rng))));     // wide normal
    streams[3].push_back(uniform(rng));                                          // anything
    streams[4].push_back(i % 7 == 0 ? 0 : (std::int64_t{1} << (i % 30)) - 1);     // every exponent
  }
  ArithmeticEncoder encoder;
  std::vector<AdaptiveIntegerModel> models(streams.size());
  for (std::size_t i = 0; i < 3000; ++i) {
    for (std::size_t s = 0; s < streams.size(); ++s) {
      if (i < streams[s].size()) models[s].Encode(encoder, streams[s][i]);
    }
  }
  const std::vector<std::uint8_t> code = encoder.Finish();
  ArithmeticDecoder decoder(code);
  std::vector<AdaptiveIntegerModel> decoder_models(streams.size());
  for (std::size_t i = 0; i < 3000; ++i) {
    for (std::size_t s = 0; s < streams.size(); ++s) {
      if (i >= streams[s].size()) continue;
      std::int64_t value = 12345;
      ASSERT_TRUE(decoder_models[s].Decode(decoder, value));
      ASSERT_EQ(value, streams[s][i]) << "stream " << s << ", value " << i;
    }
  }
  EXPECT_FALSE(decoder.overrun());
  EXPECT_EQ(decoder.bytes_consumed(), code.size() + ArithmeticDecoder::kImplicitZeroBytes);
}

TEST(AdaptiveIntegerModel, ValuesBeyondTheLimitAreRefused) {
  ArithmeticEncoder encoder;
  AdaptiveIntegerModel model;
  EXPECT_THROW(model.Encode(encoder, AdaptiveIntegerModel::kLimit), std::invalid_argument);
  EXPECT_THROW(model.Encode(encoder, -AdaptiveIntegerModel::kLimit), std::invalid_argument);
}

TEST(AdaptiveIntegerModel, SmallResidualsCostFewBits) {
  // Residuals mostly 0 and ±1, as a well-predicted channel gives: well under 2 bits each.
  std::mt19937 rng(9);
  std::discrete_distribution<int> residual({1, 6, 1});  // −1, 0, +1
  ArithmeticEncoder encoder;
  AdaptiveIntegerModel model;
  const int n = 5000;
  for (int i = 0; i < n; ++i) model.Encode(encoder, residual(rng) - 1);
  const double bits_per_value = 8.0 * static_cast<double>(encoder.Finish().size()) / n;
  // Entropy of (1/8, 3/4, 1/8) is 1.061 bits.
  EXPECT_LT(bits_per_value, 1.061 * 1.05);
  EXPECT_GT(bits_per_value, 1.061 * 0.95);
}

TEST(ArithmeticDecoder, ATruncatedCodeSetsOverrunAtEveryLength) {
  std::mt19937 rng(13);
  std::geometric_distribution<int> geometric(0.1);
  std::vector<std::int64_t> values(400);
  for (std::int64_t& v : values) v = geometric(rng) - 3;
  ArithmeticEncoder encoder;
  AdaptiveIntegerModel model;
  for (std::int64_t v : values) model.Encode(encoder, v);
  const std::vector<std::uint8_t> code = encoder.Finish();
  ASSERT_GT(code.size(), 50u);
  for (std::size_t length = 0; length < code.size(); ++length) {
    ArithmeticDecoder decoder(std::span<const std::uint8_t>(code).first(length));
    AdaptiveIntegerModel decoder_model;
    std::int64_t value = 0;
    for (std::size_t i = 0; i < values.size(); ++i) decoder_model.Decode(decoder, value);
    EXPECT_TRUE(decoder.overrun()) << "code cut to " << length << " of " << code.size() << " bytes";
  }
}

TEST(ArithmeticDecoder, DecodingNothingYieldsZerosAndOverrun) {
  ArithmeticDecoder decoder(std::span<const std::uint8_t>{});
  AdaptiveBitModel model;
  for (int i = 0; i < 100; ++i) EXPECT_EQ(decoder.DecodeBit(model), 0);
  EXPECT_EQ(decoder.DecodeRawBits(32), 0u);
  EXPECT_TRUE(decoder.overrun());
}

TEST(AdaptiveIntegerModel, AnImpossibleExponentIsReportedNotThrown) {
  // All-ones code bytes decode as 1 bits forever: nonzero, negative, an endless exponent.
  const std::vector<std::uint8_t> ones(64, 0xFF);
  ArithmeticDecoder decoder(ones);
  AdaptiveIntegerModel model;
  std::int64_t value = 7;
  EXPECT_FALSE(model.Decode(decoder, value));
  EXPECT_EQ(value, 0);
}

TEST(ArithmeticEncoder, UseAfterFinishIsAProgrammerError) {
  ArithmeticEncoder encoder;
  AdaptiveBitModel model;
  encoder.Finish();
  EXPECT_THROW(encoder.EncodeBit(0, model), std::logic_error);
  EXPECT_THROW(encoder.Finish(), std::logic_error);
}

}  // namespace
}  // namespace viaface::codex
