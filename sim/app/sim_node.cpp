// SimNode (sim_node.hpp): start-up, the lockstep and real-time loops, and the episode's end.
#include "sim_node.hpp"

#include <cmath>
#include <thread>

namespace berth::sim_app {

namespace bd = berth::dds;

SimNode::SimNode(int domain, sim::SimulatorConfig sc, SimComponentConfig cc, SimLaunch launch)
    : sim_(std::move(sc)), cc_(cc), launch_(std::move(launch)),
      inbox_(sim_.config().thrusters, cc_.max_future_s, sim_time_),
      topics_(domain, launch_.realtime, cc_.diag_stale_s, sim_.config().lidar, sim_.lidarTimeIncrement(), inbox_,
              !launch_.realtime && cc_.extra_readers > 0),
      schedule_(stepSchedule(cc_, sim_.config())) {
  updateDiagnostics();
  topics_.startDiagnostics();
  beginEpisode(launch_.episodes.front());
}

namespace {
std::string poseText(const Pose2& p) {
  return "(" + formatFixed(p.x, 2) + ", " + formatFixed(p.y, 2) + ", " + formatFixed(radToDeg(p.psi), 1) + " deg)";
}
}  // namespace

int SimNode::run() {
  topics_.publishLidarMount(sim_.config().lidar.mount);
  const std::size_t n = launch_.episodes.size();
  bd::logLine(kNode, "INFO",
              "ready: " + (launch_.batch ? std::to_string(n) + " episodes" : "start " + poseText(launch_.episodes[0].start)) +
                  ", " + (launch_.realtime ? "real-time x" + formatFixed(launch_.rate_factor, 2) : std::string("lockstep")) +
                  ", domain " + std::to_string(topics_.domainId()));
  warnAboutLockstepDelays();
  if (!launch_.realtime && !waitForPeers()) {
    endEpisode(launch_.episodes.front(), true);
    return finish(1);
  }
  int rc = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const EpisodeSpec& e = launch_.episodes[k];
    if (k > 0) beginEpisode(e);
    if (launch_.batch) {
      // The announcement: RUNNING at step 0 and t = 0. The peers reset on the time going back
      // (the odometry and the scan of t = 0 follow), which does not depend on this sample's order.
      topics_.publishEpisode(sim_.episode(), sim_.time(), 0, 0);
      bd::logLine(kNode, "INFO", "episode " + std::to_string(k + 1) + "/" + std::to_string(n) + " (" + e.label +
                                     "): start " + poseText(e.start));
    }
    files_.startTrajectory();
    wall_start_ = Clock::now();
    rc = launch_.realtime ? runRealtime() : runLockstep();
    const bool last = k + 1 == n || bd::ShutdownSignal::requested();
    endEpisode(e, last);
    if (last) break;
  }
  return finish(rc);
}

void SimNode::beginEpisode(const EpisodeSpec& e) {
  // Everything an episode changes goes back to how a fresh process starts it with e.seed: the
  // simulator (its state and every seeded stream), the inbox, the files, the counters.
  sim_.reset(e.start, e.seed);
  sim_time_.store(sim_.time());
  inbox_.reset();
  files_ = EpisodeFiles{};
  nav_due_.clear();
  cmd_pending_ = false;
  pending_step_ = 0;
  held_cmd_ = {};
  next_scan_stamp_ = 0.0;
  drop_rng_.seed(e.seed ^ 0x5ca9d509ULL);
  drop_dist_.reset();
  last_scan_dropped_ = false;
  estop_ = EstopRelay{};
  missed_.store(0);
  late_commands_.store(0);
  dropped_scans_.store(0);
  control_step_ = 0;
}

bool SimNode::waitForPeers() {
  const auto deadline = Clock::now() + std::chrono::milliseconds(static_cast<long>(cc_.startup_timeout_s * 1000));
  while (!topics_.peersMatched(cc_.require_perception, cc_.extra_readers)) {
    if (bd::ShutdownSignal::waitFor(std::chrono::milliseconds(20))) {
      sim_.episode().abort("signal");  // result.json says aborted, never "running"
      return false;
    }
    if (Clock::now() > deadline) {
      bd::logLine(kNode, "ERROR",
                  "no " + std::string(cc_.require_perception ? "controller + perception" : "controller") +
                      (cc_.extra_readers > 0 ? " + " + std::to_string(cc_.extra_readers) + " lockstep.extra_readers" : "") +
                      " appeared within " + formatFixed(cc_.startup_timeout_s, 1) + " s (lockstep.startup_timeout_s)");
      sim_.episode().abort("peers missing at start-up");
      return false;
    }
  }
  // Reliable readers that just matched may still be completing discovery the other way.
  bd::ShutdownSignal::waitFor(std::chrono::milliseconds(300));
  return true;
}

