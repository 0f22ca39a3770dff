// The .codex file: a Codex on the binary container (base/binary_container.h; layout in
// docs/codex.md), and its JSON dump for inspection.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "viaface/codex/codex.h"

namespace viaface::codex {

/// Format 2: the container, kind "VIACODEX". Format 1 (magic "VIAFCODX", its own sections) is
/// refused with a message that says how to rebuild the file. Part of the default codex's cache
/// key, so a new format rebuilds the cached one.
inline constexpr std::uint32_t kCodexFileVersion = 2;
/// The layout of CodexToJson's output ("version" in it), which format 2 did not change.
inline constexpr int kCodexJsonVersion = 1;

/// Serialises: a JSON header with the phone set, the channels' names and scalars, the
/// provenance, each utterance's id, text and counts, the head-motion rate; typed arrays with the
/// maps (f64), utterance origins (f64), phone indices (u16), phone ends, via-point times and
/// positions, head poses (f32); CRC-32 at the end. Throws std::invalid_argument for contents the
/// format cannot hold (over 65535 phones, a value beyond float32, via points whose float32 times
/// coincide, a text that is not UTF-8).
std::vector<std::uint8_t> EncodeCodex(const Codex& codex);
/// Throws InputError(name, place, cause): the container's refusals ("byte offset 16": a newer
/// format, a bad CRC, …), the codex's own ("header field 'utterances[3].phone_count'", "array
/// 'via_times'"), or those of Codex::FromContents. Whatever it accepts re-encodes to `bytes`.
Codex DecodeCodex(std::span<const std::uint8_t> bytes, const std::string& name);

/// Atomic write (temporary file + rename).
void WriteCodexFile(const std::filesystem::path& path, const Codex& codex);
Codex ReadCodexFile(const std::filesystem::path& path);

/// Everything as JSON (nlohmann), pretty-printed: format, version (kCodexJsonVersion),
/// provenance, channels, phones, utterances with phones and via points; with tokens = true also
/// every token with its triphone and its normalised via points.
std::string CodexToJson(const Codex& codex, bool tokens);

}  // namespace viaface::codex
