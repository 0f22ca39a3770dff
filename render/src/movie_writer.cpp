#include "viaface/render/movie_writer.h"

#include "movie_ffmpeg.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cassert>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <exception>
#include <fcntl.h>
#include <mutex>
#include <optional>
#include <thread>
#include <unistd.h>

#include "viaface/base/atomic_output_file.h"

namespace viaface::render {

namespace fs = std::filesystem;
using namespace movie_internal;

namespace {

enum class Container { kMp4, kMov, kMkv };

// AAC's sampling-frequency table (ISO/IEC 14496-3, Table 1.18), ascending.
constexpr std::array<int, 13> kAacRatesHz = {7350,  8000,  11025, 12000, 16000, 22050, 24000,
                                             32000, 44100, 48000, 64000, 88200, 96000};
constexpr int kPreferredAacRateHz = 48000;
// PCM has no frame size of its own; this many samples per frame keeps packets small.
constexpr int kPcmFrameSamples = 1024;

int AacRateFor(int input_rate_hz) {
  if (input_rate_hz <= kPreferredAacRateHz) return kPreferredAacRateHz;
  for (int rate : kAacRatesHz)
    if (rate >= input_rate_hz) return rate;
  return kAacRatesHz.back();
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

struct QueueItem {
  bool is_frame = false;
  std::vector<std::uint8_t> rgb;  // width × height × 3, when is_frame
  std::vector<float> audio;       // input-rate samples, otherwise
};

}  // namespace

struct MovieWriter::State {
  fs::path path;
  std::optional<base::AtomicOutputFile> output;  // the temporary the muxer writes, renamed by Finish
  MovieOptions options;
  Container container = Container::kMp4;

  AVFormatContext* format = nullptr;
  CodecPtr video_encoder, audio_encoder;
  InputPtr video_input;               // options.video_source, open while its packets are copied
  int video_input_stream = -1;
  AVStream* video_stream = nullptr;
  AVStream* audio_stream = nullptr;
  SwsPtr scaler;
  SwrPtr resampler;  // AAC only: input rate mono flt → output rate mono fltp
  FramePtr video_frame, audio_frame;
  PacketPtr packet;
  bool audio_is_aac = false;
  int audio_frame_samples = 0;       // samples per encoder frame (1024 for AAC)
  std::vector<float> audio_pending;  // output-rate samples not yet sent to the encoder
  std::int64_t video_pts = 0;        // next frame, in the video encoder's time base (1 / fps)
  std::int64_t audio_pts = 0;        // next sample, in the audio encoder's time base (1 / rate)
  std::int64_t audio_input_samples = 0;
  std::atomic<int> frames_written{0};
  int frames_added = 0;

  // Between the caller and the encoder thread. Both sides hold `mutex` to touch these.
  std::mutex mutex;
  std::condition_variable not_full, not_empty;
  std::deque<QueueItem> queue;
  int queued_frames = 0;
  bool closing = false;        // no more items: the thread exits once the queue is empty
  bool aborting = false;       // the thread exits at once
  std::exception_ptr error;    // first failure on either side; the writer is then unusable
  std::thread thread;
  bool finish_called = false;
  bool finished = false;       // the file is in place

  ~State() {
    StopThread(true);
    if (format != nullptr) {
      if (format->pb != nullptr) avio_closep(&format->pb);
      avformat_free_context(format);
      format = nullptr;  // RemoveTemporary looks at it (AddressSanitizer found the use after free)
    }
    RemoveTemporary();
  }

  void StopThread(bool abort) {
    {
      std::lock_guard lock(mutex);
      (abort ? aborting : closing) = true;
    }
    not_empty.notify_all();
    if (thread.joinable()) thread.join();
  }

  void RemoveTemporary() {
    if (finished || !output) return;
    if (format != nullptr && format->pb != nullptr) avio_closep(&format->pb);
    output.reset();  // removes the temporary
  }

