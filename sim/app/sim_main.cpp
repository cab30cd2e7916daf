// berth_sim: the simulator component. Wires berth_simlib to DDS: publishes /clock, /scan,
// /odom, /tf, /tf_static and the latched /episode; subscribes /cmd_thrust (and /dock/detection
// to keep lockstep with the perception). Writes trajectory.csv, result.json and timing.json.
//
// Lockstep (default): sim time advances only when the controller has answered the current
// control step (ThrustCommand.step) and, at scan steps, after the perception answered that scan
// (DockDetection.header.stamp == scan stamp). A missing answer within lockstep.timeout_s of wall
// time is a missed deadline: thrust goes to zero, the miss is counted, the run continues.
// Real time (--realtime): sim time follows the wall clock (x --rate-factor); commands older
// than watchdog_s (0.5 s) of sim time are dropped and thrust goes to zero.
#include "berth/core/component.hpp"
#include "berth/common/conversions.hpp"
#include "berth/common/dds.hpp"
#include "berth/common/diagnostics.hpp"
#include "berth/sim/scenarios.hpp"
#include "berth/sim/simulator.hpp"

#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

namespace bd = berth::dds;
namespace bs = berth::sim;
using berth::Pose2;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kNode = "berth_sim";

struct SimComponentConfig {
  double control_period = 0.1;
  double odom_rate_hz = 50.0;
  double lockstep_timeout_s = 2.0;
  double startup_timeout_s = 60.0;
  bool require_perception = true;
  double watchdog_s = 0.5;
  double linger_s = 1.0;
  double scan_drop_rate = 0.0;
  double max_future_s = 1.0;
  double diag_stale_s = 1.0;
};

SimComponentConfig componentConfig(berth::params::Parameters& p) {
  SimComponentConfig c;
  c.control_period = p.declareDouble("control.period", 0.1, 0.01, 1.0, "control step (s); the controller answers each");
  c.odom_rate_hz = p.declareDouble("odom.rate_hz", 50.0, 1.0, 1000.0, "odometry publication rate (Hz)");
  c.lockstep_timeout_s = p.declareDouble("lockstep.timeout_s", 2.0, 0.01, 600.0,
                                         "wall-clock wait for an answer before it counts as a missed deadline (s)");
  c.startup_timeout_s = p.declareDouble("lockstep.startup_timeout_s", 60.0, 0.1, 3600.0,
                                        "wall-clock wait for the controller (and perception) to appear (s)");
  c.require_perception = p.declareBool("lockstep.require_perception", true,
                                       "wait for a DockDetection answering each scan (false: controller only)");
  c.watchdog_s = p.declareDouble("realtime.watchdog_s", 0.5, 0.01, 10.0,
                                 "real-time mode: a command older than this (s) is dropped, thrust zero");
  c.linger_s = p.declareDouble("linger_s", 1.0, 0.0, 60.0, "keep the final /episode published this long (s)");
  c.scan_drop_rate = p.declareDouble("lidar.publish_drop_rate", 0.0, 0.0, 1.0,
                                     "fault injection: fraction of scans computed but not published (seeded); in "
                                     "lockstep the simulator does not wait for a detection of a scan it dropped");
  c.max_future_s = p.declareDouble("realtime.max_future_s", 1.0, 0.0, 3600.0,
                                   "commands (real time) and detections stamped this far after sim time are rejected (s)");
  c.diag_stale_s = p.declareDouble("diagnostics.stale_after_s", 1.0, 0.05, 600.0,
                                   "/diagnostics: a peer topic without a sample this long (wall s) is WARN");
  return c;
}

// The latest command of each kind, handed from the DDS listener thread to the loop.
struct Inbox {
  std::mutex m;
  std::condition_variable cv;
  berth_msgs::msg::ThrustCommand cmd;
  bool have_cmd = false;
  Clock::time_point cmd_wall{};
  double cmd_stamp = 0.0;
  bool cmd_new = false;  ///< not yet checked for lateness
  double last_detection_stamp = -1.0;
  std::uint64_t rejected = 0;
  std::uint64_t clamped = 0;
};

bool finiteThrust(const berth_msgs::msg::ThrustCommand& c) {
  for (double f : c.thrust()) {
    if (!std::isfinite(f)) return false;
  }
  return true;
}

using berth::RateLimitedWarning;

std::string fmt(double v, int prec = 4) { return berth::formatFixed(v, prec); }

