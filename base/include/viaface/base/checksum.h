// Checksums: CRC-32 (zlib's) for the trailers of our binary files and the zip reader, SHA-256
// (OpenSSL) for asset verification, cache keys and fingerprints.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace viaface::base {

/// CRC-32 of IEEE 802.3 as zlib computes it (reflected polynomial 0xEDB88320, initial value and
/// final xor 0xFFFFFFFF). Crc32("123456789") = 0xCBF43926.
std::uint32_t Crc32(std::span<const std::uint8_t> bytes);
std::uint32_t Crc32(std::string_view bytes);

/// SHA-256 fed piece by piece (OpenSSL EVP). Hex() ends it; call it once.
class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void Add(const void* data, std::size_t size);
  void Add(std::string_view bytes) { Add(bytes.data(), bytes.size()); }
  /// The digest as 64 lower-case hex digits.
  std::string Hex();

 private:
  struct Context;
  std::unique_ptr<Context> context_;
};

/// Lower-case hex SHA-256 of bytes / of a file's contents (read in 64 KiB pieces). The file
/// form throws InputError naming the file when it cannot be read.
std::string Sha256Hex(std::string_view bytes);
std::string Sha256OfFile(const std::filesystem::path& path);

}  // namespace viaface::base
