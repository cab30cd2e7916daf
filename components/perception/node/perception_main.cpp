// berth_perception: the perception component. Wires berth_perception_lib to DDS: subscribes
// /scan and /odom; publishes /dock/detection — one answer per scan, also when nothing was
// detected (the simulator's lockstep waits for it) — and /dock/markers for rviz2.
//
// Each scan is processed with the odometry pose at the scan's stamp (interpolated between the
// two odometry samples around it; the component waits up to odom_wait_s for the odometry that
// covers the stamp). Malformed scans (wrong length, non-finite angles) are answered with a
// not-detected sample and a rate-limited warning, never processed.
#include "berth/core/component.hpp"
#include "berth/common/conversions.hpp"
#include "berth/common/dds.hpp"
#include "berth/common/diagnostics.hpp"
#include "berth/perception/tracker.hpp"
#include "berth_topics.hpp"

#include <cmath>
#include <limits>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>

namespace bd = berth::dds;
namespace bp = berth::perception;
using berth::Pose2;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kNode = "berth_perception";

struct NodeConfig {
  double odom_wait_s = 0.5;
  int expected_rays = 0;
  double odom_buffer_s = 5.0;
  double max_future_s = 1.0;
  double diag_stale_s = 2.0;
  int scan_queue = 1;
  bool odometry_covariance = true;
};

NodeConfig nodeConfig(berth::params::Parameters& p) {
  NodeConfig c;
  c.odom_wait_s = p.declareDouble("node.odom_wait_s", 0.5, 0.0, 10.0,
                                  "wall time to wait for odometry covering a scan's stamp (s)");
  c.expected_rays = static_cast<int>(p.declareInt("node.expected_rays", 0, 0, 1000000,
                                                  "rays a scan must have (0: any number; the geometry is "
                                                  "taken from each LaserScan)"));
  c.odom_buffer_s = p.declareDouble("node.odom_buffer_s", 5.0, 0.1, 600.0, "odometry history kept (s)");
  c.max_future_s = p.declareDouble("node.max_future_s", 1.0, 0.0, 3600.0,
                                   "scans stamped this far after the newest odometry are dropped (s)");
  c.scan_queue = static_cast<int>(p.declareInt(
      "node.scan_queue", 1, 1, 1000,
      "scans kept waiting their turn: 1 answers only the newest (live: a late answer is worth nothing); more "
      "answers every scan in order while no more than this many wait (replaying a bag)"));
  c.diag_stale_s = p.declareDouble("diagnostics.stale_after_s", 2.0, 0.05, 600.0,
                                   "/diagnostics: a peer topic without a sample this long (wall s) is WARN");
  c.odometry_covariance = p.declareBool("node.odometry_covariance", true,
                                        "add the odometry's pose covariance (its white noise) to each world-frame "
                                        "dock measurement before the tracker gates it");
  return c;
}

using berth::RateLimitedWarning;

std::string fmt(double v, int prec = 4) { return berth::formatFixed(v, prec); }

struct OdomSample {
  double t;
  Pose2 pose;
  bp::NavigationUncertainty nav;  ///< from the sample's pose covariance
};

/// The white-noise standard deviations in an Odometry's pose covariance (x, y, yaw). Variances at
/// or below 1e-6 (the floor drivers, and berth_sim without noise, write for "exact") and
/// non-finite ones count as zero.
bp::NavigationUncertainty navigationUncertainty(const nav_msgs::msg::Odometry& o) {
  const auto& c = o.pose().covariance();
  auto sd = [](double var) { return std::isfinite(var) && var > 1e-6 ? std::sqrt(var) : 0.0; };
  return {std::sqrt(0.5 * (sd(c[0]) * sd(c[0]) + sd(c[7]) * sd(c[7]))), sd(c[35])};
}