class SimNode {
 public:
  SimNode(int domain, bs::SimulatorConfig sc, SimComponentConfig cc, Pose2 start, std::string out_dir, bool realtime,
          double rate_factor)
      : sim_(std::move(sc)), cc_(cc), start_(start), out_dir_(std::move(out_dir)), realtime_(realtime),
        rate_factor_(rate_factor), part_(domain, kNode), drop_rng_(sim_.config().seed ^ 0x5ca9d509ULL) {
    // Real time: /odom and /scan offer a deadline (wall) that a real-time controller may request;
    // lockstep offers none (sim time may stall waiting for an answer).
    const auto odom_deadline = realtime_ ? bd::seconds(0.5) : std::chrono::nanoseconds{0};
    const auto scan_deadline = realtime_ ? bd::seconds(1.0) : std::chrono::nanoseconds{0};
    diag_ = std::make_unique<bd::Diagnostics>(part_);
    cmd_peer_ = diag_->addPeer("/cmd_thrust", cc_.diag_stale_s);
    det_peer_ = diag_->addPeer("/dock/detection", cc_.diag_stale_s);
    clock_pub_ = part_.publisher<rosgraph_msgs::msg::Clock>("/clock", bd::QosProfile::kClock, bd::writerOptions());
    scan_pub_ = part_.publisher<sensor_msgs::msg::LaserScan>("/scan", bd::QosProfile::kSensorData,
                                                            bd::writerOptions(scan_deadline));
    odom_pub_ = part_.publisher<nav_msgs::msg::Odometry>("/odom", bd::QosProfile::kDefault,
                                                        bd::writerOptions(odom_deadline));
    tf_pub_ = part_.publisher<tf2_msgs::msg::TFMessage>("/tf", bd::QosProfile::kDefault, bd::writerOptions());
    tf_static_pub_ = part_.publisher<tf2_msgs::msg::TFMessage>("/tf_static", bd::QosProfile::kLatched);
    episode_pub_ = part_.publisher<berth_msgs::msg::EpisodeStatus>("/episode", bd::QosProfile::kLatched);
    cmd_sub_ = part_.subscribe<berth_msgs::msg::ThrustCommand>(
        "/cmd_thrust", bd::QosProfile::kDefault, [this](const berth_msgs::msg::ThrustCommand& c, const auto&) {
          cmd_peer_->touch();
          if (!finiteThrust(c)) {
            bad_cmd_warning_.warn("rejected a ThrustCommand with non-finite thrust (step " +
                                  std::to_string(c.step()) + "); expected 4 finite forces in N");
            std::lock_guard<std::mutex> l(inbox_.m);
            ++inbox_.rejected;
            return;
          }
          // Huge finite thrusts are clamped by the thrusters' saturation in the physics; say so.
          const auto& th = sim_.config().thrusters.thrusters;
          bool out_of_range = false;
          for (int i = 0; i < berth::kThrusterCount; ++i) {
            const double f = c.thrust()[static_cast<std::size_t>(i)];
            out_of_range = out_of_range || f < th[static_cast<std::size_t>(i)].f_min - 1e-9 ||
                           f > th[static_cast<std::size_t>(i)].f_max + 1e-9;
          }
          if (out_of_range) {
            clamp_warning_.warn("clamped a ThrustCommand with thrust outside the thrusters' limits (step " +
                                  std::to_string(c.step()) + "); saturated to [f_min, f_max]");
          }
          const double stamp = bd::fromTimeMsg(c.header().stamp());
          std::lock_guard<std::mutex> l(inbox_.m);
          if (out_of_range) ++inbox_.clamped;
          if (!std::isfinite(stamp)) {
            ++inbox_.rejected;
            return;
          }
          inbox_.cmd = c;
          inbox_.cmd_stamp = stamp;
          inbox_.cmd_new = true;
          inbox_.have_cmd = true;
          inbox_.cmd_wall = Clock::now();
          inbox_.cv.notify_all();
        });
    det_sub_ = part_.subscribe<berth_msgs::msg::DockDetection>(
        "/dock/detection", bd::QosProfile::kDefault,
        [this](const berth_msgs::msg::DockDetection& d, const auto&) {
          det_peer_->touch();
          const double stamp = bd::fromTimeMsg(d.header().stamp());
          // A detection stamped after any scan published so far must not release a later wait.
          if (!std::isfinite(stamp) || stamp > sim_time_.load() + cc_.max_future_s) {
            bad_det_warning_.warn("ignored a DockDetection stamped t = " + fmt(stamp, 2) + " s, after sim time " +
                                  fmt(sim_time_.load(), 2) + " s (realtime.max_future_s)");
            return;
          }
          std::lock_guard<std::mutex> l(inbox_.m);
          inbox_.last_detection_stamp = std::max(inbox_.last_detection_stamp, stamp);
          inbox_.cv.notify_all();
        },
        bd::readerOptions());
    cmd_peer_->bind(*cmd_sub_);
    det_peer_->bind(*det_sub_);
    updateDiagnostics();
    diag_->start();
    scan_msg_.header().frame_id("lidar");
    const auto& ls = sim_.config().lidar;
    scan_msg_.angle_min(static_cast<float>(ls.angle_min));
    scan_msg_.angle_increment(static_cast<float>(ls.angle_increment));
    scan_msg_.angle_max(static_cast<float>(ls.angle_min + ls.angle_increment * (ls.num_rays - 1)));
    scan_msg_.range_min(static_cast<float>(ls.range_min));
    scan_msg_.range_max(static_cast<float>(ls.range_max));
    scan_msg_.scan_time(static_cast<float>(1.0 / ls.rate_hz));
    scan_msg_.time_increment(0.0f);
    sim_.reset(start_);
    steps_per_control_ = static_cast<int>(std::lround(cc_.control_period / sim_.config().physics_dt));
    steps_per_odom_ = std::max(1, static_cast<int>(std::lround(1.0 / (cc_.odom_rate_hz * sim_.config().physics_dt))));
    controls_per_scan_ = std::max(1, static_cast<int>(std::lround(1.0 / (ls.rate_hz * cc_.control_period))));
    if (std::abs(steps_per_control_ * sim_.config().physics_dt - cc_.control_period) > 1e-9) {
      throw berth::params::ParameterError("control.period " + fmt(cc_.control_period) +
                                          ": expected a multiple of physics.dt " + fmt(sim_.config().physics_dt));
    }
  }

