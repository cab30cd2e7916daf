// The controller component's messages: /thruster_status and /dock/detection read into the
// controller's types (non-finite values refused), /cmd_thrust, /mppi/path and /mppi/rollouts
// made of its results.
#pragma once

#include "berth/common/messages.hpp"
#include "berth/core/log.hpp"
#include "berth/mppi/controller.hpp"

#include <cstdint>
#include <string>

namespace berth::mppi_node {

struct Detection {
  double stamp = -1.0;
  mppi::DockEstimate estimate;
};

inline std::string fmt(double v, int prec = 3) { return formatFixed(v, prec); }

/// The health a ThrusterStatus reports; false when a field is not finite.
bool healthFromStatus(const berth_msgs::msg::ThrusterStatus& m, mppi::ThrusterHealth& h);

/// The stamp and estimate of a DockDetection into `det`; false when a detected dock's pose, entry,
/// wall or age is not finite (`det.stamp` is set all the same). Without a dock, the walls seen
/// (the finite ones) are its observed walls.
bool detectionFromMessage(const berth_msgs::msg::DockDetection& d, Detection& det);

/// The command answering control step `step` of the odometry `o` (stamped as it).
berth_msgs::msg::ThrustCommand thrustCommand(const nav_msgs::msg::Odometry& o, std::uint64_t step, const Thrusts& f,
                                             std::uint8_t mode, double cost, double ms);

/// The optimal rollout of `r` as a path in the map frame.
nav_msgs::msg::Path optimalPath(const nav_msgs::msg::Odometry& o, const mppi::ControlResult& r);

/// Up to `max_markers` sampled rollouts of `r` (non-empty) as line strips coloured by cost.
visualization_msgs::msg::MarkerArray rolloutMarkers(const nav_msgs::msg::Odometry& o, const mppi::ControlResult& r,
                                                    int max_markers);

}  // namespace berth::mppi_node
