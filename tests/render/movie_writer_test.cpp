#include "viaface/base/error.h"
#include "viaface/render/movie_writer.h"

#include "test_assets.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <random>
#include <sys/resource.h>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace viaface::render {
namespace {

namespace fs = std::filesystem;

// Flat patch colour that encodes the frame number; neighbouring frames differ by ≥ 16 in red.
std::array<int, 3> FrameColour(int index) {
  return {32 + (index * 16) % 192, 200 - (index * 8) % 160, 64 + (index % 3) * 60};
}

// Left half: the frame's colour. Right half: grey with a white bar moving 4 px a frame.
Image SyntheticFrame(int width, int height, int index) {
  Image image;
  image.width = width;
  image.height = height;
  image.rgb.resize(std::size_t(width) * height * 3);
  const auto colour = FrameColour(index);
  const int bar_x = width / 2 + (index * 4) % (width / 2 - 8);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      std::uint8_t* p = image.rgb.data() + 3 * (std::size_t(y) * width + x);
      if (x < width / 2) {
        for (int c = 0; c < 3; ++c) p[c] = std::uint8_t(colour[c]);
      } else {
        const std::uint8_t v = (x >= bar_x && x < bar_x + 8) ? 250 : 90;
        p[0] = p[1] = p[2] = v;
      }
    }
  }
  return image;
}

std::vector<float> Tone(double frequency_hz, double amplitude, int rate_hz, std::size_t count) {
  std::vector<float> samples(count);
  for (std::size_t i = 0; i < count; ++i)
    samples[i] = float(amplitude * std::sin(2 * M_PI * frequency_hz * double(i) / rate_hz));
  return samples;
}

// Writes `frames` synthetic frames and `audio` (in chunks of `chunk` samples, one chunk after
// each frame, the rest at the end) with `options`.
void WriteMovie(const fs::path& path, const MovieOptions& options, int frames, const std::vector<float>& audio,
                std::size_t chunk = 267) {
  MovieWriter writer(path, options);
  std::size_t sent = 0;
  for (int i = 0; i < frames; ++i) {
    writer.AddFrame(SyntheticFrame(options.width, options.height, i));
    if (sent < audio.size()) {
      const std::size_t n = std::min(chunk, audio.size() - sent);
      writer.AddAudio(audio.data() + sent, n);
      sent += n;
    }
  }
  if (sent < audio.size()) writer.AddAudio(audio.data() + sent, audio.size() - sent);
  writer.Finish();
  EXPECT_EQ(writer.frames_written(), frames);
}

std::vector<fs::path> FilesIn(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir)) files.push_back(entry.path().filename());
  return files;
}

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Goertzel power of one frequency, normalised so that a sine of amplitude A gives A²/4.
double ToneLevel(const std::vector<float>& x, std::size_t begin, std::size_t end, double frequency_hz, int rate_hz) {
  const double w = 2 * M_PI * frequency_hz / rate_hz;
  double re = 0, im = 0;
  for (std::size_t i = begin; i < end; ++i) {
    re += x[i] * std::cos(w * double(i));
    im += x[i] * std::sin(w * double(i));
  }
  const double n = double(end - begin);
  return (re * re + im * im) / (n * n);
}

// 1.5 s of 640 × 480 at 60 fps with a 440 Hz tone at 16 kHz, written once for the suite.
class Mp4MovieTest : public ::testing::Test {
 protected:
  static constexpr int kFrames = 90;
  static constexpr int kInputRateHz = 16000;
  static constexpr double kToneHz = 440, kToneAmplitude = 0.5;

  static void SetUpTestSuite() {
    dir_ = new fs::path(testing::ScratchDir("movie-mp4"));
    path_ = new fs::path(*dir_ / "tone.mp4");
    MovieOptions options;
    options.audio_rate_hz = kInputRateHz;
    WriteMovie(*path_, options, kFrames, Tone(kToneHz, kToneAmplitude, kInputRateHz, kFrames * kInputRateHz / 60));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete path_;
    delete dir_;
  }
  static fs::path* dir_;
  static fs::path* path_;
};
fs::path* Mp4MovieTest::dir_ = nullptr;
fs::path* Mp4MovieTest::path_ = nullptr;

