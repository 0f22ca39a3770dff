#include "viaface/corpus/audio.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>

#include "test_assets.h"
#include "viaface/base/error.h"

namespace viaface::corpus {
namespace {

namespace fs = std::filesystem;

Audio Tone(int rate_hz, double frequency_hz, double duration_s, double amplitude) {
  Audio audio;
  audio.rate_hz = rate_hz;
  const int count = static_cast<int>(std::lround(duration_s * rate_hz));
  for (int i = 0; i < count; ++i) {
    audio.samples.push_back(static_cast<float>(amplitude * std::sin(2 * M_PI * frequency_hz * i / rate_hz)));
  }
  return audio;
}

void PutLe(std::ofstream& out, uint32_t value, int bytes) {
  for (int b = 0; b < bytes; ++b) out.put(static_cast<char>((value >> (8 * b)) & 0xff));
}

// An independent writer: a canonical 44-byte-header PCM WAV with interleaved 16-bit samples.
void WriteRawWav(const fs::path& path, int rate_hz, int channels, const std::vector<int16_t>& interleaved) {
  std::ofstream out(path, std::ios::binary);
  const uint32_t data_bytes = static_cast<uint32_t>(interleaved.size() * 2);
  out.write("RIFF", 4);
  PutLe(out, 36 + data_bytes, 4);
  out.write("WAVEfmt ", 8);
  PutLe(out, 16, 4);
  PutLe(out, 1, 2);  // PCM
  PutLe(out, channels, 2);
  PutLe(out, rate_hz, 4);
  PutLe(out, rate_hz * channels * 2, 4);
  PutLe(out, channels * 2, 2);
  PutLe(out, 16, 2);
  out.write("data", 4);
  PutLe(out, data_bytes, 4);
  for (int16_t s : interleaved) PutLe(out, static_cast<uint16_t>(s), 2);
}

std::string ReadErrorMessage(const fs::path& path, const AudioReadOptions& options = {}) {
  try {
    ReadAudio(path, options);
  } catch (const InputError& error) {
    return error.what();
  }
  ADD_FAILURE() << "no InputError for " << path;
  return {};
}

class AudioTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = viaface::testing::ScratchDir("audio"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(AudioTest, WavWriteThenReadRoundTripsWithin16BitQuantisation) {
  const Audio tone = Tone(16000, 440.0, 0.5, 0.8);
  WriteWav(dir_ / "tone.wav", tone);
  const Audio back = ReadAudio(dir_ / "tone.wav");
  EXPECT_EQ(back.rate_hz, 16000);
  ASSERT_EQ(back.samples.size(), tone.samples.size());
  EXPECT_DOUBLE_EQ(back.duration_s(), 0.5);
  double max_error = 0;
  for (size_t i = 0; i < tone.samples.size(); ++i) max_error = std::max(max_error, double(std::abs(back.samples[i] - tone.samples[i])));
  EXPECT_LE(max_error, 0.5 / 32768.0 + 1e-9);  // half a 16-bit step
}

TEST_F(AudioTest, WavWriterClipsInsteadOfWrapping) {
  Audio loud;
  loud.rate_hz = 8000;
  loud.samples = {1.5f, -2.0f, 0.5f};
  WriteWav(dir_ / "loud.wav", loud);
  const Audio back = ReadAudio(dir_ / "loud.wav");
  EXPECT_GT(back.samples[0], 0.999f);
  EXPECT_LT(back.samples[1], -0.999f);
  EXPECT_NEAR(back.samples[2], 0.5f, 1e-4);
}

TEST_F(AudioTest, FlacWriteThenReadRoundTripsLosslessly) {
  const Audio tone = Tone(22050, 300.0, 0.25, 0.5);
  WriteWav(dir_ / "tone.wav", tone);
  WriteFlac(dir_ / "tone.flac", tone);
  const Audio wav = ReadAudio(dir_ / "tone.wav");
  const Audio flac = ReadAudio(dir_ / "tone.flac");
  EXPECT_EQ(flac.rate_hz, 22050);
  EXPECT_EQ(flac.samples, wav.samples);  // both hold the same 16-bit values
  EXPECT_LT(fs::file_size(dir_ / "tone.flac"), fs::file_size(dir_ / "tone.wav"));
}

TEST_F(AudioTest, MultichannelFileSelectsOrMixesChannels) {
  // Three channels: constant 1000, ramp, constant -3000 (16-bit values).
  std::vector<int16_t> interleaved;
  for (int i = 0; i < 100; ++i) {
    interleaved.push_back(1000);
    interleaved.push_back(static_cast<int16_t>(100 * i));
    interleaved.push_back(-3000);
  }
  const fs::path path = dir_ / "three.wav";
  WriteRawWav(path, 8000, 3, interleaved);
  for (int channel = 0; channel < 3; ++channel) {
    const Audio audio = ReadAudio(path, {channel});
    ASSERT_EQ(audio.samples.size(), 100u);
    EXPECT_EQ(audio.rate_hz, 8000);
    for (int i = 0; i < 100; ++i) EXPECT_FLOAT_EQ(audio.samples[i], interleaved[3 * i + channel] / 32768.0f);
  }
  const Audio mixed = ReadAudio(path);
  for (int i = 0; i < 100; ++i) EXPECT_NEAR(mixed.samples[i], (1000 + 100 * i - 3000) / 3.0 / 32768.0, 1e-6);
  const std::string message = ReadErrorMessage(path, {3});
  EXPECT_NE(message.find("three.wav"), std::string::npos) << message;
  EXPECT_NE(message.find("3 channel"), std::string::npos) << message;
}

TEST_F(AudioTest, CorruptTruncatedMissingAndEmptyFilesAreInputErrors) {
  {
    std::ofstream out(dir_ / "garbage.wav", std::ios::binary);
    out << "RIFF\x10\x00\x00\x00WAVEjunkjunkjunkjunk not audio at all";
  }
  EXPECT_NE(ReadErrorMessage(dir_ / "garbage.wav").find("garbage.wav"), std::string::npos);
  WriteRawWav(dir_ / "empty.wav", 8000, 1, {});
  const std::string empty = ReadErrorMessage(dir_ / "empty.wav");
  EXPECT_NE(empty.find("empty.wav"), std::string::npos) << empty;
  const std::string missing = ReadErrorMessage(dir_ / "missing.wav");
  EXPECT_NE(missing.find("missing.wav: no such file"), std::string::npos) << missing;
  {
    std::ofstream out(dir_ / "zero.wav", std::ios::binary);  // zero bytes
  }
  EXPECT_NE(ReadErrorMessage(dir_ / "zero.wav").find("zero.wav"), std::string::npos);
}

TEST_F(AudioTest, FailedWriteLeavesExistingFileUntouched) {
  const Audio tone = Tone(8000, 100.0, 0.1, 0.5);
  WriteWav(dir_ / "keep.wav", tone);
  const auto size = fs::file_size(dir_ / "keep.wav");
  EXPECT_THROW(WriteWav(dir_ / "no-such-folder" / "x.wav", tone), InputError);
  EXPECT_EQ(fs::file_size(dir_ / "keep.wav"), size);
  for (const auto& entry : fs::directory_iterator(dir_)) EXPECT_EQ(entry.path().filename(), "keep.wav");
}

TEST(AudioDataTest, ReadsTheMochaTimitUtterance) {
  VIAFACE_REQUIRE_ASSETS(assets);
  const Audio audio = ReadAudio(assets / "mocha-timit-sample" / "fsew0_001.wav");
  EXPECT_EQ(audio.rate_hz, 16000);
  EXPECT_EQ(audio.samples.size(), (71034u - 44u) / 2u);  // 16-bit mono after the 44-byte header
  double energy = 0;
  for (float s : audio.samples) {
    ASSERT_LE(std::abs(s), 1.0f);
    energy += s * s;
  }
  EXPECT_GT(std::sqrt(energy / audio.samples.size()), 0.005);  // speech, not silence
}

}  // namespace
}  // namespace viaface::corpus
