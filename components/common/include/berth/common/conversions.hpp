// Conversions between Berth's plain types (berth/geometry.hpp) and ROS 2 messages. One place
// for yaw <-> quaternion and the map/base_link conventions.
#pragma once

#include "berth/common/messages.hpp"
#include "berth/core/geometry.hpp"

#include <cmath>

namespace berth::dds {

inline geometry_msgs::msg::Quaternion yawToQuaternion(double yaw) {
  geometry_msgs::msg::Quaternion q;
  q.x(0.0);
  q.y(0.0);
  q.z(std::sin(0.5 * yaw));
  q.w(std::cos(0.5 * yaw));
  return q;
}

/// Yaw of a quaternion (rotation about z; roll/pitch ignored). NaN in, NaN out.
inline double quaternionToYaw(const geometry_msgs::msg::Quaternion& q) {
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

inline geometry_msgs::msg::Point toPoint(const Vec2& p, double z = 0.0) {
  geometry_msgs::msg::Point m;
  m.x(p.x());
  m.y(p.y());
  m.z(z);
  return m;
}

inline geometry_msgs::msg::Pose toPose(const Pose2& p) {
  geometry_msgs::msg::Pose m;
  m.position(toPoint(p.position()));
  m.orientation(yawToQuaternion(p.psi));
  return m;
}

inline Pose2 fromPose(const geometry_msgs::msg::Pose& m) {
  return {m.position().x(), m.position().y(), quaternionToYaw(m.orientation())};
}

inline std_msgs::msg::ColorRGBA color(float r, float g, float b, float a = 1.0f) {
  std_msgs::msg::ColorRGBA c;
  c.r(r);
  c.g(g);
  c.b(b);
  c.a(a);
  return c;
}

}  // namespace berth::dds
