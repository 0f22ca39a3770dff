#include "viaface/corpus/audio.h"

#include <sndfile.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include "viaface/corpus/atomic_output_file.h"
#include "viaface/corpus/error.h"

namespace viaface::corpus {
namespace {

struct SndfileCloser {
  void operator()(SNDFILE* file) const { sf_close(file); }
};
using SndfileHandle = std::unique_ptr<SNDFILE, SndfileCloser>;

void WriteMono16(const std::filesystem::path& path, const Audio& audio, int major_format) {
  assert(audio.rate_hz > 0 && "WriteWav/WriteFlac: rate must be positive");
  AtomicOutputFile output(path);
  {
    SF_INFO info{};
    info.samplerate = audio.rate_hz;
    info.channels = 1;
    info.format = major_format | SF_FORMAT_PCM_16;
    SndfileHandle file(sf_open(output.temp_path().c_str(), SFM_WRITE, &info));
    if (!file) {
      throw InputError(path.string(), "", std::string("cannot create audio file: ") + sf_strerror(nullptr));
    }
    // Quantised here rather than by libsndfile, whose float-to-PCM scale differs between its WAV
    // and FLAC writers: x → round(32768 x), clipped to the 16-bit range, is the exact inverse of
    // its reader's int / 32768 (error ≤ half a step, except +1.0 which clips to 32767).
    constexpr size_t kBlock = 1 << 14;
    std::vector<short> block;
    block.reserve(kBlock);
    for (size_t begin = 0; begin < audio.samples.size(); begin += kBlock) {
      const size_t end = std::min(audio.samples.size(), begin + kBlock);
      block.clear();
      for (size_t i = begin; i < end; ++i) {
        double scaled = std::nearbyint(static_cast<double>(audio.samples[i]) * 32768.0);
        if (std::isnan(scaled)) scaled = 0.0;  // never undefined behaviour in the cast below
        block.push_back(static_cast<short>(std::clamp(scaled, -32768.0, 32767.0)));
      }
      const auto count = static_cast<sf_count_t>(block.size());
      const sf_count_t written = sf_writef_short(file.get(), block.data(), count);
      if (written != count) {
        throw InputError(path.string(), "sample " + std::to_string(begin + std::max<sf_count_t>(written, 0)),
                         std::string("write failed: ") + sf_strerror(file.get()));
      }
    }
    if (sf_close(file.release()) != 0) throw InputError(path.string(), "", "closing the audio file failed");
  }
  output.Commit();
}

// The samples of an opened file (`file` null if libsndfile could not open it).
Audio ReadOpenedAudio(SndfileHandle file, const SF_INFO& info, const std::string& name, const AudioReadOptions& options) {
  if (!file) throw InputError(name, "", std::string("cannot read audio: ") + sf_strerror(nullptr));
  if (info.channels <= 0 || info.samplerate <= 0) throw InputError(name, "", "invalid audio header (no channels or no rate)");
  if (info.frames <= 0) throw InputError(name, "", "the audio file holds no samples");
  if (options.channel < -1 || options.channel >= info.channels) {
    throw InputError(name, "", "channel " + std::to_string(options.channel) + " requested, but the file has " +
                                   std::to_string(info.channels) + " channel(s) (0-based; -1 mixes all)");
  }

  // Read in blocks so a multichannel file never needs one interleaved copy of the whole.
  constexpr sf_count_t kBlockFrames = 1 << 14;
  const int channels = info.channels;
  std::vector<float> block(static_cast<size_t>(kBlockFrames) * channels);
  Audio audio;
  audio.rate_hz = info.samplerate;
  // The header's frame count is only a promise: a corrupt one (wav_fuzz found a FLAC header
  // claiming 1.5 G samples) must not allocate gigabytes up front, so reserve at most 4 M samples.
  audio.samples.reserve(static_cast<size_t>(std::min<sf_count_t>(info.frames, sf_count_t{1} << 22)));
  sf_count_t total = 0;
  while (total < info.frames) {
    const sf_count_t wanted = std::min(kBlockFrames, info.frames - total);
    const sf_count_t got = sf_readf_float(file.get(), block.data(), wanted);
    if (got <= 0) break;
    for (sf_count_t i = 0; i < got; ++i) {
      const float* frame = block.data() + i * channels;
      if (options.channel >= 0) {
        audio.samples.push_back(frame[options.channel]);
      } else {
        double sum = 0.0;
        for (int c = 0; c < channels; ++c) sum += frame[c];
        audio.samples.push_back(static_cast<float>(sum / channels));
      }
    }
    total += got;
  }
  if (sf_error(file.get()) != SF_ERR_NO_ERROR) {
    throw InputError(name, "sample " + std::to_string(total), std::string("decoding failed: ") + sf_strerror(file.get()));
  }
  if (total < info.frames) {
    throw InputError(name, "sample " + std::to_string(total),
                     "the file is truncated: the header promises " + std::to_string(info.frames) + " samples");
  }
  return audio;
}

// libsndfile virtual I/O over a byte buffer.
struct MemoryFile {
  std::string_view bytes;
  sf_count_t position = 0;
};

sf_count_t MemoryLength(void* user) { return static_cast<sf_count_t>(static_cast<MemoryFile*>(user)->bytes.size()); }

sf_count_t MemorySeek(sf_count_t offset, int whence, void* user) {
  auto* memory = static_cast<MemoryFile*>(user);
  const auto size = static_cast<sf_count_t>(memory->bytes.size());
  sf_count_t target = offset;
  if (whence == SEEK_CUR) target = memory->position + offset;
  if (whence == SEEK_END) target = size + offset;
  if (target < 0) return -1;
  memory->position = target;  // past the end is allowed; reads there return 0
  return target;
}

sf_count_t MemoryRead(void* destination, sf_count_t count, void* user) {
  auto* memory = static_cast<MemoryFile*>(user);
  const auto size = static_cast<sf_count_t>(memory->bytes.size());
  if (count <= 0 || memory->position >= size) return 0;
  const sf_count_t available = std::min(count, size - memory->position);
  std::memcpy(destination, memory->bytes.data() + memory->position, static_cast<size_t>(available));
  memory->position += available;
  return available;
}

sf_count_t MemoryWrite(const void*, sf_count_t, void*) { return 0; }

sf_count_t MemoryTell(void* user) { return static_cast<MemoryFile*>(user)->position; }

}  // namespace

Audio ReadAudio(const std::filesystem::path& path, const AudioReadOptions& options) {
  const std::string name = path.string();
  std::error_code error;
  if (!std::filesystem::exists(path, error)) throw InputError(name, "", "no such file");
  if (std::filesystem::is_directory(path, error)) throw InputError(name, "", "is a folder, not an audio file");
  SF_INFO info{};
  SndfileHandle file(sf_open(path.c_str(), SFM_READ, &info));
  return ReadOpenedAudio(std::move(file), info, name, options);
}

Audio ReadAudioFromMemory(std::string_view bytes, const std::string& name, const AudioReadOptions& options) {
  MemoryFile memory{bytes, 0};
  SF_VIRTUAL_IO io{MemoryLength, MemorySeek, MemoryRead, MemoryWrite, MemoryTell};
  SF_INFO info{};
  SndfileHandle file(sf_open_virtual(&io, SFM_READ, &info, &memory));
  return ReadOpenedAudio(std::move(file), info, name, options);
}

void WriteWav(const std::filesystem::path& path, const Audio& audio) { WriteMono16(path, audio, SF_FORMAT_WAV); }

void WriteFlac(const std::filesystem::path& path, const Audio& audio) { WriteMono16(path, audio, SF_FORMAT_FLAC); }

}  // namespace viaface::corpus
