// From marker tracks to the channels a .vpt stream codes (face markers, or a face model's
// coefficients) and back to face markers: the glue between corpus, the face model and codex.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "viaface/codex/rate_distortion.h"
#include "viaface/codex/viapoint_encoder.h"
#include "viaface/codex/viapoint_stream.h"
#include "viaface/corpus/marker_track.h"
#include "viaface/face/face_model.h"
#include "viaface/synth/animate.h"

namespace viaface::synth {

/// A recording as channels to code, with what it takes to get face markers (mm) back:
/// markers = output_offset + output_map · channel row (empty map: the channels are the markers).
struct ViaPointChannels {
  Eigen::MatrixXd channels;            // F × C, NaN gaps (a coefficient row is NaN when no marker was seen)
  double rate_hz = 60.0;
  double start_time_s = 0.0;
  /// basis, model name, fingerprint, channel names, tick rate, start and duration; the
  /// quantiser steps are left empty for the encoder to choose.
  codex::ViaPointStreamHeader header;
  Eigen::MatrixXd output_map;          // 3M × C (coefficients: the model's marker basis B), or empty
  Eigen::VectorXd output_offset;       // 3M (coefficients: μp), or empty
  /// The face markers as measured, head motion removed (and registered into the model's frame
  /// when a face model was used): F × 3M, NaN gaps. The error of a coding is taken against these.
  Eigen::MatrixXd reference_markers;
  std::vector<std::string> marker_names;  // M face markers, the order of reference_markers

  int frame_count() const { return static_cast<int>(channels.rows()); }
  int channel_count() const { return static_cast<int>(channels.cols()); }
  double duration_s() const { return frame_count() / rate_hz; }
  /// F × 3M: the face markers that channel rows (F × C) describe.
  Eigen::MatrixXd MarkersOfChannels(const Eigen::MatrixXd& rows) const;
};

struct ViaPointChannelOptions {
  codex::ChannelBasis basis = codex::ChannelBasis::kMarkers;
  /// Required for the coefficient basis. For the marker basis optional: when the track holds all
  /// of the model's face markers (and no head marker the model does not know), the markers go
  /// through PrepareFaceDrive (head motion removed, registered into the model's frame, the
  /// model's marker order); otherwise head motion is removed by role and the track's own face
  /// markers are kept, so any marker set (e.g. MOCHA-TIMIT coils) works without a face model.
  const face::FaceModel* model = nullptr;
  /// Marker basis: the face markers to keep, in this order (empty: every face marker). Naming a
  /// marker the track does not have, or a head marker, is an InputError.
  std::vector<std::string> markers;
  double tick_rate_hz = 60.0;   // the stream's time quantum is 1 / tick_rate_hz
};

/// Channels of a track (see ViaPointChannelOptions). Throws InputError naming track_name for a
/// track with no frames, missing or unknown markers, 1–2 head markers, or a marker set that is
/// missing everywhere.
ViaPointChannels ChannelsFromTrack(const corpus::MarkerTrack& track, const std::string& track_name,
                                   const ViaPointChannelOptions& options);

/// Hex SHA-256 (first 128 bits) over the model's mean, components, face-marker mean, marker
/// basis and face-marker names: two models give the same fingerprint only if a coefficient
/// stream means the same markers under both.
std::string FaceModelFingerprint(const face::FaceModel& model);
/// Hex SHA-256 (first 128 bits) over the marker names in order (the marker basis).
std::string MarkerSetFingerprint(const std::vector<std::string>& marker_names);
/// The face-marker names of a model, in FaceMarkerIndices() order.
std::vector<std::string> FaceMarkerNames(const face::FaceModel& model);

/// What `viaface viapoint encode` does: error spec in mm on the face markers (through the output
/// map for coefficients), the header, and the encoder's default smallest via-point interval
/// (1/15 s, relaxed towards one frame or tick only when the motion needs it).
codex::EncoderOptions ViaPointEncoderOptions(const ViaPointChannels& channels, double error_bound,
                                             codex::ErrorMeasure measure);

/// The channels as one input of the rate–distortion sweep.
codex::RateDistortionInput ToRateDistortionInput(const ViaPointChannels& channels, const std::string& name);

/// The face markers a stream describes, sampled at rate_hz over its duration (frame f at
/// start + f / rate_hz; round(duration · rate_hz) frames, at least 1): the minimum-jerk spline
/// through the dequantised arrays, mapped through the face model for the coefficient basis.
/// model may be null for the marker basis. Throws InputError naming stream_name when the
/// coefficient basis has no model, when the fingerprint does not match the model given (naming
/// both), or when channel names are not NAME.x/.y/.z triples for the marker basis.
corpus::MarkerTrack DecodeViaPointMarkers(const codex::ViaPointStream& stream, double rate_hz,
                                          const face::FaceModel* model, const std::string& stream_name);

/// The decoded stream as the drive of `animate`: the model's face markers at fps, head fixed.
/// Throws InputError (as above, and when the stream lacks a face marker the model needs).
FaceDrive FaceDriveFromViaPoints(const codex::ViaPointStream& stream, const face::FaceModel& model, double fps,
                                 const std::string& stream_name);

}  // namespace viaface::synth
