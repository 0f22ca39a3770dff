#include "viaface/render/jpeg_io.h"

#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>

#include "movie_ffmpeg.h"

namespace viaface::render {
namespace {

using namespace movie_internal;

/// A scaler between packed RGB(A) and planar YUV, full range both sides with BT.601's matrix (the
/// JFIF colour space). The planar side is named by its non-J format (yuv420p, yuv444p): the
/// YUVJ names swscale calls deprecated, the range is given here instead.
SwsPtr JfifScaler(int width, int height, AVPixelFormat from, AVPixelFormat to, const std::string& name) {
  SwsPtr scaler(sws_getContext(width, height, from, width, height, to,
                               SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INP | SWS_FULL_CHR_H_INT, nullptr,
                               nullptr, nullptr));
  if (!scaler) Throw(name, "converting", "sws_getContext failed");
  const int* bt601 = sws_getCoefficients(SWS_CS_ITU601);
  sws_setColorspaceDetails(scaler.get(), bt601, 1, bt601, 1, 0, 1 << 16, 1 << 16);
  return scaler;
}

}  // namespace

std::vector<std::uint8_t> EncodeJpeg(const Image& image, const JpegOptions& options, const std::string& name) {
  assert(image.width > 0 && image.height > 0);
  assert(image.rgb.size() == std::size_t(3) * image.width * image.height);
  assert(options.qscale >= 1 && options.qscale <= 31);
  const AVCodec* codec = avcodec_find_encoder(AV_CODEC_ID_MJPEG);
  if (codec == nullptr) Throw(name, "encoding", "this FFmpeg has no mjpeg encoder");
  CodecPtr context(avcodec_alloc_context3(codec));
  FramePtr frame(av_frame_alloc());
  PacketPtr packet(av_packet_alloc());
  if (!context || !frame || !packet) Throw(name, "encoding", "out of memory");
  const AVPixelFormat planar = options.subsample_chroma ? AV_PIX_FMT_YUV420P : AV_PIX_FMT_YUV444P;
  context->width = image.width;
  context->height = image.height;
  context->pix_fmt = options.subsample_chroma ? AV_PIX_FMT_YUVJ420P : AV_PIX_FMT_YUVJ444P;
  context->color_range = AVCOL_RANGE_JPEG;
  context->time_base = {1, 1};
  context->sample_aspect_ratio = {1, 1};  // JFIF density 1:1 (square pixels)
  context->flags |= AV_CODEC_FLAG_QSCALE | AV_CODEC_FLAG_BITEXACT;
  context->global_quality = FF_QP2LAMBDA * options.qscale;
  context->qmin = context->qmax = options.qscale;  // FFmpeg's qmin 2 would clamp qscale 1
  if (const int error = avcodec_open2(context.get(), codec, nullptr); error < 0)
    ThrowAv(name, "encoding", "opening the mjpeg encoder", error);

  frame->format = planar;
  frame->width = image.width;
  frame->height = image.height;
  if (const int error = av_frame_get_buffer(frame.get(), 0); error < 0) ThrowAv(name, "encoding", "a frame", error);
  const SwsPtr scaler = JfifScaler(image.width, image.height, AV_PIX_FMT_RGB24, planar, name);
  const std::uint8_t* source[1] = {image.rgb.data()};
  const int stride[1] = {3 * image.width};
  sws_scale(scaler.get(), source, stride, 0, image.height, frame->data, frame->linesize);
  frame->format = context->pix_fmt;  // the same planes, tagged full range for the encoder
  frame->color_range = AVCOL_RANGE_JPEG;
  frame->quality = context->global_quality;
  frame->pts = 0;

  std::vector<std::uint8_t> bytes;
  int error = avcodec_send_frame(context.get(), frame.get());
  if (error >= 0) error = avcodec_send_frame(context.get(), nullptr);  // flush
  if (error < 0) ThrowAv(name, "encoding", "mjpeg", error);
  while ((error = avcodec_receive_packet(context.get(), packet.get())) >= 0) {
    bytes.insert(bytes.end(), packet->data, packet->data + packet->size);
    av_packet_unref(packet.get());
  }
  if (error != AVERROR_EOF) ThrowAv(name, "encoding", "mjpeg", error);
  if (bytes.empty()) Throw(name, "encoding", "the mjpeg encoder produced no data");
  return bytes;
}

Image DecodeJpeg(const std::vector<std::uint8_t>& bytes, const std::string& name) {
  if (bytes.size() < 4 || bytes[0] != 0xFF || bytes[1] != 0xD8) Throw(name, "byte 0", "not a JPEG (no SOI marker)");
  const AVCodec* codec = avcodec_find_decoder(AV_CODEC_ID_MJPEG);
  if (codec == nullptr) Throw(name, "decoding", "this FFmpeg has no mjpeg decoder");
  CodecPtr context(avcodec_alloc_context3(codec));
  FramePtr frame(av_frame_alloc());
  PacketPtr packet(av_packet_alloc());
  if (!context || !frame || !packet) Throw(name, "decoding", "out of memory");
  context->thread_count = 1;
  context->err_recognition = AV_EF_EXPLODE;
  if (const int error = avcodec_open2(context.get(), codec, nullptr); error < 0)
    ThrowAv(name, "decoding", "opening the mjpeg decoder", error);
  if (const int error = av_new_packet(packet.get(), int(bytes.size())); error < 0) ThrowAv(name, "decoding", "a packet", error);
  std::memcpy(packet->data, bytes.data(), bytes.size());
  int error = avcodec_send_packet(context.get(), packet.get());
  if (error >= 0) error = avcodec_send_packet(context.get(), nullptr);
  if (error < 0) ThrowAv(name, "decoding", "mjpeg", error);
  if ((error = avcodec_receive_frame(context.get(), frame.get())) < 0)
    ThrowAv(name, "decoding", "truncated or corrupt JPEG", error);

  // The decoder's YUVJ planes read as their non-J layout, the full range given to the scaler.
  AVPixelFormat format = AVPixelFormat(frame->format);
  if (format == AV_PIX_FMT_YUVJ420P) format = AV_PIX_FMT_YUV420P;
  else if (format == AV_PIX_FMT_YUVJ422P) format = AV_PIX_FMT_YUV422P;
  else if (format == AV_PIX_FMT_YUVJ444P) format = AV_PIX_FMT_YUV444P;
  else if (format == AV_PIX_FMT_YUVJ440P) format = AV_PIX_FMT_YUV440P;
  Image image;
  image.width = frame->width;
  image.height = frame->height;
  image.rgb.resize(std::size_t(3) * image.width * image.height);
  const SwsPtr scaler = JfifScaler(image.width, image.height, format, AV_PIX_FMT_RGB24, name);
  std::uint8_t* target[1] = {image.rgb.data()};
  const int stride[1] = {3 * image.width};
  sws_scale(scaler.get(), frame->data, frame->linesize, 0, image.height, target, stride);
  return image;
}

double RgbPsnrDb(const Image& a, const Image& b) {
  assert(a.width == b.width && a.height == b.height && a.rgb.size() == b.rgb.size());
  double sum = 0;
  for (std::size_t i = 0; i < a.rgb.size(); ++i) {
    const double d = double(a.rgb[i]) - double(b.rgb[i]);
    sum += d * d;
  }
  if (sum == 0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(255.0 * 255.0 * a.rgb.size() / sum);
}

Image ResizeImage(const Image& image, int width, int height) {
  assert(image.width > 0 && image.height > 0 && width > 0 && height > 0);
  // Each channel a grey plane of its own: swscale would take RGB through YUV and back.
  const bool shrink = width <= image.width && height <= image.height;
  SwsPtr scaler(sws_getContext(image.width, image.height, AV_PIX_FMT_GRAY8, width, height, AV_PIX_FMT_GRAY8,
                               (shrink ? SWS_AREA : SWS_BICUBIC) | SWS_ACCURATE_RND, nullptr, nullptr, nullptr));
  if (!scaler) Throw("texture", "resizing", "sws_getContext failed");
  const std::size_t in_texels = std::size_t(image.width) * image.height, out_texels = std::size_t(width) * height;
  std::vector<std::uint8_t> in(in_texels), out(out_texels);
  auto scale = [&] {
    const std::uint8_t* from[1] = {in.data()};
    std::uint8_t* to[1] = {out.data()};
    const int in_stride[1] = {image.width}, out_stride[1] = {width};
    sws_scale(scaler.get(), from, in_stride, 0, image.height, to, out_stride);
  };
  Image resized;
  resized.width = width;
  resized.height = height;
  resized.rgb.resize(3 * out_texels);
  for (int c = 0; c < 3; ++c) {
    for (std::size_t i = 0; i < in_texels; ++i) in[i] = image.rgb[3 * i + c];
    scale();
    for (std::size_t i = 0; i < out_texels; ++i) resized.rgb[3 * i + c] = out[i];
  }
  if (image.has_alpha()) {
    in = image.alpha;
    scale();
    resized.alpha = out;
  }
  return resized;
}

}  // namespace viaface::render