  int run() {
    publishStatic();
    bd::logLine(kNode, "INFO",
                "ready: start (" + fmt(start_.x, 2) + ", " + fmt(start_.y, 2) + ", " + fmt(berth::radToDeg(start_.psi), 1) +
                    " deg), " + (realtime_ ? "real-time x" + fmt(rate_factor_, 2) : std::string("lockstep")) +
                    ", domain " + std::to_string(part_.domainId()));
    if (!realtime_ && !waitForPeers()) return finish(1);
    csv_ = bs::Simulator::trajectoryCsvHeader();
    wall_start_ = Clock::now();
    const int rc = realtime_ ? runRealtime() : runLockstep();
    return finish(rc);
  }

 private:
  bool waitForPeers() {
    const auto deadline = Clock::now() + std::chrono::milliseconds(static_cast<long>(cc_.startup_timeout_s * 1000));
    auto ready = [&] {
      bool ok = cmd_sub_->matched() > 0 && odom_pub_->matched() > 0;
      if (cc_.require_perception) ok = ok && scan_pub_->matched() > 0 && det_sub_->matched() > 0;
      return ok;
    };
    while (!ready()) {
      if (bd::ShutdownSignal::waitFor(std::chrono::milliseconds(20))) return false;
      if (Clock::now() > deadline) {
        bd::logLine(kNode, "ERROR",
                    "no " + std::string(cc_.require_perception ? "controller + perception" : "controller") +
                        " appeared within " + fmt(cc_.startup_timeout_s, 1) + " s (lockstep.startup_timeout_s)");
        sim_.episode().abort("peers missing at start-up");
        return false;
      }
    }
    // Reliable readers that just matched may still be completing discovery the other way.
    bd::ShutdownSignal::waitFor(std::chrono::milliseconds(300));
    return true;
  }