bool SimNode::episodeGoesOn() {
  if (sim_.episode().finished()) return false;
  sim_time_.store(sim_.time());
  if (bd::ShutdownSignal::requested()) {
    sim_.episode().abort("signal");
    return false;
  }
  return true;
}

int SimNode::runLockstep() {
  double next_progress_t = 10.0;
  while (episodeGoesOn()) {
    // Odometry first: the perception pairs each scan with the odometry at its stamp.
    publishOdomAndClock();
    double scan_stamp = 0.0;
    if (scanDue(true, scan_stamp)) {
      const double stamp = publishScan(scan_stamp);
      // A scan that was not published gets no detection: no wait, no missed deadline.
      if (cc_.require_perception && !last_scan_dropped_ && !inbox_.waitDetection(stamp, cc_.lockstep_timeout_s)) {
        if (bd::ShutdownSignal::requested()) continue;
        ++missed_;
        bd::logLine(kNode, "WARN", "missed deadline: no DockDetection for the scan at t = " + formatFixed(stamp, 2) + " s");
      }
      noteTarget();
    }
    // The controller is still waited for while the e-stop holds (it answers zero thrust), so the
    // stop costs no missed deadline; the relay zeroes whatever it answered.
    const Thrusts answer = lockstepCommand();
    if (bd::ShutdownSignal::requested()) continue;
    const Thrusts cmd = estopCuts(cc_.control_period) ? Thrusts{} : answer;
    sim_.episode().setMissedDeadlines(static_cast<std::int64_t>(missed_.load()));
    files_.addTrajectoryRow(sim_);
    advanceControlPeriod(cmd);
    ++control_step_;
    publishEpisode();
    logProgress(next_progress_t);
  }
  files_.addTrajectoryRow(sim_);
  return 0;
}

Thrusts SimNode::lockstepCommand() {
  if (!cmd_pending_) return held_cmd_;
  cmd_pending_ = false;
  Thrusts cmd{};
  if (!inbox_.waitCommand(pending_step_, cc_.lockstep_timeout_s, cmd)) {
    if (bd::ShutdownSignal::requested()) return {};
    ++missed_;
    cmd = {};
    bd::logLine(kNode, "WARN",
                "missed deadline: no ThrustCommand for step " + std::to_string(pending_step_) + " (t = " +
                    formatFixed(sim_.time(), 2) + " s); thrust zero");
  }
  held_cmd_ = cmd;
  return cmd;
}

bool SimNode::scanDue(bool at_control_step, double& stamp) {
  if (!sim_.lidarRealism()) return at_control_step && control_step_ % schedule_.controls_per_scan == 0;
  const double scan_period = schedule_.controls_per_scan * cc_.control_period;
  if (sim_.time() < next_scan_stamp_ + sim_.config().realism.lidar.latency - 1e-9) return false;
  stamp = next_scan_stamp_;
  next_scan_stamp_ += scan_period;
  return true;
}

void SimNode::warnAboutLockstepDelays() const {
  const auto& r = sim_.config().realism;
  if (launch_.realtime || !cc_.require_perception || !(r.nav.active() || r.lidar.active())) return;
  if (std::abs(r.nav.delay - r.lidar.latency) > 1e-9) {
    bd::logLine(kNode, "WARN",
                "lockstep with realism.nav.delay " + formatFixed(r.nav.delay, 3) + " s != realism.lidar.latency " +
                    formatFixed(r.lidar.latency, 3) +
                    " s: the perception or the controller waits for data not yet published (wall-clock timeouts); "
                    "set them equal for a lockstep run");
  }
}