class PerceptionNode {
 public:
  PerceptionNode(int domain, bp::DetectorConfig dc, bp::BerthMapConfig bc, NodeConfig nc, std::string out_dir)
      : perception_(dc), dc_(dc), bc_(std::move(bc)), nc_(nc), out_dir_(std::move(out_dir)), part_(domain, kNode) {
    if (bc_.enabled) {  // berths.survey: every berth in view, the chosen one on /dock/detection
      berths_ = std::make_unique<bp::BerthPerception>(dc_, bc_);
      berth_topics_ = std::make_unique<berth::perception_node::BerthTopics>(part_);
    }
    diag_ = std::make_unique<bd::Diagnostics>(part_);
    scan_peer_ = diag_->addPeer("/scan", nc_.diag_stale_s);
    odom_peer_ = diag_->addPeer("/odom", nc_.diag_stale_s);
    // /dock/detection offers a 1 s (wall) deadline, so a real-time controller may request one;
    // the perception itself runs the same in lockstep and real time and requests none.
    det_pub_ = part_.publisher<berth_msgs::msg::DockDetection>("/dock/detection", bd::QosProfile::kDefault,
                                                              bd::writerOptions(bd::seconds(1.0)));
    marker_pub_ = part_.publisher<visualization_msgs::msg::MarkerArray>("/dock/markers", bd::QosProfile::kDefault,
                                                                       bd::writerOptions());
    odom_sub_ = part_.subscribe<nav_msgs::msg::Odometry>(
        "/odom", bd::QosProfile::kDefault, [this](const nav_msgs::msg::Odometry& o, const auto&) {
          odom_peer_->touch();
          const Pose2 p = bd::fromPose(o.pose().pose());
          const double t = bd::fromTimeMsg(o.header().stamp());
          if (!p.finite() || !std::isfinite(t)) {
            odom_warning_.warn("ignored an Odometry sample with a non-finite pose or stamp");
            return;
          }
          std::lock_guard<std::mutex> l(m_);
          if (t < last_odom_t_) {  // time went back: a new episode
            odom_.clear();
            ++odom_epoch_;
          }
          last_odom_t_ = t;
          odom_.push_back({t, p, nc_.odometry_covariance ? navigationUncertainty(o) : bp::NavigationUncertainty{}});
          while (!odom_.empty() && odom_.front().t < t - nc_.odom_buffer_s) odom_.pop_front();
          cv_.notify_all();
        });
    scan_sub_ = part_.subscribe<sensor_msgs::msg::LaserScan>(
        "/scan", bd::QosProfile::kSensorData, [this](const sensor_msgs::msg::LaserScan& s, const auto&) {
          scan_peer_->touch();
          std::lock_guard<std::mutex> l(m_);
          ++scans_received_;
          pending_.push_back(s);
          if (pending_.size() > static_cast<std::size_t>(nc_.scan_queue)) {
            pending_.pop_front();
            ++scans_superseded_;
          }
          cv_.notify_all();
        });
    scan_peer_->bind(*scan_sub_);
    odom_peer_->bind(*odom_sub_);
    diag_->start();
    if (!out_dir_.empty()) {
      std::filesystem::create_directories(out_dir_);
      csv_.open(out_dir_ + "/detections.csv");
      csv_ << "time,detected,measured,center_x,center_y,theta,entry_x,entry_y,quality,visible_walls,num_points,"
              "min_clearance,age,time_ms";
      for (int k = 0; k < 3; ++k) csv_ << ",wall" << k << "_x0,wall" << k << "_y0,wall" << k << "_x1,wall" << k << "_y1";
      csv_ << "\n";
    }
  }

  int run() {
    bd::logLine(kNode, "INFO", "ready on domain " + std::to_string(part_.domainId()));
    while (!bd::ShutdownSignal::requested()) {
      std::optional<sensor_msgs::msg::LaserScan> scan;
      {
        std::unique_lock<std::mutex> l(m_);
        cv_.wait_for(l, std::chrono::milliseconds(50), [&] { return !pending_.empty(); });
        if (pending_.empty()) continue;
        scan = std::move(pending_.front());
        pending_.pop_front();
      }
      handle(*scan);
    }
    std::lock_guard<std::mutex> l(m_);
    bd::logLine(kNode, "INFO", "scans: " + std::to_string(scans_received_) + " received, " +
                                   std::to_string(scans_superseded_) +
                                   " superseded by newer ones before their turn (node.scan_queue " + std::to_string(nc_.scan_queue) + ")");
    return 0;
  }