TEST_F(Mp4MovieTest, ProbeReportsH264AacYuv420pAtSixtyFpsWithEqualDurations) {
  const MovieInfo info = ProbeMovie(*path_);
  ASSERT_TRUE(info.has_video);
  ASSERT_TRUE(info.has_audio);
  EXPECT_EQ(info.video_codec, "h264");
  EXPECT_EQ(info.audio_codec, "aac");
  EXPECT_EQ(info.pix_fmt, "yuv420p");
  EXPECT_EQ(info.width, 640);
  EXPECT_EQ(info.height, 480);
  EXPECT_NEAR(info.fps, 60.0, 1e-9);
  EXPECT_EQ(info.video_frames, kFrames);
  EXPECT_EQ(info.audio_rate_hz, 48000);
  EXPECT_EQ(info.color_space, "bt709");
  EXPECT_EQ(info.color_range, "tv");
  EXPECT_NEAR(info.video_duration_s, 1.5, 1e-6);
  EXPECT_NEAR(info.audio_duration_s, 1.5, 1e-3);
  EXPECT_LE(std::abs(info.video_duration_s - info.audio_duration_s), 1.0 / 60);
  // Nothing left beside the movie.
  EXPECT_EQ(FilesIn(*dir_), std::vector<fs::path>{"tone.mp4"});
}

TEST_F(Mp4MovieTest, FfprobeBinaryReportsTheSameStreams) {
  const fs::path ffprobe = "/usr/bin/ffprobe";
  if (!fs::exists(ffprobe)) GTEST_SKIP() << "ffprobe is not installed at " << ffprobe;
  const std::string command = ffprobe.string() + " -v error -show_streams '" + path_->string() + "'";
  FILE* pipe = ::popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::vector<std::map<std::string, std::string>> streams;
  char line[1024];
  while (std::fgets(line, sizeof line, pipe) != nullptr) {
    std::string text(line);
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
    if (text == "[STREAM]") {
      streams.emplace_back();
    } else if (const auto eq = text.find('='); eq != std::string::npos && !streams.empty()) {
      streams.back()[text.substr(0, eq)] = text.substr(eq + 1);
    }
  }
  ASSERT_EQ(::pclose(pipe), 0) << command;
  ASSERT_EQ(streams.size(), 2u);
  auto& video = streams[0]["codec_type"] == "video" ? streams[0] : streams[1];
  auto& audio = streams[0]["codec_type"] == "video" ? streams[1] : streams[0];
  EXPECT_EQ(video["codec_name"], "h264");
  EXPECT_EQ(video["pix_fmt"], "yuv420p");
  EXPECT_EQ(video["width"], "640");
  EXPECT_EQ(video["height"], "480");
  EXPECT_EQ(video["r_frame_rate"], "60/1");
  EXPECT_EQ(video["avg_frame_rate"], "60/1");
  EXPECT_EQ(video["nb_frames"], std::to_string(kFrames));
  EXPECT_EQ(video["color_space"], "bt709");
  EXPECT_EQ(video["color_primaries"], "bt709");
  EXPECT_EQ(video["color_range"], "tv");
  EXPECT_EQ(audio["codec_name"], "aac");
  EXPECT_EQ(audio["sample_rate"], "48000");
  EXPECT_EQ(audio["channels"], "1");
  const double video_s = std::stod(video["duration"]);
  const double audio_s = std::stod(audio["duration"]);
  EXPECT_NEAR(video_s, 1.5, 1e-6);
  EXPECT_NEAR(audio_s, 1.5, 1e-3);
  EXPECT_LE(std::abs(video_s - audio_s), 1.0 / 60);
}

