// DockTracker (stage 7): fuses successive detections in the WORLD frame. The dock is static: a
// Kalman filter on (x, y, theta) with a small random-walk process noise, measurement covariance
// from the template fit, a Mahalanobis gate against outliers. The estimate is kept through scans
// in which the dock is hidden; `age` says how old it is (the controller decides what is too old).
// `reinit_after_rejections` mutually consistent rejected measurements in a row, spanning at least
// `reinit_min_s`, restart the track (a wrong first lock cannot stick; a jump of the navigation
// solution shorter than that, which moves every world-frame measurement, does not move the dock). Walls and clearances are recomputed every update for the
// current vessel pose, also when nothing was measured.
//
// DockPerception runs DockDetector then DockTracker on each scan.
#pragma once

#include "berth/perception/detector.hpp"

#include <optional>

namespace berth::perception {

struct DockEstimate {
  bool detected = false;  ///< a dock estimate exists (possibly old: see age)
  bool measured = false;  ///< this update's measurement was accepted
  bool rejected = false;  ///< this update's measurement failed the gate
  Pose2 dock;             ///< world frame
  Vec2 entry = Vec2::Zero();
  std::array<DockWall, 3> walls{};
  DockTemplate tpl;  ///< the slip's size the walls and the entry point are drawn with
  double min_clearance = 0.0;
  double quality = 0.0;  ///< quality of the last accepted measurement
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  int num_points = 0;     ///< of this update's measurement (0 when none)
  int visible_walls = 0;  ///< of this update's measurement
  double age = 0.0;       ///< s since the last accepted measurement
  double processing_time_ms = 0.0;
  std::vector<Segment> observed_walls;  ///< this scan's wall lines (world), see DockMeasurement
  /// With a dock detected: other walls near the vessel (world), for the controller to keep off
  /// (the berth survey's other piers and boats; empty from the one-template detector).
  std::vector<Segment> obstacles;
  /// An alongside berth (the berth survey's): `dock` is its axis towards the quay, a berthed
  /// vessel's heading is dock.psi + 90° (berth_msgs DockDetection BERTH_ALONGSIDE).
  bool alongside = false;
};

class DockTracker {
 public:
  DockTracker(TrackerConfig config, DockTemplate tpl, Footprint footprint = {});

  /// `stamp` in s (monotonic); `measurement` nullopt or not detected = nothing seen this time.
  DockEstimate update(double stamp, const std::optional<DockMeasurement>& measurement, const Pose2& vessel_pose);
  void reset();
  bool initialised() const { return initialised_; }
  const Pose2& dock() const { return dock_; }
  const Eigen::Matrix3d& covariance() const { return P_; }
  /// The slip's size: the configured template, or with track_size the measured one.
  const DockTemplate& size() const { return tpl_; }

 private:
  void initialise(double stamp, const DockMeasurement& m);
  /// With track_size: the tracked size follows the accepted measurements' (DockMeasurement::tpl).
  void addSize(const DockMeasurement& m);
  /// Counts a measurement the gate rejected; true when the consistent rejections now restart the track.
  bool rejectRestarts(double stamp, const DockMeasurement& m, bool can_start);

  TrackerConfig config_;
  DockTemplate base_;  ///< the configured template
  DockTemplate tpl_;   ///< the size the estimate's walls and entry point are drawn with
  int size_count_ = 0;
  Footprint footprint_;
  bool initialised_ = false;
  Pose2 dock_;
  Eigen::Matrix3d P_ = Eigen::Matrix3d::Identity();
  double last_stamp_ = 0.0;
  double last_measured_stamp_ = 0.0;
  double quality_ = 0.0;
  int rejections_ = 0;
  double first_rejected_stamp_ = 0.0;  ///< of the run of consistent rejections
  Pose2 last_rejected_;
  Eigen::Matrix3d last_rejected_cov_ = Eigen::Matrix3d::Identity();
};

/// The navigation solution's own uncertainty at a scan (standard deviations of its white noise,
/// e.g. from nav_msgs/Odometry's pose covariance). A dock measured in the world frame carries it:
/// the vessel's position error moves the dock with it, its heading error swings the dock about
/// the vessel (the lever arm), so the tracker's gate must allow for it.
struct NavigationUncertainty {
  double sigma_xy = 0.0;   ///< m, per axis
  double sigma_psi = 0.0;  ///< rad
};

/// Adds the navigation uncertainty to a world-frame dock measurement's covariance of (x, y, theta):
/// sigma_xy^2 diag(1, 1, 0) + sigma_psi^2 J J^T with J = (-(y_d - y_v), x_d - x_v, 1).
void addNavigationCovariance(DockMeasurement& m, const Pose2& vessel, const NavigationUncertainty& nav);

class DockPerception {
 public:
  explicit DockPerception(DetectorConfig config = {});

  /// A non-finite stamp or vessel pose gives a not-detected answer and leaves the track as it is
  /// (the node rejects such odometry before it gets here). `nav`: the vessel pose's uncertainty,
  /// added to the measurement before the tracker gates it (zero: the detector's covariance alone).
  DockEstimate process(double stamp, const ScanView& scan, const Pose2& vessel_pose_world,
                       const NavigationUncertainty& nav = {});
  /// The detector's raw result of the last process() call.
  const DockMeasurement& lastMeasurement() const { return last_; }
  DockDetector& detector() { return detector_; }
  DockTracker& tracker() { return tracker_; }

 private:
  DockDetector detector_;
  DockTracker tracker_;
  DockMeasurement last_;
};

}  // namespace berth::perception
