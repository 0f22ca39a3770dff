#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "file_contents.h"
#include "scratch_folder.h"
#include "viaface/base/error.h"
#include "viaface/corpus/audio.h"

namespace viaface::corpus {
namespace {

using viaface::testing::FileContents;
namespace fs = std::filesystem;

// 1.3 s of a gliding tone at 16 kHz: longer than the writer's 16 384-sample block.
Audio Glide() {
  Audio audio;
  audio.rate_hz = 16000;
  for (int i = 0; i < 20800; ++i) audio.samples.push_back(static_cast<float>(0.7 * std::sin(0.02 * i + 1e-6 * i * i)));
  return audio;
}

// The samples fed in pieces of 1, 2, 3, … samples (the last piece what is left).
void AddInPieces(AudioWriter& writer, const std::vector<float>& samples) {
  std::size_t at = 0;
  for (std::size_t piece = 1; at < samples.size(); ++piece) {
    const std::size_t n = std::min(piece * piece, samples.size() - at);
    writer.Add(samples.data() + at, n);
    at += n;
  }
}

TEST(AudioWriter, ManySmallAddsGiveTheBytesOfOneWriteWav) {
  const viaface::testing::ScratchFolder dir("audio-writer-pieces");
  const Audio audio = Glide();
  WriteWav(dir / "whole.wav", audio);
  AudioWriter writer(dir / "pieces.wav", audio.rate_hz);
  AddInPieces(writer, audio.samples);
  EXPECT_EQ(writer.samples_written(), audio.samples.size());
  writer.Commit();
  EXPECT_EQ(FileContents(dir / "pieces.wav"), FileContents(dir / "whole.wav"));

  WriteFlac(dir / "whole.flac", audio);
  AudioWriter flac(dir / "pieces.flac", audio.rate_hz, AudioFileFormat::kFlac);
  AddInPieces(flac, audio.samples);
  flac.Commit();
  EXPECT_EQ(ReadAudio(dir / "pieces.flac").samples, ReadAudio(dir / "whole.wav").samples);
}

TEST(AudioWriter, SamplesAreRoundedTo16BitsAndClippedAndNanIsSilence) {
  const viaface::testing::ScratchFolder dir("audio-writer-quantise");
  const std::vector<float> in = {0.0f, 0.5f, -0.25f, 1.4f / 32768, 1.6f / 32768, -1.6f / 32768, 1.0f, 1.5f, -1.0f, -2.0f,
                              std::nanf("")};
  const std::vector<int> expected = {0, 16384, -8192, 1, 2, -2, 32767, 32767, -32768, -32768, 0};
  AudioWriter writer(dir / "q.wav", 8000);
  writer.Add(in);
  writer.Commit();
  const Audio back = ReadAudio(dir / "q.wav");
  ASSERT_EQ(back.samples.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(std::lround(back.samples[i] * 32768.0), expected[i]) << i;
}

TEST(AudioWriter, AnUncommittedWriterLeavesNothing) {
  const viaface::testing::ScratchFolder dir("audio-writer-uncommitted");
  {
    AudioWriter writer(dir / "movie.wav", 16000);
    writer.Add(Glide().samples);
  }
  {
    AudioWriter writer(dir / "closed.wav", 16000);
    writer.Add(Glide().samples);
    writer.Close();  // finished, but never renamed into place
  }
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(AudioWriter, AFailedRunDoesNotClobberTheFileItWouldReplace) {
  const viaface::testing::ScratchFolder dir("audio-writer-clobber");
  const fs::path path = dir / "say.wav";
  Audio old;
  old.rate_hz = 8000;
  old.samples.assign(800, 0.25f);
  WriteWav(path, old);
  const std::string before = FileContents(path);
  try {
    AudioWriter writer(path, 16000);
    writer.Add(Glide().samples);
    throw std::runtime_error("the render failed");  // as a later stage of the run would
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(FileContents(path), before);
  // The same run, committed, replaces it.
  AudioWriter writer(path, 16000);
  writer.Add(Glide().samples);
  writer.Commit();
  EXPECT_EQ(ReadAudio(path).samples.size(), Glide().samples.size());
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(AudioWriter, AMissingFolderIsAnInputErrorNamingTheFile) {
  const viaface::testing::ScratchFolder dir("audio-writer-missing");
  try {
    AudioWriter writer(dir / "nowhere" / "x.wav", 16000);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("x.wav"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace viaface::corpus
