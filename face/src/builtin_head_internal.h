// Internals of the built-in head generator, shared by its source files (not installed).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "viaface/face/builtin_head.h"

namespace viaface::face::builtin_head {

/// What a model vertex belongs to; decides which articulatory fields move it.
enum class Region { kSkin, kLip, kRigid, kLowerJaw, kCavity };

struct VertexInfo {
  Region region = Region::kRigid;
  int lip_node = -1;   // contour node k for lip vertices (and the skin's mouth rim)
  int lip_level = -1;  // 0 outer, 1 mid, 2 inner
};

struct PartBuild {
  std::string name;
  std::string material;
  std::vector<std::uint32_t> triangles;
};

/// The model mesh while it is being generated: rest positions (the neutral, just-closed mouth),
/// per-vertex roles and triangle parts.
struct HeadMesh {
  std::vector<Eigen::Vector3d> rest;
  std::vector<VertexInfo> info;
  std::deque<PartBuild> parts;  // a deque: Part() hands out references that must survive new parts
  BuiltinHeadLayout layout;

  int Add(const Eigen::Vector3d& p, VertexInfo vi) {
    rest.push_back(p);
    info.push_back(vi);
    return static_cast<int>(rest.size()) - 1;
  }
  PartBuild& Part(const std::string& name, const std::string& material);
  /// Adds triangle (a, b, c), flipped if needed so its normal has a positive component along `outward`.
  void AddOriented(PartBuild& part, int a, int b, int c, const Eigen::Vector3d& outward);
};

double SmoothStep(double edge0, double edge1, double x);

/// Front skin surface (z) at (x, y) with every facial feature, as the grid samples it.
double FrontZ(const BuiltinHeadParams& params, double x, double y);
/// Eyeball centre; side = +1 left eye (x > 0), −1 right eye.
Eigen::Vector3d EyeballCentre(const BuiltinHeadParams& params, int side);
/// Natural cubic spline through three knots at t = 0, ½, 1: weights of the knot values at t.
std::array<double, 3> LipSplineWeights(double t);

/// Skin grid (with the mouth opening), lip contours, then eyes, teeth, gums, tongue,
/// mouth cavity, ears and neck.
void BuildSkinAndLips(const BuiltinHeadParams& params, HeadMesh& mesh);
void BuildInnerParts(const BuiltinHeadParams& params, HeadMesh& mesh);

/// One key posture: 3N positions, vertex-major, from the articulatory model.
Eigen::VectorXd PosePosture(const BuiltinHeadParams& params, const HeadMesh& mesh,
                            const ArticulatoryPosture& posture);

/// Weight of the mandible at a rest position (0 = skull, 1 = jaw).
double JawWeight(const BuiltinHeadParams& params, const Eigen::Vector3d& rest);

}  // namespace viaface::face::builtin_head
