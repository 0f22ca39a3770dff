// Private file helpers shared by the face importers, the asset step and the face catalog:
// whole-file reads, atomic writes, SHA-256.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace viaface::synth::detail {

/// The whole file as bytes; throws InputError(file, "", cause) when it cannot be read.
std::string ReadWholeFile(const std::filesystem::path& path);

/// Writes bytes to a temporary file beside `path` (corpus::AtomicOutputFile), then renames it
/// over `path`: a failure never leaves a partial file nor destroys an existing one. Throws InputError.
void WriteFileAtomically(const std::filesystem::path& path, std::string_view bytes);

/// Lower-case hex SHA-256 of bytes / of a file's contents (OpenSSL EVP).
std::string Sha256Hex(std::string_view bytes);
std::string Sha256OfFile(const std::filesystem::path& path);

}  // namespace viaface::synth::detail
