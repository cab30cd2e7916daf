// DockDetector: one LiDAR scan -> one measurement of the U-shaped berth (section V, improved).
//
//   scan -> points (vessel frame) -> DBSCAN -> dock-sized clusters, merged across small gaps
//   -> per candidate: GMM walls (2-3 by BIC) -> RANSAC line per wall -> Huber refinement
//   -> pose hypotheses from wall pairs (parallel pair at 2w: both directions; perpendicular pair:
//      either arm the back wall) -> each scored on ALL scan points near the template plus free
//      space (a ray that passes through a predicted wall counts against it)
//   -> the best refined by the robust template fit (Ceres) with covariance
//   -> walls, clearances, entry point, quality; all transformed to the world frame with the
//      odometry pose of the scan (eq. 17-18).
// A detection needs >= 2 walls with points; a one-wall view, a tie between hypotheses (the 180°
// ambiguity unresolved) or a poor fit gives low quality and detected = false.
// Deterministic: every random choice is seeded from DetectorConfig::seed. Not thread-safe (reuses
// buffers); use one detector per thread.
// Each step is a function of detector_stages.hpp, tested alone; detect() calls them in order.
#pragma once

#include "berth/core/geometry.hpp"
#include "berth/perception/clustering.hpp"
#include "berth/perception/dock_model.hpp"
#include "berth/perception/scan.hpp"
#include "berth/perception/wall_fit.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>
#include <numbers>
#include <vector>

namespace berth::params {
class Parameters;
}

