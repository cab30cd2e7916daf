// The controller component's messages (mppi_messages.hpp).
#include "mppi_messages.hpp"

#include "berth/common/conversions.hpp"
#include "berth/common/dds.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace berth::mppi_node {

namespace {

bool finitePoint(const geometry_msgs::msg::Point& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

}  // namespace

bool healthFromStatus(const berth_msgs::msg::ThrusterStatus& m, mppi::ThrusterHealth& h) {
  namespace C = berth_msgs::msg::ThrusterStatus_Constants;
  for (std::size_t k = 0; k < 4; ++k) {
    const std::uint8_t f = m.fault()[k];
    if (f == C::FAULT_NONE) continue;
    if (f == C::FAULT_STUCK_ZERO) {
      h.failed[k] = true;
      h.stuck[k] = 0.0;
    } else if (f == C::FAULT_STUCK_VALUE) {
      if (!std::isfinite(m.actual()[k])) return false;
      h.failed[k] = true;
      h.stuck[k] = m.actual()[k];
    } else {
      return false;
    }
  }
  return true;
}

bool detectionFromMessage(const berth_msgs::msg::DockDetection& d, Detection& det) {
  det.stamp = dds::fromTimeMsg(d.header().stamp());
  det.estimate.valid = d.detected();
  if (d.detected()) {
    bool ok = finitePoint(d.center()) && finitePoint(d.entry()) && std::isfinite(d.orientation()) &&
              std::isfinite(d.age()) && d.age() >= 0.0 && std::isfinite(det.stamp);
    for (const auto& w : d.walls()) ok = ok && finitePoint(w.start()) && finitePoint(w.end());
    if (!ok) return false;
    det.estimate.dock = {d.center().x(), d.center().y(), wrapAngle(d.orientation())};
    if (d.berth_type() == berth_msgs::msg::DockDetection_Constants::BERTH_ALONGSIDE) {
      // The dock frame's axis points at the quay; the berthed heading lies 90° to port of it.
      det.estimate.dock.psi = wrapAngle(d.orientation() - 0.5 * std::numbers::pi);
      det.estimate.berthed_heading_offset = 0.5 * std::numbers::pi;
    }
    det.estimate.entry = {d.entry().x(), d.entry().y()};
    det.estimate.age = d.age();
    for (const auto& w : d.walls()) {  // the dock's walls, and other walls near the vessel (role UNKNOWN)
      const Segment s{{w.start().x(), w.start().y()}, {w.end().x(), w.end().y()}};
      (w.role() == berth_msgs::msg::WallSegment_Constants::ROLE_UNKNOWN ? det.estimate.obstacles : det.estimate.walls)
          .push_back(s);
    }
  } else {
    // No dock recognised, but walls seen (e.g. one side wall from beside the dock): the
    // controller's explore behaviour looks around them.
    for (const auto& w : d.walls()) {
      if (!finitePoint(w.start()) || !finitePoint(w.end())) continue;
      det.estimate.observed_walls.push_back({{w.start().x(), w.start().y()}, {w.end().x(), w.end().y()}});
    }
  }
  return true;
}

berth_msgs::msg::ThrustCommand thrustCommand(const nav_msgs::msg::Odometry& o, std::uint64_t step, const Thrusts& f,
                                             std::uint8_t mode, double cost, double ms) {
  berth_msgs::msg::ThrustCommand c;
  c.header().stamp(o.header().stamp());
  c.header().frame_id("base_link");
  c.step(step);
  c.thrust({f[0], f[1], f[2], f[3]});
  c.mode(mode);
  c.cost(std::isfinite(cost) ? cost : 0.0);
  c.compute_time_ms(static_cast<float>(ms));
  return c;
}

nav_msgs::msg::Path optimalPath(const nav_msgs::msg::Odometry& o, const mppi::ControlResult& r) {
  nav_msgs::msg::Path path;
  path.header().stamp(o.header().stamp());
  path.header().frame_id("map");
  for (const auto& p : r.optimal_trajectory) {
    geometry_msgs::msg::PoseStamped ps;
    ps.header(path.header());
    ps.pose(dds::toPose(p));
    path.poses().push_back(ps);
  }
  return path;
}

visualization_msgs::msg::MarkerArray rolloutMarkers(const nav_msgs::msg::Odometry& o, const mppi::ControlResult& r,
                                                    int max_markers) {
  namespace M = visualization_msgs::msg::Marker_Constants;
  double lo = r.samples.front().cost, hi = lo;
  for (const auto& s : r.samples) {
    lo = std::min(lo, s.cost);
    hi = std::max(hi, s.cost);
  }
  visualization_msgs::msg::MarkerArray arr;
  const int n = std::min<int>(max_markers, static_cast<int>(r.samples.size()));
  for (int i = 0; i < n; ++i) {
    const auto& s = r.samples[static_cast<std::size_t>(i)];
    visualization_msgs::msg::Marker m;
    m.header().stamp(o.header().stamp());
    m.header().frame_id("map");
    m.ns("rollouts");
    m.id(i);
    m.type(M::LINE_STRIP);
    m.action(M::ADD);
    m.pose().orientation().w(1.0);
    m.scale().x(0.02);
    const float c = hi > lo ? static_cast<float>((s.cost - lo) / (hi - lo)) : 0.0f;
    m.color(dds::color(c, 1.0f - c, 0.2f, 0.6f));  // green: cheap, red: expensive
    m.lifetime().nanosec(500000000u);
    for (const auto& p : s.poses) m.points().push_back(dds::toPoint(p.position()));
    arr.markers().push_back(m);
  }
  return arr;
}

}  // namespace berth::mppi_node
