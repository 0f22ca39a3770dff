// libFuzzer target for the C3D reader: any bytes must give a track or an InputError, never a
// crash, hang or out-of-bounds read (build with clang, -fsanitize=fuzzer,address,undefined).
#include <cstddef>
#include <cstdint>
#include <span>

#include "viaface/base/error.h"
#include "viaface/corpus/c3d.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const viaface::corpus::C3dPoints points =
        viaface::corpus::ReadC3dPointsFromMemory(std::span<const std::uint8_t>(data, size), "fuzz.c3d");
    // Touch the result so the sanitizers see every element the reader claims to have filled.
    volatile double sink = points.track.positions.sum() + points.residual_mm.sum();
    (void)sink;
  } catch (const viaface::InputError&) {
    // Expected for malformed input.
  }
  return 0;
}