// The odometry of the period's end is published by the next step.
void SimNode::advanceControlPeriod(const Thrusts& cmd) {
  sim_.recordControlStep(cmd);
  for (int i = 1; i <= schedule_.steps_per_control && !sim_.episode().finished(); ++i) {
    sim_.step(cmd);
    if (i % schedule_.steps_per_odom == 0 && i != schedule_.steps_per_control) publishOdomAndClock();
  }
}

int SimNode::runRealtime() {
  const double dt = sim_.config().physics_dt;
  const auto t0 = Clock::now();
  const int steps_per_scan = schedule_.steps_per_control * schedule_.controls_per_scan;
  std::int64_t k = 0;
  double next_progress_t = 10.0;
  std::uint64_t last_recorded_step = UINT64_MAX;
  while (episodeGoesOn()) {
    const auto due = t0 + std::chrono::nanoseconds(static_cast<long>(k * dt / launch_.rate_factor * 1e9));
    std::this_thread::sleep_until(due);
    if (k % schedule_.steps_per_odom == 0) publishOdomAndClock();
    double scan_stamp = 0.0;
    if (sim_.lidarRealism() ? scanDue(false, scan_stamp) : k % steps_per_scan == 0) publishScan(scan_stamp);
    const Thrusts cmd = realtimeThrust(last_recorded_step, estopCuts(dt));
    if (k % schedule_.steps_per_control == 0) {
      noteTarget();
      sim_.episode().setMissedDeadlines(static_cast<std::int64_t>(missed_.load()));
      files_.addTrajectoryRow(sim_);
      ++control_step_;
      publishEpisode();
    }
    sim_.step(cmd);
    ++k;
    logProgress(next_progress_t);
  }
  files_.addTrajectoryRow(sim_);
  return 0;
}

bool SimNode::estopCuts(double dt) {
  const bool was = estop_.engaged();
  estop_.cut(topics_.estopEngaged(), sim_.time(), dt);
  sim_.episode().setEstopTime(estop_.engagedTime());
  if (estop_.engaged() != was) topics_.setEstopDiagnostics(estop_.engaged(), estop_.engagedTime(), estop_.engagements());
  return estop_.engaged();
}

Thrusts SimNode::realtimeThrust(std::uint64_t& last_recorded_step, bool stopped) {
  using Verdict = RealtimeCommand::Verdict;
  const RealtimeCommand c = inbox_.takeRealtime(sim_.time(), cc_.watchdog_s, launch_.rate_factor);
  switch (c.verdict) {
    case Verdict::kCurrent: {
      const Thrusts applied = stopped ? Thrusts{} : c.thrust;
      if (c.step != last_recorded_step) {
        sim_.recordControlStep(applied);
        last_recorded_step = c.step;
      }
      return applied;
    }
    case Verdict::kLate:
      ++missed_;
      ++late_commands_;
      late_cmd_warning_.warn("late ThrustCommand: answers t = " + formatFixed(c.stamp, 2) + " s at t = " +
                             formatFixed(sim_.time(), 2) + " s (more than realtime.watchdog_s); dropped, thrust zero");
      break;
    case Verdict::kFromFuture:
      future_cmd_warning_.warn("rejected a ThrustCommand stamped t = " + formatFixed(c.stamp, 2) + " s, in the future of t = " +
                               formatFixed(sim_.time(), 2) + " s (realtime.max_future_s)");
      break;
    case Verdict::kStale:
      ++missed_;
      bd::logLine(kNode, "WARN", "watchdog: last ThrustCommand older than " + formatFixed(cc_.watchdog_s, 2) + " s at t = " +
                                     formatFixed(sim_.time(), 2) + " s; thrust zero");
      break;
    case Verdict::kNone: break;
  }
  return Thrusts{};
}

void SimNode::logProgress(double& next_progress_t) const {
  if (sim_.time() < next_progress_t) return;
  const auto m = sim_.episode().metrics();
  const std::string heading =
      launch_.realtime ? std::string() : ", heading error " + formatFixed(m.angle_error_deg, 2) + " deg";
  bd::logLine(kNode, "INFO",
              "t = " + formatFixed(sim_.time(), 1) + " s, position error " + formatFixed(m.position_error, 3) + " m" + heading +
                  ", speed " + formatFixed(m.final_speed, 3) + " m/s");
  next_progress_t += 10.0;
}

