// The articulatory model that makes the built-in head's key postures from its rest shape:
// lip rounding, protrusion, spreading, aperture and press, then jaw rotation about the axis
// through the temporomandibular joints, then lip closure.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "builtin_head_internal.h"

namespace viaface::face::builtin_head {
namespace {

using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

/// Lateral position across the mouth, −1 … 1 between the corners, clamped beyond.
double MouthU(const BuiltinHeadParams& p, double x) {
  return std::clamp(x / p.lips.mouth_half_width_mm, -1.0, 1.0);
}

/// How strongly the lip gestures reach a skin point: 1 on the lips, 0 beyond the falloff.
double PerioralWeight(const BuiltinHeadParams& p, const Vector3d& q) {
  const double e = std::hypot(q.x() / p.lips.mouth_half_width_mm, (q.y() - p.features.stomion_y_mm) / 11.0);
  const double beyond_mm = std::max(0.0, e - 1.0) * 14.0;
  return 1.0 - SmoothStep(0.0, p.articulation.perioral_falloff_mm, beyond_mm);
}

}  // namespace

double JawWeight(const BuiltinHeadParams& p, const Vector3d& q) {
  const auto& a = p.articulation;
  const double hw = p.lips.mouth_half_width_mm, ys = p.features.stomion_y_mm;
  const double lateral = std::max(0.0, std::abs(q.x()) - hw);
  const double line = ys + a.jaw_line_rise * lateral;
  // Wider towards the corners, so the lips part less there and the opening is an oval.
  const double u = std::min(1.0, std::abs(q.x()) / hw);
  const double width = a.jaw_fade_mm + a.jaw_corner_fade_mm * std::pow(u, 4.0) + a.jaw_fade_growth * lateral;
  const double w = SmoothStep(-1.0, 1.0, (line - q.y()) / width);
  return w * SmoothStep(a.jaw_back_z_mm, a.jaw_back_z_mm + 25.0, q.z());
}

Eigen::VectorXd PosePosture(const BuiltinHeadParams& p, const HeadMesh& m, const ArticulatoryPosture& ps) {
  const auto& a = p.articulation;
  const auto& L = m.layout;
  const int n = int(m.rest.size());
  std::vector<Vector3d> pos(m.rest);
  std::vector<double> jaw(n, 0.0);

  // Jaw weights from the rest shape; each lip node takes its outer-contour node's weight, so the
  // three contours of a lip move together and the corners share the jaw half and half.
  for (int v = 0; v < n; ++v) {
    const VertexInfo& vi = m.info[v];
    switch (vi.region) {
      case Region::kSkin: jaw[v] = JawWeight(p, m.rest[v]); break;
      case Region::kLip: jaw[v] = JawWeight(p, m.rest[L.outer_contour[vi.lip_node]]); break;
      case Region::kLowerJaw: jaw[v] = 1.0; break;
      case Region::kCavity: jaw[v] = SmoothStep(4.0, -8.0, m.rest[v].y() - p.features.stomion_y_mm); break;
      case Region::kRigid: jaw[v] = 0.0; break;
    }
  }

  // 1. Lip gestures in the rest frame.
  const double ys = p.features.stomion_y_mm;
  for (int v = 0; v < n; ++v) {
    const VertexInfo& vi = m.info[v];
    if (vi.region != Region::kSkin && vi.region != Region::kLip) continue;
    const Vector3d& q = m.rest[v];
    const bool lip = vi.region == Region::kLip;
    const double w = lip ? 1.0 : PerioralWeight(p, q);
    if (w <= 0.0) continue;
    const double u = MouthU(p, q.x());
    const double u2 = u * u;
    const double prof = std::pow(std::max(0.0, 1.0 - u2), 0.7);  // vertical gestures: most at the midline
    const bool upper = lip ? (vi.lip_node <= kLipContourNodes / 2) : q.y() >= ys;
    Vector3d d = Vector3d::Zero();
    // Rounding: corners inward, lips slightly forward and the opening rounder.
    d.x() -= ps.rounding * a.rounding_mm * u * w;
    d.z() += ps.rounding * 2.0 * (1.0 - u2) * w * w;
    // Protrusion: lips forward, the mid and inner contours most.
    const double level = lip ? (vi.lip_level == 0 ? 0.75 : 1.0) : 0.6;
    d.z() += ps.protrusion * a.protrusion_mm * level * w * w;
    // Spreading: corners outward, back and up; the vermilion flattens.
    d.x() += ps.spreading * a.spreading_mm * u * w;
    d.z() -= ps.spreading * a.spreading_back_mm * u2 * w;
    d.y() += ps.spreading * a.spreading_up_mm * u2 * w;
    if (lip && vi.lip_level == 1) d.z() -= ps.spreading * a.spread_thinning_mm * (1.0 - u2);
    // Upper lip raise (skin above the mouth follows).
    if (upper) d.y() += ps.upper_lip_raise_mm * prof * (lip ? 1.0 : w) * (lip && vi.lip_level == 0 ? 0.85 : 1.0);
    if (lip) {
      // Aperture: the inner contours part (or close), the mid contours follow partly.
      const double share = vi.lip_level == 2 ? 1.0 : (vi.lip_level == 1 ? 0.4 : 0.0);
      const double ap_prof = std::pow(std::max(0.0, 1.0 - u2), 0.7 - 0.4 * ps.rounding * a.rounding_aperture);
      d.y() += (upper ? 0.5 : -0.5) * ps.aperture_mm * share * ap_prof;
      // Press: mid contour back, vermilion border towards the lip line.
      if (vi.lip_level == 1) d.z() -= ps.press * a.press_back_mm * (1.0 - u2);
      if (vi.lip_level == 0) d.y() += (upper ? -1.0 : 1.0) * ps.press * a.press_thinning_mm * (1.0 - u2);
      if (vi.lip_level == 1) d.y() += (upper ? -0.5 : 0.5) * ps.press * a.press_thinning_mm * (1.0 - u2);
    }
    pos[v] += d;
  }
  // Press also raises the chin (mentalis).
  if (ps.press > 0.0) {
    const Vector3d chin(0.0, p.features.chin_y_mm, 0.0);
    for (int v = 0; v < n; ++v) {
      if (m.info[v].region != Region::kSkin || m.rest[v].z() <= 0.0) continue;
      const double d = std::hypot(m.rest[v].x(), m.rest[v].y() - chin.y());
      const double w = 1.0 - SmoothStep(0.0, 24.0, d);
      pos[v].y() += ps.press * a.chin_raise_mm * w;
      pos[v].z() += ps.press * 0.8 * w;
    }
  }

  // 2. Jaw: rotation about the transverse hinge axis, weighted per vertex, plus condylar glide.
  const double jaw_rad = ps.jaw_deg * kPi / 180.0;
  for (int v = 0; v < n; ++v) {
    if (jaw[v] <= 0.0) continue;
    const double t = jaw_rad * jaw[v];
    const double dy = pos[v].y() - a.hinge_y_mm, dz = pos[v].z() - a.hinge_z_mm;
    pos[v].y() = a.hinge_y_mm + dy * std::cos(t) - dz * std::sin(t);
    pos[v].z() = a.hinge_z_mm + dz * std::cos(t) + dy * std::sin(t) + a.glide_mm_per_deg * ps.jaw_deg * jaw[v];
  }

  // 3. Closure: upper and lower inner contours meet halfway; the mid contours roll along.
  if (ps.closure > 0.0) {
    const int half = kLipContourNodes / 2;
    for (int k = 1; k < half; ++k) {
      const int up = L.inner_contour[k], lo = L.inner_contour[kLipContourNodes - k];
      const Vector3d gap = pos[up] - pos[lo];
      pos[up] -= 0.5 * ps.closure * gap;
      pos[lo] += 0.5 * ps.closure * gap;
      pos[L.mid_contour[k]] -= 0.25 * ps.closure * gap;
      pos[L.mid_contour[kLipContourNodes - k]] += 0.25 * ps.closure * gap;
    }
  }

  Eigen::VectorXd out(3 * n);
  for (int v = 0; v < n; ++v) out.segment<3>(3 * v) = pos[v];
  return out;
}

}  // namespace viaface::face::builtin_head
