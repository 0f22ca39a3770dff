// The skin of the built-in head: a lofted superellipse skull with facial features as smooth
// displacement fields, a mouth opening whose rim is the lips' outer contour, and the
// lip contours (outer, mid, inner) of the paper's lip mesh.
#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include "builtin_head_internal.h"

namespace viaface::face::builtin_head {
namespace {

using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

double Sq(double v) { return v * v; }
double Gauss(double d, double sigma) { return std::exp(-Sq(d / sigma)); }
/// Smooth compact bump: 1 at r = 0, 0 for r ≥ 1, zero slope at both ends.
double Bump(double r) { return r >= 1.0 ? 0.0 : Sq(1.0 - r * r); }

/// Monotone cubic interpolation (Fritsch & Carlson 1980) of (xs, ys), xs ascending; clamps outside.
double MonotoneCubic(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  const size_t n = xs.size();
  assert(n >= 2 && ys.size() == n);
  if (x <= xs.front()) return ys.front();
  if (x >= xs.back()) return ys.back();
  std::vector<double> d(n - 1), m(n);
  for (size_t i = 0; i + 1 < n; ++i) d[i] = (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i]);
  m[0] = d[0];
  m[n - 1] = d[n - 2];
  for (size_t i = 1; i + 1 < n; ++i) m[i] = (d[i - 1] * d[i] <= 0.0) ? 0.0 : 0.5 * (d[i - 1] + d[i]);
  for (size_t i = 0; i + 1 < n; ++i) {
    if (d[i] == 0.0) { m[i] = m[i + 1] = 0.0; continue; }
    const double a = m[i] / d[i], b = m[i + 1] / d[i], s = a * a + b * b;
    if (s > 9.0) { const double t = 3.0 / std::sqrt(s); m[i] = t * a * d[i]; m[i + 1] = t * b * d[i]; }
  }
  size_t i = std::upper_bound(xs.begin(), xs.end(), x) - xs.begin() - 1;
  const double h = xs[i + 1] - xs[i], t = (x - xs[i]) / h;
  const double h00 = (2 * t - 3) * t * t + 1, h10 = ((t - 2) * t + 1) * t, h01 = (3 - 2 * t) * t * t,
               h11 = (t - 1) * t * t;
  return h00 * ys[i] + h10 * h * m[i] + h01 * ys[i + 1] + h11 * h * m[i + 1];
}

/// A section of the base loft at height y (between the dome start and the chin).
HeadSection SectionAt(const BuiltinHeadShapeParams& s, double y) {
  std::vector<double> ys, w, f, b;
  for (auto it = s.sections.rbegin(); it != s.sections.rend(); ++it) {
    ys.push_back(it->y_mm); w.push_back(it->half_width_mm); f.push_back(it->front_mm); b.push_back(it->back_mm);
  }
  return {y, MonotoneCubic(ys, w, y), MonotoneCubic(ys, f, y), MonotoneCubic(ys, b, y)};
}

double SignedPow(double v, double e) { return std::copysign(std::pow(std::abs(v), e), v); }

/// Point of a superellipse section at azimuth θ (0 = front, +π/2 = subject's left).
Eigen::Vector2d SectionPoint(const BuiltinHeadShapeParams& s, const HeadSection& sec, double scale,
                             double theta) {
  const double c = std::cos(theta), sn = std::sin(theta);
  const double n = c >= 0 ? s.front_exponent : s.back_exponent;
  const double depth = c >= 0 ? sec.front_mm : sec.back_mm;
  return {scale * sec.half_width_mm * SignedPow(sn, 2.0 / n), scale * depth * SignedPow(c, 2.0 / n)};
}

/// Azimuth of the front point with lateral offset x on a section.
double ThetaOfX(const BuiltinHeadShapeParams& s, const HeadSection& sec, double x) {
  const double r = std::clamp(std::abs(x) / sec.half_width_mm, 0.0, 1.0);
  return std::copysign(std::asin(std::pow(r, s.front_exponent / 2.0)), x);
}

/// How much the facial features apply at azimuth θ: all of them on the face, none behind the ears.
double FrontMask(double theta) { return SmoothStep(0.05, 0.45, std::cos(theta)); }

/// Eye centre (x > 0 for the left eye).
Vector3d EyeCentre(const BuiltinHeadParams& p, int side);

/// Sum of the additive features at (x, y) (eye sockets excluded), mm along +z.
double Features(const BuiltinHeadParams& p, double x, double y) {
  const auto& f = p.features;
  const auto& lp = p.lips;
  const double ax = std::abs(x);
  double z = 0.0;
  // Brow ridge: an arc over both eyes, dipping a little at the glabella.
  {
    const double yb = f.brow_y_mm + 3.0 * Gauss(ax - f.eye_spacing_mm, 20.0) - 0.0015 * x * x;
    const double lateral = 1.0 - SmoothStep(0.55, 1.0, ax / f.brow_ridge_half_width_mm);
    z += f.brow_ridge_mm * Gauss(y - yb, f.brow_ridge_sigma_mm) * lateral * (1.0 - 0.3 * Gauss(x, 8.0));
  }
  // Nose: dorsum from the nasion to the tip, columella under the tip, alae, nostrils.
  {
    const double span = f.nasion_y_mm - f.nose_tip_y_mm;
    double h = 0.0, half_width = f.nose_tip_half_width_mm;
    if (y >= f.nasion_y_mm) {
      h = f.nose_bridge_height_mm * Gauss(y - f.nasion_y_mm, 9.0);
      half_width = f.nose_bridge_half_width_mm;
    } else if (y >= f.nose_tip_y_mm) {
      const double t = (f.nasion_y_mm - y) / span;
      h = f.nose_bridge_height_mm + (f.nose_tip_height_mm - f.nose_bridge_height_mm) * std::pow(t, 1.25);
      half_width = f.nose_bridge_half_width_mm + (f.nose_tip_half_width_mm - f.nose_bridge_half_width_mm) * t * t;
    } else if (y >= f.subnasale_y_mm - 2.0) {
      const double t = std::min(1.0, (f.nose_tip_y_mm - y) / (f.nose_tip_y_mm - f.subnasale_y_mm));
      h = f.nose_tip_height_mm * std::pow(std::max(0.0, 1.0 - t * t), 0.55) + 2.0 * t;
      if (y < f.subnasale_y_mm) h *= SmoothStep(f.subnasale_y_mm - 2.0, f.subnasale_y_mm, y);
    }
    const double u = ax / (1.6 * half_width);
    z += h * std::pow(std::max(0.0, 1.0 - u * u), 1.5);
    // Rounded tip lobule.
    z += 3.0 * Bump(std::hypot(x / 9.0, (y - f.nose_tip_y_mm - 1.0) / 8.0));
    // Alar wings.
    const double ala_y = f.subnasale_y_mm + 5.0;
    z += f.ala_height_mm * std::pow(std::max(0.0, 1.0 - Sq(std::hypot(ax - f.ala_half_spacing_mm, (y - ala_y) * 1.15) / f.ala_radius_mm)), 1.5);
    // Alar groove: the crease where the wing meets the cheek.
    z -= 1.2 * Gauss(std::hypot(ax - f.ala_half_spacing_mm, (y - ala_y) * 1.15) - f.ala_radius_mm, 1.4) * (y > f.subnasale_y_mm - 1 ? 1.0 : 0.0);
    // Nostrils: pits in the underside either side of the columella.
    z -= f.nostril_depth_mm * Bump(std::hypot((ax - 6.5) / f.nostril_radius_mm, (y - f.subnasale_y_mm - 2.5) / (0.7 * f.nostril_radius_mm)));
  }
  // Cheekbones and cheeks.
  z += f.cheekbone_mm * Gauss(std::hypot(ax - f.cheekbone_x_mm, (y - f.cheekbone_y_mm) * 1.3), f.cheekbone_sigma_mm);
  z += f.cheek_mm * Gauss(std::hypot(ax - 38.0, y + 38.0), 14.0);
  // Muzzle: the lips' skin stands over the dental arches.
  z += f.muzzle_mm * Bump(std::hypot(x / f.muzzle_radius_x_mm, (y - f.stomion_y_mm) / f.muzzle_radius_y_mm));
  // Nasolabial fold: a soft step from the cheek down to the lip skin, from the ala to beside the corner.
  {
    const Eigen::Vector2d a(f.ala_half_spacing_mm + 5.0, f.subnasale_y_mm + 5.0);
    const Eigen::Vector2d b(lp.mouth_half_width_mm + 7.0, f.stomion_y_mm - 8.0);
    const Eigen::Vector2d q(ax, y), ab = b - a;
    const double t = std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    const Eigen::Vector2d n(ab.y(), -ab.x());  // lateral side positive
    const double d = (q - a).dot(n.normalized());
    const double along = SmoothStep(-0.2, 0.15, t) * (1.0 - SmoothStep(0.85, 1.2, t)) *
                         (1.0 - SmoothStep(0.0, 1.0, (q - (a + t * ab)).norm() / 25.0));
    z += f.nasolabial_fold_mm * along * (SmoothStep(-4.0, 4.0, d) - 0.5 - 0.4 * Gauss(d, 1.8));
  }
  // Philtrum: two ridges and a groove from the nose to the upper lip.
  {
    const double upper_rim = f.stomion_y_mm + lp.upper_lip_height_mm;
    const double win = SmoothStep(upper_rim - 1.0, upper_rim + 2.0, y) *
                       (1.0 - SmoothStep(f.subnasale_y_mm - 3.0, f.subnasale_y_mm, y));
    z += f.philtrum_mm * win * (0.7 * Gauss(ax - 5.0, 2.0) - 0.5 * Gauss(x, 2.5));
  }
  // Mentolabial sulcus and chin.
  z -= f.mentolabial_depth_mm * Gauss(y - f.mentolabial_y_mm, 5.0) * Gauss(x, 20.0);
  z += f.chin_mm * Gauss(std::hypot(x / 1.4, y - f.chin_y_mm), f.chin_sigma_mm);
  return z;
}

/// Base surface plus additive features at the front (s = 1 section), without the eye sockets.
double FrontZNoEyes(const BuiltinHeadParams& p, double x, double y) {
  const HeadSection sec = SectionAt(p.shape, y);
  const double theta = ThetaOfX(p.shape, sec, x);
  return SectionPoint(p.shape, sec, 1.0, theta).y() + FrontMask(theta) * Features(p, x, y);
}

Vector3d EyeCentre(const BuiltinHeadParams& p, int side) {
  const auto& f = p.features;
  const double x = side * f.eye_spacing_mm;
  const double front = FrontZNoEyes(p, x, f.eye_y_mm);
  return {x, f.eye_y_mm, front - f.eyeball_recess_mm - f.eyeball_radius_mm};
}

/// The eye sockets replace the skin's z near each eye: lids hug the eyeball outside the
/// almond-shaped opening, and the skin drops behind the eyeball inside it.
double ApplyEyeSockets(const BuiltinHeadParams& p, double x, double y, double z) {
  const auto& f = p.features;
  for (int side : {-1, 1}) {
    const Vector3d e = EyeCentre(p, side);
    const double dx = x - e.x(), dy = y - e.y();
    const double dlat = side * dx;  // towards the ear
    const double d = std::hypot(dx, dy);
    const double outer = std::hypot(dx, dy * 1.15);
    if (outer >= f.socket_outer_mm) continue;
    const double r = f.eyeball_radius_mm;
    const double dc = std::min(d, f.socket_inner_mm);
    const double z_lid = e.z() + std::sqrt(std::max(0.0, Sq(r + f.lid_thickness_mm) - dc * dc));
    const double z_in = e.z() + std::sqrt(std::max(0.0, r * r - d * d)) - 3.5;
    // The opening: medial corner at u = −1, lateral at u = +1.
    const double u = dlat / f.fissure_half_width_mm;
    const double base = f.canthus_tilt_mm * 0.5 * (std::clamp(u, -1.0, 1.0) + 1.0) - 0.5;
    const double pk = f.upper_lid_peak;
    const double q = u >= pk ? (u - pk) / (1.0 - pk) : (u - pk) / (1.0 + pk);
    const double upper = base + f.upper_lid_mm * std::pow(std::max(0.0, 1.0 - q * q), 0.6);
    const double lower = base - f.lower_lid_mm * std::pow(std::max(0.0, 1.0 - u * u), 0.8);
    const double inside = std::min({upper - dy, dy - lower, (1.0 - std::abs(u)) * f.fissure_half_width_mm * 0.6});
    const double a = SmoothStep(-0.5, 0.5, inside);
    const double b = 1.0 - SmoothStep(f.socket_inner_mm, f.socket_outer_mm, outer);
    // The upper lid fold: lid skin rolls a little forward just above the opening.
    const double fold = 0.8 * Gauss(dy - upper - 2.0, 1.5) * std::max(0.0, 1.0 - u * u);
    const double lids = z + b * (z_lid + fold - z);
    z = lids + a * (z_in - lids);
  }
  return z;
}

/// Natural cubic spline through 3 knots at t = 0, ½, 1: the weights of the three knot values at t.
std::array<double, 3> NaturalSplineWeights3(double t) {
  // Second derivative at the middle knot: M1 = 6 (y0 − 2 y1 + y2) (natural ends, h = ½).
  const double h = 0.5;
  const std::array<double, 3> m1{6.0, -12.0, 6.0};
  const int seg = t < 0.5 ? 0 : 1;
  const double a = ((seg + 1) * h - t) / h, b = 1.0 - a;
  std::array<double, 3> w{0, 0, 0};
  w[seg] += a;
  w[seg + 1] += b;
  // Curvature term: seg 0 has M0 = 0 (A-term) and M1 (B-term); seg 1 has M1 (A-term), M2 = 0.
  const double coeff = (seg == 0 ? (b * b * b - b) : (a * a * a - a)) * h * h / 6.0;
  for (int i = 0; i < 3; ++i) w[i] += coeff * m1[i];
  return w;
}

}  // namespace

