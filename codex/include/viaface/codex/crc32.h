// CRC-32 (IEEE 802.3, zlib's and PNG's): the trailer checksum of the .vpt stream, also used by
// the face-model file and the zip reader in synth, so there is one implementation.
#pragma once

#include <cstdint>
#include <span>

namespace viaface::codex {

/// Reflected polynomial 0xEDB88320, initial value and final xor 0xFFFFFFFF.
/// Crc32("123456789") = 0xCBF43926.
std::uint32_t Crc32(std::span<const std::uint8_t> bytes);

}  // namespace viaface::codex
