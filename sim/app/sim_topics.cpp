// SimTopics (sim_topics.hpp): the topics with their QoS, and the sim state as messages.
#include "sim_topics.hpp"

#include "berth/common/conversions.hpp"
#include "sim_config.hpp"

#include <algorithm>
#include <sstream>

namespace berth::sim_app {

namespace bd = berth::dds;

namespace {

nav_msgs::msg::Odometry odometryMessage(double t, const VesselState& s, const sim::OdometryNoise& n) {
  nav_msgs::msg::Odometry o;
  o.header().stamp(bd::toTimeMsg(t));
  o.header().frame_id("map");
  o.child_frame_id("base_link");
  o.pose().pose(bd::toPose({s.x, s.y, s.psi}));
  o.twist().twist().linear().x(s.u);
  o.twist().twist().linear().y(s.v);
  o.twist().twist().angular().z(s.r);
  const double pv = std::max(1e-6, n.position * n.position), hv = std::max(1e-6, n.heading * n.heading);
  o.pose().covariance()[0] = pv;
  o.pose().covariance()[7] = pv;
  o.pose().covariance()[35] = hv;
  o.twist().covariance()[0] = std::max(1e-6, n.velocity * n.velocity);
  o.twist().covariance()[7] = std::max(1e-6, n.velocity * n.velocity);
  o.twist().covariance()[35] = std::max(1e-6, n.yaw_rate * n.yaw_rate);
  return o;
}

/// map -> base_link at the odometry's stamp.
tf2_msgs::msg::TFMessage baseLinkTransform(const nav_msgs::msg::Odometry& o, const VesselState& s) {
  tf2_msgs::msg::TFMessage tf;
  geometry_msgs::msg::TransformStamped ts;
  ts.header(o.header());
  ts.child_frame_id("base_link");
  ts.transform().translation().x(s.x);
  ts.transform().translation().y(s.y);
  ts.transform().rotation(bd::yawToQuaternion(s.psi));
  tf.transforms().push_back(ts);
  return tf;
}

sensor_msgs::msg::LaserScan scanTemplate(const sim::LidarSpec& ls, double time_increment) {
  sensor_msgs::msg::LaserScan scan;
  scan.header().frame_id("lidar");
  scan.angle_min(static_cast<float>(ls.angle_min));
  scan.angle_increment(static_cast<float>(ls.angle_increment));
  scan.angle_max(static_cast<float>(ls.angle_min + ls.angle_increment * (ls.num_rays - 1)));
  scan.range_min(static_cast<float>(ls.range_min));
  scan.range_max(static_cast<float>(ls.range_max));
  scan.scan_time(static_cast<float>(1.0 / ls.rate_hz));
  scan.time_increment(static_cast<float>(time_increment));
  return scan;
}

std::uint8_t episodeState(sim::EpisodeOutcome outcome) {
  namespace C = berth_msgs::msg::EpisodeStatus_Constants;
  switch (outcome) {
    case sim::EpisodeOutcome::running: return C::STATE_RUNNING;
    case sim::EpisodeOutcome::docked: return C::STATE_DOCKED;
    case sim::EpisodeOutcome::collision: return C::STATE_COLLISION;
    case sim::EpisodeOutcome::timeout: return C::STATE_TIMEOUT;
    case sim::EpisodeOutcome::aborted: return C::STATE_ABORTED;
  }
  return C::STATE_RUNNING;
}

}  // namespace

SimTopics::SimTopics(int domain, bool realtime, double diag_stale_s, const sim::LidarSpec& lidar,
                     double scan_time_increment, CommandInbox& inbox, bool lossless)
    : part_(domain, kNode), scan_msg_(scanTemplate(lidar, scan_time_increment)) {
  const auto odom_deadline = realtime ? bd::seconds(0.5) : std::chrono::nanoseconds{0};
  const auto scan_deadline = realtime ? bd::seconds(1.0) : std::chrono::nanoseconds{0};
  diag_ = std::make_unique<bd::Diagnostics>(part_);
  cmd_peer_ = diag_->addPeer("/cmd_thrust", diag_stale_s);
  det_peer_ = diag_->addPeer("/dock/detection", diag_stale_s);
  clock_pub_ = part_.publisher<rosgraph_msgs::msg::Clock>("/clock", bd::QosProfile::kClock, bd::writerOptions());
  scan_pub_ = part_.publisher<sensor_msgs::msg::LaserScan>("/scan", bd::QosProfile::kSensorData,
                                                          bd::writerOptions(scan_deadline));
  auto reliable = [lossless](std::chrono::nanoseconds deadline) {
    bd::EndpointOptions o = bd::writerOptions(deadline);
    o.keep_all = lossless;
    return o;
  };
  odom_pub_ = part_.publisher<nav_msgs::msg::Odometry>("/odom", bd::QosProfile::kDefault, reliable(odom_deadline));
  tf_pub_ = part_.publisher<tf2_msgs::msg::TFMessage>("/tf", bd::QosProfile::kDefault, reliable({}));
  tf_static_pub_ = part_.publisher<tf2_msgs::msg::TFMessage>("/tf_static", bd::QosProfile::kLatched);
  episode_pub_ = part_.publisher<berth_msgs::msg::EpisodeStatus>("/episode", bd::QosProfile::kLatched);
  thruster_pub_ = part_.publisher<berth_msgs::msg::ThrusterStatus>("/thruster_status", bd::QosProfile::kDefault,
                                                                   reliable({}));
  cmd_sub_ = part_.subscribe<berth_msgs::msg::ThrustCommand>(
      "/cmd_thrust", bd::QosProfile::kDefault, [this, &inbox](const berth_msgs::msg::ThrustCommand& c, const auto& info) {
        cmd_peer_->touch();
        noteCommandWriter(info);
        inbox.receiveCommand(c);
      });
  det_sub_ = part_.subscribe<berth_msgs::msg::DockDetection>(
      "/dock/detection", bd::QosProfile::kDefault,
      [this, &inbox](const berth_msgs::msg::DockDetection& d, const auto&) {
        det_peer_->touch();
        inbox.receiveDetection(d);
      },
      bd::readerOptions());
  cmd_peer_->bind(*cmd_sub_);
  det_peer_->bind(*det_sub_);
  estop_ = std::make_unique<bd::EstopSubscription>(part_);
}

SimTopics::~SimTopics() {
  // The readers' callbacks run on DDS threads and use other members (the diagnostics' peer
  // entries, queues): they go first, after the diagnostics' thread, which reads their match
  // state. Declaration order alone destroyed the diagnostics before the readers (ASan: a
  // heap-use-after-free when a sample arrived during shutdown).
  if (diag_) diag_->stop();
  cmd_sub_.reset();
  det_sub_.reset();
  estop_.reset();
}

bool SimTopics::peersMatched(bool require_perception, int extra_readers) const {
  const int perception = require_perception ? 1 : 0;
  bool ok = cmd_sub_->matched() > 0 && static_cast<int>(odom_pub_->matched()) >= 1 + perception + extra_readers &&
            static_cast<int>(scan_pub_->matched()) >= perception + extra_readers;
  if (require_perception) ok = ok && det_sub_->matched() > 0;
  return ok;
}

void SimTopics::publishClock(double t) {
  rosgraph_msgs::msg::Clock c;
  c.clock(bd::toTimeMsg(t));
  clock_pub_->publish(c);
}

void SimTopics::publishOdometry(double stamp, const VesselState& odometry, const sim::OdometryNoise& noise) {
  const nav_msgs::msg::Odometry o = odometryMessage(stamp, odometry, noise);
  odom_pub_->publish(o);
  tf_pub_->publish(baseLinkTransform(o, odometry));
}

void SimTopics::publishLidarMount(const Pose2& mount) {
  tf2_msgs::msg::TFMessage tf;
  geometry_msgs::msg::TransformStamped ts;
  ts.header().frame_id("base_link");
  ts.child_frame_id("lidar");
  ts.transform().translation().x(mount.x);
  ts.transform().translation().y(mount.y);
  ts.transform().rotation(bd::yawToQuaternion(mount.psi));
  tf.transforms().push_back(ts);
  tf_static_pub_->publish(tf);
}

void SimTopics::publishScan(double t, const std::vector<float>& ranges) {
  scan_msg_.header().stamp(bd::toTimeMsg(t));
  scan_msg_.ranges(ranges);
  scan_pub_->publish(scan_msg_);
}

void SimTopics::publishEpisode(const sim::EpisodeMonitor& episode, double t, std::uint64_t step,
                               std::uint64_t missed_deadlines) {
  const auto m = episode.metrics();
  berth_msgs::msg::EpisodeStatus e;
  e.header().stamp(bd::toTimeMsg(t));
  e.header().frame_id("map");
  e.state(episodeState(m.outcome));
  e.step(step);
  e.sim_time(t);
  e.position_error(m.position_error);
  e.angle_error_deg(m.angle_error_deg);
  e.speed(m.final_speed);
  e.yaw_rate(m.final_yaw_rate);
  e.min_clearance(m.min_clearance);
  e.time_in_warning(m.time_in_warning);
  e.path_length(m.path_length);
  const double hs = episode.holdStart();
  e.hold_time(hs >= 0 ? t - hs : 0.0);
  e.missed_deadlines(static_cast<uint32_t>(missed_deadlines));
  e.berth(m.berth);
  if (!m.targets.empty()) {
    e.target(m.targets.back().berth);
    e.target_reason(m.targets.back().reason);
  }
  episode_pub_->publish(e);
}

void SimTopics::publishThrusterStatus(double t, const sim::Simulator& sim) {
  namespace C = berth_msgs::msg::ThrusterStatus_Constants;
  const bool realism = sim.config().realism.actuators.active();
  const sim::ActuatorModel& a = sim.actuators();
  berth_msgs::msg::ThrusterStatus m;
  m.header().stamp(bd::toTimeMsg(t));
  m.header().frame_id("base_link");
  for (int i = 0; i < kThrusterCount; ++i) {
    const auto k = static_cast<std::size_t>(i);
    m.commanded()[k] = realism ? a.driveCommand()[k] : sim.commandedThrusts()[k];
    m.actual()[k] = sim.actualThrusts()[k];
    const sim::ThrusterFault f = realism ? a.fault(i) : sim::ThrusterFault::none;
    m.fault()[k] = f == sim::ThrusterFault::stuck_zero    ? C::FAULT_STUCK_ZERO
                   : f == sim::ThrusterFault::stuck_value ? C::FAULT_STUCK_VALUE
                                                          : C::FAULT_NONE;
    m.fault_time()[k] = realism ? a.faultTime(i) : -1.0;
    if (t < last_status_time_) logged_fault_time_[k] = -1.0;  // a new episode
    if (f != sim::ThrusterFault::none && m.fault_time()[k] != logged_fault_time_[k]) {
      logged_fault_time_[k] = m.fault_time()[k];
      bd::logLine("berth_sim", "WARN",
                  "thruster " + std::to_string(i) + " failed at t = " + formatFixed(m.fault_time()[k], 2) + " s: " +
                      (f == sim::ThrusterFault::stuck_zero ? "stuck at zero" : "stuck at " + formatFixed(m.actual()[k], 2) + " N") +
                      " (reported on /thruster_status)");
    }
  }
  last_status_time_ = t;
  thruster_pub_->publish(m);
}

void SimTopics::setEpisodeDiagnostics(const FaultCounts& faults, double sim_time, bool realtime) {
  const std::uint64_t missed = faults.missed_deadlines;
  diag_->setStatus("episode", missed > 0 ? bd::diag_level::kWarn : bd::diag_level::kOk,
                   missed > 0 ? std::to_string(missed) + " missed deadline(s)" : "no missed deadlines",
                   {{"missed_deadlines", std::to_string(missed)},
                    {"late_commands", std::to_string(faults.late_commands)},
                    {"dropped_scans", std::to_string(faults.dropped_scans)},
                    {"rejected_commands", std::to_string(faults.rejected_commands)},
                    {"clamped_commands", std::to_string(faults.clamped_commands)},
                    {"sim_time", formatFixed(sim_time, 2)},
                    {"mode", realtime ? "realtime" : "lockstep"}});
}

void SimTopics::setEstopDiagnostics(bool engaged, double engaged_time, std::uint64_t engagements) {
  diag_->setStatus("estop", engaged ? bd::diag_level::kWarn : bd::diag_level::kOk,
                   engaged ? "engaged: zero thrust applied, whatever /cmd_thrust says" : "released",
                   {{"engaged", engaged ? "true" : "false"},
                    {"engaged_time_s", formatFixed(engaged_time, 2)},
                    {"engagements", std::to_string(engagements)}});
}

void SimTopics::noteCommandWriter(const eprosima::fastdds::dds::SampleInfo& info) {
  const auto& w = info.sample_identity.writer_guid();
  const auto now = std::chrono::steady_clock::now();
  if (w != cmd_writers_.last && cmd_writers_.last != eprosima::fastrtps::rtps::GUID_t::unknown() &&
      now - cmd_writers_.at < std::chrono::seconds(1) && !cmd_writers_.warned) {
    cmd_writers_.warned = true;
    std::ostringstream a, b;
    a << cmd_writers_.last;
    b << w;
    bd::logLine("berth_sim", "WARN",
                "/cmd_thrust: commands from two writers within 1 s (" + a.str() + " and " + b.str() +
                    "): two controllers on domain " + std::to_string(domainId()) +
                    "? Whichever answers a step first drives the vessel");
  }
  cmd_writers_.last = w;
  cmd_writers_.at = now;
}

}  // namespace berth::sim_app
