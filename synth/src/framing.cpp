#include "viaface/synth/framing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "viaface/base/error.h"

namespace viaface::synth {
namespace {

bool StartsWith(const std::string& text, std::string_view prefix) { return text.rfind(prefix, 0) == 0; }

// Vertices drawn by some part (parts or materials named "hidden" are not drawn), and of those
// the ones of parts whose material is "skin".
void DrawnVertices(const render::MeshTopology& topology, std::vector<bool>& drawn, std::vector<bool>& skin) {
  drawn.assign(topology.vertex_count, false);
  skin.assign(topology.vertex_count, false);
  for (const auto& part : topology.parts) {
    const std::string material =
        part.material >= 0 && part.material < static_cast<int>(topology.materials.size())
            ? topology.materials[part.material].name
            : "";
    if (part.name == "hidden" || material == "hidden") continue;
    for (std::uint32_t v : part.triangles) {
      if (v >= drawn.size()) continue;
      drawn[v] = true;
      if (material == "skin") skin[v] = true;
    }
  }
}

}  // namespace

Framing ParseFraming(const std::string& text) {
  if (text == "head") return Framing::kHead;
  if (text == "shoulders") return Framing::kShoulders;
  if (text == "mouth") return Framing::kMouth;
  throw UsageError("--framing '" + text + "': expected head, shoulders or mouth");
}

std::string_view ToString(Framing framing) {
  switch (framing) {
    case Framing::kHead: return "head";
    case Framing::kShoulders: return "shoulders";
    case Framing::kMouth: return "mouth";
  }
  return "head";
}

FaceLandmarks FindFaceLandmarks(const face::FaceModel& model) {
  const Eigen::VectorXd markers = model.MarkersOfShape(model.mean());
  const auto& bindings = model.markers();
  const auto face_markers = model.FaceMarkerIndices();
  if (face_markers.empty()) throw InputError(model.name(), "framing", "the face has no face markers to frame on");
  auto marker = [&](int i) -> Eigen::Vector3d { return markers.segment<3>(3 * i); };

  FaceLandmarks l;
  // Chin: the lowest chin marker; the horizontal centre: the mean of the face markers.
  int chin = -1, lowest = face_markers.front();
  l.centre_x = 0;
  for (int i : face_markers) {
    l.centre_x += marker(i).x() / static_cast<double>(face_markers.size());
    if (marker(i).y() < marker(lowest).y()) lowest = i;
    if (StartsWith(bindings[i].name, "CHIN") && (chin < 0 || marker(i).y() < marker(chin).y())) chin = i;
  }
  l.chin = marker(chin >= 0 ? chin : lowest);
  l.open_chin = l.chin;
  for (int k = 0; k < model.posture_count(); ++k) {
    const Eigen::VectorXd posed = model.MarkersOfShape(model.ShapeFromCoefficients(model.posture_coefficients().col(k)));
    const Eigen::Vector3d p = posed.segment<3>(3 * (chin >= 0 ? chin : lowest));
    if (p.y() < l.open_chin.y()) l.open_chin = p;
  }

  // Lips: the lip markers furthest apart in x (the mouth corners on every canonical face).
  int left = -1, right = -1;
  double mouth_y = 0;
  int lip_count = 0;
  for (int i : face_markers) {
    const auto& name = bindings[i].name;
    if (!StartsWith(name, "LIP_") && !StartsWith(name, "MOUTH_CORNER")) continue;
    if (left < 0 || marker(i).x() > marker(left).x()) left = i;
    if (right < 0 || marker(i).x() < marker(right).x()) right = i;
    mouth_y += marker(i).y();
    ++lip_count;
  }
  if (left < 0) {  // no lip markers by name: the face markers' extremes below their mean height
    for (int i : face_markers) {
      if (left < 0 || marker(i).x() > marker(left).x()) left = i;
      if (right < 0 || marker(i).x() < marker(right).x()) right = i;
      mouth_y += marker(i).y();
      ++lip_count;
    }
  }
  l.lip_left = marker(left);
  l.lip_right = marker(right);
  mouth_y /= lip_count;

  // Head markers: the temples for the eyes' height and the neck's depth, the highest for the forehead.
  Eigen::Vector3d temples = Eigen::Vector3d::Zero();
  int temple_count = 0;
  double forehead_y = -std::numeric_limits<double>::infinity();
  for (int i : model.HeadMarkerIndices()) {
    if (StartsWith(bindings[i].name, "HEAD_TEMPLE")) temples += marker(i), ++temple_count;
    forehead_y = std::max(forehead_y, marker(i).y());
  }

  // The mesh: drawn vertices for depth, skin for the crown, the width and the nose.
  const Eigen::Matrix3Xf positions = model.RenderPositions(model.mean());
  std::vector<bool> drawn, skin;
  DrawnVertices(model.topology(), drawn, skin);
  if (std::none_of(skin.begin(), skin.end(), [](bool s) { return s; })) skin = drawn;
  bool any = false;
  l.z_min = std::numeric_limits<double>::infinity();
  l.z_max = -l.z_min;
  l.crown = l.chin;
  l.top = l.chin;
  for (Eigen::Index v = 0; v < positions.cols(); ++v) {
    if (v >= static_cast<Eigen::Index>(drawn.size()) || !drawn[v] || !positions.col(v).allFinite()) continue;
    const Eigen::Vector3d p = positions.col(v).cast<double>();
    any = true;
    l.z_min = std::min(l.z_min, p.z());
    l.z_max = std::max(l.z_max, p.z());
    if (skin[v] && p.y() > l.crown.y()) l.crown = p;
    if (p.y() > l.top.y()) l.top = p;
  }
  if (!any) throw InputError(model.name(), "framing", "the face has no drawn vertex");
  if (!std::isfinite(forehead_y)) forehead_y = l.chin.y() + 0.75 * (l.crown.y() - l.chin.y());

  // Width (ears included) of the skin between chin and crown, and the nose tip: the most forward
  // skin vertex within 15 mm of the midline between the mouth and the forehead markers.
  l.half_width = 0;
  l.width_z = l.chin.z();
  l.nose_tip = Eigen::Vector3d(l.centre_x, 0.5 * (mouth_y + forehead_y), l.chin.z());
  bool nose = false;
  for (Eigen::Index v = 0; v < positions.cols(); ++v) {
    if (v >= static_cast<Eigen::Index>(skin.size()) || !skin[v] || !positions.col(v).allFinite()) continue;
    const Eigen::Vector3d p = positions.col(v).cast<double>();
    if (p.y() < l.chin.y() || p.y() > l.crown.y()) continue;
    if (std::abs(p.x() - l.centre_x) > l.half_width) {
      l.half_width = std::abs(p.x() - l.centre_x);
      l.width_z = p.z();
    }
    if (std::abs(p.x() - l.centre_x) < 15.0 && p.y() > mouth_y && p.y() < forehead_y &&
        (!nose || p.z() > l.nose_tip.z())) {
      l.nose_tip = p;
      nose = true;
    }
  }
  if (l.half_width <= 0) l.half_width = std::max(1.0, 0.5 * std::abs(l.lip_left.x() - l.lip_right.x()));

  // The bottom of the chin, below the chin marker on the front of the chin.
  const Eigen::Vector3d chin_marker = l.chin;
  for (Eigen::Index v = 0; v < positions.cols(); ++v) {
    if (v >= static_cast<Eigen::Index>(skin.size()) || !skin[v] || !positions.col(v).allFinite()) continue;
    const Eigen::Vector3d p = positions.col(v).cast<double>();
    if (std::abs(p.x() - l.centre_x) < 20.0 && p.z() > chin_marker.z() - 15.0 && p.y() < l.chin.y() &&
        p.y() > chin_marker.y() - 40.0)
      l.chin = p;
  }

  // Head motion turns about the top of the spine (the atlanto-occipital joint, level with the
  // mouth and behind the jaw): 30 mm behind the temples, or a third of the depth from the back.
  const double back_z = temple_count > 0 ? temples.z() / temple_count - 30.0
                                         : l.z_min + (l.z_max - l.z_min) / 3.0;
  l.neck_pivot = Eigen::Vector3d(l.centre_x, mouth_y, back_z);

  // The eyes: the middle of the eye pivots, else the temples' height in front of them.
  l.eyes = Eigen::Vector3d(l.centre_x, temple_count > 0 ? temples.y() / temple_count : forehead_y - 20.0,
                           l.nose_tip.z() - 25.0);
  Eigen::Vector3d eye_sum = Eigen::Vector3d::Zero();
  int eyes = 0;
  for (const auto& group : model.derived().rigid)
    if (group.kind == face::RigidDerivedGroup::Kind::kEye) eye_sum += group.pivot, ++eyes;
  if (eyes > 0) l.eyes = eye_sum / eyes;
  return l;
}

FramedCamera FrameFace(const FaceLandmarks& l, Framing framing, const render::RenderOptions& options) {
  const double t = std::tan(options.fov_deg * std::numbers::pi / 360.0);
  const double aspect = static_cast<double>(options.width) / options.height;

  // Two points placed at NDC heights a (top) and b (bottom) of a camera at (cx, cy, ze) looking
  // down −z: ndc(p) = (p.y − cy) / ((ze − p.z) t).
  Eigen::Vector3d top = l.crown, bottom = l.chin;
  double a = 1.0 - 2.0 * kHeadHeadroom, b = a - 2.0 * kHeadFill;
  // Hair more than 1 % of the head's height above the crown: frame the hair's top instead.
  const bool hair = l.top.y() - l.crown.y() > 0.01 * (l.crown.y() - l.chin.y());
  if (framing == Framing::kHead && hair) {
    top = l.top;
    a = 1.0 - 2.0 * kHairHeadroom;
    b = a - 2.0 * kHairFill;
  } else if (framing == Framing::kShoulders) {
    if (hair) top = l.top;
    a = 1.0 - 2.0 * kShouldersHeadroom;
    b = a - 2.0 * kShouldersFill;
  } else if (framing == Framing::kMouth) {
    top = l.nose_tip;
    bottom = l.open_chin;
    a = kMouthFill;
    b = -kMouthFill;
  }
  double ze = ((top.y() - bottom.y()) / t + a * top.z() - b * bottom.z()) / (a - b);
  if (framing == Framing::kMouth) {
    // The lips at least kMouthLipWidth of the width: come closer if need be.
    const double half_span = 0.5 * std::abs(l.lip_left.x() - l.lip_right.x());
    const double lip_z = 0.5 * (l.lip_left.z() + l.lip_right.z());
    ze = std::min(ze, lip_z + half_span / (kMouthLipWidth * t * aspect));
  } else {
    // The whole face across, at most kWidthFill of the width (a tall frame is width-driven).
    ze = std::max(ze, l.width_z + l.half_width / (kWidthFill * t * aspect));
  }
  ze = std::max(ze, l.z_max + 10.0);  // never inside the face
  // cy keeps the pair's centre where a and b put it: ndc(top) + ndc(bottom) = a + b.
  const double wt = (ze - top.z()) * t, wb = (ze - bottom.z()) * t;
  const double cy = (top.y() / wt + bottom.y() / wb - (a + b)) / (1.0 / wt + 1.0 / wb);

  // A box FrameBox fits at exactly that camera: centred on (cx, cy) at the middle of the face's
  // depth, spanning all of it, its height filling the view at its front (margin 1).
  const double zc = 0.5 * (l.z_min + l.z_max), hz = 0.5 * (l.z_max - l.z_min);
  const double front = ze - zc - hz;  // camera to the box's front face
  const double hy = front * t;
  const double hx = std::min(l.half_width, front * t * aspect);
  FramedCamera out;
  out.box = Eigen::AlignedBox3f(Eigen::Vector3d(l.centre_x - hx, cy - hy, zc - hz).cast<float>(),
                                Eigen::Vector3d(l.centre_x + hx, cy + hy, zc + hz).cast<float>());
  out.options = options;
  out.options.frame_margin = 1.0f;
  render::CameraFraming camera;
  camera.fov_deg = options.fov_deg;
  camera.aspect = static_cast<float>(aspect);
  camera.yaw_deg = options.yaw_deg;
  camera.pitch_deg = options.pitch_deg;
  camera.margin = 1.0f;
  out.camera = render::FrameBox(out.box, camera);
  return out;
}

FramedCamera FrameFace(const face::FaceModel& model, Framing framing, const render::RenderOptions& options) {
  return FrameFace(FindFaceLandmarks(model), framing, options);
}

}  // namespace viaface::synth
