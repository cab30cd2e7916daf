// The controller component's topics and control loop (mppi_node.hpp).
#include "mppi_node.hpp"

#include "berth/core/control_grid.hpp"
#include "berth/core/dock.hpp"
#include "berth/common/conversions.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <sys/resource.h>

namespace berth::mppi_node {

NodeConfig nodeConfig(params::Parameters& p) {
  NodeConfig c;
  c.lockstep = p.declareBool("sync.lockstep", true,
                             "wait for the detection of each scan before the cycle at its time (deterministic)");
  c.control_period = p.declareDouble("sync.control_period", 0.1, 0.01, 1.0, "control period (s), = berth_sim's");
  c.scan_period = p.declareDouble("sync.scan_period", 0.2, 0.0, 10.0, "scan period (s), = berth_sim's; 0: never wait");
  c.detection_wait_s = p.declareDouble("sync.detection_wait_s", 2.0, 0.0, 60.0,
                                       "lockstep: wall time to wait for a scan's detection (s)");
  c.max_future_s = p.declareDouble("sync.max_future_s", 1.0, 0.0, 3600.0,
                                   "detections stamped this far after the odometry are rejected (s)");
  c.rollout_markers = static_cast<int>(p.declareInt("viz.rollout_markers", 32, 0, 1024, "sampled rollouts drawn"));
  c.diag_stale_s = p.declareDouble("diagnostics.stale_after_s", 2.0, 0.05, 600.0,
                                   "/diagnostics: a peer topic without a sample this long (wall s) is WARN");
  c.faults = p.declareBool("faults.enabled", true,
                           "read /thruster_status: a failed thruster is held at its stuck thrust in the rollouts");
  c.fault_report_delay = p.declareDouble("faults.report_delay", 0.3, 0.0, 10.0,
                                         "a status report is used from the cycle this long after its stamp (s)");
  return c;
}

MppiNode::MppiNode(int domain, mppi::ControllerConfig cc, VesselModelConfig model, NodeConfig nc,
                   std::optional<Pose2> true_dock)
    : controller_(cc, model.vessel, model.thrusters, model.footprint), model_(model), nc_(nc),
      true_dock_(true_dock), part_(domain, kNode) {
  // Real time: offer a 0.5 s (wall) deadline on /cmd_thrust; lockstep: none (sim time stalls
  // while a component waits for another). Readers request no deadline: a requested deadline
  // would make every writer that offers none (ros2 tools, berth_play, test participants)
  // incompatible; silence is detected by liveliness and the sample age (diagnostics.hpp).
  const bool rt = !nc_.lockstep;
  const auto none = std::chrono::nanoseconds{0};
  diag_ = std::make_unique<dds::Diagnostics>(part_);
  odom_peer_ = diag_->addPeer("/odom", nc_.diag_stale_s);
  if (!true_dock_) det_peer_ = diag_->addPeer("/dock/detection", nc_.diag_stale_s);
  estop_ = std::make_unique<EstopGate>(part_, *diag_, kNode);
  cmd_pub_ = part_.publisher<berth_msgs::msg::ThrustCommand>("/cmd_thrust", dds::QosProfile::kDefault,
                                                            dds::writerOptions(rt ? dds::seconds(0.5) : none));
  path_pub_ = part_.publisher<nav_msgs::msg::Path>("/mppi/path", dds::QosProfile::kDefault, dds::writerOptions());
  rollout_pub_ = part_.publisher<visualization_msgs::msg::MarkerArray>("/mppi/rollouts", dds::QosProfile::kDefault,
                                                                      dds::writerOptions());
  odom_sub_ = part_.subscribe<nav_msgs::msg::Odometry>(
      "/odom", dds::QosProfile::kDefault,
      [this](const nav_msgs::msg::Odometry& o, const auto&) {
        odom_peer_->touch();
        std::lock_guard<std::mutex> l(m_);
        const double t = dds::fromTimeMsg(o.header().stamp());
        if (std::isfinite(t)) latest_odom_t_ = t;
        odom_.push_back(o);
        if (odom_.size() > 200) odom_.pop_front();
        cv_.notify_all();
      },
      dds::readerOptions());
  odom_peer_->bind(*odom_sub_);
  if (nc_.faults) {
    status_sub_ = part_.subscribe<berth_msgs::msg::ThrusterStatus>(
        "/thruster_status", dds::QosProfile::kDefault,
        [this](const berth_msgs::msg::ThrusterStatus& m, const auto&) { onStatus(m); }, dds::readerOptions());
  }
  if (!true_dock_) {
    det_sub_ = part_.subscribe<berth_msgs::msg::DockDetection>(
        "/dock/detection", dds::QosProfile::kDefault,
        [this](const berth_msgs::msg::DockDetection& d, const auto&) {
          det_peer_->touch();
          onDetection(d);
        },
        dds::readerOptions());
    det_peer_->bind(*det_sub_);
  } else {
    DockSpec spec;
    spec.pose = *true_dock_;
    fixed_.valid = true;
    fixed_.dock = spec.pose;
    fixed_.entry = spec.entryPoint();
    for (const auto& w : spec.walls()) {
      const Vec2 d{std::cos(w.yaw), std::sin(w.yaw)};
      fixed_.walls.push_back({w.pose().position() - 0.5 * w.length * d, w.pose().position() + 0.5 * w.length * d});
    }
  }
}

int MppiNode::run() {
  dds::logLine(kNode, "INFO",
               std::string("ready on domain ") + std::to_string(part_.domainId()) + ", profile " +
                   (controller_.config().profile == mppi::Profile::kPaper ? "paper" : "berth") +
                   (true_dock_ ? ", TRUE DOCK POSE (test mode)" : "") + (nc_.lockstep ? ", lockstep" : ", real time"));
  diag_->start();
  while (!dds::ShutdownSignal::requested()) {
    std::optional<nav_msgs::msg::Odometry> odom;
    {
      std::unique_lock<std::mutex> l(m_);
      cv_.wait_for(l, std::chrono::milliseconds(50), [&] { return !odom_.empty(); });
      if (odom_.empty()) continue;
      odom = odom_.front();
      odom_.pop_front();
    }
    cycle(*odom);
  }
  diag_->stop();
  logTiming("final");
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  dds::logLine(kNode, "INFO", "peak RSS " + fmt(ru.ru_maxrss / 1024.0, 1) + " MB");
  return 0;
}

MppiNode::~MppiNode() {
  // The readers' callbacks run on DDS threads and use other members (the diagnostics' peer
  // entries, queues): they go first, after the diagnostics' thread, which reads their match
  // state. Declaration order alone destroyed the diagnostics before the readers (ASan: a
  // heap-use-after-free when a sample arrived during shutdown).
  if (diag_) diag_->stop();
  odom_sub_.reset();
  det_sub_.reset();
  status_sub_.reset();
  estop_.reset();
}

void MppiNode::onStatus(const berth_msgs::msg::ThrusterStatus& m) {
  StatusReport r;
  r.stamp = dds::fromTimeMsg(m.header().stamp());
  if (!std::isfinite(r.stamp) || !healthFromStatus(m, r.health)) {
    bad_status_.warn("rejected a ThrusterStatus with a non-finite stamp or thrust, or a fault code other than "
                     "FAULT_NONE (0), FAULT_STUCK_ZERO (1), FAULT_STUCK_VALUE (2)");
    return;
  }
  std::lock_guard<std::mutex> l(m_);
  if (!status_.empty() && r.stamp < status_.back().stamp) status_.clear();  // a new episode
  status_.push_back(r);
  if (status_.size() > 100) status_.pop_front();
}

void MppiNode::updateHealth(double t) {
  if (!nc_.faults) return;
  std::optional<mppi::ThrusterHealth> h;
  {
    std::lock_guard<std::mutex> l(m_);
    for (const auto& r : status_) {
      if (r.stamp <= t - nc_.fault_report_delay + 1e-9) h = r.health;
    }
  }
  if (!h || *h == controller_.thrusterHealth()) return;
  std::string what;
  for (int k = 0; k < 4; ++k) {
    if (h->failed[k]) what += " " + model_.thrusters.thrusters[k].name + " stuck at " + fmt(h->stuck[k], 2) + " N;";
  }
  dds::logLine(kNode, h->anyFailed() ? "WARN" : "INFO",
               "thruster health at t = " + fmt(t, 2) + " s:" + (what.empty() ? std::string(" all healthy") : what) +
                   (h->anyFailed() ? " re-allocating to the others" : ""));
  controller_.setThrusterHealth(*h);
}

void MppiNode::onDetection(const berth_msgs::msg::DockDetection& d) {
  Detection det;
  if (!detectionFromMessage(d, det)) {
    bad_detection_.warn("rejected a DockDetection with a non-finite pose, entry, wall or age (stamp " +
                        fmt(det.stamp) + "); expected finite values in the map frame");
    return;  // the tracked estimate stays
  }
  std::lock_guard<std::mutex> l(m_);
  // Stamped in the future of the newest odometry: rejected on arrival, so it can neither
  // replace the tracked estimate nor make the next genuine detection look like time went back.
  if (std::isfinite(det.stamp) && latest_odom_t_ >= 0 && det.stamp > latest_odom_t_ + nc_.max_future_s) {
    future_detection_.warn("rejected a DockDetection stamped " + fmt(det.stamp, 2) + " s, after the odometry at " +
                           fmt(latest_odom_t_, 2) + " s (more than sync.max_future_s)");
    return;
  }
  if (!std::isfinite(det.stamp)) return;
  if (nc_.lockstep && nc_.scan_period > 0 &&
      std::abs(det.stamp - std::round(det.stamp / nc_.scan_period) * nc_.scan_period) > 1e-6) {
    // The cycles between two waited-for scans would use whichever detection came first.
    off_grid_detection_.warn("a DockDetection stamped " + fmt(det.stamp, 3) + " s is off the sync.scan_period grid (" +
                             fmt(nc_.scan_period, 3) +
                             " s): the LiDAR scans more often than the lockstep waits for; the run is not "
                             "reproducible: set sync.scan_period to the LiDAR's scan period");
  }
  if (det.stamp < detection_.stamp) {
    // Time went back: a new episode (simulator restarted), at the latest from this stamp on.
    fresh_episode_ = true;
    fresh_episode_stamp_ = det.stamp;
  }
  detection_ = det;
  cv_.notify_all();
}

mppi::DockEstimate MppiNode::estimateAt(double t) {
  if (true_dock_) return fixed_;
  std::unique_lock<std::mutex> l(m_);
  const bool scan_time =
      nc_.scan_period > 0 && std::abs(t - std::round(t / nc_.scan_period) * nc_.scan_period) < 1e-6;
  if (nc_.lockstep && scan_time) {
    const bool got = cv_.wait_for(l, std::chrono::milliseconds(static_cast<long>(nc_.detection_wait_s * 1000)),
                                  [&] { return detection_.stamp >= t - 1e-6 || dds::ShutdownSignal::requested(); });
    if (!got) {
      missing_detection_.warn("no DockDetection for the scan at t = " + fmt(t, 2) + " s after " +
                              fmt(nc_.detection_wait_s, 1) + " s (sync.detection_wait_s); using the last one. If the "
                              "LiDAR scans less often than every sync.scan_period (" + fmt(nc_.scan_period, 3) +
                              " s), set that to its scan period: each missing scan costs this wait");
    }
  }
  Detection d = detection_;
  l.unlock();
  if (d.stamp > t + nc_.max_future_s) {
    bad_detection_.warn("rejected a DockDetection stamped " + fmt(d.stamp, 2) + " s, after the odometry at " +
                        fmt(t, 2) + " s (more than sync.max_future_s)");
    return {};
  }
  if (d.stamp < 0) return {};
  // The tracked estimate ages with sim time also when no detection arrives at all (the
  // perception is gone): age = its age at its stamp + the time since.
  d.estimate.age += std::max(0.0, t - d.stamp);
  const bool stale = d.estimate.valid && d.estimate.age > controller_.config().supervisor.max_estimate_age;
  if (d.estimate.valid && stale != estimate_stale_) {
    estimate_stale_ = stale;
    dds::logLine(kNode, stale ? "WARN" : "INFO",
                 stale ? "dock estimate stale at t = " + fmt(t, 2) + " s: age " + fmt(d.estimate.age, 2) +
                             " s > supervisor.max_estimate_age " +
                             fmt(controller_.config().supervisor.max_estimate_age, 1) + " s; holding position"
                       : "dock estimate fresh again at t = " + fmt(t, 2) + " s (age " + fmt(d.estimate.age, 2) + " s)");
  }
  return d.estimate;
}

void MppiNode::cycle(const nav_msgs::msg::Odometry& o) {
  const double t = dds::fromTimeMsg(o.header().stamp());
  const std::int64_t step = controlStepOf(t, nc_.control_period);
  bool new_by_detection = false;
  {
    // A detection went back in time: a new episode, but the old episode's last odometry may
    // still be on its way (the reset waits for odometry of the new episode: not newer than
    // that detection; an old sample would reset twice).
    std::lock_guard<std::mutex> l(m_);
    new_by_detection = fresh_episode_ && t <= fresh_episode_stamp_ + nc_.max_future_s;
  }
  if (step < last_step_ || new_by_detection) {
    controller_.reset();
    controller_.setThrusterHealth({});
    actual_ = {};
    {
      // The old episode's estimate must not carry over into the new one.
      std::lock_guard<std::mutex> l(m_);
      if (detection_.stamp > t + nc_.max_future_s) detection_ = {};
      fresh_episode_ = false;
    }
    estimate_stale_ = false;
    dds::logLine(kNode, "INFO", "sim time went back to " + fmt(t, 2) + " s: new episode, controller reset");
  } else if (step == last_step_) {
    return;
  }
  last_step_ = step;
  namespace C = berth_msgs::msg::ThrustCommand_Constants;
  using Gate = EstopGate::Step;
  const Gate gate = estop_->at(t);
  if (gate == Gate::kStopped) {
    const Thrusts zero{};
    model_.thrusters.updateActual(actual_, zero, nc_.control_period);  // the drives stop
    publishCommand(o, static_cast<std::uint64_t>(step), zero, C::MODE_IDLE, 0.0, 0.0);
    return;
  }
  if (gate == Gate::kResume) controller_.resume();
  const Pose2 pose = dds::fromPose(o.pose().pose());
  VesselState s{pose.x, pose.y, pose.psi, o.twist().twist().linear().x(), o.twist().twist().linear().y(),
                o.twist().twist().angular().z()};
  if (!std::isfinite(s.x) || !std::isfinite(s.y) || !std::isfinite(s.psi) || !std::isfinite(s.u) ||
      !std::isfinite(s.v) || !std::isfinite(s.r)) {
    bad_odom_.warn("odometry at t = " + fmt(t, 2) + " s has non-finite values; answering zero thrust");
    publishCommand(o, static_cast<std::uint64_t>(step), {}, C::MODE_IDLE, 0.0, 0.0);
    return;
  }
  const mppi::DockEstimate est = estimateAt(t);
  updateHealth(t);
  const mppi::ControlResult r = controller_.compute(s, actual_, est, static_cast<std::uint64_t>(step));
  model_.thrusters.updateActual(actual_, r.thrusts, nc_.control_period);
  const std::uint8_t mode = r.mode == mppi::ControlMode::kDocking ? C::MODE_DOCKING
                            : r.mode == mppi::ControlMode::kHold   ? C::MODE_HOLD
                                                                   : C::MODE_SEARCH;  // search or explore
  publishCommand(o, static_cast<std::uint64_t>(step), r.thrusts, mode, r.best_cost, r.compute_ms);
  publishViz(o, r);
  times_ms_.push_back(r.compute_ms);
  if (t >= next_timing_log_) {
    logTiming("t = " + fmt(t, 1) + " s, mode " + mppi::toString(r.mode));
    next_timing_log_ = t + 10.0;
  }
}

void MppiNode::publishCommand(const nav_msgs::msg::Odometry& o, std::uint64_t step, const Thrusts& f,
                              std::uint8_t mode, double cost, double ms) {
  cmd_pub_->publish(thrustCommand(o, step, f, mode, cost, ms));
}

void MppiNode::publishViz(const nav_msgs::msg::Odometry& o, const mppi::ControlResult& r) {
  if (path_pub_->matched() > 0) path_pub_->publish(optimalPath(o, r));
  if (rollout_pub_->matched() > 0 && !r.samples.empty()) {
    rollout_pub_->publish(rolloutMarkers(o, r, nc_.rollout_markers));
  }
}

void MppiNode::logTiming(const std::string& what) {
  if (times_ms_.empty()) return;
  std::vector<double> v = times_ms_;
  std::sort(v.begin(), v.end());
  const auto q = [&](double f) { return v[std::min(v.size() - 1, static_cast<std::size_t>(f * v.size()))]; };
  dds::logLine(kNode, "INFO",
               what + ": cycle time median " + fmt(q(0.5), 2) + " ms, p99 " + fmt(q(0.99), 2) + " ms over " +
                   std::to_string(v.size()) + " cycles");
}

}  // namespace berth::mppi_node