  ~PerceptionNode() {
    // The readers' callbacks run on DDS threads and use other members (the diagnostics' peer
    // entries, queues): they go first, after the diagnostics' thread, which reads their match
    // state. Declaration order alone destroyed the diagnostics before the readers (ASan: a
    // heap-use-after-free when a sample arrived during shutdown).
    if (diag_) diag_->stop();
    odom_sub_.reset();
    scan_sub_.reset();
  }

 private:
  // Odometry pose at stamp t: interpolated, waiting briefly for a sample at or after t.
  std::optional<Pose2> poseAt(double t) {
    std::unique_lock<std::mutex> l(m_);
    cv_.wait_for(l, std::chrono::milliseconds(static_cast<long>(nc_.odom_wait_s * 1000)), [&] {
      return odom_epoch_ >= scan_epoch_ && !odom_.empty() && odom_.back().t >= t - 1e-9;
    });
    if (odom_.empty() || odom_epoch_ < scan_epoch_) return std::nullopt;
    pose_nav_ = odom_.back().nav;  // the newest sample's (the noise is stationary)
    if (odom_.back().t <= t) return odom_.back().pose;  // newest is older: hold it
    if (odom_.front().t >= t) return odom_.front().pose;
    for (std::size_t i = 1; i < odom_.size(); ++i) {
      if (odom_[i].t >= t) {
        const auto& a = odom_[i - 1];
        const auto& b = odom_[i];
        const double w = (b.t - a.t) > 0 ? (t - a.t) / (b.t - a.t) : 1.0;
        return Pose2{a.pose.x + w * (b.pose.x - a.pose.x), a.pose.y + w * (b.pose.y - a.pose.y),
                     berth::wrapAngle(a.pose.psi + w * berth::wrapAngle(b.pose.psi - a.pose.psi))};
      }
    }
    return odom_.back().pose;
  }

  std::optional<std::string> validate(const sensor_msgs::msg::LaserScan& s) const {
    if (nc_.expected_rays > 0 && static_cast<int>(s.ranges().size()) != nc_.expected_rays) {
      return "scan with " + std::to_string(s.ranges().size()) + " ranges: expected " +
             std::to_string(nc_.expected_rays) + " (node.expected_rays)";
    }
    if (!(s.angle_increment() > 0.0f)) {
      return "scan with angle_increment " + fmt(s.angle_increment()) + ": expected a finite value > 0";
    }
    bp::ScanView view;
    view.angle_min = s.angle_min();
    view.angle_increment = s.angle_increment();
    view.count = s.ranges().size();
    if (auto problem = bp::scanGeometryProblem(view)) return "scan with " + *problem;
    if (!std::isfinite(s.range_max()) || s.range_max() <= 0.0f) {
      return "scan with range_max " + fmt(s.range_max()) + ": expected a finite value > 0";
    }
    return std::nullopt;
  }

  /// The answer to scan s before it is looked at: its stamp, nothing detected.
  static berth_msgs::msg::DockDetection answerTo(const sensor_msgs::msg::LaserScan& s) {
    berth_msgs::msg::DockDetection msg;
    msg.header().stamp(s.header().stamp());
    msg.header().frame_id("map");
    msg.min_clearance(std::numeric_limits<double>::infinity());
    return msg;
  }