namespace berth::perception {

struct TrackerConfig {
  double process_noise_xy = 0.01;      ///< random-walk density of the dock position (m/sqrt(s))
  double process_noise_theta = 0.002;  ///< of its orientation (rad/sqrt(s))
  double gate_chi2 = 16.27;            ///< Mahalanobis gate (chi^2, 3 dof, 99.9 %)
  int reinit_after_rejections = 5;     ///< consistent rejected measurements in a row that restart the track
  double reinit_min_s = 3.0;           ///< ... and the time they must span (s): a shorter disagreement is a
                                       ///< navigation glitch (a multipath jump), the dock does not move
  double min_quality = 0.3;            ///< measurements below this quality are ignored
  /// Set with template.estimate_size: a track starts only from a measurement that measured the
  /// slip's size (DockMeasurement::size_measured), and the walls and the entry point are drawn at
  /// the mean size of those.
  bool track_size = false;
};

struct DetectorConfig {
  // scan
  double max_range = 40.0;  ///< returns beyond are dropped (the paper's code: 40 m)
  Pose2 mount;              ///< LiDAR pose in the vessel frame
  // clustering and candidates
  DbscanConfig dbscan;
  int min_cluster_points = 20;
  double max_dock_extent = 8.0;  ///< bounding-box diagonal above which a cluster is not the dock (m)
  double merge_gap = 1.5;        ///< clusters closer than this are tried as one dock (m)
  // walls
  GmmConfig gmm;
  int gmm_max_points = 80;  ///< the GMM is fitted to at most this many points (evenly strided)
  RansacConfig ransac;
  double line_loss_scale = 0.1;  ///< Huber scale of the line refinement (m)
  int line_max_points = 40;
  double parallel_tolerance = 0.17;  ///< rad (~10°) for parallel / perpendicular wall pairs
  double width_tolerance = 0.6;      ///< |separation - 2w| allowed for the side-wall pair (m)
  // template fit and decision
  DockTemplate dock;
  TemplateFitConfig fit;
  /// Size search (template.estimate_size; issue #14, berths of any size): hypotheses also from
  /// wall pairs of any separation and walls of any length within `size`, each ranked and refined
  /// with its own size, the best fitted with its width and length free.
  bool estimate_size = false;
  SizeBounds size;
  double fit_gate = 0.5;          ///< points within this of the template take part in the fit (m)
  double inlier_threshold = 0.25; ///< |residual| of a supporting point (m)
  int max_fit_points = 300;
  int min_wall_points = 15;     ///< a wall counts as seen with this many inliers ...
  double min_wall_extent = 0.8; ///< ... spread over this length (m)
  double free_space_margin = 0.5;  ///< a ray this much longer than a predicted wall passed through it (m)
  double min_quality = 0.3;        ///< below: detected = false
  Footprint footprint;             ///< hull for the clearances
  std::uint64_t seed = 1;
  TrackerConfig tracker;
  /// The angular resolution (rad) that the point counts above (dbscan.min_points,
  /// min_cluster_points, min_wall_points) are given for: the paper's 0.1°. A sparser scan sees a
  /// wall with proportionally fewer points, so its counts are scaled down by the ratio
  /// (forScanResolution); 0 turns the scaling off.
  double reference_resolution = 0.1 * std::numbers::pi / 180.0;
};

/// `c` for a scan of `angle_increment` (rad): the point counts scaled by
/// reference_resolution / |angle_increment| where that is below 1 (a sparser scan than the
/// reference), with floors of 3 (dbscan.min_points), 8 (min_cluster_points) and 5
/// (min_wall_points); unchanged for a scan as dense as the reference or denser.
DetectorConfig forScanResolution(const DetectorConfig& c, double angle_increment);

/// Reads every key (detector.*, template.*, tracker.*) with its range and description; throws
/// params::ParameterError on a bad value. Does not call finalize().
DetectorConfig detectorConfigFromParameters(params::Parameters& p);

struct DockWall {
  WallRole role = WallRole::Left;
  Segment segment;          ///< centre line, world frame (template at the estimated pose)
  double clearance = 0.0;   ///< min distance hull corner -> wall face (segment minus t/2), m
  int num_points = 0;       ///< scan points assigned to this wall (0: not seen)
  bool visible = false;     ///< seen well enough to count towards visible_walls
};

struct DockMeasurement {
  bool detected = false;
  Pose2 dock;                 ///< centre and berthed heading, world frame
  Vec2 entry = Vec2::Zero();  ///< world frame
  std::array<DockWall, 3> walls{};  ///< indexed by WallRole
  double min_clearance = 0.0;
  double quality = 0.0;  ///< [0, 1]
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  ///< of (x, y, theta), world frame
  DockTemplate tpl;       ///< the slip's size as measured (the configured one without the size search)
  /// The size search saw the whole slip: both side walls and the back (width) and an open end
  /// (length). A corner alone leaves the size, and which wall is the back, open.
  bool size_measured = false;
  /// The caller matched it to the track already, by geometry (BerthPerception's quay face near the
  /// tracked quay line): the tracker takes it without its Mahalanobis gate.
  bool associated = false;
  int num_points = 0;     ///< points supporting the template
  int visible_walls = 0;
  double processing_time_ms = 0.0;
  /// Every wall line found in a dock-sized cluster (world frame), whether or not a dock was
  /// recognised: with one wall in view the controller explores around its ends.
  std::vector<Segment> observed_walls;
  // diagnostics
  int scan_points = 0;
  int clusters = 0;
  int hypotheses = 0;
  double fit_rms = 0.0;
};

/// Walls and clearances of a dock at `dock` (world) for a vessel at `vessel` (world).
std::array<DockWall, 3> dockWalls(const DockTemplate& tpl, const Pose2& dock, const Pose2& vessel,
                                  const Footprint& footprint, double* min_clearance);

class DockDetector {
 public:
  explicit DockDetector(DetectorConfig config = {});
  ~DockDetector();
  DockDetector(DockDetector&&) noexcept;
  DockDetector& operator=(DockDetector&&) noexcept;

  /// `vessel_pose_world`: odometry pose at the scan's time; identity gives vessel-frame output.
  DockMeasurement detect(const ScanView& scan, const Pose2& vessel_pose_world);

  const DetectorConfig& config() const { return config_; }
  /// The points of the last scan (vessel frame), for visualisation and tests.
  const ScanPoints& lastPoints() const;

 private:
  struct Work;
  DetectorConfig config_;
  DetectorConfig resolved_;                ///< config_ for the last scan's angular resolution
  double resolved_increment_ = 0.0;        ///< the angle_increment resolved_ is for (0: none yet)
  std::unique_ptr<Work> work_;
};

}  // namespace berth::perception