void SimNode::endEpisode(const EpisodeSpec& e, bool last) {
  if (last) topics_.stopDiagnostics();
  sim_.episode().setMissedDeadlines(static_cast<std::int64_t>(missed_.load()));
  publishEpisode();
  const auto m = sim_.episode().metrics();
  const double wall = std::chrono::duration<double>(Clock::now() - wall_start_).count();
  if (!e.out_dir.empty()) files_.write(e.out_dir, sim_, e.start, {wall, launch_.realtime, faultCounts()});
  bd::logLine(kNode, "INFO",
              std::string("episode ") + (launch_.batch ? "(" + e.label + ") " : std::string()) + sim::toString(m.outcome) +
                  " at t = " + formatFixed(sim_.time(), 2) +
                  " s: position error " + formatFixed(m.position_error, 3) + " m, heading error " + formatFixed(m.angle_error_deg, 2) +
                  " deg, speed " + formatFixed(m.final_speed, 4) + " m/s, min clearance " + formatFixed(m.min_clearance, 3) +
                  " m, missed deadlines " + std::to_string(missed_.load()) + " (late commands " +
                  std::to_string(late_commands_.load()) + "), dropped scans " + std::to_string(dropped_scans_.load()) +
                  ", wall " + formatFixed(wall, 2) + " s");
}

int SimNode::finish(int rc) {
  bd::ShutdownSignal::waitFor(std::chrono::milliseconds(static_cast<long>(cc_.linger_s * 1000)));
  return rc;
}

void SimNode::publishOdomAndClock() {
  topics_.publishClock(sim_.time());
  nav_due_.clear();
  sim_.odometryTick(nav_due_);
  for (const sim::NavSample& n : nav_due_) {
    topics_.publishOdometry(n.stamp, n.state, sim_.config().odometry_noise);
    // The controller answers the samples stamped on the control grid, with the step of the stamp.
    const auto step = std::llround(n.stamp / cc_.control_period);
    if (step >= 0 && std::abs(n.stamp - static_cast<double>(step) * cc_.control_period) < 1e-6) {
      cmd_pending_ = true;
      pending_step_ = static_cast<std::uint64_t>(step);
    }
  }
}

double SimNode::publishScan(double stamp) {
  if (sim_.lidarRealism()) {
    sim_.scanAt(stamp, ranges_);
  } else {
    sim_.scan(ranges_);
  }
  files_.addScanPointsIfDue(sim_, ranges_);
  const double t = sim_.lidarRealism() ? stamp : sim_.time();
  // The scan is computed (the noise stream stays the same) even when it is not published.
  last_scan_dropped_ = cc_.scan_drop_rate > 0.0 && drop_dist_(drop_rng_) < cc_.scan_drop_rate;
  if (last_scan_dropped_) {
    ++dropped_scans_;
  } else {
    topics_.publishScan(t, ranges_);
  }
  // The stamp as the message carries it (nanoseconds).
  return bd::fromTimeMsg(bd::toTimeMsg(t));
}

void SimNode::noteTarget() {
  const TargetNote n = inbox_.target();
  const auto before = sim_.episode().targetCount();
  sim_.episode().noteTarget(sim_.time(), n.berth_id, n.reason);
  if (sim_.episode().targetCount() == before) return;
  bd::logLine(kNode, "INFO", "t = " + formatFixed(sim_.time(), 1) + " s: the perception's target is " +
                                 (n.berth_id.empty() ? std::string("none") : n.berth_id) +
                                 (n.reason.empty() ? std::string() : " (" + n.reason + ")"));
}

void SimNode::publishEpisode() {
  topics_.publishEpisode(sim_.episode(), sim_.time(), control_step_, missed_.load());
  topics_.publishThrusterStatus(sim_.time(), sim_);
  if (control_step_ % 10 == 0) updateDiagnostics();
}

FaultCounts SimNode::faultCounts() const {
  return {missed_.load(), late_commands_.load(), dropped_scans_.load(), inbox_.rejected(), inbox_.clamped()};
}

void SimNode::updateDiagnostics() {
  topics_.setEpisodeDiagnostics(faultCounts(), sim_time_.load(), launch_.realtime);
  topics_.setEstopDiagnostics(estop_.engaged(), estop_.engagedTime(), estop_.engagements());
}

}  // namespace berth::sim_app
