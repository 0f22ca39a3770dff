// Parts of the built-in head other than the skin: eyeballs (white, iris, pupil), dental
// arches with gums, tongue, the dark mouth cavity behind the lips, ears and neck.
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "builtin_head_internal.h"

namespace viaface::face::builtin_head {
namespace {

using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;
double Rad(double deg) { return deg * kPi / 180.0; }

/// A UV sphere (or ellipsoid) about an axis frame; rings at the given polar angles (0 = pole
/// along `axis_z`, π = opposite pole). Returns per-band triangles split by `band_part`.
template <typename PartOf>
void AddEllipsoid(HeadMesh& m, const Vector3d& centre, const Eigen::Matrix3d& frame, const Vector3d& radii,
                  const std::vector<double>& polar, int segments, VertexInfo vi, PartOf part_of,
                  bool inward = false, double max_polar = kPi) {
  auto point = [&](double b, double a) {
    const Vector3d local(radii.x() * std::sin(b) * std::cos(a), radii.y() * std::sin(b) * std::sin(a),
                         radii.z() * std::cos(b));
    return Vector3d(centre + frame * local);
  };
  const int front = m.Add(point(0.0, 0.0), vi);
  std::vector<int> ring_start;
  for (double b : polar) {
    ring_start.push_back(int(m.rest.size()));
    for (int s = 0; s < segments; ++s) m.Add(point(b, 2 * kPi * s / segments), vi);
  }
  const bool closed = max_polar >= kPi;
  const int back = closed ? m.Add(point(kPi, 0.0), vi) : -1;
  auto orient = [&](int a, int b, int c, double band_mid) {
    const Vector3d ctr = (m.rest[a] + m.rest[b] + m.rest[c]) / 3.0;
    Vector3d out = ctr - centre;
    if (inward) out = -out;
    m.AddOriented(part_of(band_mid), a, b, c, out);
  };
  const int n = int(polar.size());
  for (int s = 0; s < segments; ++s) {
    const int s1 = (s + 1) % segments;
    orient(front, ring_start[0] + s, ring_start[0] + s1, 0.5 * polar[0]);
    for (int r = 0; r + 1 < n; ++r) {
      const double mid = 0.5 * (polar[r] + polar[r + 1]);
      orient(ring_start[r] + s, ring_start[r + 1] + s, ring_start[r] + s1, mid);
      orient(ring_start[r] + s1, ring_start[r + 1] + s, ring_start[r + 1] + s1, mid);
    }
    if (closed) orient(ring_start[n - 1] + s, back, ring_start[n - 1] + s1, 0.5 * (polar[n - 1] + kPi));
  }
}

/// A dental arch (or gum band): a closed tube along an elliptic arch x = a sin φ,
/// z = z_front − d (1 − cos φ); the cross-section is a rounded profile given by (offset
/// outward from the arch, y) pairs, as a function of the arch parameter.
template <typename Profile>
void AddArch(HeadMesh& m, PartBuild& part, double z_front, double a, double d, double phi_max, int samples,
             VertexInfo vi, Profile profile) {
  std::vector<int> starts;
  int ring = 0;
  std::vector<Vector3d> centres;
  for (int i = 0; i < samples; ++i) {
    const double phi = -phi_max + 2 * phi_max * i / (samples - 1);
    const Vector3d c(a * std::sin(phi), 0.0, z_front - d * (1.0 - std::cos(phi)));
    Eigen::Vector2d n(d * std::sin(phi), a * std::cos(phi));  // outward normal in xz
    n.normalize();
    const std::vector<Eigen::Vector2d> prof = profile(phi / phi_max);
    ring = int(prof.size());
    starts.push_back(int(m.rest.size()));
    Vector3d centroid = Vector3d::Zero();
    for (const auto& q : prof) {
      const Vector3d p(c.x() + q.x() * n.x(), q.y(), c.z() + q.x() * n.y());
      m.Add(p, vi);
      centroid += p;
    }
    centres.push_back(centroid / ring);
  }
  for (int i = 0; i + 1 < samples; ++i) {
    for (int j = 0; j < ring; ++j) {
      const int j1 = (j + 1) % ring;
      const int a0 = starts[i] + j, a1 = starts[i] + j1, b0 = starts[i + 1] + j, b1 = starts[i + 1] + j1;
      const Vector3d mid = 0.5 * (centres[i] + centres[i + 1]);
      m.AddOriented(part, a0, b0, a1, m.rest[a0] - mid);
      m.AddOriented(part, a1, b0, b1, m.rest[a1] - mid);
    }
  }
  // End caps.
  for (int e : {0, samples - 1}) {
    const Vector3d out = e == 0 ? Vector3d(centres[0] - centres[1]) : Vector3d(centres[e] - centres[e - 1]);
    const int c = m.Add(centres[e], vi);
    for (int j = 0; j < ring; ++j) m.AddOriented(part, c, starts[e] + j, starts[e] + (j + 1) % ring, out);
  }
}

}  // namespace

void BuildInnerParts(const BuiltinHeadParams& p, HeadMesh& m) {
  const auto& f = p.features;
  const auto& s = p.shape;
  const auto& mp = p.mesh;
  const double ys = f.stomion_y_mm;

  // Eyeballs looking along +z: pupil and iris are caps around the front pole.
  for (int side : {1, -1}) {
    const Vector3d c = EyeballCentre(p, side);
    const double pu = Rad(f.pupil_angle_deg), ir = Rad(f.iris_angle_deg);
    std::vector<double> polar{0.5 * pu, pu, 0.5 * (pu + ir), ir, ir + 0.08};
    const int rest = std::max(3, mp.eyeball_rings - int(polar.size()));
    const double from = polar.back();
    for (int i = 1; i <= rest; ++i) polar.push_back(from + (kPi - 0.15 - from) * i / rest);
    PartBuild& white = m.Part("eye_white", "eye_white");
    PartBuild& iris = m.Part("iris", "iris");
    PartBuild& pupil = m.Part("pupil", "pupil");
    const double r = f.eyeball_radius_mm;
    AddEllipsoid(m, c, Eigen::Matrix3d::Identity(), Vector3d(r, r, r), polar, mp.eyeball_segments,
                 {Region::kRigid, -1, -1}, [&](double b) -> PartBuild& {
                   return b < pu ? pupil : (b < ir ? iris : white);
                 });
  }

  // Dental arches: upper teeth and gums stay with the skull, lower ones ride with the jaw.
  const double z_teeth = FrontZ(p, 0.0, ys) - 9.0;
  auto teeth_profile = [](double top, double edge, double thick, double notch_y) {
    return [=](double t) {
      // Incisal edge scalloped at the gaps between teeth (widths shrink towards the back).
      const double pos = std::abs(t) * 6.0;  // about 6 teeth per side along the visible arch
      const double gap = std::pow(std::abs(std::cos(kPi * (pos + 0.5))), 8.0);
      const double e = edge + notch_y * gap;
      const double h = thick * (1.0 - 0.35 * std::abs(t));
      const double dir = top > edge ? 1.0 : -1.0;  // +1: teeth hang down from the top
      return std::vector<Eigen::Vector2d>{{0.5 * h, top}, {0.5 * h, e + dir * 2.0}, {0.2 * h, e},
                                          {-0.2 * h, e}, {-0.5 * h, e + dir * 2.0}, {-0.5 * h, top}};
    };
  };
  auto gum_profile = [](double near, double far, double thick) {
    return [=](double) {
      const double dir = far > near ? 1.0 : -1.0;
      return std::vector<Eigen::Vector2d>{{0.5 * thick, near}, {0.6 * thick, near + dir * 3.0},
                                          {0.3 * thick, far}, {-0.4 * thick, far}, {-0.5 * thick, near}};
    };
  };
  const double phi = Rad(100.0);
  AddArch(m, m.Part("teeth_upper", "teeth"), z_teeth, 24.0, 27.0, phi, 28, {Region::kRigid, -1, -1},
          teeth_profile(ys + 11.0, ys - 1.0, 6.5, 1.0));
  AddArch(m, m.Part("gums_upper", "gums"), z_teeth + 0.8, 24.5, 27.0, phi, 24, {Region::kRigid, -1, -1},
          gum_profile(ys + 10.0, ys + 18.0, 7.0));
  AddArch(m, m.Part("teeth_lower", "teeth"), z_teeth - 6.0, 22.0, 25.0, phi, 28, {Region::kLowerJaw, -1, -1},
          teeth_profile(ys - 9.0, ys + 0.8, 6.0, -0.8));
  AddArch(m, m.Part("gums_lower", "gums"), z_teeth - 5.5, 22.5, 25.0, phi, 24, {Region::kLowerJaw, -1, -1},
          gum_profile(ys - 7.0, ys - 14.0, 7.0));

  // Tongue: a flattened ellipsoid on the floor of the mouth.
  {
    PartBuild& tongue = m.Part("tongue", "tongue");
    std::vector<double> polar;
    for (int i = 1; i < 9; ++i) polar.push_back(kPi * i / 9);
    Eigen::Matrix3d frame;
    frame << 1, 0, 0, 0, 1, 0, 0, 0, 1;
    AddEllipsoid(m, Vector3d(0.0, ys - 6.5, z_teeth - 28.0), frame, Vector3d(18.0, 7.0, 20.0), polar, 16,
                 {Region::kLowerJaw, -1, -1}, [&](double) -> PartBuild& { return tongue; });
  }

  // Mouth cavity: the back half of an ellipsoid, open towards the lips, seen from inside.
  {
    PartBuild& cavity = m.Part("mouth", "mouth");
    std::vector<double> polar;
    // Polar angle from the −z pole (the back of the throat) out to the rim at 90°.
    for (int i = 1; i <= 7; ++i) polar.push_back((kPi / 2) * i / 7);
    Eigen::Matrix3d frame;
    frame << 1, 0, 0, 0, 1, 0, 0, 0, -1;  // local +z = head −z
    AddEllipsoid(m, Vector3d(0.0, ys - 2.0, z_teeth - 6.0), frame, Vector3d(27.0, 22.0, 45.0), polar, 24,
                 {Region::kCavity, -1, -1}, [&](double) -> PartBuild& { return cavity; }, true, kPi / 2);
  }

  // Eyebrows: thin dark strips just off the skin along the brow ridge.
  {
    PartBuild& brows = m.Part("eyebrows", "eyebrow");
    const int along = 14, across = 3;
    for (int side : {1, -1}) {
      const int first = int(m.rest.size());
      for (int i = 0; i < along; ++i) {
        const double t = double(i) / (along - 1);  // 0 medial … 1 lateral
        const double x = side * (f.eye_spacing_mm - 17.0 + 34.0 * t);
        const double centre = f.eye_y_mm + 12.5 + 3.0 * std::sin(kPi * std::min(1.0, 1.2 * t)) - 2.0 * t;
        const double half = 0.5 * (6.5 - 4.0 * t);
        for (int j = 0; j < across; ++j) {
          const double y = centre + half * (1.0 - 2.0 * j / (across - 1));
          m.Add({x, y, FrontZ(p, x, y) + 0.5}, {Region::kRigid, -1, -1});
        }
      }
      for (int i = 0; i + 1 < along; ++i)
        for (int j = 0; j + 1 < across; ++j) {
          const int a = first + i * across + j, b = a + 1, c = a + across, d = c + 1;
          m.AddOriented(brows, a, b, c, Vector3d(0, 0, 1));
          m.AddOriented(brows, c, b, d, Vector3d(0, 0, 1));
        }
    }
  }

  // Ears: flattened ellipsoids at the sides, tilted back and standing out, outer face hollowed.
  if (s.ears) {
    PartBuild& ears = m.Part("ears", "skin");
    for (int side : {1, -1}) {
      const int first = int(m.rest.size());
      std::vector<double> polar;
      for (int i = 1; i < 9; ++i) polar.push_back(kPi * i / 9);
      // Local frame: x = outward (thickness), y = up (height), z = forward (length).
      const double flare = Rad(s.ear_flare_deg) * side, tilt = Rad(s.ear_tilt_deg);
      Eigen::Matrix3d tilt_m = Eigen::AngleAxisd(tilt, Vector3d::UnitX()).toRotationMatrix();
      Eigen::Matrix3d flare_m = Eigen::AngleAxisd(-flare, Vector3d::UnitY()).toRotationMatrix();
      Eigen::Matrix3d frame;
      // Ellipsoid polar axis along the local outward direction (±x of the head).
      frame.col(0) = Vector3d(0, 0, 1);       // ellipsoid local x → head z (length)
      frame.col(1) = Vector3d(0, 1, 0);       // local y → height
      frame.col(2) = Vector3d(side, 0, 0);    // local z (pole) → outward
      frame = flare_m * tilt_m * frame;
      const double x = side * 71.0;
      const Vector3d centre(x, s.ear_centre_y_mm, s.ear_centre_z_mm);
      AddEllipsoid(m, centre, frame, Vector3d(0.5 * s.ear_length_mm, 0.5 * s.ear_height_mm, 0.5 * s.ear_thickness_mm),
                   polar, 16, {Region::kRigid, -1, -1}, [&](double) -> PartBuild& { return ears; });
      // Hollow the outer face (concha), leaving the rim (helix) standing.
      const Vector3d out = frame.col(2);
      for (int v = first; v < int(m.rest.size()); ++v) {
        const Vector3d d = frame.transpose() * (m.rest[v] - centre);
        if (d.z() <= 0) continue;
        const double r = std::hypot(d.x() / (0.5 * s.ear_length_mm), d.y() / (0.5 * s.ear_height_mm));
        const double depth = s.ear_concha_depth_mm * std::max(0.0, 1.0 - r * r / 0.55);
        m.rest[v] -= depth * out;
      }
    }
  }

  // Neck: an elliptic tube from inside the head down to the shoulders, open at both ends.
  {
    PartBuild& neck = m.Part("neck", "skin");
    const int rings = 8, segs = 20;
    const int first = int(m.rest.size());
    for (int r = 0; r < rings; ++r) {
      const double t = double(r) / (rings - 1);
      const double y = s.neck_top_y_mm + (s.neck_bottom_y_mm - s.neck_top_y_mm) * t;
      const double w = s.neck_half_width_mm + s.neck_flare_mm * t * t;
      for (int k = 0; k < segs; ++k) {
        const double a = 2 * kPi * k / segs;
        m.Add({w * std::sin(a), y, s.neck_centre_z_mm + s.neck_half_depth_mm * std::cos(a) + 4.0 * t * std::cos(a)},
              {Region::kRigid, -1, -1});
      }
    }
    for (int r = 0; r + 1 < rings; ++r)
      for (int k = 0; k < segs; ++k) {
        const int a = first + r * segs + k, b = first + (r + 1) * segs + k, c = first + r * segs + (k + 1) % segs,
                  d = first + (r + 1) * segs + (k + 1) % segs;
        const Vector3d axis(0.0, m.rest[a].y(), s.neck_centre_z_mm);
        m.AddOriented(neck, a, b, c, m.rest[a] - axis);
        m.AddOriented(neck, c, b, d, m.rest[c] - axis);
      }
  }
}

}  // namespace viaface::face::builtin_head