TEST_F(Mp4MovieTest, DecodedAudioHasTheToneFrequencyAndLevel) {
  int rate_hz = 0;
  const std::vector<float> audio = DecodeMovieAudio(*path_, &rate_hz);
  ASSERT_EQ(rate_hz, 48000);
  EXPECT_EQ(audio.size(), std::size_t(1.5 * rate_hz));  // no priming, no padding
  // Away from the ends (encoder start-up), count rising zero crossings over whole seconds.
  const std::size_t begin = 4800, end = begin + 48000;
  ASSERT_LT(end, audio.size());
  int crossings = 0;
  for (std::size_t i = begin + 1; i < end; ++i) crossings += (audio[i - 1] < 0 && audio[i] >= 0);
  EXPECT_NEAR(crossings, kToneHz, 1);
  // Level: the 440 Hz component keeps its amplitude; the octave holds almost nothing.
  const double amplitude = 2 * std::sqrt(ToneLevel(audio, begin, end, kToneHz, rate_hz));
  EXPECT_NEAR(amplitude, kToneAmplitude, 0.03);
  EXPECT_LT(2 * std::sqrt(ToneLevel(audio, begin, end, 2 * kToneHz, rate_hz)), 0.01);
}

TEST_F(Mp4MovieTest, DecodedAudioIsAlignedWithTheInput) {
  // The input is A sin(ωt) from t = 0, so its phase at 440 Hz is 0 if the encoder's priming
  // (1024 samples, 9.4 periods) and the resampler's delay are accounted for; 0.1 rad is 36 µs.
  int rate_hz = 0;
  const std::vector<float> audio = DecodeMovieAudio(*path_, &rate_hz);
  const double w = 2 * M_PI * kToneHz / rate_hz;
  double re = 0, im = 0;
  for (std::size_t i = 4800; i < 4800 + 48000; ++i) {
    re += audio[i] * std::cos(w * double(i));
    im += audio[i] * std::sin(w * double(i));
  }
  EXPECT_NEAR(std::atan2(re, im), 0.0, 0.1);
}

TEST_F(Mp4MovieTest, DecodedFramesHaveTheColourOfTheirFrameNumber) {
  for (int index : {0, 1, 45, kFrames - 1}) {
    const Image frame = DecodeMovieFrame(*path_, index);
    ASSERT_EQ(frame.width, 640);
    ASSERT_EQ(frame.height, 480);
    const auto expected = FrameColour(index);
    // Mean over the inside of the flat left half (away from the edge with the grey half).
    double sum[3] = {0, 0, 0};
    int count = 0;
    for (int y = 40; y < 440; y += 4)
      for (int x = 20; x < 300; x += 4, ++count)
        for (int c = 0; c < 3; ++c) sum[c] += frame.Pixel(x, y)[c];
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(sum[c] / count, expected[c], 4.0) << "frame " << index << " channel " << c;
    // The moving bar is where it was drawn.
    const int bar_x = 320 + (index * 4) % (320 - 8);
    EXPECT_GT(frame.Pixel(bar_x + 4, 240)[1], 220) << "frame " << index;
    EXPECT_LT(frame.Pixel(bar_x + 40 < 640 ? bar_x + 40 : bar_x - 40, 240)[1], 120) << "frame " << index;
  }
  EXPECT_THROW(DecodeMovieFrame(*path_, kFrames), InputError);
}

