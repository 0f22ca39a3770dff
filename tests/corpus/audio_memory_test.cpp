#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

#include "test_assets.h"
#include "viaface/base/error.h"
#include "viaface/corpus/audio.h"

namespace viaface::corpus {
namespace {

namespace fs = std::filesystem;

std::string Bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(AudioMemoryTest, ReadAudioFromMemoryMatchesReadAudioForWavAndFlac) {
  const fs::path dir = testing::ScratchDir("audio-memory");
  Audio audio;
  audio.rate_hz = 22050;
  for (int i = 0; i < 5000; ++i) audio.samples.push_back(static_cast<float>(0.6 * std::sin(0.01 * i * i / 50.0)));
  WriteWav(dir / "a.wav", audio);
  WriteFlac(dir / "a.flac", audio);
  for (const char* name : {"a.wav", "a.flac"}) {
    const Audio from_file = ReadAudio(dir / name);
    const Audio from_memory = ReadAudioFromMemory(Bytes(dir / name), name);
    EXPECT_EQ(from_memory.rate_hz, 22050) << name;
    EXPECT_EQ(from_memory.samples, from_file.samples) << name;
  }
  fs::remove_all(dir);
}

TEST(AudioMemoryTest, TruncatedOrGarbageBytesGiveInputErrorNamingTheFile) {
  const fs::path dir = testing::ScratchDir("audio-memory-bad");
  Audio audio;
  audio.rate_hz = 8000;
  audio.samples.assign(1000, 0.25f);
  WriteWav(dir / "a.wav", audio);
  const std::string bytes = Bytes(dir / "a.wav");
  for (size_t length : {size_t{0}, size_t{4}, size_t{30}, size_t{44}}) {
    try {
      ReadAudioFromMemory(bytes.substr(0, length), "cut.wav");
      ADD_FAILURE() << "no error at length " << length;
    } catch (const InputError& error) {
      EXPECT_EQ(error.file(), "cut.wav");
    }
  }
  EXPECT_THROW(ReadAudioFromMemory("RIFF garbage that is not a wave file at all", "junk.wav"), InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace viaface::corpus
