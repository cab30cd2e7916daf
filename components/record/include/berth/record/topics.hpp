// The topics of a Berth system, with the ROS 2 type and the QoS profile their publishers use:
// what berth_record subscribes to. One place, so the recorder follows the components.
#pragma once

#include "berth/common/dds.hpp"

#include <string>
#include <vector>

namespace berth::record {

struct BerthTopic {
  std::string name;      ///< ROS 2 name
  std::string ros_type;  ///< pkg/msg/Name
  dds::QosProfile profile;
};

inline const std::vector<BerthTopic>& berthTopics() {
  using dds::QosProfile;
  static const std::vector<BerthTopic> topics = {
      {"/clock", "rosgraph_msgs/msg/Clock", QosProfile::kClock},
      {"/scan", "sensor_msgs/msg/LaserScan", QosProfile::kSensorData},
      {"/odom", "nav_msgs/msg/Odometry", QosProfile::kDefault},
      {"/tf", "tf2_msgs/msg/TFMessage", QosProfile::kDefault},
      {"/tf_static", "tf2_msgs/msg/TFMessage", QosProfile::kLatched},
      {"/episode", "berth_msgs/msg/EpisodeStatus", QosProfile::kLatched},
      {"/cmd_thrust", "berth_msgs/msg/ThrustCommand", QosProfile::kDefault},
      {"/dock/detection", "berth_msgs/msg/DockDetection", QosProfile::kDefault},
      {"/dock/markers", "visualization_msgs/msg/MarkerArray", QosProfile::kDefault},
      {"/mppi/path", "nav_msgs/msg/Path", QosProfile::kDefault},
      {"/mppi/rollouts", "visualization_msgs/msg/MarkerArray", QosProfile::kDefault},
      {"/thruster_status", "berth_msgs/msg/ThrusterStatus", QosProfile::kDefault},  // the drives' reports
      {"/estop", "std_msgs/msg/Bool", QosProfile::kLatched},                        // the emergency stop
  };
  return topics;
}

}  // namespace berth::record
