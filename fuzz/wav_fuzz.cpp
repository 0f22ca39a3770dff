// libFuzzer target for the audio reader (libsndfile through corpus::ReadAudioFromMemory): any
// bytes give audio or an InputError, never a crash. libsndfile itself is not instrumented, so
// coverage guidance comes from our side only; ASan still catches overruns into our buffers.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "viaface/base/error.h"
#include "viaface/corpus/audio.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace viaface::corpus;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    const Audio audio = ReadAudioFromMemory(bytes, "fuzz.wav");
    if (audio.rate_hz <= 0 || audio.samples.empty()) __builtin_trap();  // ReadAudio promises both
    volatile double sink = 0.0;
    for (float sample : audio.samples) sink = sink + sample;
    (void)sink;
    ReadAudioFromMemory(bytes, "fuzz.wav", {.channel = 0});
  } catch (const viaface::InputError&) {
    // Expected for malformed input.
  }
  return 0;
}
