#include "viaface/corpus/audio.h"

#include <sndfile.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include "viaface/base/atomic_output_file.h"
#include "viaface/base/error.h"

namespace viaface::corpus {
namespace {

struct SndfileCloser {
  void operator()(SNDFILE* file) const { sf_close(file); }
};
using SndfileHandle = std::unique_ptr<SNDFILE, SndfileCloser>;

void QuantiseTo16(const float* samples, std::size_t count, std::vector<short>& out) {
  out.clear();
  for (std::size_t i = 0; i < count; ++i) {
    double scaled = std::nearbyint(static_cast<double>(samples[i]) * 32768.0);
    if (std::isnan(scaled)) scaled = 0.0;  // never undefined behaviour in the cast below
    out.push_back(static_cast<short>(std::clamp(scaled, -32768.0, 32767.0)));
  }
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

struct AudioWriter::State {
  std::filesystem::path path;
  base::AtomicOutputFile output;
  SndfileHandle file;
  std::vector<short> block;
  std::size_t written = 0;
  bool closed = false;

  explicit State(const std::filesystem::path& final_path) : path(final_path), output(final_path) {}
};

AudioWriter::AudioWriter(const std::filesystem::path& path, int rate_hz, AudioFileFormat format)
    : state_(std::make_unique<State>(path)) {
  assert(rate_hz > 0 && "AudioWriter: rate must be positive");
  SF_INFO info{};
  info.samplerate = rate_hz;
  info.channels = 1;
  info.format = (format == AudioFileFormat::kFlac ? SF_FORMAT_FLAC : SF_FORMAT_WAV) | SF_FORMAT_PCM_16;
  state_->file.reset(sf_open(state_->output.temp_path().c_str(), SFM_WRITE, &info));
  if (!state_->file) throw InputError(path.string(), "", std::string("cannot create audio file: ") + sf_strerror(nullptr));
}

AudioWriter::~AudioWriter() = default;

void AudioWriter::Add(const float* samples, std::size_t count) {
  State& s = *state_;
  assert(!s.closed && "AudioWriter::Add after Close");
  constexpr std::size_t kBlock = 1 << 14;
  for (std::size_t begin = 0; begin < count; begin += kBlock) {
    const std::size_t n = std::min(kBlock, count - begin);
    QuantiseTo16(samples + begin, n, s.block);
    const auto frames = static_cast<sf_count_t>(n);
    const sf_count_t written = sf_writef_short(s.file.get(), s.block.data(), frames);
    if (written != frames) {
      throw InputError(s.path.string(), "sample " + std::to_string(s.written + std::max<sf_count_t>(written, 0)),
                       std::string("write failed: ") + sf_strerror(s.file.get()));
    }
    s.written += n;
  }
}

void AudioWriter::Close() {
  State& s = *state_;
  if (s.closed) return;
  s.closed = true;
  if (sf_close(s.file.release()) != 0) throw InputError(s.path.string(), "", "closing the audio file failed");
}

void AudioWriter::Commit() {
  Close();
  state_->output.Commit();
}

std::size_t AudioWriter::samples_written() const { return state_->written; }

void WriteWav(const std::filesystem::path& path, const Audio& audio) {
  AudioWriter writer(path, audio.rate_hz, AudioFileFormat::kWav);
  writer.Add(audio.samples);
  writer.Commit();
}

void WriteFlac(const std::filesystem::path& path, const Audio& audio) {
  AudioWriter writer(path, audio.rate_hz, AudioFileFormat::kFlac);
  writer.Add(audio.samples);
  writer.Commit();
}

}  // namespace viaface::corpus
