// Marker tracks made by posing a face model through a sequence of its key postures: test
// fixtures and demos that need motion whose shapes are known exactly.
#pragma once

#include <string>
#include <vector>

#include "viaface/corpus/marker_track.h"
#include "viaface/face/face_model.h"

namespace viaface::face {

struct PostureHold {
  std::string posture;   // a posture name of the model
  double duration_s = 0.3;
};

/// Parses "relaxed:0.3,a:0.4,open:0.5"; throws UsageError naming the bad item.
std::vector<PostureHold> ParsePostureSequence(const std::string& text);

struct PostureSequenceOptions {
  double rate_hz = 60.0;
  double transition_s = 0.12;     // minimum-jerk blend between consecutive postures
  double head_sway_deg = 0.0;     // > 0: slow rigid head motion (yaw/pitch sinusoids) added
  double head_sway_mm = 0.0;      // translation amplitude of that motion
  double noise_mm = 0.0;          // Gaussian measurement noise on every marker coordinate
  unsigned seed = 1;
};

/// All the model's markers (face and head) over time, in mm: each posture is held for its
/// duration, with minimum-jerk (10s³ − 15s⁴ + 6s⁵) transitions in coefficient space.
corpus::MarkerTrack PoseThroughPostures(const FaceModel& model, const std::vector<PostureHold>& holds,
                                        const PostureSequenceOptions& options = {});

}  // namespace viaface::face
