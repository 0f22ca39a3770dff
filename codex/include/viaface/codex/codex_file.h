// The .codex file: a compact, versioned binary of a Codex (layout in docs/codex.md), and its
// JSON dump for inspection.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "viaface/codex/codex.h"

namespace viaface::codex {

inline constexpr int kCodexFileVersion = 1;

/// Serialises: magic "VIAFCODX", version, sections (phones, channels with maps, provenance,
/// utterances with phones and via points as float32, head motion), CRC-32 at the end.
std::vector<std::uint8_t> EncodeCodex(const Codex& codex);
/// Throws InputError(name, "byte N", cause) for a wrong magic, a newer version, a count larger
/// than the bytes left, a bad CRC, or contents Codex::FromContents refuses.
Codex DecodeCodex(std::span<const std::uint8_t> bytes, const std::string& name);

/// Atomic write (temporary file + rename).
void WriteCodexFile(const std::filesystem::path& path, const Codex& codex);
Codex ReadCodexFile(const std::filesystem::path& path);

/// Everything as JSON (nlohmann), pretty-printed: provenance, channels, phones, utterances with
/// phones and via points; with tokens = true also every token with its triphone and its
/// normalised via points.
std::string CodexToJson(const Codex& codex, bool tokens);

}  // namespace viaface::codex
