// Recorded or synthesised speech as mono float samples, read and written through libsndfile.
#pragma once

#include <filesystem>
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

/// Writes mono 16-bit PCM WAV; samples beyond [-1, 1] are clipped. Atomic: a failure leaves no
/// partial file and an existing file untouched. Aborts if rate_hz ≤ 0.
void WriteWav(const std::filesystem::path& path, const Audio& audio);

/// Writes mono 16-bit FLAC (lossless), otherwise like WriteWav.
void WriteFlac(const std::filesystem::path& path, const Audio& audio);

}  // namespace viaface::corpus
