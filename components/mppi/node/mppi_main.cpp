// berth_mppi: the controller component. Wires berth_mppi_lib to DDS: subscribes /odom and
// /dock/detection; publishes /cmd_thrust (the 4 thrusts and the control step they answer),
// /mppi/path (the optimal rollout) and /mppi/rollouts (sampled rollouts coloured by cost).
//
// A control cycle runs for the first odometry sample at or after each tick of the control grid
// (t = step * period, berth/core/control_grid.hpp: on the tick from berth_sim, just after it
// from a GNSS/INS publishing at its own rate and phase). In
// lockstep (sync.lockstep, default) a cycle at a scan time first waits for the detection of that
// scan, so the command never depends on which message arrived first: same seed, same bytes.
// The controller's own rollout model of the actual thrusts (lag) is advanced from its commands.
// /thruster_status (the drives' fault reports) tells the controller which thruster is stuck and
// at what thrust; a report is used from the first cycle `faults.report_delay` after its stamp, so
// in lockstep the cycle that first sees a fault does not depend on DDS arrival order.
// /estop (std_msgs/Bool, latched) stops it at once: while engaged every control step is answered
// with zero thrust (estop_gate.hpp).
#include "berth/core/component.hpp"
#include "berth/core/control_grid.hpp"
#include "berth/common/conversions.hpp"
#include "berth/common/dds.hpp"
#include "berth/common/diagnostics.hpp"
#include "berth/mppi/controller.hpp"
#include "berth/core/vessel_config.hpp"
#include "berth/core/dock.hpp"
#include "estop_gate.hpp"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <sstream>

#include <sys/resource.h>

namespace bd = berth::dds;
namespace bm = berth::mppi;
using berth::Pose2;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kNode = "berth_mppi";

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