  void publishOdomAndClock() {
    const double t = sim_.time();
    rosgraph_msgs::msg::Clock c;
    c.clock(bd::toTimeMsg(t));
    clock_pub_->publish(c);
    const berth::VesselState s = sim_.odometry();
    nav_msgs::msg::Odometry o;
    o.header().stamp(bd::toTimeMsg(t));
    o.header().frame_id("map");
    o.child_frame_id("base_link");
    o.pose().pose(bd::toPose({s.x, s.y, s.psi}));
    o.twist().twist().linear().x(s.u);
    o.twist().twist().linear().y(s.v);
    o.twist().twist().angular().z(s.r);
    const auto& n = sim_.config().odometry_noise;
    const double pv = std::max(1e-6, n.position * n.position), hv = std::max(1e-6, n.heading * n.heading);
    o.pose().covariance()[0] = pv;
    o.pose().covariance()[7] = pv;
    o.pose().covariance()[35] = hv;
    o.twist().covariance()[0] = std::max(1e-6, n.velocity * n.velocity);
    o.twist().covariance()[7] = std::max(1e-6, n.velocity * n.velocity);
    o.twist().covariance()[35] = std::max(1e-6, n.yaw_rate * n.yaw_rate);
    odom_pub_->publish(o);
    tf2_msgs::msg::TFMessage tf;
    geometry_msgs::msg::TransformStamped ts;
    ts.header(o.header());
    ts.child_frame_id("base_link");
    ts.transform().translation().x(s.x);
    ts.transform().translation().y(s.y);
    ts.transform().rotation(bd::yawToQuaternion(s.psi));
    tf.transforms().push_back(ts);
    tf_pub_->publish(tf);
  }

  void publishStatic() {
    tf2_msgs::msg::TFMessage tf;
    geometry_msgs::msg::TransformStamped ts;
    ts.header().frame_id("base_link");
    ts.child_frame_id("lidar");
    const auto& m = sim_.config().lidar.mount;
    ts.transform().translation().x(m.x);
    ts.transform().translation().y(m.y);
    ts.transform().rotation(bd::yawToQuaternion(m.psi));
    tf.transforms().push_back(ts);
    tf_static_pub_->publish(tf);
  }

  double publishScan() {
    sim_.scan(ranges_);
    const double t = sim_.time();
    if (t + 1e-9 >= next_scan_dump_) {
      dumpScanPoints(t);
      next_scan_dump_ += 5.0;
    }
    scan_msg_.header().stamp(bd::toTimeMsg(t));
    scan_msg_.ranges(ranges_);
    // Fault injection (lidar.publish_drop_rate): the scan is computed (the noise stream stays
    // the same) but not published. Seeded: the same seed drops the same scans.
    last_scan_dropped_ = cc_.scan_drop_rate > 0.0 && drop_dist_(drop_rng_) < cc_.scan_drop_rate;
    if (last_scan_dropped_) {
      ++dropped_scans_;
    } else {
      scan_pub_->publish(scan_msg_);
    }
    return bd::fromTimeMsg(scan_msg_.header().stamp());
  }

  void updateDiagnostics() {
    std::uint64_t rejected = 0, clamped = 0;
    {
      std::lock_guard<std::mutex> l(inbox_.m);
      rejected = inbox_.rejected;
      clamped = inbox_.clamped;
    }
    const std::uint64_t missed = missed_.load();
    diag_->setStatus("episode", missed > 0 ? bd::diag_level::kWarn : bd::diag_level::kOk,
                     missed > 0 ? std::to_string(missed) + " missed deadline(s)" : "no missed deadlines",
                     {{"missed_deadlines", std::to_string(missed)},
                      {"late_commands", std::to_string(late_commands_.load())},
                      {"dropped_scans", std::to_string(dropped_scans_.load())},
                      {"rejected_commands", std::to_string(rejected)},
                      {"clamped_commands", std::to_string(clamped)},
                      {"sim_time", fmt(sim_time_.load(), 2)},
                      {"mode", realtime_ ? "realtime" : "lockstep"}});
  }

  // A few scans as world-frame points, for the plot (trajectory.png).
  void dumpScanPoints(double t) {
    const auto& ls = sim_.config().lidar;
    const Pose2 lidar_pose = sim_.pose().compose(ls.mount);
    for (std::size_t i = 0; i < ranges_.size(); i += 2) {
      if (!std::isfinite(ranges_[i])) continue;
      const double a = ls.angle_min + static_cast<double>(i) * ls.angle_increment;
      const berth::Vec2 w = lidar_pose.toParent({ranges_[i] * std::cos(a), ranges_[i] * std::sin(a)});
      scan_csv_ += fmt(t, 2) + "," + fmt(w.x(), 3) + "," + fmt(w.y(), 3) + "\n";
    }
  }

