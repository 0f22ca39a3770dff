// libFuzzer target for the TextGrid reader: any bytes give labels or an InputError, never a
// crash; and what was read writes and reads back to the same labels (long and short forms).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "viaface/base/error.h"
#include "viaface/corpus/textgrid.h"

namespace {

bool SameTiers(const viaface::corpus::Labels& a, const viaface::corpus::Labels& b) {
  if (a.tiers.size() != b.tiers.size()) return false;
  for (size_t t = 0; t < a.tiers.size(); ++t) {
    const auto& x = a.tiers[t];
    const auto& y = b.tiers[t];
    if (x.name != y.name || x.labels.size() != y.labels.size()) return false;
    for (size_t i = 0; i < x.labels.size(); ++i) {
      if (x.labels[i].start_s != y.labels[i].start_s || x.labels[i].end_s != y.labels[i].end_s ||
          x.labels[i].text != y.labels[i].text) {
        return false;
      }
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace viaface::corpus;
  Labels labels;
  try {
    labels = ParseTextGrid(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.TextGrid");
  } catch (const viaface::InputError&) {
    return 0;  // expected for malformed input
  }
  for (bool short_form : {false, true}) {
    const Labels back = ParseTextGrid(FormatTextGrid(labels, {.short_form = short_form, .fill_gaps = false}), "back");
    if (!SameTiers(labels, back)) __builtin_trap();
  }
  return 0;
}
