// The stages of DockDetector::detect, in the order it calls them; each is tested alone in
// tests/perception/test_detector_stages.cpp. All geometry is in the vessel frame.
//
//   scanToPoints (scan.hpp)  ScanView                          -> ScanPoints (in ray order)
//   dbscan (clustering.hpp)  points                            -> Clustering
//   candidateGroups          points, Clustering                -> ClusterGroups tried as the dock
//   groupPoints              points, labels, ClusterGroup      -> the group's points
//   isStraightQuay           group points                      -> skip the group?
//   findWalls                group points                      -> FoundWalls (distinct, refined)
//   poseHypotheses           FoundWalls                        -> dock poses
//   distinctPoses            dock poses                        -> without near-duplicates
//   rankHypotheses           ScoringScan, dock poses           -> ScoredPoses, best first
//   refineHypotheses         ScoringScan, ScoredPoses          -> RefinedPoses, best first
//   polishBest               ScoringScan, RefinedPose          -> RefinedPose with covariance
//   decide                   RefinedPose, runner-up's score    -> Decision (walls seen, quality)
//   fillMeasurement          RefinedPose, Decision, vessel     -> DockMeasurement (world frame)
//
// Stages that need scratch memory take it by reference (WallScratch, FitScratch, ScoringBuffers),
// so a detector that keeps them allocates nothing for them once warm.
#pragma once

#include "berth/core/geometry.hpp"
#include "berth/perception/clustering.hpp"
#include "berth/perception/detector.hpp"
#include "berth/perception/dock_model.hpp"
#include "berth/perception/scan.hpp"
#include "berth/perception/wall_fit.hpp"

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