  std::string worldJson() const {
    std::string j = "{\"walls\": [";
    const auto& walls = sim_.world().walls;
    for (std::size_t i = 0; i < walls.size(); ++i) {
      const auto& w = walls[i];
      j += std::string(i ? ", " : "") + "{\"x\": " + fmt(w.x) + ", \"y\": " + fmt(w.y) + ", \"yaw\": " + fmt(w.yaw, 6) +
           ", \"length\": " + fmt(w.length) + ", \"thickness\": " + fmt(w.thickness) + "}";
    }
    j += "], \"docks\": [";
    const auto& docks = sim_.world().docks;
    for (std::size_t i = 0; i < docks.size(); ++i) {
      const auto& d = docks[i];
      const berth::Vec2 e = d.entryPoint();
      j += std::string(i ? ", " : "") + "{\"x\": " + fmt(d.pose.x) + ", \"y\": " + fmt(d.pose.y) + ", \"theta\": " +
           fmt(d.pose.psi, 6) + ", \"entry\": [" + fmt(e.x()) + ", " + fmt(e.y()) + "]}";
    }
    const auto& fp = sim_.config().footprint;
    j += "], \"footprint\": {\"length\": " + fmt(fp.length) + ", \"beam\": " + fmt(fp.beam) + "}, \"start\": [" +
         fmt(start_.x) + ", " + fmt(start_.y) + ", " + fmt(start_.psi, 6) + "]}";
    return j;
  }

  void publishEpisode() {
    const auto m = sim_.episode().metrics();
    berth_msgs::msg::EpisodeStatus e;
    e.header().stamp(bd::toTimeMsg(sim_.time()));
    e.header().frame_id("map");
    namespace C = berth_msgs::msg::EpisodeStatus_Constants;
    switch (m.outcome) {
      case bs::EpisodeOutcome::running: e.state(C::STATE_RUNNING); break;
      case bs::EpisodeOutcome::docked: e.state(C::STATE_DOCKED); break;
      case bs::EpisodeOutcome::collision: e.state(C::STATE_COLLISION); break;
      case bs::EpisodeOutcome::timeout: e.state(C::STATE_TIMEOUT); break;
      case bs::EpisodeOutcome::aborted: e.state(C::STATE_ABORTED); break;
    }
    e.step(control_step_);
    e.sim_time(sim_.time());
    e.position_error(m.position_error);
    e.angle_error_deg(m.angle_error_deg);
    e.speed(m.final_speed);
    e.yaw_rate(m.final_yaw_rate);
    e.min_clearance(m.min_clearance);
    e.time_in_warning(m.time_in_warning);
    e.path_length(m.path_length);
    const double hs = sim_.episode().holdStart();
    e.hold_time(hs >= 0 ? sim_.time() - hs : 0.0);
    e.missed_deadlines(static_cast<uint32_t>(missed_.load()));
    episode_pub_->publish(e);
    if (control_step_ % 10 == 0) updateDiagnostics();
  }

  // Advances one control period under `cmd`, publishing odometry at its rate in between (the
  // odometry of the period's end is published by the next step).
  void advanceControlPeriod(const berth::Thrusts& cmd) {
    sim_.recordControlStep(cmd);
    for (int i = 1; i <= steps_per_control_ && !sim_.episode().finished(); ++i) {
      sim_.step(cmd);
      if (i % steps_per_odom_ == 0 && i != steps_per_control_) publishOdomAndClock();
    }
  }

  bool waitCommand(std::uint64_t step, berth::Thrusts& out) {
    std::unique_lock<std::mutex> l(inbox_.m);
    const auto deadline = Clock::now() + std::chrono::milliseconds(static_cast<long>(cc_.lockstep_timeout_s * 1000));
    while (!(inbox_.have_cmd && inbox_.cmd.step() == step)) {
      if (bd::ShutdownSignal::requested()) return false;
      if (inbox_.cv.wait_until(l, std::min(deadline, Clock::now() + std::chrono::milliseconds(50))) ==
              std::cv_status::timeout &&
          Clock::now() >= deadline) {
        return false;
      }
    }
    for (int i = 0; i < berth::kThrusterCount; ++i) out[i] = inbox_.cmd.thrust()[i];
    return true;
  }

  bool waitDetection(double stamp) {
    std::unique_lock<std::mutex> l(inbox_.m);
    const auto deadline = Clock::now() + std::chrono::milliseconds(static_cast<long>(cc_.lockstep_timeout_s * 1000));
    while (inbox_.last_detection_stamp < stamp - 1e-9) {
      if (bd::ShutdownSignal::requested()) return false;
      if (inbox_.cv.wait_until(l, std::min(deadline, Clock::now() + std::chrono::milliseconds(50))) ==
              std::cv_status::timeout &&
          Clock::now() >= deadline) {
        return false;
      }
    }
    return true;
  }

