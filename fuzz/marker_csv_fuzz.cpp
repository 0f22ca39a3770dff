// libFuzzer target for the viaface marker CSV reader: any bytes give a track or an InputError, never a crash.
#include <cstddef>
#include <cstdint>

#include "marker_file_fuzz_input.h"
#include "viaface/base/error.h"
#include "viaface/corpus/marker_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    viaface::corpus::ReadMarkerCsv(viaface::fuzz::WriteFuzzInput(data, size, ".csv"));
  } catch (const viaface::InputError&) {
    // expected for malformed input
  }
  return 0;
}
