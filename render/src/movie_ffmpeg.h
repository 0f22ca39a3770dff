// Shared by the movie writer and reader and the JPEG codec: FFmpeg headers, error text, owning handles.
#pragma once

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/audio_fifo.h>
#include <libavutil/channel_layout.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libavutil/pixdesc.h>
#include <libswresample/swresample.h>
#include <libswscale/swscale.h>
}

#include "viaface/base/error.h"

#include <filesystem>
#include <memory>
#include <string>

namespace viaface::render::movie_internal {

/// FFmpeg's message for an AVERROR code (av_strerror).
inline std::string AvErrorText(int error) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(error, text, sizeof text);
  return text;
}

/// InputError "file: place: what: <FFmpeg's text>".
[[noreturn]] inline void ThrowAv(const std::filesystem::path& file, const std::string& place,
                                 const std::string& what, int error) {
  throw InputError(file.string(), place, what + ": " + AvErrorText(error));
}

[[noreturn]] inline void Throw(const std::filesystem::path& file, const std::string& place,
                               const std::string& cause) {
  throw InputError(file.string(), place, cause);
}

struct InputCloser { void operator()(AVFormatContext* c) const { avformat_close_input(&c); } };
struct CodecFreer { void operator()(AVCodecContext* c) const { avcodec_free_context(&c); } };
struct FrameFreer { void operator()(AVFrame* f) const { av_frame_free(&f); } };
struct PacketFreer { void operator()(AVPacket* p) const { av_packet_free(&p); } };
struct SwrFreer { void operator()(SwrContext* s) const { swr_free(&s); } };
struct SwsFreer { void operator()(SwsContext* s) const { sws_freeContext(s); } };

using InputPtr = std::unique_ptr<AVFormatContext, InputCloser>;
using CodecPtr = std::unique_ptr<AVCodecContext, CodecFreer>;
using FramePtr = std::unique_ptr<AVFrame, FrameFreer>;
using PacketPtr = std::unique_ptr<AVPacket, PacketFreer>;
using SwrPtr = std::unique_ptr<SwrContext, SwrFreer>;
using SwsPtr = std::unique_ptr<SwsContext, SwsFreer>;

}  // namespace viaface::render::movie_internal