  int runLockstep() {
    double next_progress = 10.0;
    while (!sim_.episode().finished()) {
      sim_time_.store(sim_.time());
      if (bd::ShutdownSignal::requested()) {
        sim_.episode().abort("signal");
        break;
      }
      // Odometry first: the perception pairs each scan with the odometry at its stamp.
      publishOdomAndClock();
      if (control_step_ % controls_per_scan_ == 0) {
        const double stamp = publishScan();
        // A scan that was not published gets no detection: no wait, no missed deadline.
        if (cc_.require_perception && !last_scan_dropped_ && !waitDetection(stamp)) {
          if (bd::ShutdownSignal::requested()) continue;
          ++missed_;
          bd::logLine(kNode, "WARN", "missed deadline: no DockDetection for the scan at t = " + fmt(stamp, 2) + " s");
        }
      }
      berth::Thrusts cmd{};
      if (!waitCommand(control_step_, cmd)) {
        if (bd::ShutdownSignal::requested()) continue;
        ++missed_;
        cmd = {};
        bd::logLine(kNode, "WARN",
                    "missed deadline: no ThrustCommand for step " + std::to_string(control_step_) + " (t = " +
                        fmt(sim_.time(), 2) + " s); thrust zero");
      }
      sim_.episode().setMissedDeadlines(static_cast<std::int64_t>(missed_.load()));
      sim_.appendTrajectoryCsvRow(csv_);
      advanceControlPeriod(cmd);
      ++control_step_;
      publishEpisode();
      if (sim_.time() >= next_progress) {
        const auto m = sim_.episode().metrics();
        bd::logLine(kNode, "INFO",
                    "t = " + fmt(sim_.time(), 1) + " s, position error " + fmt(m.position_error, 3) + " m, heading error " +
                        fmt(m.angle_error_deg, 2) + " deg, speed " + fmt(m.final_speed, 3) + " m/s");
        next_progress += 10.0;
      }
    }
    sim_.appendTrajectoryCsvRow(csv_);
    return 0;
  }

  int runRealtime() {
    const double dt = sim_.config().physics_dt;
    const auto t0 = Clock::now();
    const int steps_per_scan = steps_per_control_ * controls_per_scan_;
    std::int64_t k = 0;
    double next_progress = 10.0;
    std::uint64_t last_recorded_step = UINT64_MAX;
    while (!sim_.episode().finished()) {
      sim_time_.store(sim_.time());
      if (bd::ShutdownSignal::requested()) {
        sim_.episode().abort("signal");
        break;
      }
      const auto due = t0 + std::chrono::nanoseconds(static_cast<long>(k * dt / rate_factor_ * 1e9));
      std::this_thread::sleep_until(due);
      if (k % steps_per_odom_ == 0) publishOdomAndClock();
      if (k % steps_per_scan == 0) publishScan();
      berth::Thrusts cmd{};
      {
        std::lock_guard<std::mutex> l(inbox_.m);
        const double age_s = std::chrono::duration<double>(Clock::now() - inbox_.cmd_wall).count() * rate_factor_;
        // A command answering odometry older than the watchdog (a late command), or stamped
        // in the future, is dropped like a stale one.
        // Checked once per received command; a command that was on time and then not followed
        // by another one is the watchdog's case below.
        const double lag_s = sim_.time() - inbox_.cmd_stamp;
        const bool check_new = inbox_.have_cmd && inbox_.cmd_new;
        inbox_.cmd_new = false;
        if (check_new && age_s <= cc_.watchdog_s && lag_s > cc_.watchdog_s) {
          inbox_.have_cmd = false;
          ++missed_;
          ++late_commands_;
          late_cmd_warning_.warn("late ThrustCommand: answers t = " + fmt(inbox_.cmd_stamp, 2) + " s at t = " +
                                 fmt(sim_.time(), 2) + " s (more than realtime.watchdog_s); dropped, thrust zero");
        } else if (check_new && age_s <= cc_.watchdog_s && -lag_s > cc_.max_future_s) {
          inbox_.have_cmd = false;
          ++inbox_.rejected;
          future_cmd_warning_.warn("rejected a ThrustCommand stamped t = " + fmt(inbox_.cmd_stamp, 2) +
                                 " s, in the future of t = " + fmt(sim_.time(), 2) + " s (realtime.max_future_s)");
        }
        if (inbox_.have_cmd && age_s <= cc_.watchdog_s) {
          for (int i = 0; i < berth::kThrusterCount; ++i) cmd[i] = inbox_.cmd.thrust()[i];
          if (inbox_.cmd.step() != last_recorded_step) {
            sim_.recordControlStep(cmd);
            last_recorded_step = inbox_.cmd.step();
          }
        } else if (inbox_.have_cmd) {
          inbox_.have_cmd = false;
          ++missed_;
          bd::logLine(kNode, "WARN", "watchdog: last ThrustCommand older than " + fmt(cc_.watchdog_s, 2) +
                                         " s at t = " + fmt(sim_.time(), 2) + " s; thrust zero");
        }
      }
      if (k % steps_per_control_ == 0) {
        sim_.episode().setMissedDeadlines(static_cast<std::int64_t>(missed_.load()));
        sim_.appendTrajectoryCsvRow(csv_);
        ++control_step_;
        publishEpisode();
      }
      sim_.step(cmd);
      ++k;
      if (sim_.time() >= next_progress) {
        const auto m = sim_.episode().metrics();
        bd::logLine(kNode, "INFO",
                    "t = " + fmt(sim_.time(), 1) + " s, position error " + fmt(m.position_error, 3) + " m, speed " +
                        fmt(m.final_speed, 3) + " m/s");
        next_progress += 10.0;
      }
    }
    sim_.appendTrajectoryCsvRow(csv_);
    return 0;
  }

