// ProbeMovie, DecodeMovieAudio, DecodeMovieFrame: reading movies back with libavformat, for
// tests and reports.
#include "viaface/render/movie_writer.h"

#include "movie_ffmpeg.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

namespace viaface::render {

namespace fs = std::filesystem;
using namespace movie_internal;

namespace {

InputPtr OpenInput(const fs::path& path) {
  AVFormatContext* raw = nullptr;
  int ret = avformat_open_input(&raw, path.c_str(), nullptr, nullptr);
  if (ret < 0) ThrowAv(path, "opening", "avformat_open_input", ret);
  InputPtr input(raw);
  ret = avformat_find_stream_info(raw, nullptr);
  if (ret < 0) ThrowAv(path, "reading stream info", "avformat_find_stream_info", ret);
  return input;
}

// Matroska keeps per-track durations in a "DURATION" tag, "HH:MM:SS.nnnnnnnnn".
double ParseDurationTag(const AVStream* stream) {
  const AVDictionaryEntry* entry = av_dict_get(stream->metadata, "DURATION", nullptr, 0);
  if (entry == nullptr) return -1;
  int hours = 0, minutes = 0;
  double seconds = 0;
  if (std::sscanf(entry->value, "%d:%d:%lf", &hours, &minutes, &seconds) != 3) return -1;
  return hours * 3600.0 + minutes * 60.0 + seconds;
}

// A stream's duration in seconds as ffprobe reports it: the stream's own, else Matroska's
// DURATION tag; -1 when neither is there.
double StreamDurationS(const AVStream* stream) {
  if (stream->duration != AV_NOPTS_VALUE) return stream->duration * av_q2d(stream->time_base);
  return ParseDurationTag(stream);
}

CodecPtr OpenDecoder(const fs::path& path, const AVStream* stream) {
  const AVCodec* codec = avcodec_find_decoder(stream->codecpar->codec_id);
  if (codec == nullptr)
    Throw(path, "stream " + std::to_string(stream->index), std::string("no decoder for ") + avcodec_get_name(stream->codecpar->codec_id));
  CodecPtr decoder(avcodec_alloc_context3(codec));
  int ret = avcodec_parameters_to_context(decoder.get(), stream->codecpar);
  if (ret < 0) ThrowAv(path, "stream " + std::to_string(stream->index), "avcodec_parameters_to_context", ret);
  decoder->pkt_timebase = stream->time_base;
  ret = avcodec_open2(decoder.get(), codec, nullptr);
  if (ret < 0) ThrowAv(path, "stream " + std::to_string(stream->index), std::string("opening the ") + codec->name + " decoder", ret);
  return decoder;
}

// Feeds every packet of `stream` to `decoder` (then flushes it) and hands each decoded frame
// to `on_frame`, which returns false to stop early.
template <typename OnFrame>
void DecodeStream(const fs::path& path, AVFormatContext* input, const AVStream* stream, AVCodecContext* decoder,
                  OnFrame on_frame) {
  PacketPtr packet(av_packet_alloc());
  FramePtr frame(av_frame_alloc());
  auto receive = [&]() -> bool {
    for (;;) {
      int ret = avcodec_receive_frame(decoder, frame.get());
      if (ret == AVERROR(EAGAIN) || ret == AVERROR_EOF) return true;
      if (ret < 0) ThrowAv(path, "stream " + std::to_string(stream->index), "decoding", ret);
      const bool more = on_frame(frame.get());
      av_frame_unref(frame.get());
      if (!more) return false;
    }
  };
  for (;;) {
    int ret = av_read_frame(input, packet.get());
    if (ret == AVERROR_EOF) break;
    if (ret < 0) ThrowAv(path, "byte " + std::to_string(avio_tell(input->pb)), "av_read_frame", ret);
    if (packet->stream_index != stream->index) {
      av_packet_unref(packet.get());
      continue;
    }
    const double time_s = packet->pts == AV_NOPTS_VALUE ? 0 : packet->pts * av_q2d(stream->time_base);
    ret = avcodec_send_packet(decoder, packet.get());
    av_packet_unref(packet.get());
    if (ret < 0) {
      char place[64];
      std::snprintf(place, sizeof place, "stream %d at %.3f s", stream->index, time_s);
      ThrowAv(path, place, "avcodec_send_packet", ret);
    }
    if (!receive()) return;
  }
  avcodec_send_packet(decoder, nullptr);
  receive();
}

}  // namespace

MovieInfo ProbeMovie(const fs::path& path) {
  InputPtr input = OpenInput(path);
  AVFormatContext* in = input.get();
  MovieInfo info;
  const int video = av_find_best_stream(in, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  const int audio = av_find_best_stream(in, AVMEDIA_TYPE_AUDIO, -1, -1, nullptr, 0);

  // One pass over the packets: frame count, and each stream's span for containers without
  // stream durations.
  std::map<int, std::int64_t> first_pts, end_pts;
  PacketPtr packet(av_packet_alloc());
  for (;;) {
    int ret = av_read_frame(in, packet.get());
    if (ret == AVERROR_EOF) break;
    if (ret < 0) ThrowAv(path, "byte " + std::to_string(avio_tell(in->pb)), "av_read_frame", ret);
    const int index = packet->stream_index;
    if (index == video) ++info.video_frames;
    if (packet->pts != AV_NOPTS_VALUE) {
      auto [it, inserted] = first_pts.emplace(index, packet->pts);
      if (!inserted) it->second = std::min(it->second, packet->pts);
      auto [end, end_inserted] = end_pts.emplace(index, packet->pts + packet->duration);
      if (!end_inserted) end->second = std::max(end->second, packet->pts + packet->duration);
    }
    av_packet_unref(packet.get());
  }
  auto duration_s = [&](int index) {
    if (double known_s = StreamDurationS(in->streams[index]); known_s >= 0) return known_s;
    if (first_pts.count(index)) return (end_pts[index] - first_pts[index]) * av_q2d(in->streams[index]->time_base);
    return 0.0;
  };

  if (video >= 0) {
    const AVStream* stream = in->streams[video];
    const AVCodecParameters* par = stream->codecpar;
    info.has_video = true;
    info.video_codec = avcodec_get_name(par->codec_id);
    const char* pix_fmt = av_get_pix_fmt_name(AVPixelFormat(par->format));
    info.pix_fmt = pix_fmt != nullptr ? pix_fmt : "unknown";
    info.width = par->width;
    info.height = par->height;
    info.fps = stream->avg_frame_rate.den != 0 ? av_q2d(stream->avg_frame_rate) : av_q2d(stream->r_frame_rate);
    info.video_duration_s = duration_s(video);
    const char* space = av_color_space_name(par->color_space);
    const char* range = av_color_range_name(par->color_range);
    info.color_space = space != nullptr ? space : "unknown";
    info.color_range = range != nullptr ? range : "unknown";
  }
  if (audio >= 0) {
    const AVStream* stream = in->streams[audio];
    info.has_audio = true;
    info.audio_codec = avcodec_get_name(stream->codecpar->codec_id);
    info.audio_rate_hz = stream->codecpar->sample_rate;
    info.audio_duration_s = duration_s(audio);
  }
  return info;
}

std::vector<float> DecodeMovieAudio(const fs::path& path, int* rate_hz) {
  InputPtr input = OpenInput(path);
  const int index = av_find_best_stream(input.get(), AVMEDIA_TYPE_AUDIO, -1, -1, nullptr, 0);
  if (index < 0) Throw(path, "audio", "the file has no audio stream");
  const AVStream* stream = input->streams[index];
  CodecPtr decoder = OpenDecoder(path, stream);
  if (rate_hz != nullptr) *rate_hz = decoder->sample_rate;

  std::vector<float> mono;
  SwrPtr converter;  // any sample format → interleaved float, same channels and rate
  std::vector<float> interleaved;
  DecodeStream(path, input.get(), stream, decoder.get(), [&](AVFrame* frame) {
    const int channels = frame->ch_layout.nb_channels;
    if (!converter) {
      SwrContext* swr = nullptr;
      int ret = swr_alloc_set_opts2(&swr, &frame->ch_layout, AV_SAMPLE_FMT_FLT, frame->sample_rate,
                                    &frame->ch_layout, AVSampleFormat(frame->format), frame->sample_rate, 0, nullptr);
      converter.reset(swr);
      if (ret >= 0) ret = swr_init(swr);
      if (ret < 0) ThrowAv(path, "audio", "swr_init", ret);
    }
    interleaved.resize(std::size_t(frame->nb_samples) * std::size_t(channels));
    std::uint8_t* out[1] = {reinterpret_cast<std::uint8_t*>(interleaved.data())};
    const int got = swr_convert(converter.get(), out, frame->nb_samples,
                                const_cast<const std::uint8_t**>(frame->extended_data), frame->nb_samples);
    if (got < 0) ThrowAv(path, "audio", "swr_convert", got);
    for (int i = 0; i < got; ++i) {
      float sum = 0;
      for (int c = 0; c < channels; ++c) sum += interleaved[std::size_t(i) * std::size_t(channels) + std::size_t(c)];
      mono.push_back(sum / float(channels));
    }
    return true;
  });
  // The decoder drops the priming samples (the edit list's start) but keeps the padding of the
  // last AAC frame; the stream's duration says where the samples really end.
  if (const double duration_s = StreamDurationS(stream); duration_s >= 0) {
    const auto count = std::size_t(std::llround(duration_s * decoder->sample_rate));
    if (mono.size() > count) mono.resize(count);
  }
  return mono;
}

Image DecodeMovieFrame(const fs::path& path, int index) {
  InputPtr input = OpenInput(path);
  const int stream_index = av_find_best_stream(input.get(), AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  if (stream_index < 0) Throw(path, "video", "the file has no video stream");
  const AVStream* stream = input->streams[stream_index];
  CodecPtr decoder = OpenDecoder(path, stream);

  Image image;
  int seen = 0;
  DecodeStream(path, input.get(), stream, decoder.get(), [&](AVFrame* frame) {
    if (seen++ < index) return true;
    SwsPtr scaler(sws_getContext(frame->width, frame->height, AVPixelFormat(frame->format), frame->width,
                                 frame->height, AV_PIX_FMT_RGB24,
                                 SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT, nullptr, nullptr, nullptr));
    if (!scaler) Throw(path, "frame " + std::to_string(index), "sws_getContext failed");
    // The matrix and range the stream is tagged with; sws_getCoefficients maps unspecified
    // and unknown spaces to BT.601.
    const int* matrix = sws_getCoefficients(frame->colorspace);
    sws_setColorspaceDetails(scaler.get(), matrix, frame->color_range == AVCOL_RANGE_JPEG ? 1 : 0, matrix, 1, 0,
                             1 << 16, 1 << 16);
    image.width = frame->width;
    image.height = frame->height;
    image.rgb.resize(std::size_t(frame->width) * std::size_t(frame->height) * 3);
    std::uint8_t* out[1] = {image.rgb.data()};
    const int out_stride[1] = {3 * frame->width};
    sws_scale(scaler.get(), frame->data, frame->linesize, 0, frame->height, out, out_stride);
    return false;
  });
  if (image.rgb.empty())
    Throw(path, "frame " + std::to_string(index), "the video has only " + std::to_string(seen) + " frames");
  return image;
}

}  // namespace viaface::render
