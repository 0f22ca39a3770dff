#include "viaface/render/movie_benchmark.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <unistd.h>

namespace viaface::render {

namespace {

// A gradient background with a bar that moves 8 pixels a frame, so that x264 sees motion.
Image SyntheticFrame(int width, int height, int index) {
  Image image;
  image.width = width;
  image.height = height;
  image.rgb.resize(std::size_t(width) * std::size_t(height) * 3);
  const int bar_x = (index * 8) % width;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      std::uint8_t* p = image.rgb.data() + 3 * (std::size_t(y) * std::size_t(width) + std::size_t(x));
      const bool bar = x >= bar_x && x < bar_x + width / 10;
      p[0] = bar ? 230 : std::uint8_t(x * 255 / width);
      p[1] = bar ? 40 : std::uint8_t(y * 255 / height);
      p[2] = bar ? 60 : std::uint8_t((index * 3) & 255);
    }
  }
  return image;
}

}  // namespace

double BenchmarkEncode(const MovieOptions& options, int frames) {
  const bool pcm = options.audio_rate_hz > 0 && options.audio_codec == AudioCodec::kPcm;
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
      ("viaface-encode-benchmark-" + std::to_string(::getpid()) + (pcm ? ".mkv" : ".mp4"));
  // Frames are made before the clock starts: this measures the writer, not the pattern.
  std::vector<Image> images;
  for (int i = 0; i < 16; ++i) images.push_back(SyntheticFrame(options.width, options.height, i));
  const double fps = double(options.fps_num) / options.fps_den;
  const int samples_per_frame = options.audio_rate_hz > 0 ? int(std::lround(options.audio_rate_hz / fps)) : 0;
  std::vector<float> tone(static_cast<std::size_t>(samples_per_frame));
  for (int i = 0; i < samples_per_frame; ++i) tone[std::size_t(i)] = 0.3f * std::sin(2 * M_PI * 440.0 * i / options.audio_rate_hz);

  const auto start = std::chrono::steady_clock::now();
  {
    MovieWriter writer(path, options);
    for (int i = 0; i < frames; ++i) {
      writer.AddFrame(images[std::size_t(i) % images.size()]);
      if (samples_per_frame > 0) writer.AddAudio(tone.data(), tone.size());
    }
    writer.Finish();
  }
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::filesystem::remove(path);
  return frames / elapsed_s;
}

}  // namespace viaface::render
