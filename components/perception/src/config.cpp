#include "berth/core/parameters.hpp"
#include "berth/perception/detector.hpp"

#include <numbers>

namespace berth::perception {
namespace {

// Each fills its part of the config, declaring the keys in the order --help lists them.

/// detector.*: the scan, the clustering and the candidate clusters.
void declareScanAndClusters(params::Parameters& p, DetectorConfig& c) {
  c.max_range = p.declareDouble("detector.max_range", c.max_range, 0.1, 1000.0, "returns beyond are dropped (m)");
  const auto mount = p.declareDoubleList("detector.mount", {0.0, 0.0, 0.0}, 3, -100.0, 100.0,
                                         "LiDAR pose in the vessel frame [x m, y m, yaw RAD]");
  c.mount = {mount[0], mount[1], wrapAngle(mount[2])};
  c.dbscan.eps = p.declareDouble("detector.dbscan.eps", c.dbscan.eps, 0.01, 10.0, "DBSCAN neighbourhood radius (m)");
  c.dbscan.min_points = static_cast<int>(p.declareInt("detector.dbscan.min_points", c.dbscan.min_points, 1, 10000,
                                                      "DBSCAN neighbours (self included) of a core point"));
  c.dbscan.search = p.declareString("detector.dbscan.search", "grid", {"grid", "kdtree"},
                                    "neighbour search: grid (fast, exact) or kdtree (PCL, reference)") == "kdtree"
                        ? NeighbourSearch::KdTree
                        : NeighbourSearch::Grid;
  c.min_cluster_points = static_cast<int>(
      p.declareInt("detector.min_cluster_points", c.min_cluster_points, 1, 100000, "smallest cluster tried as the dock"));
  c.reference_resolution =
      p.declareDouble("detector.reference_resolution_deg", c.reference_resolution * 180.0 / std::numbers::pi, 0.0, 10.0,
                      "angular resolution the point counts (dbscan.min_points, min_cluster_points, "
                      "min_wall_points) are given for; sparser scans scale them down (deg, 0: off)") *
      std::numbers::pi / 180.0;
  c.max_dock_extent = p.declareDouble("detector.max_dock_extent", c.max_dock_extent, 0.5, 100.0,
                                      "clusters with a longer bounding-box diagonal are not the dock (m)");
  c.merge_gap = p.declareDouble("detector.merge_gap", c.merge_gap, 0.0, 20.0,
                                "clusters closer than this are also tried as one dock (m)");
}

/// detector.*: the GMM, RANSAC and line fits of the walls and their pairing.
void declareWallFits(params::Parameters& p, DetectorConfig& c) {
  c.gmm.max_iterations = static_cast<int>(p.declareInt("detector.gmm.max_iterations", c.gmm.max_iterations, 1, 10000,
                                                       "EM iterations at most"));
  c.gmm.tolerance = p.declareDouble("detector.gmm.tolerance", c.gmm.tolerance, 0.0, 1.0,
                                    "EM stops when the log-likelihood per point improves less");
  c.gmm_max_points = static_cast<int>(
      p.declareInt("detector.gmm.max_points", c.gmm_max_points, 10, 100000, "points the GMM is fitted to, at most"));
  c.ransac.threshold = p.declareDouble("detector.ransac.threshold", c.ransac.threshold, 0.001, 5.0,
                                       "RANSAC inlier distance (m)");
  c.ransac.max_iterations = static_cast<int>(
      p.declareInt("detector.ransac.max_iterations", c.ransac.max_iterations, 1, 100000, "RANSAC iterations at most"));
  c.line_loss_scale = p.declareDouble("detector.line_loss_scale", c.line_loss_scale, 0.001, 5.0,
                                      "Huber scale of the wall line refinement (m)");
  c.line_max_points = static_cast<int>(
      p.declareInt("detector.line_max_points", c.line_max_points, 3, 100000, "points per line refinement, at most"));
  c.parallel_tolerance = degToRad(p.declareDouble("detector.parallel_tolerance_deg", radToDeg(c.parallel_tolerance),
                                                  0.1, 45.0, "angle tolerance of parallel/perpendicular walls (deg)"));
  c.width_tolerance = p.declareDouble("detector.width_tolerance", c.width_tolerance, 0.0, 10.0,
                                      "allowed |side-wall separation - 2 half_width| (m)");
}

/// detector.*: the template fit, the decision and the seed.
void declareTemplateFitAndDecision(params::Parameters& p, DetectorConfig& c) {
  c.fit_gate = p.declareDouble("detector.fit_gate", c.fit_gate, 0.01, 5.0,
                               "points this close to the template take part in the pose fit (m)");
  c.inlier_threshold = p.declareDouble("detector.inlier_threshold", c.inlier_threshold, 0.01, 5.0,
                                       "|residual| of a point that supports the template (m)");
  c.max_fit_points = static_cast<int>(
      p.declareInt("detector.max_fit_points", c.max_fit_points, 10, 100000, "points in the template fit, at most"));
  c.min_wall_points = static_cast<int>(
      p.declareInt("detector.min_wall_points", c.min_wall_points, 2, 100000, "inliers that make a wall seen"));
  c.min_wall_extent = p.declareDouble("detector.min_wall_extent", c.min_wall_extent, 0.0, 100.0,
                                      "length the inliers of a seen wall must span (m)");
  c.free_space_margin = p.declareDouble("detector.free_space_margin", c.free_space_margin, 0.01, 10.0,
                                        "a ray this much longer than a predicted wall passed through it (m)");
  c.min_quality = p.declareDouble("detector.min_quality", c.min_quality, 0.0, 1.0, "detections below are reported as not detected");
  c.footprint.length = p.declareDouble("detector.footprint.length", c.footprint.length, 0.01, 100.0, "hull length for the clearances (m)");
  c.footprint.beam = p.declareDouble("detector.footprint.beam", c.footprint.beam, 0.01, 100.0, "hull beam for the clearances (m)");
  c.seed = static_cast<std::uint64_t>(p.declareInt("detector.seed", 1, 0, (1LL << 62), "seed of GMM and RANSAC sampling"));
  c.gmm.seed = c.seed;
  c.ransac.seed = c.seed;
}

/// template.*: the berth template and its fit.
void declareTemplate(params::Parameters& p, DetectorConfig& c) {
  c.dock.side_length = p.declareDouble("template.side_length", c.dock.side_length, 0.1, 100.0, "side wall length L (m)");
  c.dock.half_width = p.declareDouble("template.half_width", c.dock.half_width, 0.1, 50.0,
                                      "berth axis to side-wall centre line w (m)");
  c.dock.back_offset = p.declareDouble("template.back_offset", c.dock.back_offset, 0.0, 100.0,
                                       "centre to back-wall centre line b (m)");
  c.dock.wall_thickness = p.declareDouble("template.wall_thickness", c.dock.wall_thickness, 0.0, 10.0, "wall thickness t (m)");
  c.dock.entry_distance = p.declareDouble("template.entry_distance", c.dock.entry_distance, 0.0, 100.0,
                                          "entry point distance outside the centre, d_entry (m)");
  c.estimate_size = p.declareBool("template.estimate_size", c.estimate_size,
                                  "estimate the slip's width and length (within template.size.*) instead of "
                                  "assuming the template's (berths of any size)");
  c.size.min_half_width = p.declareDouble("template.size.min_half_width", c.size.min_half_width, 0.1, 50.0,
                                          "size search: smallest half width w (m)");
  c.size.max_half_width = p.declareDouble("template.size.max_half_width", c.size.max_half_width, 0.1, 50.0,
                                          "size search: largest half width w (m)");
  c.size.min_side_length = p.declareDouble("template.size.min_side_length", c.size.min_side_length, 0.1, 100.0,
                                           "size search: shortest side wall L (m)");
  c.size.max_side_length = p.declareDouble("template.size.max_side_length", c.size.max_side_length, 0.1, 100.0,
                                           "size search: longest side wall L (m)");
  if (c.size.min_half_width > c.size.max_half_width || c.size.min_side_length > c.size.max_side_length) {
    throw params::ParameterError("parameters 'template.size.*': expected min_half_width <= max_half_width and "
                                 "min_side_length <= max_side_length");
  }
  c.fit.loss_scale = p.declareDouble("template.loss_scale", c.fit.loss_scale, 0.001, 5.0, "Cauchy scale of the template fit (m)");
  c.fit.max_iterations = static_cast<int>(
      p.declareInt("template.max_iterations", c.fit.max_iterations, 1, 1000, "template fit iterations at most"));
  c.fit.min_sigma_xy = p.declareDouble("template.min_sigma_xy", c.fit.min_sigma_xy, 0.0, 10.0,
                                       "floor added to the position standard deviation (m)");
  c.fit.min_sigma_theta = degToRad(p.declareDouble("template.min_sigma_theta_deg", radToDeg(c.fit.min_sigma_theta), 0.0,
                                                   90.0, "floor added to the orientation standard deviation (deg)"));
}

/// tracker.*
void declareTracker(params::Parameters& p, DetectorConfig& c) {
  c.tracker.process_noise_xy = p.declareDouble("tracker.process_noise_xy", c.tracker.process_noise_xy, 0.0, 10.0,
                                               "random walk of the dock position (m/sqrt(s))");
  c.tracker.process_noise_theta = degToRad(p.declareDouble("tracker.process_noise_theta_deg",
                                                           radToDeg(c.tracker.process_noise_theta), 0.0, 90.0,
                                                           "random walk of the dock orientation (deg/sqrt(s))"));
  c.tracker.gate_chi2 = p.declareDouble("tracker.gate_chi2", c.tracker.gate_chi2, 0.1, 1e6,
                                        "Mahalanobis gate, chi^2 with 3 dof (16.27 = 99.9 %)");
  c.tracker.reinit_after_rejections = static_cast<int>(p.declareInt(
      "tracker.reinit_after_rejections", c.tracker.reinit_after_rejections, 1, 1000000,
      "consistent rejected measurements in a row that restart the track"));
  c.tracker.reinit_min_s = p.declareDouble("tracker.reinit_min_s", c.tracker.reinit_min_s, 0.0, 600.0,
                                           "... and the time they must span (s): a shorter disagreement (a jump "
                                           "of the navigation solution) does not restart it");
  c.tracker.min_quality = p.declareDouble("tracker.min_quality", c.tracker.min_quality, 0.0, 1.0,
                                          "measurements of lower quality are ignored");
}

}  // namespace

DetectorConfig detectorConfigFromParameters(params::Parameters& p) {
  DetectorConfig c;
  declareScanAndClusters(p, c);
  declareWallFits(p, c);
  declareTemplateFitAndDecision(p, c);
  declareTemplate(p, c);
  declareTracker(p, c);
  return c;
}

}  // namespace berth::perception