// Other sound for a movie: its video packets copied (the decoded pictures identical), the new
// audio in place of the old, durations still equal; a missing source is refused, nothing written.
TEST_F(Mp4MovieTest, CopiedVideoKeepsThePicturesAndTakesTheNewSound) {
  const fs::path copy = *dir_ / "copy.mp4";
  MovieOptions options;
  options.video_source = *path_;
  options.audio_rate_hz = 22050;
  const auto tone = Tone(1000, 0.25, 22050, std::size_t(kFrames) * 22050 / 60);
  {
    MovieWriter writer(copy, options);
    writer.AddAudio(tone.data(), tone.size());
    writer.Finish();
    EXPECT_EQ(writer.frames_written(), kFrames);
  }
  const MovieInfo info = ProbeMovie(copy);
  EXPECT_EQ(info.video_frames, kFrames);
  EXPECT_EQ(info.width, 640);
  EXPECT_NEAR(info.fps, 60, 1e-9);
  EXPECT_NEAR(info.audio_duration_s, info.video_duration_s, 1.0 / 60);
  for (int index : {0, 37, kFrames - 1}) {
    EXPECT_EQ(DecodeMovieFrame(copy, index).rgb, DecodeMovieFrame(*path_, index).rgb) << "frame " << index;
  }
  int rate = 0;
  const auto audio = DecodeMovieAudio(copy, &rate);
  const std::size_t mid = audio.size() / 2;
  EXPECT_NEAR(ToneLevel(audio, mid - 4800, mid + 4800, 1000, rate), 0.25 * 0.25 / 4, 0.002);
  EXPECT_LT(ToneLevel(audio, mid - 4800, mid + 4800, kToneHz, rate), 1e-4);

  MovieOptions bad;
  bad.video_source = *dir_ / "missing.mp4";
  EXPECT_THROW(MovieWriter(*dir_ / "bad.mp4", bad), InputError);
  EXPECT_FALSE(fs::exists(*dir_ / "bad.mp4"));
}

TEST(MovieWriterTest, MkvWithPcmKeepsTheInputRateAndSamples) {
  const fs::path dir = testing::ScratchDir("movie-pcm");
  MovieOptions options;
  options.width = 64;
  options.height = 48;
  options.audio_rate_hz = 16000;
  const int frames = 45;
  std::vector<float> audio = Tone(440, 0.7, 16000, frames * 16000 / 60);
  audio[100] = 1.5f;  // clipped to full scale
  WriteMovie(dir / "pcm.mkv", options, frames, audio, 1001);
  const MovieInfo info = ProbeMovie(dir / "pcm.mkv");
  EXPECT_EQ(info.video_codec, "h264");
  EXPECT_EQ(info.audio_codec, "pcm_s16le");
  EXPECT_EQ(info.audio_rate_hz, 16000);
  EXPECT_EQ(info.video_frames, frames);
  EXPECT_NEAR(info.video_duration_s, 0.75, 1e-3);
  EXPECT_NEAR(info.audio_duration_s, 0.75, 1e-3);
  int rate_hz = 0;
  const std::vector<float> decoded = DecodeMovieAudio(dir / "pcm.mkv", &rate_hz);
  EXPECT_EQ(rate_hz, 16000);
  ASSERT_EQ(decoded.size(), audio.size());
  double worst = 0;
  for (std::size_t i = 0; i < audio.size(); ++i)
    worst = std::max(worst, std::abs(double(decoded[i]) - std::clamp(audio[i], -1.0f, 1.0f)));
  EXPECT_LE(worst, 1.0 / 32768 + 1e-7);  // s16 quantisation only (+1.0 clips to 32767)
  fs::remove_all(dir);
}

// Matroska has no edit list for AAC's 1024 priming samples: as with FFmpeg's own muxing, the
// priming becomes a 21 ms start offset of both streams (kept in sync), so the tagged durations
// include it, but they still agree within one frame.
TEST(MovieWriterTest, MkvWithAacKeepsDurationsWithinOneFrame) {
  const fs::path dir = testing::ScratchDir("movie-mkv-aac");
  MovieOptions options;
  options.width = 64;
  options.height = 48;
  options.audio_rate_hz = 16000;
  options.audio_codec = AudioCodec::kAac;
  WriteMovie(dir / "aac.mkv", options, 141, Tone(440, 0.5, 16000, 37520));  // 2.35 s, 2.345 s
  const MovieInfo info = ProbeMovie(dir / "aac.mkv");
  EXPECT_EQ(info.audio_codec, "aac");
  EXPECT_NEAR(info.video_duration_s, 2.35 + 1024.0 / 48000, 2e-3);
  EXPECT_LE(std::abs(info.video_duration_s - info.audio_duration_s), 1.0 / 60);
  fs::remove_all(dir);
}

