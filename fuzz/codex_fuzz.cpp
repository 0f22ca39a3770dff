// libFuzzer target for the .codex decoder (codex::DecodeCodex, on base's binary container): any
// bytes give a codex or an InputError, never a crash or another exception. Each input is decoded
// as given, and again with its JSON header length and last four bytes repaired (the length set
// to where the header's outermost object ends, the CRC-32 recomputed), so that the fuzzer reaches
// the header fields, the arrays and Codex::FromContents without forging them. An accepted file
// must re-encode to exactly its own bytes (the decoder refuses anything non-canonical), and every
// token, the description and the JSON dump must be computable. Seeds: fuzz/make_fuzz_seeds.cpp.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "viaface/base/checksum.h"
#include "viaface/base/error.h"
#include "viaface/codex/codex_file.h"

namespace {

using namespace viaface::codex;

constexpr std::size_t kPreambleBytes = 32, kChecksumBytes = 4;

void DecodeAndCheck(std::span<const std::uint8_t> bytes) {
  try {
    const Codex codex = DecodeCodex(bytes, "fuzz.codex");
    const std::vector<std::uint8_t> again = EncodeCodex(codex);
    if (!std::equal(again.begin(), again.end(), bytes.begin(), bytes.end())) __builtin_trap();
    for (const CodexToken& token : codex.tokens()) {
      const ViaPointArrays via = codex.NormalisedTokenViaPoints(token);
      if (via.via_point_count() < 2 || via.channel_count() != codex.channel_count()) __builtin_trap();
      for (int i = 1; i < via.via_point_count(); ++i) {
        if (!(via.times[i] > via.times[i - 1])) __builtin_trap();
      }
      (void)codex.TokenPhoneDurations(token);
    }
    (void)DescribeCodex(codex);
    (void)CodexToJson(codex, true);
  } catch (const viaface::InputError&) {
    // Expected for malformed input.
  }
}

/// Where the JSON object starting at `begin` ends (one past its closing brace), or 0: braces
/// counted outside strings, so a mutation that lengthens or shortens the header keeps it whole.
std::size_t JsonObjectEnd(std::span<const std::uint8_t> bytes, std::size_t begin) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (std::size_t i = begin; i < bytes.size(); ++i) {
    const std::uint8_t c = bytes[i];
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      ++depth;
    } else if ((c == '}' || c == ']') && --depth == 0) {
      return i + 1;
    }
  }
  return 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  DecodeAndCheck(bytes);
  if (size >= kPreambleBytes + kChecksumBytes) {
    std::vector<std::uint8_t> fixed(bytes.begin(), bytes.end());
    const std::size_t end = JsonObjectEnd(bytes, kPreambleBytes);
    if (end > kPreambleBytes && end <= size - kChecksumBytes) {
      const std::uint64_t length = end - kPreambleBytes;
      std::memcpy(fixed.data() + 24, &length, sizeof length);
    }
    const std::uint32_t crc = viaface::base::Crc32(std::span(fixed).first(size - kChecksumBytes));
    std::memcpy(fixed.data() + size - kChecksumBytes, &crc, sizeof crc);
    DecodeAndCheck(fixed);
  }
  return 0;
}
