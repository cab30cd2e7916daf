// Plain-CDR reading of the two recorded message types berth_detect needs (berth/core/cdr_reader.hpp).
#include "berth/perception/scan_cdr.hpp"

#include "berth/core/cdr_reader.hpp"

#include <cmath>

namespace berth::perception {
namespace {

using CdrIn = berth::CdrReader;

double stampOf(CdrIn& in) {
  return in.time("header.stamp");
}

}  // namespace

StampedScan decodeLaserScanCdr(const std::uint8_t* data, std::size_t size) {
  CdrIn in(data, size, "sensor_msgs/msg/LaserScan");
  StampedScan s;
  s.stamp = stampOf(in);
  s.frame_id = in.string("header.frame_id");
  s.scan.angle_min = in.read<float>("angle_min");
  in.read<float>("angle_max");
  s.scan.angle_increment = in.read<float>("angle_increment");
  in.read<float>("time_increment");
  in.read<float>("scan_time");
  s.scan.range_min = in.read<float>("range_min");
  s.scan.range_max = in.read<float>("range_max");
  s.scan.ranges = in.floats("ranges");
  in.floats("intensities");
  // The geometry the detector relies on, as the scan-file reader checks it.
  if (const auto problem = scanGeometryProblem(s.scan.view())) {
    throw CdrDecodeError("sensor_msgs/msg/LaserScan CDR: field " + *problem);
  }
  return s;
}

StampedPose decodeOdometryPoseCdr(const std::uint8_t* data, std::size_t size) {
  CdrIn in(data, size, "nav_msgs/msg/Odometry");
  StampedPose p;
  p.stamp = stampOf(in);
  in.string("header.frame_id");
  in.string("child_frame_id");
  const double x = in.read<double>("pose.pose.position.x");
  const double y = in.read<double>("pose.pose.position.y");
  in.read<double>("pose.pose.position.z");
  const double qx = in.read<double>("pose.pose.orientation.x");
  const double qy = in.read<double>("pose.pose.orientation.y");
  const double qz = in.read<double>("pose.pose.orientation.z");
  const double qw = in.read<double>("pose.pose.orientation.w");
  in.skip(36 * sizeof(double), 8, "pose.covariance");
  // The yaw of the quaternion, as berth_perception takes it (berth/common/conversions.hpp).
  p.pose = {x, y, std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))};
  if (!p.pose.finite()) in.fail("pose.pose", "a finite position and orientation");
  return p;
}

}  // namespace berth::perception