namespace berth::perception {

/// Takes at most `max` elements of `v`, evenly strided (deterministic), into `out`.
void stridedSubset(const std::vector<Vec2>& v, int max, std::vector<Vec2>& out);

// --- Stage 2: candidate groups.

/// Labels of the clusters tried together as one dock.
using ClusterGroup = std::vector<int>;

/// Clusters with >= min_cluster_points and a bounding-box diagonal <= max_dock_extent, each alone
/// (in label order), then those merged greedily across gaps <= merge_gap while the merged box stays
/// dock-sized (only merges of two or more). Rejects noise, small clusters and long ones (quays).
std::vector<ClusterGroup> candidateGroups(const std::vector<Vec2>& points, const Clustering& clusters,
                                          const DetectorConfig& cfg);

/// The points whose label is in `group`, in point order, into `out`.
void groupPoints(const std::vector<Vec2>& points, const std::vector<int>& labels, const ClusterGroup& group,
                 std::vector<Vec2>& out);

/// A thin (minor standard deviation < 0.2 m) straight group longer than a side wall + 1 m: a quay,
/// never the dock, so its wall fits are skipped.
bool isStraightQuay(const std::vector<Vec2>& group, const DockTemplate& tpl);

// --- Stages 3-5a: walls of one group.

/// A wall found in the points: its line, the extent of its inliers along it, their number.
struct FoundWall {
  Line2 line;
  Vec2 a = Vec2::Zero(), b = Vec2::Zero();
  int count = 0;
  double length() const { return (b - a).norm(); }
  Vec2 mid() const { return 0.5 * (a + b); }
};

/// Reused buffers of the wall stages.
struct WallScratch {
  std::vector<Vec2> sub, component, inliers, refine_points;
  std::vector<double> along;
};

/// `line`'s inliers in `group` (|distance| < ransac.threshold, left in scratch.inliers) and the
/// longest run of them with no gap over 1 m along the line: its ends and count. Fewer than
/// min_wall_points inliers: count 0.
FoundWall measureWall(const Line2& line, const std::vector<Vec2>& group, const DetectorConfig& cfg,
                      WallScratch& scratch);

/// GMM (2-3 components by BIC, on <= gmm_max_points) -> a seeded RANSAC line per component of >= 6
/// points -> measured on the whole group; walls with < min_wall_points dropped; then duplicates
/// dropped (a wall needs max(min_wall_points, count/2) inliers no stronger wall explains), then each
/// refined by the Huber line fit and re-measured. Empty when the GMM cannot be fitted.
std::vector<FoundWall> findWalls(const std::vector<Vec2>& group, const DetectorConfig& cfg, WallScratch& scratch);

// --- Pose hypotheses.

/// Dock poses the walls allow: a parallel pair 2w (+- width_tolerance) apart gives the axis in both
/// directions; a perpendicular pair gives a corner with either wall as the back wall (walls too
/// long for their role rejected). No usable pair: every role the first wall that can play one
/// could play (back wall or either side wall, both directions).
std::vector<Pose2> poseHypotheses(const std::vector<FoundWall>& walls, const DetectorConfig& cfg);

/// `cfg` for the size search's candidate groups: the template at the largest size it may report,
/// max_dock_extent at least that slip's diagonal + 1 m.
DetectorConfig largestSlip(const DetectorConfig& cfg);

/// A dock pose with the slip size it was made for.
struct SizedHypothesis {
  Pose2 pose;
  DockTemplate tpl;
};

/// The size search's hypotheses: poseHypotheses with the configured size, plus those of every
/// size the walls show within cfg.size: a parallel pair of any separation as side walls (width
/// from the separation, length from the pair's extent), a perpendicular pair as a corner (width
/// from the back wall's length, length from the side wall's).
std::vector<SizedHypothesis> sizedHypotheses(const std::vector<FoundWall>& walls, const DetectorConfig& cfg);

/// Two dock poses within 0.3 m and 10° of each other: the same dock for the hypothesis stages.
bool samePose(const Pose2& a, const Pose2& b);

/// `poses` without those within 0.3 m and 10° of an earlier one.
std::vector<Pose2> distinctPoses(const std::vector<Pose2>& poses);

// --- Scoring.

/// Support minus free-space violations of one hypothesis, with per-wall statistics (indexed by
/// WallRole).
struct HypothesisScore {
  double value = -std::numeric_limits<double>::infinity();
  int inliers = 0;
  int violations = 0;
  int predicted = 0;
  std::array<int, 3> wall_points{0, 0, 0};
  std::array<double, 3> wall_extent{0, 0, 0};
  // Expected visibility from ray-casting the template at this pose (rays occluded by something
  // nearer excluded): returns each wall should give, the length they span, and how many of those
  // rays meet the wall at a non-grazing angle.
  std::array<int, 3> expected_points{0, 0, 0};
  std::array<double, 3> expected_extent{0, 0, 0};
  std::array<int, 3> expected_strong{0, 0, 0};
};

/// Reused buffers of the scoring: per-point weights, and ray directions cached for the scan
/// geometry (first ray, increment, count) they were made for.
struct ScoringBuffers {
  std::vector<double> weight;
  std::vector<Vec2> ray_dir;
  double ray_key[3] = {0.0, 0.0, -1.0};
};

/// One scan as the scoring sees it; views into the scan, its points and ScoringBuffers.
struct ScoringScan {
  const ScanView& scan;
  const ScanPoints& points;
  const std::vector<double>& weight;  ///< metres of wall each point covers (range x angle step)
  const std::vector<Vec2>& ray_dir;   ///< per ray, vessel frame
  const DetectorConfig& cfg;
  Vec2 sensor;         ///< the LiDAR's position
  double radius;       ///< of the template
  double ray0;         ///< direction of ray 0 (rad)
  double inc;          ///< angle increment (rad, may be 0 or negative)
  double dtheta;       ///< |inc|, or 1e-3 when 0
  double r_cap;        ///< longest usable range
  double misfit_band;  ///< points beyond the inlier threshold but within this count against
  long full;           ///< rays in a full turn (0 when inc is 0)
  bool is360;          ///< the scan covers a full turn
};

/// Prepares the scoring of `scan` (whose points are `points`): fills `buffers` (ray directions only
/// when the scan geometry changed) and returns the view.
ScoringScan scoringScan(const ScanView& scan, const ScanPoints& points, const DetectorConfig& cfg,
                        ScoringBuffers& buffers);

/// The template at `pose`, scored on every point near it (weighted inliers minus weighted
/// misfits) and on free space along the rays (twice the metres of predicted wall that rays passed
/// through). `grazing`: also count rays meeting a wall at a grazing angle, sound only for a
/// refined (cm-accurate) pose.
HypothesisScore scoreHypothesis(const ScoringScan& s, const Pose2& pose, bool grazing);

/// Appends the points within fit_gate of the template at `pose` to `out`.
void gatherFitPoints(const ScoringScan& s, const Pose2& pose, std::vector<Vec2>& out);

struct ScoredPose {
  HypothesisScore score;
  Pose2 pose;
};

/// Every hypothesis scored (no grazing rays), best first.
std::vector<ScoredPose> rankHypotheses(const ScoringScan& s, const std::vector<Pose2>& poses);

// --- Stage 5b: refinement.

struct RefinedPose {
  Pose2 pose;
  TemplateFit fit;
  HypothesisScore score;  ///< with grazing rays
};

/// Reused buffers of the template fits.
struct FitScratch {
  std::vector<Vec2> gathered, subset;
};

/// The best four distinct hypotheses (stopping at one with < 2 min_wall_points inliers or < 10 %
/// of the best score), each refined by up to two coarse template fits (max_fit_points/4 points,
/// <= 6 iterations, no covariance) and re-scored with grazing rays; best first. A refined pose
/// within 0.3 m and 10° of a better-ranked one is dropped. Empty: no hypothesis good enough.
std::vector<RefinedPose> refineHypotheses(const ScoringScan& s, const std::vector<ScoredPose>& ranked,
                                          FitScratch& scratch);

/// The full template fit (max_fit_points, with covariance) from `best`, re-scored.
RefinedPose polishBest(const ScoringScan& s, RefinedPose best, FitScratch& scratch);

// --- Decision.

struct Decision {
  std::array<bool, 3> wall_visible{};  ///< indexed by WallRole
  int visible_walls = 0;
  double quality = 0.0;  ///< walls x fit x free space x ambiguity, in [0, 1]
  bool detected = false;
};

/// Which walls `best` shows and its quality; `runner_up_score`: the second refined hypothesis's
/// score (a close one makes the estimate ambiguous). Detected with >= 2 walls and min_quality.
Decision decide(const RefinedPose& best, std::optional<double> runner_up_score, const DetectorConfig& cfg);

/// Stage 6: `best` and `decision` into `m`, transformed to the world frame with `vessel` (eq. 17-18).
void fillMeasurement(const RefinedPose& best, const Decision& decision, const Pose2& vessel, const DetectorConfig& cfg,
                     DockMeasurement& m);

// --- The size search (template.estimate_size).

/// The slip's length from where its side walls end (the size search). In the frame of `pose` (the
/// dock in the vessel frame, fitted at `tpl`'s length): a ray whose return lies on a side wall's
/// face (within 0.3 m of where the ray crosses it), next to a ray that crosses the face's line
/// further out and passes it (a longer range, or none), marks the wall's open end halfway between
/// the two crossings. The crossing points are exact (ray direction and fitted face), so the range
/// noise does not move the end. The outermost mark of the two side walls and the back wall's
/// returns (their median) give the length; nullopt when no end is seen, or no back (min_wall_points
/// returns clear of the side walls): the length stays.
struct LengthFromEnds {
  Pose2 pose;
  DockTemplate tpl;
};
std::optional<LengthFromEnds> openEndLength(const ScoringScan& s, const Pose2& pose, const DockTemplate& tpl);

/// The size search's pick (template.estimate_size): the hypotheses grouped by size, each group
/// ranked and refined with its size, the best over all groups polished, its size fitted
/// (fitDockSize) and its pose polished again at that size. `found` false: none good enough.
struct SizedChoice {
  bool found = false;
  RefinedPose best;
  DockTemplate tpl;
  std::optional<double> runner_up;  ///< the best other refined hypothesis's score
  bool length_from_ends = false;    ///< openEndLength saw an open end
};
SizedChoice chooseSized(const ScanView& scan, const ScanPoints& points, const DetectorConfig& cfg,
                        const std::vector<SizedHypothesis>& hypotheses, ScoringBuffers& buffers, FitScratch& scratch);

}  // namespace berth::perception