TEST(MovieWriterTest, AudioGivenBeforeAnyFrameInOneChunkWorks) {
  const fs::path dir = testing::ScratchDir("movie-audio-first");
  MovieOptions options;
  options.width = 64;
  options.height = 48;
  options.audio_rate_hz = 22050;
  const int frames = 30;
  const std::vector<float> audio = Tone(1000, 0.5, 22050, 22050 / 2);
  {
    MovieWriter writer(dir / "m.mov", options);
    writer.AddAudio(audio.data(), audio.size());
    for (int i = 0; i < frames; ++i) writer.AddFrame(SyntheticFrame(64, 48, i));
    writer.Finish();
  }
  const MovieInfo info = ProbeMovie(dir / "m.mov");
  EXPECT_EQ(info.audio_codec, "aac");
  EXPECT_NEAR(info.video_duration_s, 0.5, 1e-6);
  EXPECT_NEAR(info.audio_duration_s, 0.5, 1e-3);
  fs::remove_all(dir);
}

TEST(MovieWriterTest, AbandonedWriteLeavesNoFile) {
  const fs::path dir = testing::ScratchDir("movie-abandon");
  {
    MovieOptions options;
    options.width = 64;
    options.height = 48;
    options.audio_rate_hz = 16000;
    MovieWriter writer(dir / "gone.mp4", options);
    const std::vector<float> audio = Tone(440, 0.5, 16000, 4000);
    for (int i = 0; i < 20; ++i) writer.AddFrame(SyntheticFrame(64, 48, i));
    writer.AddAudio(audio.data(), audio.size());
    EXPECT_EQ(FilesIn(dir).size(), 1u);  // the temporary file, while writing
  }
  EXPECT_TRUE(FilesIn(dir).empty());
  fs::remove_all(dir);
}

class ExistingFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::ScratchDir("movie-existing");
    std::ofstream(dir_ / "keep.mp4") << "precious";
  }
  void TearDown() override { fs::remove_all(dir_); }
  void ExpectUntouched() {
    EXPECT_EQ(ReadAll(dir_ / "keep.mp4"), "precious");
    EXPECT_EQ(FilesIn(dir_), std::vector<fs::path>{"keep.mp4"});
  }
  fs::path dir_;
};

TEST_F(ExistingFileTest, UnknownPresetThrowsAndLeavesTheFileUntouched) {
  MovieOptions options;
  options.x264_preset = "warp-speed";
  try {
    MovieWriter writer(dir_ / "keep.mp4", options);
    FAIL() << "an unknown preset was accepted";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("keep.mp4"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("warp-speed"), std::string::npos) << error.what();
  }
  ExpectUntouched();
}

TEST_F(ExistingFileTest, FrameOfTheWrongSizeThrowsAndLeavesTheFileUntouched) {
  MovieOptions options;
  options.width = 64;
  options.height = 48;
  {
    MovieWriter writer(dir_ / "keep.mp4", options);
    writer.AddFrame(SyntheticFrame(64, 48, 0));
    EXPECT_THROW(writer.AddFrame(SyntheticFrame(32, 48, 1)), InputError);
    EXPECT_THROW(writer.AddFrame(SyntheticFrame(64, 48, 2)), InputError);  // the writer stays failed
    EXPECT_THROW(writer.Finish(), InputError);
  }
  ExpectUntouched();
}

TEST_F(ExistingFileTest, PcmInMp4IsRefusedWithAClearMessage) {
  MovieOptions options;
  options.audio_rate_hz = 16000;
  options.audio_codec = AudioCodec::kPcm;
  try {
    MovieWriter writer(dir_ / "keep.mp4", options);
    FAIL() << "PCM in MP4 was accepted";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("PCM audio cannot go in MP4"), std::string::npos) << error.what();
  }
  ExpectUntouched();
}

