#include "viaface/render/png_io.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavutil/error.h>
#include <libavutil/frame.h>
#include <libavutil/imgutils.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}


#include <array>
#include <cassert>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"

namespace viaface::render {

namespace {

constexpr std::array<std::uint8_t, 8> kPngSignature = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

std::string AvText(int error) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(error, text, sizeof text);
  return text;
}

[[noreturn]] void Fail(const std::filesystem::path& path, const std::string& place, const std::string& cause) {
  throw InputError(path.string(), place, cause);
}

struct CodecContextFree {
  void operator()(AVCodecContext* c) const { avcodec_free_context(&c); }
};
struct FrameFree {
  void operator()(AVFrame* f) const { av_frame_free(&f); }
};
struct PacketFree {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};
struct SwsFree {
  void operator()(SwsContext* s) const { sws_freeContext(s); }
};
using CodecContextPtr = std::unique_ptr<AVCodecContext, CodecContextFree>;
using FramePtr = std::unique_ptr<AVFrame, FrameFree>;
using PacketPtr = std::unique_ptr<AVPacket, PacketFree>;

/// Encodes the image into the bytes of a PNG file.
std::vector<std::uint8_t> EncodePngBytes(const std::filesystem::path& path, const Image& image) {
  const AVCodec* codec = avcodec_find_encoder(AV_CODEC_ID_PNG);
  if (codec == nullptr) Fail(path, "encoding", "this FFmpeg has no PNG encoder");
  CodecContextPtr context(avcodec_alloc_context3(codec));
  FramePtr frame(av_frame_alloc());
  PacketPtr packet(av_packet_alloc());
  if (!context || !frame || !packet) Fail(path, "encoding", "out of memory");
  const bool alpha = image.has_alpha();
  const AVPixelFormat format = alpha ? AV_PIX_FMT_RGBA : AV_PIX_FMT_RGB24;
  context->width = image.width;
  context->height = image.height;
  context->pix_fmt = format;
  context->time_base = {1, 1};
  // Square pixels said in the pHYs chunk (FFmpeg otherwise writes 0:0 there, which glTF's
  // validator reads as non-square pixels).
  context->sample_aspect_ratio = {1, 1};
  // Paeth prediction on every row (FFmpeg's default is none): 15–30 % smaller textures and stills
  // for about a fifth more time ("mixed", the best filter per row, saves 1–4 % more, slower).
  AVDictionary* settings = nullptr;
  av_dict_set(&settings, "pred", "paeth", 0);
  const int opened = avcodec_open2(context.get(), codec, &settings);
  av_dict_free(&settings);
  if (opened < 0) Fail(path, "encoding", "opening the PNG encoder: " + AvText(opened));

  // Wrap the image's rows without copying: RGB24 with a stride of 3 × width; with alpha, the
  // planes interleaved into RGBA first.
  std::vector<std::uint8_t> rgba;
  if (alpha) {
    const std::size_t pixels = std::size_t(image.width) * image.height;
    rgba.resize(4 * pixels);
    for (std::size_t i = 0; i < pixels; ++i) {
      std::memcpy(&rgba[4 * i], &image.rgb[3 * i], 3);
      rgba[4 * i + 3] = image.alpha[i];
    }
  }
  frame->format = format;
  frame->width = image.width;
  frame->height = image.height;
  frame->data[0] = alpha ? rgba.data() : const_cast<std::uint8_t*>(image.rgb.data());
  frame->linesize[0] = (alpha ? 4 : 3) * image.width;
  std::vector<std::uint8_t> bytes;
  int error = avcodec_send_frame(context.get(), frame.get());
  if (error >= 0) error = avcodec_send_frame(context.get(), nullptr);  // flush
  if (error < 0) Fail(path, "encoding", AvText(error));
  while ((error = avcodec_receive_packet(context.get(), packet.get())) >= 0) {
    bytes.insert(bytes.end(), packet->data, packet->data + packet->size);
    av_packet_unref(packet.get());
  }
  if (error != AVERROR_EOF) Fail(path, "encoding", AvText(error));
  if (bytes.empty()) Fail(path, "encoding", "the PNG encoder produced no data");
  return bytes;
}

/// Whether the decoded PNG carries transparency: an alpha channel (RGBA, grey + alpha, or the
/// tRNS colour key FFmpeg turns into one), or a palette with an entry that is not opaque (tRNS
/// on a palette image: FFmpeg's PAL8 palette is 0xAARRGGBB words).
bool HasAlpha(const AVFrame& frame) {
  const auto format = AVPixelFormat(frame.format);
  if (format == AV_PIX_FMT_PAL8) {
    const auto* palette = reinterpret_cast<const std::uint32_t*>(frame.data[1]);
    if (palette == nullptr) return false;
    for (int i = 0; i < 256; ++i)
      if ((palette[i] >> 24) != 0xFF) return true;
    return false;
  }
  const AVPixFmtDescriptor* descriptor = av_pix_fmt_desc_get(format);
  return descriptor != nullptr && (descriptor->flags & AV_PIX_FMT_FLAG_ALPHA) != 0;
}

}  // namespace

