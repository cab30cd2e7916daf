// MppiNode: the controller component's topics and control loop. Subscribes /odom,
// /dock/detection (unless a true dock pose is given) and /thruster_status; answers each control
// step of the odometry with a /cmd_thrust from the controller (zero thrust while /estop is
// engaged), and draws /mppi/path and /mppi/rollouts when someone listens. The message
// conversions are in mppi_messages.hpp.
#pragma once

#include "berth/common/dds.hpp"
#include "berth/common/diagnostics.hpp"
#include "berth/core/log.hpp"
#include "berth/core/vessel_config.hpp"
#include "berth/mppi/controller.hpp"
#include "estop_gate.hpp"
#include "mppi_messages.hpp"

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace berth::mppi_node {

inline constexpr const char* kNode = "berth_mppi";

struct NodeConfig {
  bool lockstep = true;
  double control_period = 0.1;
  double scan_period = 0.2;
  double detection_wait_s = 2.0;
  double max_future_s = 1.0;
  int rollout_markers = 32;
  double diag_stale_s = 2.0;
  bool faults = true;
  double fault_report_delay = 0.3;
};

/// Declares and reads the node's own keys (`sync.*`, `viz.rollout_markers`,
/// `diagnostics.stale_after_s`, `faults.*`).
NodeConfig nodeConfig(params::Parameters& p);

struct StatusReport {
  double stamp = 0.0;
  mppi::ThrusterHealth health;
};

class MppiNode {
 public:
  /// Sets up every topic; with `true_dock` the controller uses that dock pose and no detection.
  MppiNode(int domain, mppi::ControllerConfig cc, VesselModelConfig model, NodeConfig nc,
           std::optional<Pose2> true_dock);
  ~MppiNode();

  /// Runs control cycles until a shutdown signal; returns the exit code.
  int run();

 private:
  void onStatus(const berth_msgs::msg::ThrusterStatus& m);
  /// The health of the newest report stamped at least faults.report_delay before t.
  void updateHealth(double t);
  void onDetection(const berth_msgs::msg::DockDetection& d);
  /// The detection to use at odometry time t (lockstep: waits for the scan at t).
  mppi::DockEstimate estimateAt(double t);
  void cycle(const nav_msgs::msg::Odometry& o);
  void publishCommand(const nav_msgs::msg::Odometry& o, std::uint64_t step, const Thrusts& f, std::uint8_t mode,
                      double cost, double ms);
  void publishViz(const nav_msgs::msg::Odometry& o, const mppi::ControlResult& r);
  void logTiming(const std::string& what);

  mppi::Controller controller_;
  VesselModelConfig model_;
  NodeConfig nc_;
  std::optional<Pose2> true_dock_;
  mppi::DockEstimate fixed_;
  dds::Participant part_;
  std::unique_ptr<dds::Publisher<berth_msgs::msg::ThrustCommand>> cmd_pub_;
  std::unique_ptr<dds::Publisher<nav_msgs::msg::Path>> path_pub_;
  std::unique_ptr<dds::Publisher<visualization_msgs::msg::MarkerArray>> rollout_pub_;
  std::unique_ptr<dds::Subscription<nav_msgs::msg::Odometry>> odom_sub_;
  std::unique_ptr<dds::Subscription<berth_msgs::msg::DockDetection>> det_sub_;
  std::unique_ptr<dds::Subscription<berth_msgs::msg::ThrusterStatus>> status_sub_;
  std::deque<StatusReport> status_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<nav_msgs::msg::Odometry> odom_;
  Detection detection_;
  bool fresh_episode_ = false;       ///< a detection went back in time (guarded by m_)
  double fresh_episode_stamp_ = 0.0;  ///< that detection's stamp (guarded by m_)
  std::int64_t last_step_ = -1;
  Thrusts actual_{};
  std::vector<double> times_ms_;
  double next_timing_log_ = 0.0;
  RateLimitedWarning bad_detection_, future_detection_, missing_detection_, bad_odom_, bad_status_, off_grid_detection_;
  double latest_odom_t_ = -1.0;
  bool estimate_stale_ = false;
  dds::PeerTopic* odom_peer_ = nullptr;
  dds::PeerTopic* det_peer_ = nullptr;
  std::unique_ptr<EstopGate> estop_;  // reset in the destructor, before the diagnostics
  std::unique_ptr<dds::Diagnostics> diag_;  // last: stopped and destroyed before the endpoints
};

}  // namespace berth::mppi_node