TEST_F(ExistingFileTest, SuccessfulWriteReplacesTheFile) {
  MovieOptions options;
  options.width = 64;
  options.height = 48;
  WriteMovie(dir_ / "keep.mp4", options, 3, {});
  EXPECT_EQ(ProbeMovie(dir_ / "keep.mp4").video_frames, 3);
  EXPECT_FALSE(ProbeMovie(dir_ / "keep.mp4").has_audio);
  EXPECT_EQ(FilesIn(dir_), std::vector<fs::path>{"keep.mp4"});
}

TEST(MovieWriterTest, UnknownContainerAndMissingFolderAreRenderErrors) {
  const fs::path dir = testing::ScratchDir("movie-bad-path");
  EXPECT_THROW(MovieWriter(dir / "movie.avi", MovieOptions{}), InputError);
  try {
    MovieWriter(dir / "no-such-folder" / "movie.mp4", MovieOptions{});
    FAIL() << "a missing folder was accepted";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("no-such-folder"), std::string::npos) << error.what();
  }
  EXPECT_TRUE(FilesIn(dir).empty());
  fs::remove_all(dir);
}

// A write error on the encoder thread (here the file-size limit: EFBIG) comes back to the
// caller as a InputError from a later call, and the temporary file goes. Run in a child
// process so that the limit does not touch the rest of the suite.
TEST(MovieWriterDeathTest, EncoderThreadErrorIsRethrownAndTheTemporaryRemoved) {
  const fs::path dir = testing::ScratchDir("movie-fsize");
  auto write_until_full = [&dir] {
    std::signal(SIGXFSZ, SIG_IGN);  // fail the write with EFBIG instead of killing us
    const rlimit limit{200000, 200000};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    MovieOptions options;
    options.width = 320;
    options.height = 240;
    options.crf = 0;  // lossless: random pixels cost about their size
    Image noise{320, 240, std::vector<std::uint8_t>(320 * 240 * 3), {}};
    std::mt19937 random(1);
    std::string message;
    try {
      MovieWriter writer(dir / "big.mp4", options);
      for (int i = 0; i < 200; ++i) {
        for (auto& byte : noise.rgb) byte = std::uint8_t(random());
        writer.AddFrame(noise);
      }
      writer.Finish();
    } catch (const InputError& error) {
      message = error.what();
    }
    const bool named = message.find("big.mp4") != std::string::npos &&
                       message.find("File too large") != std::string::npos;
    const bool empty = fs::is_empty(dir);
    std::cerr << "message: " << message << (empty ? "" : " (files left)") << std::endl;
    std::exit(named && empty ? 0 : 1);
  };
  EXPECT_EXIT(write_until_full(), ::testing::ExitedWithCode(0), "message: .*big.mp4.*File too large");
  fs::remove_all(dir);
}

// Input rates up to 48 kHz are resampled to 48 kHz; above it, to the next AAC rate.
class AacRateTest : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(AacRateTest, ToneSurvivesResampling) {
  const auto [input_hz, expected_hz] = GetParam();
  const fs::path dir = testing::ScratchDir("movie-aac-rate");
  MovieOptions options;
  options.width = 64;
  options.height = 48;
  options.audio_rate_hz = input_hz;
  WriteMovie(dir / "rate.mp4", options, 30, Tone(1000, 0.5, input_hz, std::size_t(input_hz / 2)));
  EXPECT_EQ(ProbeMovie(dir / "rate.mp4").audio_rate_hz, expected_hz);
  int rate_hz = 0;
  const std::vector<float> audio = DecodeMovieAudio(dir / "rate.mp4", &rate_hz);
  EXPECT_EQ(rate_hz, expected_hz);
  ASSERT_EQ(audio.size(), std::size_t(expected_hz / 2));
  const std::size_t begin = audio.size() / 10, end = audio.size() - audio.size() / 10;
  EXPECT_NEAR(2 * std::sqrt(ToneLevel(audio, begin, end, 1000, rate_hz)), 0.5, 0.03);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Rates, AacRateTest,
                         ::testing::Values(std::pair{8000, 48000}, std::pair{44100, 48000},
                                           std::pair{48000, 48000}, std::pair{64000, 64000},
                                           std::pair{96000, 96000}));

