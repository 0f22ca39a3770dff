// The renderer's camera maths, free of OpenGL: framing a mesh's bounding box, look-at view
// and perspective projection matrices (OpenGL conventions), projecting points to pixels.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace viaface::render {

/// How a camera is framed on a box: it looks at the box centre from +z, rotated by yaw
/// (about the world y axis; positive turns the camera towards +x) and pitch (positive looks
/// down from above), at the smallest distance at which every box corner lies inside the
/// vertical and horizontal fields of view shrunk by `margin`.
struct CameraFraming {
  float fov_deg = 18;     // vertical field of view, degrees, in (0, 180)
  float aspect = 4.0f / 3.0f;  // width / height
  float yaw_deg = 0, pitch_deg = 0;
  float margin = 1.15f;   // ≥ 1: the box fills at most 1 / margin of the half-angles' tangents
};

/// A camera: world → view (right-handed, looking down −z) and view → clip (OpenGL clip
/// space, depth in [−1, 1]).
struct Camera {
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity();
  Eigen::Matrix4f projection = Eigen::Matrix4f::Identity();
  Eigen::Vector3f eye = Eigen::Vector3f::Zero();     // camera position, world
  Eigen::Vector3f target = Eigen::Vector3f::Zero();  // point looked at, world
  float near_plane = 0.1f, far_plane = 100.0f;       // view-space distances, world units
};

/// Axis-aligned bounds of 3 × V positions; non-finite entries are skipped.
/// Asserts that at least one position is finite.
Eigen::AlignedBox3f ComputeBounds(const Eigen::Matrix3Xf& positions);

/// Right-handed look-at view matrix (gluLookAt): eye at the origin of view space, target on −z.
Eigen::Matrix4f LookAtMatrix(const Eigen::Vector3f& eye, const Eigen::Vector3f& target, const Eigen::Vector3f& up);

/// OpenGL perspective projection (gluPerspective): vertical fov in degrees, aspect = w / h.
Eigen::Matrix4f PerspectiveMatrix(float fov_deg, float aspect, float near_plane, float far_plane);

/// Frames `box` as CameraFraming describes. Near and far planes enclose the box's bounding
/// sphere with a little slack, so any pose that keeps the mesh inside that sphere is not clipped
/// in depth. A degenerate (point) box is treated as a box of size 1e-3 around it.
Camera FrameBox(const Eigen::AlignedBox3f& box, const CameraFraming& framing);

/// Projects a world point to pixel coordinates of a width × height image: x right from the left
/// edge, y down from the top edge (pixel centres at +0.5), z = NDC depth in [−1, 1].
Eigen::Vector3f ProjectToPixel(const Camera& camera, const Eigen::Vector3f& point, int width, int height);

}  // namespace viaface::render
