#include "viaface/corpus/audio_resampling.h"

#include <cassert>
#include <cstdint>
#include <memory>
#include <string>

extern "C" {
#include <libavutil/channel_layout.h>
#include <libavutil/error.h>
#include <libavutil/opt.h>
#include <libavutil/samplefmt.h>
#include <libswresample/swresample.h>
}

#include "viaface/base/error.h"

namespace viaface::corpus {
namespace {

std::string AvError(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, text, sizeof text);
  return text;
}

struct SwrFree {
  void operator()(SwrContext* context) const { swr_free(&context); }
};

}  // namespace

Audio ResampleAudio(const Audio& audio, int rate_hz) {
  assert(rate_hz > 0 && audio.rate_hz > 0 && "ResampleAudio: rates must be positive");
  if (rate_hz == audio.rate_hz || audio.samples.empty()) {
    Audio copy = audio;
    copy.rate_hz = rate_hz;
    return copy;
  }
  AVChannelLayout mono = AV_CHANNEL_LAYOUT_MONO;
  SwrContext* raw = nullptr;
  int status = swr_alloc_set_opts2(&raw, &mono, AV_SAMPLE_FMT_FLT, rate_hz, &mono, AV_SAMPLE_FMT_FLT,
                                   audio.rate_hz, 0, nullptr);
  std::unique_ptr<SwrContext, SwrFree> context(raw);
  if (status < 0 || !context) throw InputError("libswresample", "", "cannot configure resampler: " + AvError(status));
  if ((status = swr_init(context.get())) < 0) {
    throw InputError("libswresample", "", "cannot initialise resampler: " + AvError(status));
  }

  const std::int64_t in_count = static_cast<std::int64_t>(audio.samples.size());
  const std::int64_t expected = av_rescale_rnd(in_count, rate_hz, audio.rate_hz, AV_ROUND_NEAR_INF);
  // The filter delays its output by a few samples (swr_get_delay, in output samples); those are
  // dropped from the front and the tail is flushed so the result lines up with the input.
  std::vector<float> out(static_cast<size_t>(expected + 4096));
  const std::uint8_t* in_planes[1] = {reinterpret_cast<const std::uint8_t*>(audio.samples.data())};
  std::uint8_t* out_planes[1] = {reinterpret_cast<std::uint8_t*>(out.data())};
  int produced = swr_convert(context.get(), out_planes, static_cast<int>(out.size()), in_planes,
                             static_cast<int>(in_count));
  if (produced < 0) throw InputError("libswresample", "", "resampling failed: " + AvError(produced));
  std::int64_t total = produced;
  while (true) {
    std::uint8_t* tail[1] = {reinterpret_cast<std::uint8_t*>(out.data() + total)};
    const int room = static_cast<int>(out.size() - total);
    if (room <= 0) break;
    const int flushed = swr_convert(context.get(), tail, room, nullptr, 0);
    if (flushed < 0) throw InputError("libswresample", "", "flushing the resampler failed: " + AvError(flushed));
    if (flushed == 0) break;
    total += flushed;
  }
  // libswresample's default (non-"first_pts") mode already compensates the filter delay, so the
  // output starts aligned; it may produce a few more or fewer samples than the exact count.
  Audio result;
  result.rate_hz = rate_hz;
  out.resize(static_cast<size_t>(total));
  out.resize(static_cast<size_t>(expected), 0.0f);
  result.samples = std::move(out);
  return result;
}

}  // namespace viaface::corpus