  int finish(int rc) {
    diag_->stop();
    sim_.episode().setMissedDeadlines(static_cast<std::int64_t>(missed_.load()));
    publishEpisode();
    const auto m = sim_.episode().metrics();
    const double wall = std::chrono::duration<double>(Clock::now() - wall_start_).count();
    if (!out_dir_.empty()) {
      std::filesystem::create_directories(out_dir_);
      std::ofstream(out_dir_ + "/trajectory.csv") << csv_;
      std::ofstream(out_dir_ + "/result.json") << m.toJson() << "\n";
      std::ofstream(out_dir_ + "/world.json") << worldJson() << "\n";
      std::ofstream(out_dir_ + "/scan_points.csv") << "time,x,y\n" << scan_csv_;
      std::ofstream(out_dir_ + "/timing.json")
          << "{\"wall_time_s\": " << fmt(wall, 3) << ", \"sim_time_s\": " << fmt(sim_.time(), 3)
          << ", \"sim_per_wall\": " << fmt(wall > 0 ? sim_.time() / wall : 0.0, 2) << ", \"mode\": \""
          << (realtime_ ? "realtime" : "lockstep") << "\", \"rejected_commands\": " << inbox_.rejected
          << ", \"clamped_commands\": " << inbox_.clamped << ", \"dropped_scans\": " << dropped_scans_.load()
          << ", \"late_commands\": " << late_commands_.load() << ", \"missed_deadlines\": " << missed_.load() << "}\n";
    }
    bd::logLine(kNode, "INFO",
                std::string("episode ") + bs::toString(m.outcome) + " at t = " + fmt(sim_.time(), 2) +
                    " s: position error " + fmt(m.position_error, 3) + " m, heading error " +
                    fmt(m.angle_error_deg, 2) + " deg, speed " + fmt(m.final_speed, 4) + " m/s, min clearance " +
                    fmt(m.min_clearance, 3) + " m, missed deadlines " + std::to_string(missed_.load()) + " (late commands " +
                    std::to_string(late_commands_.load()) + "), dropped scans " + std::to_string(dropped_scans_.load()) + ", wall " +
                    fmt(wall, 2) + " s");
    bd::ShutdownSignal::waitFor(std::chrono::milliseconds(static_cast<long>(cc_.linger_s * 1000)));
    return rc;
  }

