// A Cyclone DDS participant for the second-vendor tests, behind a plain C++ interface. Its
// implementation (cyclone_probe.cpp) is the only code that sees idlc's C types: they share the
// include paths of fastddsgen's (`berth_msgs/msg/ThrustCommand.h`), so no file includes both.
// Topics use idlc's descriptors renamed to the ROS 2 type names (pkg::msg::dds_::Name_), as
// rmw_cyclonedds registers them; every endpoint offers/accepts XCDR1 only (Fast DDS 2.9 lacks XCDR2).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace berth::cyclone {

struct Odom {
  double t = 0;  ///< header.stamp, s
  std::string frame_id, child_frame_id;
  double x = 0, y = 0, qx = 0, qy = 0, qz = 0, qw = 0, u = 0;
};
struct Scan {
  std::string frame_id;
  float angle_min = 0, angle_max = 0, angle_increment = 0, range_min = 0, range_max = 0;
  std::vector<float> ranges;
};
struct Cmd {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  std::string frame_id;
  std::uint64_t step = 0;
  std::array<double, 4> thrust{};
};
struct Wall {
  double start_x = 0, end_y = 0, clearance = 0;
  std::uint8_t role = 0;
  std::uint32_t num_points = 0;
};
struct Detection {
  std::int32_t sec = 0;
  std::string frame_id;
  bool detected = false, measured = false;
  double center_x = 0, center_y = 0, orientation = 0, entry_x = 0, min_clearance = 0, quality = 0, age = 0;
  std::vector<Wall> walls;
  std::array<double, 9> pose_covariance{};
  std::uint32_t num_points = 0, visible_walls = 0;
  float processing_time_ms = 0;
};

class Probe {
 public:
  explicit Probe(int domain);
  ~Probe();
  Probe(const Probe&) = delete;
  Probe& operator=(const Probe&) = delete;

  void subscribeOdom();       ///< rt/odom, reliable
  void subscribeScan();       ///< rt/scan, best effort
  void subscribeCmd();        ///< rt/cmd_thrust, reliable
  void subscribeDetection();  ///< rt/dock/detection, reliable
  void advertiseCmd();        ///< rt/cmd_thrust writer, reliable, keep last 10

  std::vector<Odom> takeOdom();
  std::vector<Scan> takeScan();
  std::vector<Cmd> takeCmd();
  std::vector<Detection> takeDetection();
  bool publishCmd(const Cmd& c);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace berth::cyclone
