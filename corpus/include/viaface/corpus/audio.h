// Recorded or synthesised speech as mono float samples, read and written through libsndfile.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace viaface::corpus {

struct Audio {
  int rate_hz = 0;
  std::vector<float> samples;  // mono, nominally in [-1, 1]

  double duration_s() const { return rate_hz > 0 ? static_cast<double>(samples.size()) / rate_hz : 0.0; }
};

struct AudioReadOptions {
  int channel = -1;  // -1: mix all channels to mono (their mean); else take this 0-based channel
};

/// Reads any file libsndfile reads (WAV, FLAC, AIFF, OGG, …); integer formats are scaled to
/// [-1, 1]. Throws InputError naming the file for a missing, unreadable, corrupt, truncated or
/// empty (zero-sample) file and for a channel out of range.
Audio ReadAudio(const std::filesystem::path& path, const AudioReadOptions& options = {});

/// Reads audio file bytes already in memory (libsndfile's virtual I/O), with the checks and
/// errors of ReadAudio; `name` is the file named in errors. Used by the fuzz target.
Audio ReadAudioFromMemory(std::string_view bytes, const std::string& name, const AudioReadOptions& options = {});

enum class AudioFileFormat { kWav, kFlac };

/// Mono 16-bit audio written as it comes (libsndfile), so a long run never holds its audio whole.
/// Samples are quantised as round(32768 x), clipped to the 16-bit range: the exact inverse of the
/// reader's int / 32768 (libsndfile's own float scale differs between its WAV and FLAC writers).
/// All-or-nothing like every output: the file is written to a temporary beside `path`, which
/// Commit() renames into place; an uncommitted writer removes it.
class AudioWriter {
 public:
  /// Throws InputError naming `path` when the temporary cannot be created. Aborts if rate_hz ≤ 0.
  AudioWriter(const std::filesystem::path& path, int rate_hz, AudioFileFormat format = AudioFileFormat::kWav);
  ~AudioWriter();
  AudioWriter(const AudioWriter&) = delete;
  AudioWriter& operator=(const AudioWriter&) = delete;

  /// Appends samples. Throws InputError naming the file and the sample where writing failed.
  void Add(const float* samples, std::size_t count);
  void Add(const std::vector<float>& samples) { Add(samples.data(), samples.size()); }
  /// Finishes the file (still under its temporary name). Throws InputError on failure.
  void Close();
  /// Close() if not yet closed, then renames the temporary into place.
  void Commit();
  std::size_t samples_written() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// Writes mono 16-bit PCM WAV (AudioWriter: samples beyond [-1, 1] are clipped). Atomic: a
/// failure leaves no partial file and an existing file untouched. Aborts if rate_hz ≤ 0.
void WriteWav(const std::filesystem::path& path, const Audio& audio);

/// Writes mono 16-bit FLAC (lossless), otherwise like WriteWav.
void WriteFlac(const std::filesystem::path& path, const Audio& audio);

}  // namespace viaface::corpus
