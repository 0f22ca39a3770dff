// libFuzzer target for the HTK / MOCHA .lab reader: any bytes give a tier or an InputError, never
// a crash; and what was read writes (seconds) and reads back to the same labels.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "viaface/base/error.h"
#include "viaface/corpus/htk_lab.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace viaface::corpus;
  LabelTier tier;
  try {
    tier = ParseHtkLab(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.lab");
  } catch (const viaface::InputError&) {
    return 0;  // expected for malformed input
  }
  const LabelTier back = ParseHtkLab(FormatHtkLab(tier, "back.lab"), "back.lab");
  if (back.labels.size() != tier.labels.size()) __builtin_trap();
  for (size_t i = 0; i < tier.labels.size(); ++i) {
    if (back.labels[i].start_s != tier.labels[i].start_s || back.labels[i].end_s != tier.labels[i].end_s ||
        back.labels[i].text != tier.labels[i].text) {
      __builtin_trap();
    }
  }
  return 0;
}
