#include "viaface/render/camera.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

namespace viaface::render {

namespace {

float Radians(float deg) { return deg * std::numbers::pi_v<float> / 180.0f; }

}  // namespace

Eigen::AlignedBox3f ComputeBounds(const Eigen::Matrix3Xf& positions) {
  Eigen::AlignedBox3f box;  // empty
  for (Eigen::Index i = 0; i < positions.cols(); ++i) {
    const auto p = positions.col(i);
    if (p.allFinite()) box.extend(p);
  }
  assert(!box.isEmpty() && "ComputeBounds needs at least one finite position");
  return box;
}

Eigen::Matrix4f LookAtMatrix(const Eigen::Vector3f& eye, const Eigen::Vector3f& target, const Eigen::Vector3f& up) {
  const Eigen::Vector3f f = (target - eye).normalized();
  const Eigen::Vector3f s = f.cross(up).normalized();
  const Eigen::Vector3f u = s.cross(f);
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Eigen::Matrix4f PerspectiveMatrix(float fov_deg, float aspect, float near_plane, float far_plane) {
  assert(fov_deg > 0 && fov_deg < 180 && aspect > 0 && near_plane > 0 && far_plane > near_plane);
  const float f = 1.0f / std::tan(Radians(fov_deg) / 2);
  Eigen::Matrix4f m = Eigen::Matrix4f::Zero();
  m(0, 0) = f / aspect;
  m(1, 1) = f;
  m(2, 2) = (far_plane + near_plane) / (near_plane - far_plane);
  m(2, 3) = 2 * far_plane * near_plane / (near_plane - far_plane);
  m(3, 2) = -1;
  return m;
}

Camera FrameBox(const Eigen::AlignedBox3f& box, const CameraFraming& framing) {
  assert(!box.isEmpty());
  assert(framing.margin >= 1 && framing.aspect > 0);
  const Eigen::Vector3f centre = box.center();
  Eigen::Vector3f half = box.sizes() / 2;
  half = half.cwiseMax(Eigen::Vector3f::Constant(5e-4f));
  const float radius = half.norm();

  // Orientation of the camera about the centre: start at +z looking down −z, pitch (look
  // down from above = rotate the camera about x by −pitch), then yaw about world y.
  const Eigen::Matrix3f rotation =
      (Eigen::AngleAxisf(Radians(framing.yaw_deg), Eigen::Vector3f::UnitY()) *
       Eigen::AngleAxisf(-Radians(framing.pitch_deg), Eigen::Vector3f::UnitX()))
          .toRotationMatrix();
  const Eigen::Vector3f back = rotation.col(2);  // from the centre towards the camera
  const Eigen::Vector3f up = rotation.col(1);
  const Eigen::Vector3f right = rotation.col(0);

  // A corner at (x, y, z) in the camera's axes, seen from distance d along `back`, projects
  // inside the field of view when |y| ≤ (d − z) tan(fov_y / 2) / margin, likewise for x.
  const float tan_y = std::tan(Radians(framing.fov_deg) / 2) / framing.margin;
  const float tan_x = tan_y * framing.aspect;
  float distance = 0;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3f offset((corner & 1) ? half.x() : -half.x(), (corner & 2) ? half.y() : -half.y(),
                                 (corner & 4) ? half.z() : -half.z());
    const float x = std::abs(offset.dot(right)), y = std::abs(offset.dot(up)), z = offset.dot(back);
    distance = std::max({distance, z + y / tan_y, z + x / tan_x});
  }
  // Never inside the bounding sphere, whatever the fov.
  distance = std::max(distance, 1.05f * radius);

  Camera camera;
  camera.target = centre;
  camera.eye = centre + distance * back;
  camera.view = LookAtMatrix(camera.eye, centre, up);
  camera.near_plane = std::max(distance - 1.5f * radius, 0.01f * distance);
  camera.far_plane = distance + 1.5f * radius;
  camera.projection = PerspectiveMatrix(framing.fov_deg, framing.aspect, camera.near_plane, camera.far_plane);
  return camera;
}

Eigen::Vector3f ProjectToPixel(const Camera& camera, const Eigen::Vector3f& point, int width, int height) {
  const Eigen::Vector4f clip = camera.projection * camera.view * point.homogeneous();
  const Eigen::Vector3f ndc = clip.head<3>() / clip.w();
  return {(ndc.x() + 1) / 2 * width, (1 - ndc.y()) / 2 * height, ndc.z()};
}

}  // namespace viaface::render