struct RateCase {
  int fps_num, fps_den, frames;
  const char* ffprobe_rate;
};

class FrameRateTest : public ::testing::TestWithParam<RateCase> {};

TEST_P(FrameRateTest, DurationsMatchTheFrameCount) {
  const RateCase rate = GetParam();
  const fs::path dir = testing::ScratchDir("movie-rate");
  MovieOptions options;
  options.width = 160;
  options.height = 120;
  options.fps_num = rate.fps_num;
  options.fps_den = rate.fps_den;
  options.audio_rate_hz = 16000;
  const double duration_s = double(rate.frames) * rate.fps_den / rate.fps_num;
  WriteMovie(dir / "rate.mp4", options, rate.frames,
             Tone(440, 0.5, 16000, std::size_t(std::lround(duration_s * 16000))));
  const MovieInfo info = ProbeMovie(dir / "rate.mp4");
  EXPECT_NEAR(info.fps, double(rate.fps_num) / rate.fps_den, 1e-6);
  EXPECT_EQ(info.video_frames, rate.frames);
  EXPECT_NEAR(info.video_duration_s, duration_s, 1e-3);
  EXPECT_NEAR(info.audio_duration_s, duration_s, 1e-3);
  EXPECT_LE(std::abs(info.video_duration_s - info.audio_duration_s), double(rate.fps_den) / rate.fps_num);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Rates, FrameRateTest,
                         ::testing::Values(RateCase{25, 1, 30, "25/1"}, RateCase{30000, 1001, 37, "30000/1001"},
                                           RateCase{60, 1, 61, "60/1"}));

// Audio lengths that are not whole AAC frames (1024 samples at 48 kHz) nor whole video frames:
// the reported audio duration is the samples given (no priming, no padding), and the video's
// frame count is the nearest whole frame.
class OddLengthTest : public ::testing::TestWithParam<std::tuple<double, const char*>> {};

TEST_P(OddLengthTest, AudioDurationIsTheSamplesGivenAndWithinOneFrameOfTheVideo) {
  const auto [length_s, extension] = GetParam();
  const fs::path dir = testing::ScratchDir("movie-odd");
  const fs::path path = dir / (std::string("odd") + extension);
  MovieOptions options;
  options.width = 64;
  options.height = 48;
  options.audio_rate_hz = 16000;
  const int frames = int(std::lround(length_s * 60));
  WriteMovie(path, options, frames, Tone(300, 0.5, 16000, std::size_t(std::lround(length_s * 16000))));
  const MovieInfo info = ProbeMovie(path);
  // Matroska keeps times in milliseconds; MP4 and MOV in the streams' own time bases.
  const double resolution_s = std::string(extension) == ".mkv" ? 1e-3 : 1e-6;
  EXPECT_NEAR(info.video_duration_s, frames / 60.0, resolution_s);
  EXPECT_NEAR(info.audio_duration_s, length_s, resolution_s);
  EXPECT_LE(std::abs(info.video_duration_s - info.audio_duration_s), 1.0 / 60);
  int rate_hz = 0;
  const std::vector<float> decoded = DecodeMovieAudio(path, &rate_hz);
  EXPECT_NEAR(double(decoded.size()), length_s * rate_hz, resolution_s * rate_hz + 0.5);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Lengths, OddLengthTest,
                         ::testing::Combine(::testing::Values(1.0, 1.013, 2.345),
                                            ::testing::Values(".mp4", ".mov", ".mkv")));

}  // namespace
}  // namespace viaface::render