NodeConfig nodeConfig(berth::params::Parameters& p) {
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

using berth::RateLimitedWarning;

struct StatusReport {
  double stamp = 0.0;
  bm::ThrusterHealth health;
};

/// The health a ThrusterStatus reports; false when a field is not finite.
bool healthFromStatus(const berth_msgs::msg::ThrusterStatus& m, bm::ThrusterHealth& h) {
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

std::string fmt(double v, int prec = 3) { return berth::formatFixed(v, prec); }

bool finitePoint(const geometry_msgs::msg::Point& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

struct Detection {
  double stamp = -1.0;
  bm::DockEstimate estimate;
};

class MppiNode {
 public:
  MppiNode(int domain, bm::ControllerConfig cc, berth::VesselModelConfig model, NodeConfig nc,
           std::optional<Pose2> true_dock)
      : controller_(cc, model.vessel, model.thrusters, model.footprint), model_(model), nc_(nc),
        true_dock_(true_dock), part_(domain, kNode) {
    // Real time: offer a 0.5 s (wall) deadline on /cmd_thrust; lockstep: none (sim time stalls
    // while a component waits for another). Readers request no deadline: a requested deadline
    // would make every writer that offers none (ros2 tools, berth_play, test participants)
    // incompatible; silence is detected by liveliness and the sample age (diagnostics.hpp).
    const bool rt = !nc_.lockstep;
    const auto none = std::chrono::nanoseconds{0};
    diag_ = std::make_unique<bd::Diagnostics>(part_);
    odom_peer_ = diag_->addPeer("/odom", nc_.diag_stale_s);
    if (!true_dock_) det_peer_ = diag_->addPeer("/dock/detection", nc_.diag_stale_s);
    estop_ = std::make_unique<berth::mppi_node::EstopGate>(part_, *diag_, kNode);
    cmd_pub_ = part_.publisher<berth_msgs::msg::ThrustCommand>("/cmd_thrust", bd::QosProfile::kDefault,
                                                              bd::writerOptions(rt ? bd::seconds(0.5) : none));
    path_pub_ = part_.publisher<nav_msgs::msg::Path>("/mppi/path", bd::QosProfile::kDefault, bd::writerOptions());
    rollout_pub_ = part_.publisher<visualization_msgs::msg::MarkerArray>("/mppi/rollouts", bd::QosProfile::kDefault,
                                                                        bd::writerOptions());
    odom_sub_ = part_.subscribe<nav_msgs::msg::Odometry>(
        "/odom", bd::QosProfile::kDefault,
        [this](const nav_msgs::msg::Odometry& o, const auto&) {
          odom_peer_->touch();
          std::lock_guard<std::mutex> l(m_);
          const double t = bd::fromTimeMsg(o.header().stamp());
          if (std::isfinite(t)) latest_odom_t_ = t;
          odom_.push_back(o);
          if (odom_.size() > 200) odom_.pop_front();
          cv_.notify_all();
        },
        bd::readerOptions());
    odom_peer_->bind(*odom_sub_);
    if (nc_.faults) {
      status_sub_ = part_.subscribe<berth_msgs::msg::ThrusterStatus>(
          "/thruster_status", bd::QosProfile::kDefault,
          [this](const berth_msgs::msg::ThrusterStatus& m, const auto&) { onStatus(m); }, bd::readerOptions());
    }
    if (!true_dock_) {
      det_sub_ = part_.subscribe<berth_msgs::msg::DockDetection>(
          "/dock/detection", bd::QosProfile::kDefault,
          [this](const berth_msgs::msg::DockDetection& d, const auto&) {
            det_peer_->touch();
            onDetection(d);
          },
          bd::readerOptions());
      det_peer_->bind(*det_sub_);
    } else {
      berth::DockSpec spec;
      spec.pose = *true_dock_;
      fixed_.valid = true;
      fixed_.dock = spec.pose;
      fixed_.entry = spec.entryPoint();
      for (const auto& w : spec.walls()) {
        const berth::Vec2 d{std::cos(w.yaw), std::sin(w.yaw)};
        fixed_.walls.push_back({w.pose().position() - 0.5 * w.length * d, w.pose().position() + 0.5 * w.length * d});
      }
    }
  }

  int run() {
    bd::logLine(kNode, "INFO",
                std::string("ready on domain ") + std::to_string(part_.domainId()) + ", profile " +
                    (controller_.config().profile == bm::Profile::kPaper ? "paper" : "berth") +
                    (true_dock_ ? ", TRUE DOCK POSE (test mode)" : "") + (nc_.lockstep ? ", lockstep" : ", real time"));
    diag_->start();
    while (!bd::ShutdownSignal::requested()) {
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
    bd::logLine(kNode, "INFO", "peak RSS " + fmt(ru.ru_maxrss / 1024.0, 1) + " MB");
    return 0;
  }

  ~MppiNode() {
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

 private:
  void onStatus(const berth_msgs::msg::ThrusterStatus& m) {
    StatusReport r;
    r.stamp = bd::fromTimeMsg(m.header().stamp());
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

  /// The health of the newest report stamped at least faults.report_delay before t.
  void updateHealth(double t) {
    if (!nc_.faults) return;
    std::optional<bm::ThrusterHealth> h;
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
    bd::logLine(kNode, h->anyFailed() ? "WARN" : "INFO",
                "thruster health at t = " + fmt(t, 2) + " s:" + (what.empty() ? std::string(" all healthy") : what) +
                    (h->anyFailed() ? " re-allocating to the others" : ""));
    controller_.setThrusterHealth(*h);
  }

  void onDetection(const berth_msgs::msg::DockDetection& d) {
    Detection det;
    det.stamp = bd::fromTimeMsg(d.header().stamp());
    det.estimate.valid = d.detected();
    if (d.detected()) {
      bool ok = finitePoint(d.center()) && finitePoint(d.entry()) && std::isfinite(d.orientation()) &&
                std::isfinite(d.age()) && d.age() >= 0.0 && std::isfinite(det.stamp);
      for (const auto& w : d.walls()) ok = ok && finitePoint(w.start()) && finitePoint(w.end());
      if (!ok) {
        bad_detection_.warn("rejected a DockDetection with a non-finite pose, entry, wall or age (stamp " +
                            fmt(det.stamp) + "); expected finite values in the map frame");
        return;  // the tracked estimate stays
      } else {
        det.estimate.dock = {d.center().x(), d.center().y(), berth::wrapAngle(d.orientation())};
        det.estimate.entry = {d.entry().x(), d.entry().y()};
        det.estimate.age = d.age();
        for (const auto& w : d.walls()) {
          det.estimate.walls.push_back({{w.start().x(), w.start().y()}, {w.end().x(), w.end().y()}});
        }
      }
    } else {
      // No dock recognised, but walls seen (e.g. one side wall from beside the dock): the
      // controller's explore behaviour looks around them.
      for (const auto& w : d.walls()) {
        if (!finitePoint(w.start()) || !finitePoint(w.end())) continue;
        det.estimate.observed_walls.push_back({{w.start().x(), w.start().y()}, {w.end().x(), w.end().y()}});
      }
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
      // Time went back: a new episode (simulator restarted).
      fresh_episode_ = true;
    }
    detection_ = det;
    cv_.notify_all();
  }

  // The detection to use at odometry time t (lockstep: waits for the scan at t).
  bm::DockEstimate estimateAt(double t) {
    if (true_dock_) return fixed_;
    std::unique_lock<std::mutex> l(m_);
    const bool scan_time =
        nc_.scan_period > 0 && std::abs(t - std::round(t / nc_.scan_period) * nc_.scan_period) < 1e-6;
    if (nc_.lockstep && scan_time) {
      const bool got = cv_.wait_for(l, std::chrono::milliseconds(static_cast<long>(nc_.detection_wait_s * 1000)),
                                    [&] { return detection_.stamp >= t - 1e-6 || bd::ShutdownSignal::requested(); });
      if (!got) missing_detection_.warn("no DockDetection for the scan at t = " + fmt(t, 2) + " s; using the last one");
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
      bd::logLine(kNode, stale ? "WARN" : "INFO",
                  stale ? "dock estimate stale at t = " + fmt(t, 2) + " s: age " + fmt(d.estimate.age, 2) +
                              " s > supervisor.max_estimate_age " +
                              fmt(controller_.config().supervisor.max_estimate_age, 1) + " s; holding position"
                        : "dock estimate fresh again at t = " + fmt(t, 2) + " s (age " + fmt(d.estimate.age, 2) + " s)");
    }
    return d.estimate;
  }

  void cycle(const nav_msgs::msg::Odometry& o) {
    const double t = bd::fromTimeMsg(o.header().stamp());
    const std::int64_t step = berth::controlStepOf(t, nc_.control_period);
    if (step < last_step_ || fresh_episode_) {
      controller_.reset();
      controller_.setThrusterHealth({});
      actual_ = {};
      {
        // The old episode's estimate must not carry over into the new one.
        std::lock_guard<std::mutex> l(m_);
        if (detection_.stamp > t + nc_.max_future_s) detection_ = {};
      }
      estimate_stale_ = false;
      bd::logLine(kNode, "INFO", "sim time went back to " + fmt(t, 2) + " s: new episode, controller reset");
      fresh_episode_ = false;
    } else if (step == last_step_) {
      return;
    }
    last_step_ = step;
    namespace C = berth_msgs::msg::ThrustCommand_Constants;
    using Gate = berth::mppi_node::EstopGate::Step;
    const Gate gate = estop_->at(t);
    if (gate == Gate::kStopped) {
      const berth::Thrusts zero{};
      model_.thrusters.updateActual(actual_, zero, nc_.control_period);  // the drives stop
      publishCommand(o, static_cast<std::uint64_t>(step), zero, C::MODE_IDLE, 0.0, 0.0);
      return;
    }
    if (gate == Gate::kResume) controller_.resume();
    const Pose2 pose = bd::fromPose(o.pose().pose());
    berth::VesselState s{pose.x, pose.y, pose.psi, o.twist().twist().linear().x(), o.twist().twist().linear().y(),
                      o.twist().twist().angular().z()};
    if (!std::isfinite(s.x) || !std::isfinite(s.y) || !std::isfinite(s.psi) || !std::isfinite(s.u) ||
        !std::isfinite(s.v) || !std::isfinite(s.r)) {
      bad_odom_.warn("odometry at t = " + fmt(t, 2) + " s has non-finite values; answering zero thrust");
      publishCommand(o, static_cast<std::uint64_t>(step), {}, C::MODE_IDLE, 0.0, 0.0);
      return;
    }
    const bm::DockEstimate est = estimateAt(t);
    updateHealth(t);
    const bm::ControlResult r = controller_.compute(s, actual_, est, static_cast<std::uint64_t>(step));
    model_.thrusters.updateActual(actual_, r.thrusts, nc_.control_period);
    const std::uint8_t mode = r.mode == bm::ControlMode::kDocking ? C::MODE_DOCKING
                              : r.mode == bm::ControlMode::kHold   ? C::MODE_HOLD
                                                                   : C::MODE_SEARCH;  // search or explore
    publishCommand(o, static_cast<std::uint64_t>(step), r.thrusts, mode, r.best_cost, r.compute_ms);
    publishViz(o, r);
    times_ms_.push_back(r.compute_ms);
    if (t >= next_timing_log_) {
      logTiming("t = " + fmt(t, 1) + " s, mode " + bm::toString(r.mode));
      next_timing_log_ = t + 10.0;
    }
  }

  void publishCommand(const nav_msgs::msg::Odometry& o, std::uint64_t step, const berth::Thrusts& f, std::uint8_t mode,
                      double cost, double ms) {
    berth_msgs::msg::ThrustCommand c;
    c.header().stamp(o.header().stamp());
    c.header().frame_id("base_link");
    c.step(step);
    c.thrust({f[0], f[1], f[2], f[3]});
    c.mode(mode);
    c.cost(std::isfinite(cost) ? cost : 0.0);
    c.compute_time_ms(static_cast<float>(ms));
    cmd_pub_->publish(c);
  }

  void publishViz(const nav_msgs::msg::Odometry& o, const bm::ControlResult& r) {
    if (path_pub_->matched() > 0) {
      nav_msgs::msg::Path path;
      path.header().stamp(o.header().stamp());
      path.header().frame_id("map");
      for (const auto& p : r.optimal_trajectory) {
        geometry_msgs::msg::PoseStamped ps;
        ps.header(path.header());
        ps.pose(bd::toPose(p));
        path.poses().push_back(ps);
      }
      path_pub_->publish(path);
    }
    if (rollout_pub_->matched() > 0 && !r.samples.empty()) {
      namespace M = visualization_msgs::msg::Marker_Constants;
      double lo = r.samples.front().cost, hi = lo;
      for (const auto& s : r.samples) {
        lo = std::min(lo, s.cost);
        hi = std::max(hi, s.cost);
      }
      visualization_msgs::msg::MarkerArray arr;
      const int n = std::min<int>(nc_.rollout_markers, static_cast<int>(r.samples.size()));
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
        m.color(bd::color(c, 1.0f - c, 0.2f, 0.6f));  // green: cheap, red: expensive
        m.lifetime().nanosec(500000000u);
        for (const auto& p : s.poses) m.points().push_back(bd::toPoint(p.position()));
        arr.markers().push_back(m);
      }
      rollout_pub_->publish(arr);
    }
  }

  void logTiming(const std::string& what) {
    if (times_ms_.empty()) return;
    std::vector<double> v = times_ms_;
    std::sort(v.begin(), v.end());
    const auto q = [&](double f) { return v[std::min(v.size() - 1, static_cast<std::size_t>(f * v.size()))]; };
    bd::logLine(kNode, "INFO",
                what + ": cycle time median " + fmt(q(0.5), 2) + " ms, p99 " + fmt(q(0.99), 2) + " ms over " +
                    std::to_string(v.size()) + " cycles");
  }

  bm::Controller controller_;
  berth::VesselModelConfig model_;
  NodeConfig nc_;
  std::optional<Pose2> true_dock_;
  bm::DockEstimate fixed_;
  bd::Participant part_;
  std::unique_ptr<bd::Publisher<berth_msgs::msg::ThrustCommand>> cmd_pub_;
  std::unique_ptr<bd::Publisher<nav_msgs::msg::Path>> path_pub_;
  std::unique_ptr<bd::Publisher<visualization_msgs::msg::MarkerArray>> rollout_pub_;
  std::unique_ptr<bd::Subscription<nav_msgs::msg::Odometry>> odom_sub_;
  std::unique_ptr<bd::Subscription<berth_msgs::msg::DockDetection>> det_sub_;
  std::unique_ptr<bd::Subscription<berth_msgs::msg::ThrusterStatus>> status_sub_;
  std::deque<StatusReport> status_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<nav_msgs::msg::Odometry> odom_;
  Detection detection_;
  bool fresh_episode_ = false;
  std::int64_t last_step_ = -1;
  berth::Thrusts actual_{};
  std::vector<double> times_ms_;
  double next_timing_log_ = 0.0;
  RateLimitedWarning bad_detection_, future_detection_, missing_detection_, bad_odom_, bad_status_, off_grid_detection_;
  double latest_odom_t_ = -1.0;
  bool estimate_stale_ = false;
  bd::PeerTopic* odom_peer_ = nullptr;
  bd::PeerTopic* det_peer_ = nullptr;
  std::unique_ptr<berth::mppi_node::EstopGate> estop_;  // reset in the destructor, before the diagnostics
  std::unique_ptr<bd::Diagnostics> diag_;  // last: stopped and destroyed before the endpoints
};

}  // namespace

int main(int argc, char** argv) {
  return berth::runComponent(
      argc, argv,
      {kNode, "Berth MPPI docking controller: sampled rollouts of the vessel model, multi-objective cost.", true},
      [](berth::cli::CommandLine& cl) {
        cl.addOption("--true-dock", "X,Y,THETA_DEG",
                     "TEST ONLY: use this dock pose instead of /dock/detection (no perception needed)");
      },
      [](berth::ComponentContext& ctx) {
        auto& p = ctx.params();
        bm::ControllerConfig cc = bm::controllerConfigFromParameters(p);
        berth::VesselModelConfig defaults;
        defaults.thrusters = berth::ThrusterLayout::vesselDefault();
        const berth::VesselModelConfig model = berth::vesselModelConfigFromParameters(p, "model.", defaults);
        const NodeConfig nc = nodeConfig(p);
        ctx.finishParameters();
        std::optional<Pose2> true_dock;
        if (auto d = ctx.commandLine().numbers("--true-dock", 3)) true_dock = Pose2{(*d)[0], (*d)[1], berth::degToRad((*d)[2])};
        bd::ShutdownSignal::install();
        MppiNode node(ctx.domainId(), cc, model, nc, true_dock);
        return node.run();
      });
}