void WritePng(const std::filesystem::path& path, const Image& image) {
  assert(image.width > 0 && image.height > 0);
  assert(image.rgb.size() == std::size_t(3) * image.width * image.height);
  assert(!image.has_alpha() || image.alpha.size() == std::size_t(image.width) * image.height);
  const std::vector<std::uint8_t> bytes = EncodePngBytes(path, image);

  base::AtomicOutputFile out(path);
  std::FILE* file = std::fopen(out.temp_path().c_str(), "wb");
  if (file == nullptr) Fail(path, "creating " + out.temp_path().string(), std::strerror(errno));
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
  const int write_errno = written ? 0 : errno;
  if (std::fclose(file) != 0 || !written) Fail(path, "writing", std::strerror(write_errno != 0 ? write_errno : errno));
  out.Commit();
}

std::vector<std::uint8_t> EncodePng(const Image& image, const std::filesystem::path& name) {
  assert(image.width > 0 && image.height > 0);
  assert(image.rgb.size() == std::size_t(3) * image.width * image.height);
  assert(!image.has_alpha() || image.alpha.size() == std::size_t(image.width) * image.height);
  return EncodePngBytes(name, image);
}

Image ReadPng(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "opening", std::strerror(errno));
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) Fail(path, "reading", std::strerror(errno));
  return DecodePng(bytes, path);
}

Image DecodePng(const std::vector<std::uint8_t>& bytes, const std::filesystem::path& path) {
  if (bytes.size() < kPngSignature.size() || !std::equal(kPngSignature.begin(), kPngSignature.end(), bytes.begin()))
    Fail(path, "byte 0", "not a PNG file (no PNG signature)");

  const AVCodec* codec = avcodec_find_decoder(AV_CODEC_ID_PNG);
  if (codec == nullptr) Fail(path, "decoding", "this FFmpeg has no PNG decoder");
  CodecContextPtr context(avcodec_alloc_context3(codec));
  FramePtr frame(av_frame_alloc());
  PacketPtr packet(av_packet_alloc());
  if (!context || !frame || !packet) Fail(path, "decoding", "out of memory");
  context->thread_count = 1;  // frame threading would delay the one frame we want
  context->err_recognition = AV_EF_CRCCHECK | AV_EF_EXPLODE | AV_EF_BITSTREAM;  // refuse damaged files
  if (const int error = avcodec_open2(context.get(), codec, nullptr); error < 0)
    Fail(path, "decoding", "opening the PNG decoder: " + AvText(error));
  // One packet holds the whole file; the decoder wants input padding after it.
  if (const int error = av_new_packet(packet.get(), int(bytes.size())); error < 0)
    Fail(path, "decoding", AvText(error));
  std::memcpy(packet->data, bytes.data(), bytes.size());
  int error = avcodec_send_packet(context.get(), packet.get());
  if (error >= 0) error = avcodec_send_packet(context.get(), nullptr);
  if (error < 0) Fail(path, "decoding", AvText(error));
  error = avcodec_receive_frame(context.get(), frame.get());
  if (error < 0) Fail(path, "decoding", error == AVERROR_EOF ? "truncated or corrupt PNG (no image)" : AvText(error));
  if (frame->decode_error_flags != 0 || (frame->flags & AV_FRAME_FLAG_CORRUPT))
    Fail(path, "decoding", "corrupt PNG data");

  Image image;
  image.width = frame->width;
  image.height = frame->height;
  const std::size_t pixels = std::size_t(image.width) * image.height;
  image.rgb.resize(3 * pixels);
  const auto format = AVPixelFormat(frame->format);
  const bool alpha = HasAlpha(*frame);
  if (format == AV_PIX_FMT_RGB24 || format == AV_PIX_FMT_RGBA) {
    const int channels = format == AV_PIX_FMT_RGBA ? 4 : 3;
    if (alpha) image.alpha.resize(pixels);
    for (int y = 0; y < image.height; ++y) {
      const std::uint8_t* row = frame->data[0] + std::ptrdiff_t(frame->linesize[0]) * y;
      std::uint8_t* rgb = image.rgb.data() + std::size_t(3) * image.width * y;
      if (channels == 3) {
        std::memcpy(rgb, row, std::size_t(3) * image.width);
        continue;
      }
      std::uint8_t* a = image.alpha.data() + std::size_t(image.width) * y;
      for (int x = 0; x < image.width; ++x) {
        std::memcpy(rgb + 3 * x, row + 4 * x, 3);
        a[x] = row[4 * x + 3];
      }
    }
    return image;
  }
  // Everything else (grey, grey + alpha, 16-bit, palette with or without tRNS) through swscale
  // to RGBA or RGB.
  const AVPixelFormat target = alpha ? AV_PIX_FMT_RGBA : AV_PIX_FMT_RGB24;
  std::unique_ptr<SwsContext, SwsFree> sws(sws_getContext(image.width, image.height, format, image.width, image.height,
                                                          target, SWS_POINT, nullptr, nullptr, nullptr));
  if (!sws)
    Fail(path, "decoding", std::string("cannot convert pixel format ") + std::to_string(format) + " to RGB");
  std::vector<std::uint8_t> rgba(alpha ? 4 * pixels : 0);
  std::uint8_t* dst[4] = {alpha ? rgba.data() : image.rgb.data(), nullptr, nullptr, nullptr};
  int dst_stride[4] = {(alpha ? 4 : 3) * image.width, 0, 0, 0};
  sws_scale(sws.get(), frame->data, frame->linesize, 0, image.height, dst, dst_stride);
  if (alpha) {
    image.alpha.resize(pixels);
    for (std::size_t i = 0; i < pixels; ++i) {
      std::memcpy(&image.rgb[3 * i], &rgba[4 * i], 3);
      image.alpha[i] = rgba[4 * i + 3];
    }
  }
  return image;
}

}  // namespace viaface::render