  std::string FramePlace(std::int64_t frame) const { return "frame " + std::to_string(frame); }
  std::string AudioPlace() const {
    char text[64];
    std::snprintf(text, sizeof text, "audio at %.3f s",
                  double(audio_input_samples) / std::max(1, options.audio_rate_hz));
    return text;
  }

  void Open();
  void OpenVideo();
  void OpenCopiedVideo();
  void CopyVideoPackets();
  void OpenAudio();
  void Run();
  void EncodeFrame(const std::vector<std::uint8_t>& rgb);
  void EncodeAudio(const std::vector<float>& samples);
  void SendPendingAudio(bool final);
  void SendAudioFrame(const float* samples, int count);
  void Drain(AVCodecContext* encoder, AVStream* stream, const std::string& place);
  void Close();
  void Fail(std::exception_ptr failure) {
    {
      std::lock_guard lock(mutex);
      if (!error) error = failure;
      queue.clear();
      queued_frames = 0;
    }
    not_full.notify_all();
  }
};

void MovieWriter::State::Open() {
  // libx264 and the muxers log statistics at INFO on stderr; failures reach the caller as
  // InputError instead. Quieten them unless the program has chosen a level of its own.
  static std::once_flag log_level_once;
  std::call_once(log_level_once, [] {
    if (av_log_get_level() == AV_LOG_INFO) av_log_set_level(AV_LOG_WARNING);
  });
  const MovieOptions& o = options;
  if (o.video_source.empty() && (o.width <= 0 || o.height <= 0 || o.width % 2 != 0 || o.height % 2 != 0))
    Throw(path, "options", "width and height must be positive and even for yuv420p, got " +
                               std::to_string(o.width) + "×" + std::to_string(o.height));
  if (o.fps_num <= 0 || o.fps_den <= 0)
    Throw(path, "options", "frame rate must be positive, got " + std::to_string(o.fps_num) + "/" +
                               std::to_string(o.fps_den));
  if (o.queue_frames < 1) Throw(path, "options", "queue_frames must be at least 1");
  if (o.audio_rate_hz < 0) Throw(path, "options", "audio_rate_hz must be ≥ 0");
  if (o.crf < 0 || o.crf > 51) Throw(path, "options", "crf must be in 0…51, got " + std::to_string(o.crf));
  if (o.encoder_threads < 0) Throw(path, "options", "encoder_threads must be ≥ 0");

  const std::string extension = Lower(path.extension().string());
  const char* format_name = nullptr;
  if (extension == ".mp4") {
    container = Container::kMp4, format_name = "mp4";
  } else if (extension == ".mov") {
    container = Container::kMov, format_name = "mov";
  } else if (extension == ".mkv") {
    container = Container::kMkv, format_name = "matroska";
  } else {
    Throw(path, "options", "unknown movie container '" + extension + "' (use .mp4, .mov or .mkv)");
  }
  if (o.audio_rate_hz > 0) {
    audio_is_aac = o.audio_codec == AudioCodec::kAac ||
                   (o.audio_codec == AudioCodec::kAuto && container != Container::kMkv);
    if (!audio_is_aac && container == Container::kMp4)
      Throw(path, "options", "PCM audio cannot go in MP4; use .mkv or .mov, or AAC");
  }

  output.emplace(path);
  const fs::path& temp_path = output->temp_path();
  // The format comes from the final name; the URL is the temporary file, which the MP4
  // muxer reopens for reading when it moves the index to the front (faststart).
  int ret = avformat_alloc_output_context2(&format, nullptr, format_name, temp_path.c_str());
  if (ret < 0) ThrowAv(path, "opening", "avformat_alloc_output_context2", ret);

  OpenVideo();
  if (o.audio_rate_hz > 0) OpenAudio();

  ret = avio_open(&format->pb, temp_path.c_str(), AVIO_FLAG_WRITE);
  if (ret < 0) ThrowAv(path, "opening " + temp_path.string(), "avio_open", ret);
  AVDictionary* muxer_options = nullptr;
  if (container != Container::kMkv) av_dict_set(&muxer_options, "movflags", "+faststart", 0);
  ret = avformat_write_header(format, &muxer_options);
  av_dict_free(&muxer_options);
  if (ret < 0) ThrowAv(path, "writing the header", "avformat_write_header", ret);

  packet.reset(av_packet_alloc());
  if (!packet) Throw(path, "opening", "out of memory");
}

void MovieWriter::State::OpenCopiedVideo() {
  const fs::path& source = options.video_source;
  AVFormatContext* raw = nullptr;
  int ret = avformat_open_input(&raw, source.c_str(), nullptr, nullptr);
  if (ret < 0) ThrowAv(source, "opening", "avformat_open_input", ret);
  video_input.reset(raw);
  ret = avformat_find_stream_info(raw, nullptr);
  if (ret < 0) ThrowAv(source, "reading", "avformat_find_stream_info", ret);
  video_input_stream = av_find_best_stream(raw, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  if (video_input_stream < 0) Throw(source, "reading", "the movie has no video stream");
  const AVStream* in = raw->streams[video_input_stream];
  video_stream = avformat_new_stream(format, nullptr);
  if (video_stream == nullptr) Throw(path, "opening", "avformat_new_stream failed");
  ret = avcodec_parameters_copy(video_stream->codecpar, in->codecpar);
  if (ret < 0) ThrowAv(path, "opening", "avcodec_parameters_copy", ret);
  video_stream->codecpar->codec_tag = 0;  // the output container chooses its own tag
  video_stream->time_base = in->time_base;
  video_stream->avg_frame_rate = in->avg_frame_rate;
  video_stream->r_frame_rate = in->r_frame_rate;
  options.width = in->codecpar->width;
  options.height = in->codecpar->height;
  if (in->avg_frame_rate.num > 0) options.fps_num = in->avg_frame_rate.num, options.fps_den = in->avg_frame_rate.den;
}

// On the caller's thread after the encoder thread has been joined: the source's video packets,
// their times moved into the output stream's time base.
void MovieWriter::State::CopyVideoPackets() {
  const fs::path& source = options.video_source;
  const AVStream* in = video_input->streams[video_input_stream];
  for (;;) {
    int ret = av_read_frame(video_input.get(), packet.get());
    if (ret == AVERROR_EOF) break;
    if (ret < 0) ThrowAv(source, "reading " + FramePlace(frames_written.load()), "av_read_frame", ret);
    if (packet->stream_index != video_input_stream) {
      av_packet_unref(packet.get());
      continue;
    }
    av_packet_rescale_ts(packet.get(), in->time_base, video_stream->time_base);
    packet->stream_index = video_stream->index;
    packet->pos = -1;
    ret = av_interleaved_write_frame(format, packet.get());
    if (ret < 0) ThrowAv(path, FramePlace(frames_written.load()), "writing a packet to " + output->temp_path().string(), ret);
    frames_written.fetch_add(1);
  }
  if (frames_written.load() == 0) Throw(source, "reading", "the movie's video stream has no frames");
  video_input.reset();
}

void MovieWriter::State::OpenVideo() {
  const MovieOptions& o = options;
  if (!o.video_source.empty()) return OpenCopiedVideo();
  const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
  if (codec == nullptr) Throw(path, "opening", "FFmpeg has no libx264 encoder");
  video_encoder.reset(avcodec_alloc_context3(codec));
  AVCodecContext* c = video_encoder.get();
  c->width = o.width;
  c->height = o.height;
  c->pix_fmt = AV_PIX_FMT_YUV420P;
  c->time_base = AVRational{o.fps_den, o.fps_num};
  c->framerate = AVRational{o.fps_num, o.fps_den};
  c->sample_aspect_ratio = AVRational{1, 1};
  c->gop_size = o.keyframe_interval > 0 ? o.keyframe_interval
                                       : std::max(1, int(std::lround(2.0 * o.fps_num / o.fps_den)));  // a keyframe every 2 s for seeking
  c->thread_count = o.encoder_threads;
  // BT.709 matrix, limited range, as HD players assume; tagged so that every player agrees.
  c->color_range = AVCOL_RANGE_MPEG;
  c->colorspace = AVCOL_SPC_BT709;
  c->color_primaries = AVCOL_PRI_BT709;
  c->color_trc = AVCOL_TRC_BT709;
  if (format->oformat->flags & AVFMT_GLOBALHEADER) c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;

  AVDictionary* codec_options = nullptr;
  av_dict_set(&codec_options, "preset", o.x264_preset.c_str(), 0);
  av_dict_set_int(&codec_options, "crf", o.crf, 0);
  int ret = avcodec_open2(c, codec, &codec_options);
  av_dict_free(&codec_options);
  if (ret < 0)
    ThrowAv(path, "opening", "libx264 refused preset '" + o.x264_preset + "', crf " + std::to_string(o.crf), ret);

  video_stream = avformat_new_stream(format, nullptr);
  if (video_stream == nullptr) Throw(path, "opening", "avformat_new_stream failed");
  video_stream->time_base = c->time_base;
  video_stream->avg_frame_rate = c->framerate;
  ret = avcodec_parameters_from_context(video_stream->codecpar, c);
  if (ret < 0) ThrowAv(path, "opening", "avcodec_parameters_from_context", ret);

  scaler.reset(sws_getContext(o.width, o.height, AV_PIX_FMT_RGB24, o.width, o.height, AV_PIX_FMT_YUV420P,
                              SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INP, nullptr, nullptr, nullptr));
  if (!scaler) Throw(path, "opening", "sws_getContext failed for RGB24 → yuv420p");
  // Source full-range RGB; destination BT.709 limited range (the table argument is the one
  // swscale uses for RGB → YUV).
  const int* bt709 = sws_getCoefficients(SWS_CS_ITU709);
  sws_setColorspaceDetails(scaler.get(), bt709, 1, bt709, 0, 0, 1 << 16, 1 << 16);

  video_frame.reset(av_frame_alloc());
  video_frame->format = AV_PIX_FMT_YUV420P;
  video_frame->width = o.width;
  video_frame->height = o.height;
  video_frame->color_range = c->color_range;
  video_frame->colorspace = c->colorspace;
  video_frame->color_primaries = c->color_primaries;
  video_frame->color_trc = c->color_trc;
  ret = av_frame_get_buffer(video_frame.get(), 0);
  if (ret < 0) ThrowAv(path, "opening", "av_frame_get_buffer", ret);
}

void MovieWriter::State::OpenAudio() {
  const MovieOptions& o = options;
  const AVCodec* codec = audio_is_aac ? avcodec_find_encoder(AV_CODEC_ID_AAC)
                                      : avcodec_find_encoder(AV_CODEC_ID_PCM_S16LE);
  if (codec == nullptr) Throw(path, "opening", std::string("FFmpeg has no ") + (audio_is_aac ? "aac" : "pcm_s16le") + " encoder");
  audio_encoder.reset(avcodec_alloc_context3(codec));
  AVCodecContext* c = audio_encoder.get();
  const int rate_hz = audio_is_aac ? AacRateFor(o.audio_rate_hz) : o.audio_rate_hz;
  c->sample_rate = rate_hz;
  c->time_base = AVRational{1, rate_hz};
  c->sample_fmt = audio_is_aac ? AV_SAMPLE_FMT_FLTP : AV_SAMPLE_FMT_S16;
  av_channel_layout_default(&c->ch_layout, 1);
  if (audio_is_aac) c->bit_rate = o.aac_bitrate;
  if (format->oformat->flags & AVFMT_GLOBALHEADER) c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  int ret = avcodec_open2(c, codec, nullptr);
  if (ret < 0) ThrowAv(path, "opening", std::string("cannot open the ") + codec->name + " encoder at " + std::to_string(rate_hz) + " Hz", ret);
  audio_frame_samples = c->frame_size > 0 ? c->frame_size : kPcmFrameSamples;

  audio_stream = avformat_new_stream(format, nullptr);
  if (audio_stream == nullptr) Throw(path, "opening", "avformat_new_stream failed");
  audio_stream->time_base = c->time_base;
  ret = avcodec_parameters_from_context(audio_stream->codecpar, c);
  if (ret < 0) ThrowAv(path, "opening", "avcodec_parameters_from_context", ret);

  if (audio_is_aac) {
    AVChannelLayout mono;
    av_channel_layout_default(&mono, 1);
    SwrContext* swr = nullptr;
    ret = swr_alloc_set_opts2(&swr, &mono, AV_SAMPLE_FMT_FLTP, rate_hz, &mono, AV_SAMPLE_FMT_FLT,
                              o.audio_rate_hz, 0, nullptr);
    resampler.reset(swr);
    if (ret >= 0) ret = swr_init(swr);
    if (ret < 0) ThrowAv(path, "opening", "cannot resample " + std::to_string(o.audio_rate_hz) + " Hz to " + std::to_string(rate_hz) + " Hz", ret);
  }

  audio_frame.reset(av_frame_alloc());
  audio_frame->format = c->sample_fmt;
  audio_frame->sample_rate = rate_hz;
  audio_frame->nb_samples = audio_frame_samples;
  av_channel_layout_copy(&audio_frame->ch_layout, &c->ch_layout);
  ret = av_frame_get_buffer(audio_frame.get(), 0);
  if (ret < 0) ThrowAv(path, "opening", "av_frame_get_buffer", ret);
}

void MovieWriter::State::Run() {
  for (;;) {
    QueueItem item;
    {
      std::unique_lock lock(mutex);
      not_empty.wait(lock, [&] { return aborting || closing || !queue.empty(); });
      if (aborting || error || queue.empty()) return;
      item = std::move(queue.front());
      queue.pop_front();
      if (item.is_frame) --queued_frames;
    }
    not_full.notify_one();
    try {
      if (item.is_frame) {
        EncodeFrame(item.rgb);
      } else {
        EncodeAudio(item.audio);
      }
    } catch (...) {
      Fail(std::current_exception());
      return;
    }
  }
}

void MovieWriter::State::Drain(AVCodecContext* encoder, AVStream* stream, const std::string& place) {
  for (;;) {
    int ret = avcodec_receive_packet(encoder, packet.get());
    if (ret == AVERROR(EAGAIN) || ret == AVERROR_EOF) return;
    if (ret < 0) ThrowAv(path, place, std::string("encoding ") + encoder->codec->name, ret);
    // Constant frame rate: every video packet lasts one frame, the last one included (libx264
    // leaves the duration 0, and the muxer would then give the last frame none).
    if (stream == video_stream) packet->duration = 1;
    av_packet_rescale_ts(packet.get(), encoder->time_base, stream->time_base);
    packet->stream_index = stream->index;
    ret = av_interleaved_write_frame(format, packet.get());
    if (ret < 0) ThrowAv(path, place, "writing a packet to " + output->temp_path().string(), ret);
    if (stream == video_stream) frames_written.fetch_add(1);
  }
}

void MovieWriter::State::EncodeFrame(const std::vector<std::uint8_t>& rgb) {
  const std::string place = FramePlace(video_pts);
  AVFrame* frame = video_frame.get();
  int ret = av_frame_make_writable(frame);  // the encoder may still hold the last one
  if (ret < 0) ThrowAv(path, place, "av_frame_make_writable", ret);
  const std::uint8_t* source[1] = {rgb.data()};
  const int source_stride[1] = {3 * options.width};
  sws_scale(scaler.get(), source, source_stride, 0, options.height, frame->data, frame->linesize);
  frame->pts = video_pts++;
  ret = avcodec_send_frame(video_encoder.get(), frame);
  if (ret < 0) ThrowAv(path, place, "libx264", ret);
  Drain(video_encoder.get(), video_stream, place);
}

void MovieWriter::State::EncodeAudio(const std::vector<float>& samples) {
  const std::string place = AudioPlace();
  audio_input_samples += std::int64_t(samples.size());
  if (audio_is_aac) {
    const int count = int(samples.size());
    const int capacity = swr_get_out_samples(resampler.get(), count);
    if (capacity < 0) ThrowAv(path, place, "swr_get_out_samples", capacity);
    const std::size_t old_size = audio_pending.size();
    audio_pending.resize(old_size + std::size_t(capacity));
    std::uint8_t* out[1] = {reinterpret_cast<std::uint8_t*>(audio_pending.data() + old_size)};
    const std::uint8_t* in[1] = {reinterpret_cast<const std::uint8_t*>(samples.data())};
    const int produced = swr_convert(resampler.get(), out, capacity, in, count);
    if (produced < 0) ThrowAv(path, place, "swr_convert", produced);
    audio_pending.resize(old_size + std::size_t(produced));
  } else {
    audio_pending.insert(audio_pending.end(), samples.begin(), samples.end());
  }
  SendPendingAudio(false);
}

void MovieWriter::State::SendAudioFrame(const float* samples, int count) {
  const std::string place = AudioPlace();
  AVFrame* frame = audio_frame.get();
  frame->nb_samples = audio_frame_samples;
  int ret = av_frame_make_writable(frame);
  if (ret < 0) ThrowAv(path, place, "av_frame_make_writable", ret);
  frame->nb_samples = count;  // only the last frame is short (AAC allows it: SMALL_LAST_FRAME)
  if (audio_is_aac) {
    std::memcpy(frame->data[0], samples, sizeof(float) * std::size_t(count));
  } else {
    auto* out = reinterpret_cast<std::int16_t*>(frame->data[0]);
    // Scale by 32768 and clip, as libswresample does, so that decoding (÷ 32768) round-trips.
    for (int i = 0; i < count; ++i)
      out[i] = std::int16_t(std::clamp(std::lrint(double(samples[i]) * 32768.0), -32768L, 32767L));
  }
  frame->pts = audio_pts;
  audio_pts += count;
  ret = avcodec_send_frame(audio_encoder.get(), frame);
  if (ret < 0) ThrowAv(path, place, audio_encoder->codec->name, ret);
  Drain(audio_encoder.get(), audio_stream, place);
}

void MovieWriter::State::SendPendingAudio(bool final) {
  std::size_t sent = 0;
  const std::size_t frame_samples = std::size_t(audio_frame_samples);
  while (audio_pending.size() - sent >= frame_samples) {
    SendAudioFrame(audio_pending.data() + sent, audio_frame_samples);
    sent += frame_samples;
  }
  if (final && audio_pending.size() > sent) {
    SendAudioFrame(audio_pending.data() + sent, int(audio_pending.size() - sent));
    sent = audio_pending.size();
  }
  audio_pending.erase(audio_pending.begin(), audio_pending.begin() + std::ptrdiff_t(sent));
}

// Runs on the caller's thread after the encoder thread has been joined.
void MovieWriter::State::Close() {
  int ret = 0;
  const std::string place = "finishing after " + FramePlace(video_pts);
  if (video_encoder) {
    if (frames_added == 0) Throw(path, "finishing", "no video frames were added");
    ret = avcodec_send_frame(video_encoder.get(), nullptr);
    if (ret < 0) ThrowAv(path, place, "flushing libx264", ret);
    Drain(video_encoder.get(), video_stream, place);
  } else {
    CopyVideoPackets();
  }
  if (audio_encoder) {
    if (audio_is_aac) {
      // The resampler holds back a filter's length of samples; take them all.
      for (;;) {
        const int capacity = swr_get_out_samples(resampler.get(), 0) + 64;
        const std::size_t old_size = audio_pending.size();
        audio_pending.resize(old_size + std::size_t(capacity));
        std::uint8_t* out[1] = {reinterpret_cast<std::uint8_t*>(audio_pending.data() + old_size)};
        const int produced = swr_convert(resampler.get(), out, capacity, nullptr, 0);
        if (produced < 0) ThrowAv(path, place, "swr_convert", produced);
        audio_pending.resize(old_size + std::size_t(produced));
        if (produced == 0) break;
      }
    }
    SendPendingAudio(true);
    ret = avcodec_send_frame(audio_encoder.get(), nullptr);
    if (ret < 0) ThrowAv(path, place, "flushing the audio encoder", ret);
    Drain(audio_encoder.get(), audio_stream, place);
  }
  ret = av_write_trailer(format);
  if (ret < 0) ThrowAv(path, place, "av_write_trailer", ret);
  ret = avio_closep(&format->pb);
  if (ret < 0) ThrowAv(path, place, "closing " + output->temp_path().string(), ret);
  output->Commit();
  finished = true;
}

MovieWriter::MovieWriter(const fs::path& path, const MovieOptions& options) : state_(std::make_unique<State>()) {
  state_->path = path;
  state_->options = options;
  state_->Open();
  state_->thread = std::thread([state = state_.get()] { state->Run(); });
}

MovieWriter::~MovieWriter() = default;

void MovieWriter::AddFrame(const Image& frame) {
  State& s = *state_;
  assert(!s.finish_called && "MovieWriter::AddFrame after Finish");
  assert(s.options.video_source.empty() && "MovieWriter::AddFrame on a writer that copies its video");
  if (frame.width != s.options.width || frame.height != s.options.height ||
      frame.rgb.size() != std::size_t(frame.width) * std::size_t(frame.height) * 3) {
    auto failure = std::make_exception_ptr(InputError(
        s.path.string(), s.FramePlace(s.frames_added), "frame is " + std::to_string(frame.width) + "×" +
        std::to_string(frame.height) + " with " + std::to_string(frame.rgb.size()) + " bytes, the movie is " +
        std::to_string(s.options.width) + "×" + std::to_string(s.options.height) + " RGB"));
    s.Fail(failure);
    std::rethrow_exception(failure);
  }
  QueueItem item;
  item.is_frame = true;
  item.rgb = frame.rgb;  // copied outside the lock
  {
    std::unique_lock lock(s.mutex);
    s.not_full.wait(lock, [&] { return s.error || s.queued_frames < s.options.queue_frames; });
    if (s.error) std::rethrow_exception(s.error);
    s.queue.push_back(std::move(item));
    ++s.queued_frames;
  }
  ++s.frames_added;
  s.not_empty.notify_one();
}

void MovieWriter::AddAudio(const float* samples, std::size_t count) {
  State& s = *state_;
  assert(!s.finish_called && "MovieWriter::AddAudio after Finish");
  assert(s.options.audio_rate_hz > 0 && "MovieWriter::AddAudio without an audio stream (audio_rate_hz = 0)");
  QueueItem item;
  item.audio.assign(samples, samples + count);
  {
    std::lock_guard lock(s.mutex);
    if (s.error) std::rethrow_exception(s.error);
    if (count == 0) return;
    s.queue.push_back(std::move(item));
  }
  s.not_empty.notify_one();
}

void MovieWriter::Finish() {
  State& s = *state_;
  assert(!s.finish_called && "MovieWriter::Finish called twice");
  s.finish_called = true;
  s.StopThread(false);
  if (s.error) {
    s.RemoveTemporary();
    std::rethrow_exception(s.error);
  }
  try {
    s.Close();
  } catch (...) {
    s.error = std::current_exception();
    s.RemoveTemporary();
    throw;
  }
}

int MovieWriter::frames_written() const { return state_->frames_written.load(); }

}  // namespace viaface::render
