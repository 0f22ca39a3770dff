// Internal to `say`: codex channels → codex face markers → a face model's markers, and codex
// markers as a track (what --audio face reads).
#pragma once

#include <Eigen/Core>

#include "viaface/codex/codex.h"
#include "viaface/corpus/marker_track.h"
#include "viaface/synth/say.h"

namespace viaface::synth::detail {

/// Codex channel rows (F × C) → codex face markers (F × 3M, the codex's marker order).
Eigen::MatrixXd CodexMarkersOfChannels(const codex::CodexChannels& ch, const Eigen::MatrixXd& channels);

/// Codex face markers (F × 3M) → the model's face markers (F × 3Mf; NaN for a marker the codex lacks).
Eigen::MatrixXd ApplyRetarget(const MarkerRetarget& retarget, const Eigen::MatrixXd& codex_markers);

/// Codex face markers (F × 3M) as a track at `rate_hz`, the markers named as the codex names them.
corpus::MarkerTrack CodexMarkerTrack(const codex::Codex& codex, double rate_hz, const Eigen::MatrixXd& markers);

}  // namespace viaface::synth::detail