  /// Whether scan s, stamped t, goes on to the detector. One stamped in the future of the
  /// odometry is dropped unanswered (its stamp would release the simulator's lockstep wait for
  /// scans not yet taken) and does not move last_stamp_. Before the first odometry (another
  /// topic: it may come just after) it waits as poseAt does; without any, the scan's stamp cannot
  /// be judged: it is answered (not detected) and does not become the newest stamp either. A
  /// future-stamped one that did made the next true scan look like a new episode whose odometry
  /// never came, and every later scan went unanswered.
  bool admit(const sensor_msgs::msg::LaserScan& s, double t) {
    bool no_odometry = false;
    {
      std::unique_lock<std::mutex> l(m_);
      cv_.wait_for(l, std::chrono::milliseconds(static_cast<long>(nc_.odom_wait_s * 1000)), [&] { return !odom_.empty(); });
      if (!odom_.empty() && t > odom_.back().t + nc_.max_future_s) {
        future_scan_warning_.warn("dropped a scan stamped t = " + fmt(t, 2) + " s, after the newest odometry at t = " +
                           fmt(odom_.back().t, 2) + " s (more than node.max_future_s)");
        return false;
      }
      no_odometry = odom_.empty();
    }
    if (no_odometry) {
      odom_warning_.warn("no odometry yet for the scan at t = " + fmt(t, 2) + " s; answering not detected");
      det_pub_->publish(answerTo(s));
      return false;
    }
    return true;
  }

  void handle(const sensor_msgs::msg::LaserScan& s) {
    const double t = bd::fromTimeMsg(s.header().stamp());
    if (auto err = validate(s)) {  // answered, and its stamp not taken: a malformed scan is no clock
      // One rate limit per kind of defect, so each kind is reported.
      (err->find("ranges: expected") != std::string::npos ? length_warning_ : scan_warning_).warn("rejected " + *err);
      det_pub_->publish(answerTo(s));
      return;
    }
    if (!admit(s, t)) return;
    if (t < last_stamp_) {
      perception_ = bp::DockPerception(dc_);  // sim time went back: a new episode, forget the old dock
      if (berths_) berths_ = std::make_unique<bp::BerthPerception>(dc_, bc_);
      {
        // The odometry must go back too before this scan gets a pose: the old episode's last
        // samples may still be on their way (another topic, another reader) and would pass for
        // the pose at the new scan's stamp (poseAt waits for the odometry's epoch).
        std::lock_guard<std::mutex> l(m_);
        ++scan_epoch_;
      }
      bd::logLine(kNode, "INFO", "scan time went back (" + fmt(t, 2) + " s < " + fmt(last_stamp_, 2) +
                                     " s): new episode, tracker reset");
    }
    last_stamp_ = t;
    berth_msgs::msg::DockDetection msg = answerTo(s);
    const auto pose = poseAt(t);
    if (!pose) {
      odom_warning_.warn("no odometry yet for the scan at t = " + fmt(t, 2) + " s; answering not detected");
      det_pub_->publish(msg);
      return;
    }
    bp::ScanView view;
    view.angle_min = s.angle_min();
    view.angle_increment = s.angle_increment();
    view.range_min = s.range_min();
    view.range_max = s.range_max();
    view.ranges = s.ranges().data();
    view.count = s.ranges().size();
    if (auto rule = berth_topics_ ? berth_topics_->takeRule() : std::nullopt) berths_->chooser().setRule(*rule);
    const bp::DockEstimate e =
        berths_ ? berths_->process(t, view, *pose, pose_nav_).target : perception_.process(t, view, *pose, pose_nav_);
    berth::perception_node::fillDetection(msg, e);
    if (berths_) {  // the choice and its reason ride with the detection (the simulator's /episode)
      const auto& ch = berths_->chooser();
      msg.berth_id(ch.chosen() ? "B" + std::to_string(ch.chosen()) : std::string());
      msg.target_reason(ch.reason());
    }
    det_pub_->publish(msg);
    if (berth_topics_) {
      berth_topics_->publish(s.header().stamp(), *berths_);
      const auto& ch = berths_->chooser();
      if (ch.changed() || ch.reasonChanged()) {  // /diagnostics says which berth and why (WARN: one was left)
        const bool left = ch.reason().find(" is ") != std::string::npos;
        diag_->setStatus("berth", left ? bd::diag_level::kWarn : bd::diag_level::kOk,
                         (ch.chosen() ? "target B" + std::to_string(ch.chosen()) + ": " : std::string("no target: ")) + ch.reason(),
                         {{"target", ch.chosen() ? "B" + std::to_string(ch.chosen()) : ""}, {"rule", ch.rule()}});
      }
    }
    marker_pub_->publish(berth::perception_node::dockMarkers(msg, e));
    writeCsv(t, e);
  }

