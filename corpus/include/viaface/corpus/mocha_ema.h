// Reads MOCHA-TIMIT electromagnetic articulograph (EMA) data in its ASCII form (`.ema`): the
// one real articulatory recording with speech we can test against (../shared/data/mocha-timit-sample).
//
// Layout: one row per sample at 500 Hz, whitespace-separated: time in s, a flag (1 = valid; any
// other value makes the whole row a gap), then 20 numbers for 10 coils in the midsagittal plane,
// in four blocks of five: x of coils 0–4, y of coils 0–4, x of coils 5–9, y of coils 5–9.
// Axes (from the data): x grows towards the back of the head (lips at x ≈ −10 mm, tongue dorsum
// at +47 mm), y grows upwards; the origin is the upper-incisor coil (the data are head-corrected).
// Units: hundredths of a millimetre, converted to mm (z = 0 for every coil).
//
// How the order and units were found (fsew0_001, "This was easy for us."; asserted in
// tests/corpus/mocha_ema_test.cpp):
// - Columns 0 and 5 are the only ones with mean ≈ 0 (SD 0.15 and 0.11 mm) and they are correlated:
//   one static coil at the origin, so the file pairs column k with column k + 5, not k + 1. With
//   that pairing every coil lands where anatomy puts it; with x/y interleaved it does not.
// - Coil 0 (UI) sits at the origin and moves < 0.5 mm: the reference the data were corrected to.
// - Coil 1 (LI) is 20 mm below UI and moves vertically with the jaw (SD ≈ 1.3 mm).
// - Coils 2, 3 (UL, LL) are in front of the incisors (x < 0), UL above LL; the lower lip moves
//   most; the lower lip comes closest to the upper incisor during the labiodental /f/ of "for",
//   and lip aperture narrows for /w/ of "was".
// - Coils 4, 5, 6 (TT, TB, TD) lie behind the incisors in that order front to back, 15–20 mm apart;
//   the tongue tip is highest during the alveolar /s z/ and lowest in /f @/.
// - Coil 7 (V) is behind the tongue dorsum at palate height and moves along one line (x–y
//   correlation 0.99), as the velum does.
// - Coils 8 and 9 are near-static (SD < 0.7 mm): 9 is 57 mm above the upper incisor (bridge of
//   the nose, BN); 8 is a second reference coil (REF) 110 mm in front and 39 mm below.
// - Units: read as 0.01 mm the distances are anatomical (UI–BN 57 mm, lip aperture 16–29 mm between
//   the lip coils); read as mm the head would be metres across.
#pragma once

#include <array>
#include <filesystem>
#include <string_view>
#include <vector>

#include "viaface/corpus/marker_track.h"

namespace viaface::corpus {

/// Coil names in file order: upper incisor, lower incisor, upper lip, lower lip, tongue tip,
/// tongue blade, tongue dorsum, velum, reference coil, bridge of the nose.
inline constexpr std::array<std::string_view, 10> kMochaCoilNames = {
    "UI", "LI", "UL", "LL", "TT", "TB", "TD", "V", "REF", "BN"};

/// UI, REF and BN move with the skull only: role kHead (three non-collinear points for Horn).
constexpr bool IsMochaReferenceCoil(int coil) { return coil == 0 || coil == 8 || coil == 9; }

struct MochaEma {
  MarkerTrack track;       // 10 coils in kMochaCoilNames order, mm (x, y, z = 0), 500 Hz, start = first time
  std::vector<int> flags;  // per row, the file's flag column (rows with flag ≠ 1 are gaps)
};

/// Throws InputError "FILE: line N: cause" for malformed rows, non-uniform time, an empty file.
MochaEma ReadMochaEma(const std::filesystem::path& path);

}  // namespace viaface::corpus