  bs::Simulator sim_;
  SimComponentConfig cc_;
  Pose2 start_;
  std::string out_dir_;
  bool realtime_;
  double rate_factor_;
  bd::Participant part_;
  std::unique_ptr<bd::Publisher<rosgraph_msgs::msg::Clock>> clock_pub_;
  std::unique_ptr<bd::Publisher<sensor_msgs::msg::LaserScan>> scan_pub_;
  std::unique_ptr<bd::Publisher<nav_msgs::msg::Odometry>> odom_pub_;
  std::unique_ptr<bd::Publisher<tf2_msgs::msg::TFMessage>> tf_pub_, tf_static_pub_;
  std::unique_ptr<bd::Publisher<berth_msgs::msg::EpisodeStatus>> episode_pub_;
  std::unique_ptr<bd::Subscription<berth_msgs::msg::ThrustCommand>> cmd_sub_;
  std::unique_ptr<bd::Subscription<berth_msgs::msg::DockDetection>> det_sub_;
  Inbox inbox_;
  RateLimitedWarning bad_cmd_warning_, clamp_warning_, late_cmd_warning_, future_cmd_warning_, bad_det_warning_;
  std::mt19937_64 drop_rng_;
  std::uniform_real_distribution<double> drop_dist_{0.0, 1.0};
  bool last_scan_dropped_ = false;
  std::atomic<std::uint64_t> dropped_scans_{0}, late_commands_{0};
  std::atomic<double> sim_time_{0.0};
  bd::PeerTopic* cmd_peer_ = nullptr;
  bd::PeerTopic* det_peer_ = nullptr;
  sensor_msgs::msg::LaserScan scan_msg_;
  std::vector<float> ranges_;
  std::string csv_, scan_csv_;
  double next_scan_dump_ = 0.0;
  int steps_per_control_ = 10, steps_per_odom_ = 2, controls_per_scan_ = 2;
  std::uint64_t control_step_ = 0;
  std::atomic<std::uint64_t> missed_{0};
  Clock::time_point wall_start_ = Clock::now();
  std::unique_ptr<bd::Diagnostics> diag_;  // last: stopped and destroyed before the endpoints
};

}  // namespace

int main(int argc, char** argv) {
  return berth::runComponent(
      argc, argv,
      {kNode, "Berth simulator: 3-DOF vessel, 4 thrusters, U-shaped dock, 2D LiDAR, episode judging.", true},
      [](berth::cli::CommandLine& cl) {
        cl.addOption("--start", "X,Y,PSI_DEG", "start pose (m, m, degrees)");
        cl.addOption("--scenario", "NAME", "draw the start from a region of the scenarios file (front, side, behind...)");
        cl.addOption("--scenarios-file", "FILE", "scenario regions (default config/scenarios.yaml)");
        cl.addOption("--seed", "N", "seed of the start draw and of every noise source (default: parameter seed)");
        cl.addOption("--out", "DIR", "write trajectory.csv, result.json, timing.json here");
        cl.addSwitch("--realtime", "sim time follows the wall clock (default: lockstep)");
        cl.addOption("--rate-factor", "F", "real-time mode: sim seconds per wall second (default 1)");
      },
      [](berth::ComponentContext& ctx) {
        auto& cl = ctx.commandLine();
        auto& p = ctx.params();
        if (auto seed = cl.integer("--seed", 0, 1L << 62)) p.setOverride("seed=" + std::to_string(*seed));
        bs::SimulatorConfig sc = bs::simulatorConfigFromParameters(p);
        const SimComponentConfig cc = componentConfig(p);
        ctx.finishParameters();
        if (cl.has("--start") && cl.has("--scenario")) throw berth::cli::UsageError("give --start or --scenario, not both");
        Pose2 start{5.0, -5.0, 0.0};
        if (auto s = cl.numbers("--start", 3)) {
          start = {(*s)[0], (*s)[1], berth::degToRad((*s)[2])};
        } else if (auto name = cl.value("--scenario")) {
          const std::string file = cl.value("--scenarios-file").value_or(std::string(BERTH_CONFIG_DIR) + "/scenarios.yaml");
          try {
            const auto regions = bs::loadScenarios(file);
            const auto& region = bs::findScenario(regions, *name);
            start = bs::drawStart(region, sc.seed, sc.world, sc.footprint, 0.3);
          } catch (const bs::ScenarioError& e) {
            throw berth::cli::UsageError(std::string("--scenario ") + *name + ": " + e.what());
          }
        }
        const double rate = cl.number("--rate-factor").value_or(1.0);
        if (!(rate > 0.0 && rate <= 100.0)) throw berth::cli::UsageError("--rate-factor: expected a number in (0, 100]");
        bd::ShutdownSignal::install();
        SimNode node(ctx.domainId(), std::move(sc), cc, start, cl.value("--out").value_or(""), cl.has("--realtime"),
                     rate);
        return node.run();
      });
}