  void writeCsv(double t, const bp::DockEstimate& e) {
    if (!csv_.is_open()) return;
    csv_ << fmt(t, 3) << "," << (e.detected ? 1 : 0) << "," << (e.measured ? 1 : 0) << "," << fmt(e.dock.x) << ","
         << fmt(e.dock.y) << "," << fmt(e.dock.psi, 6) << "," << fmt(e.entry.x()) << "," << fmt(e.entry.y()) << ","
         << fmt(e.quality, 3) << "," << e.visible_walls << "," << e.num_points << "," << fmt(e.min_clearance) << ","
         << fmt(e.age, 2) << "," << fmt(e.processing_time_ms, 3);
    for (const auto& w : e.walls) {
      csv_ << "," << fmt(w.segment.a.x()) << "," << fmt(w.segment.a.y()) << "," << fmt(w.segment.b.x()) << ","
           << fmt(w.segment.b.y());
    }
    csv_ << "\n";
    csv_.flush();
  }

  bp::DockPerception perception_;
  bp::DetectorConfig dc_;
  bp::BerthMapConfig bc_;
  std::unique_ptr<bp::BerthPerception> berths_;  ///< with berths.survey
  NodeConfig nc_;
  std::string out_dir_;
  bd::Participant part_;
  std::unique_ptr<bd::Publisher<berth_msgs::msg::DockDetection>> det_pub_;
  std::unique_ptr<bd::Publisher<visualization_msgs::msg::MarkerArray>> marker_pub_;
  std::unique_ptr<bd::Subscription<nav_msgs::msg::Odometry>> odom_sub_;
  bp::NavigationUncertainty pose_nav_;  ///< of the pose poseAt() last gave
  std::unique_ptr<bd::Subscription<sensor_msgs::msg::LaserScan>> scan_sub_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<OdomSample> odom_;
  std::deque<sensor_msgs::msg::LaserScan> pending_;  ///< oldest first, at most node.scan_queue
  std::uint64_t scans_received_ = 0, scans_superseded_ = 0;  ///< under m_
  double last_stamp_ = -1e300;
  // Episodes (sim time going back) as the odometry and the scans have seen them: a scan of
  // episode k is paired only with odometry of episode k.
  double last_odom_t_ = -1e300;
  std::uint64_t odom_epoch_ = 0, scan_epoch_ = 0;
  RateLimitedWarning scan_warning_, length_warning_, future_scan_warning_, odom_warning_;
  std::ofstream csv_;
  bd::PeerTopic* scan_peer_ = nullptr;
  bd::PeerTopic* odom_peer_ = nullptr;
  std::unique_ptr<berth::perception_node::BerthTopics> berth_topics_;
  std::unique_ptr<bd::Diagnostics> diag_;  // last: stopped and destroyed before the endpoints
};

}  // namespace

int main(int argc, char** argv) {
  return berth::runComponent(
      argc, argv,
      {kNode, "Berth perception: LiDAR scan -> DBSCAN -> GMM -> RANSAC -> Ceres template fit -> tracked dock.", true},
      [](berth::cli::CommandLine& cl) { cl.addOption("--out", "DIR", "also write DIR/detections.csv"); },
      [](berth::ComponentContext& ctx) {
        auto& p = ctx.params();
        bp::DetectorConfig dc = bp::detectorConfigFromParameters(p);
        bp::BerthMapConfig bc = bp::berthMapConfigFromParameters(p, dc);
        const NodeConfig nc = nodeConfig(p);
        ctx.finishParameters();
        bd::ShutdownSignal::install();
        PerceptionNode node(ctx.domainId(), dc, bc, nc, ctx.commandLine().value("--out").value_or(""));
        return node.run();
      });
}
