// libFuzzer target for the Qualisys TSV reader: any bytes give a track or an InputError, never a crash.
#include <cstddef>
#include <cstdint>

#include "marker_file_fuzz_input.h"
#include "viaface/base/error.h"
#include "viaface/corpus/qualisys_tsv.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    viaface::corpus::ReadQualisysTsv(viaface::fuzz::WriteFuzzInput(data, size, ".tsv"));
  } catch (const viaface::InputError&) {
    // expected for malformed input
  }
  return 0;
}
