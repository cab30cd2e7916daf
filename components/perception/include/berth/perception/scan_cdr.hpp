// Recorded samples without DDS: sensor_msgs/msg/LaserScan, and the stamp and pose of
// nav_msgs/msg/Odometry, decoded from the serialized CDR a rosbag2 bag stores (sqlite3 or MCAP:
// the 4-byte encapsulation header, then plain CDR, little- or big-endian, alignment counted from
// the end of that header; ROS 2 wire format, docs/ros2.md). berth_detect reads bags with it.
// Every error throws CdrDecodeError naming the field, the byte offset and what was expected;
// a length field never allocates more than the bytes present.
#pragma once

#include "berth/core/cdr_reader.hpp"
#include "berth/core/geometry.hpp"
#include "berth/perception/scan_json.hpp"

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace berth::perception {

using berth::CdrDecodeError;  // berth/core/cdr_reader.hpp: one CDR cursor for every bag tool

/// A LaserScan: header stamp (s), frame id and the sweep (range_min/max, angles, ranges).
struct StampedScan {
  double stamp = 0.0;
  std::string frame_id;
  ScanData scan;
};

/// An Odometry sample's header stamp (s) and planar pose (x, y, yaw of the quaternion).
struct StampedPose {
  double stamp = 0.0;
  Pose2 pose;
};

StampedScan decodeLaserScanCdr(const std::uint8_t* data, std::size_t size);
StampedPose decodeOdometryPoseCdr(const std::uint8_t* data, std::size_t size);

}  // namespace berth::perception
