// libFuzzer target for the viaface labels JSON reader: any bytes give labels or an InputError,
// never a crash; and what was read writes and reads back to the same labels.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "viaface/base/error.h"
#include "viaface/corpus/labels_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace viaface::corpus;
  Labels labels;
  try {
    labels = ParseLabelsJson(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.json");
  } catch (const viaface::InputError&) {
    return 0;  // expected for malformed input
  }
  const Labels back = ParseLabelsJson(FormatLabelsJson(labels), "back.json");
  if (back.start_s != labels.start_s || back.end_s != labels.end_s || back.tiers.size() != labels.tiers.size()) {
    __builtin_trap();
  }
  for (size_t t = 0; t < labels.tiers.size(); ++t) {
    const auto& x = labels.tiers[t].labels;
    const auto& y = back.tiers[t].labels;
    if (labels.tiers[t].name != back.tiers[t].name || x.size() != y.size()) __builtin_trap();
    for (size_t i = 0; i < x.size(); ++i) {
      if (x[i].start_s != y[i].start_s || x[i].end_s != y[i].end_s || x[i].text != y[i].text) __builtin_trap();
    }
  }
  return 0;
}