double SmoothStep(double edge0, double edge1, double x) {
  const double t = std::clamp((x - edge0) / (edge1 - edge0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

double FrontZ(const BuiltinHeadParams& p, double x, double y) {
  return ApplyEyeSockets(p, x, y, FrontZNoEyes(p, x, y));
}

Vector3d EyeballCentre(const BuiltinHeadParams& p, int side) { return EyeCentre(p, side); }

std::array<double, 3> LipSplineWeights(double t) { return NaturalSplineWeights3(t); }

void BuildSkinAndLips(const BuiltinHeadParams& p, HeadMesh& mesh) {
  const auto& s = p.shape;
  const auto& f = p.features;
  const auto& lp = p.lips;
  const auto& mp = p.mesh;
  const double ys = f.stomion_y_mm, hw = lp.mouth_half_width_mm;
  const HeadSection mouth_sec = SectionAt(s, ys);
  constexpr int kHalf = kLipContourNodes / 4;  // 10 columns from the midline to each corner

  // Columns (azimuths), symmetric: 2.4 mm across the mouth, finer around the eyes and nose
  // sides, coarser out to the ears, a few around the back.
  std::vector<double> half{0.0};
  for (int i = 1; i <= kHalf; ++i) half.push_back(ThetaOfX(s, mouth_sec, i * hw / kHalf));
  const double face_limit_x = 46.0;
  {
    const int n = std::max(1, int(std::round((face_limit_x - hw) / mp.face_column_mm)));
    for (int i = 1; i <= n; ++i) half.push_back(ThetaOfX(s, mouth_sec, hw + i * (face_limit_x - hw) / n));
  }
  {
    const double t0 = half.back();
    const int n = std::max(1, int(std::round(mouth_sec.half_width_mm * (kPi / 2 - t0) / mp.cheek_column_mm)));
    for (int i = 1; i <= n; ++i) half.push_back(t0 + i * (kPi / 2 - t0) / n);
  }
  {
    const int n = std::max(2, mp.back_columns / 2);
    for (int i = 1; i < n; ++i) half.push_back(kPi / 2 + i * (kPi / 2) / n);
  }
  // Full ring from −π (exclusive … the back seam at +π) to π.
  std::vector<double> thetas;
  for (int i = int(half.size()) - 1; i >= 1; --i) thetas.push_back(-half[i]);
  for (double t : half) thetas.push_back(t);
  thetas.push_back(kPi);
  const int cols = int(thetas.size());
  const int mid_col = int(half.size()) - 1;  // θ = 0
  const int c0 = mid_col - kHalf;            // right corner (x < 0)
  const int c1 = mid_col + kHalf;            // left corner (x > 0)

  // Rows: dome (elliptic, by angle), face rows by height (fine through the eyes), under the chin.
  struct Row { double y, scale; bool face; };
  std::vector<Row> rows;
  const double y0 = s.dome_start_y_mm;
  for (int i = 1; i <= mp.dome_rows; ++i) {
    const double a = (kPi / 2) * (1.0 - double(i) / mp.dome_rows);
    rows.push_back({y0 + (s.crown_y_mm - y0) * std::sin(a), std::cos(a), false});
  }
  auto spacing = [&](double y) {
    const double e = std::abs(y - f.eye_y_mm);
    return e < 11.0 ? mp.eye_row_mm : mp.face_row_mm;
  };
  const double y_chin = s.sections.back().y_mm;
  std::vector<double> above, below;
  for (double y = ys + spacing(ys); y < y0 - 0.6 * spacing(y); y += spacing(y)) above.push_back(y);
  for (double y = ys - spacing(ys); y >= y_chin - 0.1; y -= spacing(y)) below.push_back(y);
  for (auto it = above.rbegin(); it != above.rend(); ++it) rows.push_back({*it, 1.0, true});
  const int mouth_row = int(rows.size());
  rows.push_back({ys, 1.0, true});
  for (double y : below) rows.push_back({y, 1.0, true});
  for (const auto& uc : s.under_chin) rows.push_back({uc.x(), uc.y(), false});
  const int nrows = int(rows.size());

  // Mouth rim above and below the stomion, by column (zero outside the mouth).
  auto upper_h = [&](double u) {
    const double au = std::abs(u);
    if (au >= 1.0) return 0.0;
    return lp.upper_lip_height_mm * std::pow(1.0 - u * u, 0.7) *
           (1.0 + lp.cupid_bow * Gauss(au - 0.25, 0.13) - 0.08 * Gauss(u, 0.07));
  };
  auto lower_h = [&](double u) {
    const double au = std::abs(u);
    return au >= 1.0 ? 0.0 : lp.lower_lip_height_mm * std::pow(1.0 - u * u, 0.8);
  };
  const double warp_mm = 2.4 * std::max(lp.upper_lip_height_mm, lp.lower_lip_height_mm);

  auto skin_point = [&](int c, double y, double scale, bool warp_up, bool warp_down) {
    const double theta = thetas[c];
    const double u = (c >= c0 && c <= c1) ? double(c - mid_col) / kHalf : 2.0;
    if (warp_up) y += upper_h(u) * (1.0 - SmoothStep(0.0, warp_mm, y - ys));
    if (warp_down) y -= lower_h(u) * (1.0 - SmoothStep(0.0, warp_mm, ys - y));
    const HeadSection sec = SectionAt(s, std::clamp(y, y_chin, y0));
    HeadSection use = sec;
    use.y_mm = y;
    const Eigen::Vector2d xz = SectionPoint(s, use, scale, theta);
    double z = xz.y();
    const double mask = FrontMask(theta);
    if (mask > 0.0) {
      z += mask * Features(p, xz.x(), y);
      z = ApplyEyeSockets(p, xz.x(), y, z);
    }
    return Vector3d(xz.x(), y, z);
  };

  HeadMesh& m = mesh;
  m.layout.skin_begin = int(m.rest.size());
  const int grid0 = int(m.rest.size());
  for (int r = 0; r < nrows; ++r) {
    const Row& row = rows[r];
    for (int c = 0; c < cols; ++c) {
      Vector3d pt;
      if (!row.face) {
        const double yy = row.y > y0 ? row.y : row.y;
        const HeadSection sec = SectionAt(s, std::clamp(yy, y_chin, y0));
        HeadSection use = sec;
        use.y_mm = yy;
        const Eigen::Vector2d xz = SectionPoint(s, use, row.scale, thetas[c]);
        double z = xz.y();
        const double mask = FrontMask(thetas[c]);
        if (mask > 0.0) z = ApplyEyeSockets(p, xz.x(), yy, z + mask * Features(p, xz.x(), yy));
        pt = Vector3d(xz.x(), yy, z);
      } else {
        pt = skin_point(c, row.y, 1.0, row.y >= ys, row.y < ys);
      }
      m.Add(pt, {Region::kSkin, -1, -1});
    }
  }
  auto grid = [&](int c, int r) { return grid0 + r * cols + ((c % cols) + cols) % cols; };
  const int top_pole = m.Add({0.0, s.crown_y_mm, 0.0}, {Region::kSkin, -1, -1});
  const Vector3d bottom{0.0, s.bottom_pole_y_mm, 0.0};
  const int bottom_pole = m.Add(bottom, {Region::kSkin, -1, -1});
  // Lower copies of the mouth row inside the mouth (the row above is the upper rim).
  std::vector<int> lower_rim(cols, -1);
  for (int c = c0 + 1; c < c1; ++c) lower_rim[c] = m.Add(skin_point(c, ys, 1.0, false, true), {Region::kSkin, -1, -1});
  m.layout.skin_end = int(m.rest.size());

  // Outer contour: k = 0 left corner, upper lip to k = 20 right corner, lower lip back.
  auto& L = m.layout;
  for (int i = 0; i <= 2 * kHalf; ++i) L.outer_contour[2 * kHalf - i] = grid(c0 + i, mouth_row);
  for (int i = 1; i < 2 * kHalf; ++i) L.outer_contour[2 * kHalf + i] = lower_rim[c0 + i];
  for (int k = 0; k < kLipContourNodes; ++k) {
    m.info[L.outer_contour[k]] = {Region::kLip, k, 0};
  }
  // Mid and inner contours, derived from the rest shape of the lips.
  for (int k = 0; k < kLipContourNodes; ++k) {
    const bool upper = k <= 2 * kHalf;
    const double u = upper ? double(kHalf - k) / kHalf : double(k - 3 * kHalf) / kHalf;
    const double line = ys + lp.mouth_line_smile_mm * u * u;
    const double bulge = std::sqrt(std::max(0.0, 1.0 - u * u));
    const double xi = u * (hw - lp.inner_corner_inset_mm);
    const Vector3d inner(xi, line, FrontZ(p, xi, line) + lp.inner_forward_mm * bulge);
    const double xm = u * (hw - 0.4 * lp.inner_corner_inset_mm);
    const double ym = upper ? line + 0.45 * upper_h(u) : line - 0.5 * lower_h(u);
    const double full = upper ? lp.upper_fullness_mm : lp.lower_fullness_mm;
    const Vector3d mid(xm, ym, FrontZ(p, xm, ym) + full * bulge);
    L.mid_contour[k] = m.Add(mid, {Region::kLip, k, 1});
    L.inner_contour[k] = m.Add(inner, {Region::kLip, k, 2});
  }
  (void)c1;

  // Skin triangles: outward is (c, r), (c, r+1), (c+1, r) on this grid.
  PartBuild& skin = m.Part("skin", "skin");
  auto vtx = [&](int c, int r, bool below_band) {
    const int cc = ((c % cols) + cols) % cols;
    if (r == mouth_row && below_band && cc > c0 && cc < c1) return lower_rim[cc];
    return grid(cc, r);
  };
  auto tri = [&](int a, int b, int c) {
    skin.triangles.insert(skin.triangles.end(), {std::uint32_t(a), std::uint32_t(b), std::uint32_t(c)});
  };
  for (int c = 0; c < cols; ++c) tri(top_pole, grid(c, 0), grid(c + 1, 0));
  for (int r = 0; r + 1 < nrows; ++r) {
    const bool below = r == mouth_row;  // band (mouth_row, mouth_row + 1) uses the lower copies
    for (int c = 0; c < cols; ++c) {
      const int a = vtx(c, r, below), b = vtx(c, r + 1, false), cc = vtx(c + 1, r, below),
                d = vtx(c + 1, r + 1, false);
      tri(a, b, cc);
      tri(cc, b, d);
    }
  }
  for (int c = 0; c < cols; ++c) tri(grid(c, nrows - 1), bottom_pole, grid(c + 1, nrows - 1));
}

}  // namespace viaface::face::builtin_head
