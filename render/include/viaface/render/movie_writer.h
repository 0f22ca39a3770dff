// Movie muxing with the FFmpeg 5.1 libraries: H.264 (libx264, yuv420p) video plus AAC or PCM
// audio in MP4, MOV or MKV, encoded on a thread of its own, written atomically.
#pragma once

#include "viaface/render/mesh.h"

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace viaface::render {

/// kAuto: AAC in .mp4 and .mov, PCM s16 in .mkv. kPcm in .mp4 is refused (MP4 has no PCM).
enum class AudioCodec { kAuto, kAac, kPcm };

/// Encoder settings. Defaults suit the project's 60 Hz marker rate on a 2-core machine.
struct MovieOptions {
  int width = 640, height = 480;       // pixels; both must be even (yuv420p halves the chroma)
  int fps_num = 60, fps_den = 1;       // video frame rate, frames per second = fps_num / fps_den
  std::string x264_preset = "veryfast";  // libx264 preset: ultrafast … placebo
  int crf = 20;                        // x264 constant rate factor, 0 (lossless) … 51
  int audio_rate_hz = 0;               // rate of the samples passed to AddAudio; 0 = no audio stream
  AudioCodec audio_codec = AudioCodec::kAuto;
  int aac_bitrate = 96000;             // bits per second (AAC only)
  int queue_frames = 8;                // frames buffered between the caller and the encoder thread
  int keyframe_interval = 0;           // frames between keyframes; 0: every 2 s (for seeking). A held
                                       // still wants one keyframe, so that no later one re-quantises it
  int encoder_threads = 2;             // libx264 frame threads; 0 = libx264's choice (1.5 × cores).
                                       // 2 measured best beside a renderer on 2 cores
  /// When set: the video stream is this movie's, its packets copied as they are (not decoded or
  /// re-encoded, so the pictures are bit for bit the source's) and AddFrame must not be called;
  /// width, height, fps, preset and crf are then the source's. For giving a movie other sound.
  std::filesystem::path video_source;
};

/// Writes one movie. Video: libx264, yuv420p, BT.709 matrix, limited ("tv") range, tagged as such
/// in the stream (primaries, transfer, matrix, range). Audio, when audio_rate_hz > 0: mono; AAC
/// (FFmpeg's native encoder) resampled to 48 kHz, or to the nearest AAC rate ≥ the input above
/// 48 kHz; PCM s16le at the input rate. The stream lasts exactly as long as the samples given:
/// the caller pads or trims audio to the video's length (frames / fps).
///
/// In .mkv, AAC has no edit list for its 1024 priming samples: FFmpeg then starts both streams
/// 21 ms late (in sync); PCM, the default there, has none.
///
/// Output goes to a temporary file beside `path` ("./.<name>.tmp-XXXXXX") that Finish renames
/// onto `path`; an error, or destruction before Finish, removes it and leaves `path` untouched.
/// Not thread-safe: call from one thread. Errors are InputError naming the file, the frame or
/// time, and FFmpeg's error text; an error on the encoder thread is rethrown by the next call.
/// The first writer lowers FFmpeg's global log level from its default INFO to WARNING (libx264
/// prints statistics at INFO) unless the program has set a level of its own.
class MovieWriter {
 public:
  /// Container from the extension: .mp4, .mov or .mkv. Opens the encoders and the temporary
  /// file and starts the encoder thread. Throws InputError on bad options or I/O failure.
  MovieWriter(const std::filesystem::path& path, const MovieOptions& options);
  /// Not finished: stops the thread and deletes the temporary file.
  ~MovieWriter();
  MovieWriter(const MovieWriter&) = delete;
  MovieWriter& operator=(const MovieWriter&) = delete;

  /// Copies `frame` (options.width × options.height) into a bounded queue of options.queue_frames
  /// and returns; blocks while the queue is full. Throws InputError on a wrong size.
  void AddFrame(const Image& frame);
  /// Mono samples in [-1, 1] at options.audio_rate_hz; any chunking, at any time (audio chunks
  /// are copied and queued in order with the frames, unbounded). Values outside [-1, 1] clip.
  /// Needs options.audio_rate_hz > 0 (a check that aborts).
  void AddAudio(const float* samples, std::size_t count);
  /// Flushes the encoders, writes the trailer, renames the temporary file onto the path.
  /// Rethrows an encoder-thread error; a movie without frames is an error. Call once; after
  /// any error the writer is unusable and the temporary file is gone.
  void Finish();
  /// Frames encoded and muxed so far (all frames added, once Finish has returned).
  int frames_written() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// What a movie file holds, read with libavformat. Durations are the streams' own as ffprobe
/// -show_streams reports them; where the container has none (Matroska), from the DURATION tag,
/// else from the packets' timestamps.
struct MovieInfo {
  bool has_video = false, has_audio = false;
  std::string video_codec, audio_codec, pix_fmt;  // FFmpeg names: "h264", "aac", "pcm_s16le", "yuv420p"
  int width = 0, height = 0;
  double video_duration_s = 0, audio_duration_s = 0;
  double fps = 0;                      // average frame rate
  int audio_rate_hz = 0;
  int video_frames = 0;                // frames counted by demuxing (0 if no video)
  std::string color_space, color_range;  // "bt709", "tv", … ("unknown" when untagged)
};

/// Throws InputError when the file cannot be opened or read.
MovieInfo ProbeMovie(const std::filesystem::path& path);

/// The first audio stream decoded to mono float (channels averaged) at its own rate, priming
/// and padding removed as the container says; *rate_hz receives the rate (may be null).
std::vector<float> DecodeMovieAudio(const std::filesystem::path& path, int* rate_hz);

/// Video frame `index` (0-based, in presentation order) decoded and converted to RGB with the
/// matrix and range the stream is tagged with (BT.601 when untagged). Throws InputError when
/// the file has fewer frames.
Image DecodeMovieFrame(const std::filesystem::path& path, int index);

}  // namespace viaface::render
