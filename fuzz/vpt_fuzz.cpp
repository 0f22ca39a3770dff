// libFuzzer target for the .vpt decoder (codex::DecodeViaPointStream): any bytes give a stream
// or an InputError, never a crash or another exception. Each input is decoded twice: as given,
// and with its last four bytes replaced by the CRC-32 of the rest, so that the fuzzer reaches
// the payload decoder without having to forge checksums. A decoded stream must hold what the
// decoder promises and survive re-encoding unchanged.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "viaface/base/checksum.h"
#include "viaface/base/error.h"
#include "viaface/codex/viapoint_stream.h"

namespace {

void DecodeAndCheck(std::span<const std::uint8_t> bytes) {
  using namespace viaface::codex;
  try {
    StreamSize size;
    const ViaPointStream stream = DecodeViaPointStream(bytes, "fuzz.vpt", &size);
    if (size.total_bits() != 8 * static_cast<std::int64_t>(bytes.size())) __builtin_trap();
    const int channels = static_cast<int>(stream.header.channel_names.size());
    if (channels < 1 || stream.header.quantiser_steps.size() != channels || stream.values.cols() != channels ||
        stream.values.rows() != stream.array_count()) {
      __builtin_trap();
    }
    for (int i = 1; i < stream.array_count(); ++i) {
      if (stream.ticks[i] <= stream.ticks[i - 1]) __builtin_trap();
    }
    // What was accepted encodes and decodes back to the same stream (the bytes may differ only
    // in the arithmetic code's flush, which any value of the final interval satisfies).
    const std::vector<std::uint8_t> again = EncodeViaPointStream(stream);
    const ViaPointStream back = DecodeViaPointStream(again, "fuzz-again.vpt");
    if (back.ticks != stream.ticks || back.values != stream.values ||
        back.header.channel_names != stream.header.channel_names ||
        back.header.model_fingerprint != stream.header.model_fingerprint) {
      __builtin_trap();
    }
    (void)Dequantise(stream);
  } catch (const viaface::InputError&) {
    // Expected for malformed input.
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  DecodeAndCheck(bytes);
  if (size >= 8) {
    std::vector<std::uint8_t> fixed(bytes.begin(), bytes.end());
    const std::uint32_t crc = viaface::base::Crc32(std::span(fixed).first(size - 4));
    for (int i = 0; i < 4; ++i) fixed[size - 4 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
    DecodeAndCheck(fixed);
  }
  return 0;
}
