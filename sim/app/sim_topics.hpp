// SimTopics: the simulator component's DDS side. Owns the participant, the writers of /clock,
// /scan, /odom, /tf, /tf_static, /thruster_status and the latched /episode, the readers of /cmd_thrust and
// /dock/detection (feeding a CommandInbox), of /estop (the emergency stop) and /diagnostics;
// turns the simulator's state into the ROS 2 messages it publishes.
#pragma once

#include "berth/common/dds.hpp"
#include "berth/common/diagnostics.hpp"
#include "berth/common/estop.hpp"
#include "berth/sim/simulator.hpp"
#include "command_inbox.hpp"
#include "fault_counts.hpp"

#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

namespace berth::sim_app {

class SimTopics {
 public:
  /// Real time offers deadlines on /odom and /scan; lockstep none (sim time may stall there).
  /// Diagnostics are set up but not started (startDiagnostics()).
  /// `scan_time_increment`: LaserScan.time_increment (s between rays; 0 for an instantaneous scan).
  /// `lossless`: the reliable writers keep every sample until acknowledged (lockstep with
  /// lockstep.extra_readers: a recorder gets every /odom however far the lockstep runs ahead).
  SimTopics(int domain, bool realtime, double diag_stale_s, const sim::LidarSpec& lidar, double scan_time_increment,
            CommandInbox& inbox, bool lossless = false);
  ~SimTopics();
  SimTopics(const SimTopics&) = delete;
  SimTopics& operator=(const SimTopics&) = delete;

  int domainId() const { return part_.domainId(); }
  /// The controller (/cmd_thrust, /odom) and, when required, the perception (/scan,
  /// /dock/detection) are matched.
  /// The controller (and perception) matched, and `extra_readers` more readers of /scan and /odom.
  bool peersMatched(bool require_perception, int extra_readers) const;

  void publishClock(double t);
  /// /odom and /tf (map -> base_link) of a measurement taken at `stamp`.
  void publishOdometry(double stamp, const VesselState& odometry, const sim::OdometryNoise& noise);
  /// /thruster_status: the drives' commands, actual thrusts and faults at time t.
  void publishThrusterStatus(double t, const sim::Simulator& sim);
  void publishLidarMount(const Pose2& mount);
  void publishScan(double t, const std::vector<float>& ranges);
  void publishEpisode(const sim::EpisodeMonitor& episode, double t, std::uint64_t step,
                      std::uint64_t missed_deadlines);

  /// Whether the last /estop sample engaged the emergency stop.
  bool estopEngaged() const { return estop_->engaged(); }

  void setEpisodeDiagnostics(const FaultCounts& faults, double sim_time, bool realtime);
  /// The status "berth_sim: estop": engaged (WARN) or released, the engaged sim time.
  void setEstopDiagnostics(bool engaged, double engaged_time, std::uint64_t engagements);
  void startDiagnostics() { diag_->start(); }
  void stopDiagnostics() { diag_->stop(); }

 private:
  dds::Participant part_;
  std::unique_ptr<dds::Publisher<rosgraph_msgs::msg::Clock>> clock_pub_;
  std::unique_ptr<dds::Publisher<sensor_msgs::msg::LaserScan>> scan_pub_;
  std::unique_ptr<dds::Publisher<nav_msgs::msg::Odometry>> odom_pub_;
  std::unique_ptr<dds::Publisher<tf2_msgs::msg::TFMessage>> tf_pub_, tf_static_pub_;
  std::unique_ptr<dds::Publisher<berth_msgs::msg::EpisodeStatus>> episode_pub_;
  std::unique_ptr<dds::Publisher<berth_msgs::msg::ThrusterStatus>> thruster_pub_;
  std::array<double, kThrusterCount> logged_fault_time_{-1.0, -1.0, -1.0, -1.0};  ///< the faults already logged
  double last_status_time_ = -1.0;
  std::unique_ptr<dds::Subscription<berth_msgs::msg::ThrustCommand>> cmd_sub_;
  std::unique_ptr<dds::Subscription<berth_msgs::msg::DockDetection>> det_sub_;
  std::unique_ptr<dds::EstopSubscription> estop_;
  dds::PeerTopic* cmd_peer_ = nullptr;
  dds::PeerTopic* det_peer_ = nullptr;
  /// The writer of the last /cmd_thrust sample and when it came (the listener thread's only):
  /// commands of a second writer while another's still arrive mean two controllers answer the
  /// simulator (warned once); a restarted controller (the old writer silent for 1 s) is fine.
  struct CommandWriters {
    eprosima::fastrtps::rtps::GUID_t last;
    std::chrono::steady_clock::time_point at{};
    bool warned = false;
  } cmd_writers_;
  void noteCommandWriter(const eprosima::fastdds::dds::SampleInfo& info);
  sensor_msgs::msg::LaserScan scan_msg_;  ///< the LiDAR's fixed fields, filled once
  std::unique_ptr<dds::Diagnostics> diag_;  // last: stopped and destroyed before the endpoints
};

}  // namespace berth::sim_app
