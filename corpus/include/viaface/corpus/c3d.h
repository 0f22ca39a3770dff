// Reads and writes C3D motion-capture files (point data only): the binary format most
// marker-tracking labs export (Vicon, Qualisys, OPTOTRAK via converters).
//
// Format (C3D User Guide, c3d.org, "The C3D File Format"): the file is a sequence of 512-byte
// blocks. Block 1 is the header (16-bit words, 1-based): word 1 = parameter-section start block
// (low byte) and 0x50 (high byte); 2 = points per frame; 3 = analog samples per frame; 4/5 = first
// and last frame number (1-based); 6 = maximum interpolation gap; 7-8 = scale factor (float);
// 9 = data-section start block; 10 = analog samples per frame; 11-12 = frame rate (float).
// The parameter section opens with 4 bytes (reserved, reserved, block count, processor type:
// 84 Intel, 85 DEC, 86 MIPS/SGI), then groups (negative id) and parameters (positive id), each
// with a signed name length, name, int16 offset to the next entry, and for parameters a type
// (-1 char, 1 byte, 2 int16, 4 float), dimension count, dimensions, data, description.
// Point data: per frame, per point, x y z residual — int16 × scale (integer storage, POINT:SCALE
// > 0) or float32 (floating storage, POINT:SCALE < 0, coordinates already in POINT:UNITS). The
// residual word holds the camera mask in its high byte and the residual / |SCALE| in its low byte;
// a negative residual word marks an occluded point: a gap (NaN) in the MarkerTrack.
//
// Read: the Intel processor type only (little-endian IEEE floats); DEC and MIPS/SGI files are
// refused naming the type. Uses POINT:USED, SCALE, RATE, LABELS (LABELS2… when more than 255
// points), UNITS (mm, cm, m → mm), DATA_START, FRAMES; analog samples are skipped. Head roles:
// a point whose POINT:DESCRIPTIONS entry is "head" (as WriteC3d writes it), or whose label is in
// C3dReadOptions::head_markers. Start time = (first frame − 1) / rate.
// Errors: InputError "FILE: byte N: cause" for truncated or corrupt files, never a crash.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "viaface/corpus/marker_track.h"

namespace viaface::corpus {

struct C3dReadOptions {
  /// Labels of head-appliance markers (role kHead), merged with POINT:DESCRIPTIONS "head".
  /// Naming a label the file does not hold is an error.
  std::vector<std::string> head_markers;
};

struct C3dWriteOptions {
  /// POINT:SCALE. < 0: 32-bit float storage (coordinates exact to float precision), |scale| is the
  /// residual unit in mm. > 0: 16-bit integer storage, `scale` mm per count (so positions must lie
  /// within ±32767 × scale mm, else InputError); values are rounded, error ≤ scale / 2.
  double scale = -0.1;
};

/// Everything the reader takes from a C3D file: the track plus per-sample residuals.
struct C3dPoints {
  MarkerTrack track;            // positions in mm; gaps NaN
  Eigen::MatrixXf residual_mm;  // F × M; −1 where the point is occluded
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic> camera_mask;  // F × M, bit c: camera c+1 saw it; 0 in gaps
  std::string units;            // POINT:UNITS as written in the file ("mm" when absent)
  double scale = 0.0;           // POINT:SCALE (< 0 float storage)
};

/// Reads the point data of a C3D file. Throws InputError naming the file and byte offset.
C3dPoints ReadC3dPoints(const std::filesystem::path& path, const C3dReadOptions& options = {});
/// Same, from bytes in memory; `name` stands for the file in error messages (fuzzing, archives).
C3dPoints ReadC3dPointsFromMemory(std::span<const std::uint8_t> bytes, const std::string& name,
                                  const C3dReadOptions& options = {});
/// ReadC3dPoints(...).track.
MarkerTrack ReadC3d(const std::filesystem::path& path, const C3dReadOptions& options = {});

/// Writes the track as a C3D file, Intel processor type, no analog data: POINT:USED, SCALE, RATE,
/// FRAMES, DATA_START, UNITS "mm", LABELS (marker names, at most 32 characters, unique),
/// DESCRIPTIONS ("face" / "head"). Present points get residual 0 and camera mask 0; gaps a residual
/// of −1. First frame number = round(start_time_s × rate_hz) + 1 (the start time is kept to the
/// nearest frame; it must not be negative). At most 65535 frames and 255 markers. Atomic
/// (temporary file + rename). Throws InputError for what the format cannot hold.
void WriteC3d(const std::filesystem::path& path, const MarkerTrack& track, const C3dWriteOptions& options = {});
/// Same, keeping what the reader returned: residuals (mm, rounded to |scale| steps, 0..255 steps;
/// negative = occluded) and camera masks (7 bits); either may be empty (then 0). F × M each.
void WriteC3dPoints(const std::filesystem::path& path, const C3dPoints& points, const C3dWriteOptions& options = {});

/// The bytes WriteC3d / WriteC3dPoints would write (for tests, benchmarks and archives).
std::vector<std::uint8_t> EncodeC3d(const MarkerTrack& track, const C3dWriteOptions& options = {},
                                    const std::string& name = "<memory>");
std::vector<std::uint8_t> EncodeC3dPoints(const C3dPoints& points, const C3dWriteOptions& options = {},
                                          const std::string& name = "<memory>");

}  // namespace viaface::corpus
