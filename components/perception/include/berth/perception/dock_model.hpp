// The U-shaped berth template and its robust pose fit (stage 5b).
//
// Dock frame: origin at the berth centre, +x pointing from the open face to the back wall (the
// heading of a vessel berthed inside), +y to the left. Wall centre lines: left  y = +w and right
// y = -w for x in [-L/2, L/2]; back x = b for y in [-(w + t/2), w + t/2] (it closes the corners).
// A LiDAR sees a wall's FACE, t/2 from its centre line on the sensor's side, so the residual of a
// point is its signed distance to the nearest face (see templateResidual).
//
// fitDockTemplate: Ceres, one residual per point, Cauchy loss, pose (x, y, theta) of the dock in
// the points' frame; covariance from ceres::Covariance scaled by the residual variance.
#pragma once

#include "berth/core/geometry.hpp"

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace berth::perception {

enum class WallRole { Left = 0, Right = 1, Back = 2 };
const char* wallRoleName(WallRole role);

struct DockTemplate {
  double side_length = 4.0;     ///< L: side walls' length (m)
  double half_width = 1.75;     ///< w: berth axis to side-wall centre line (m)
  double back_offset = 2.0;     ///< b: centre to back-wall centre line (m)
  double wall_thickness = 0.1;  ///< t (m)
  double entry_distance = 2.0;  ///< entry point = centre - entry_distance * direction (m)

  /// Wall centre lines in the dock frame, indexed by WallRole.
  std::array<Segment, 3> localWalls() const;
  /// Wall centre lines in the parent frame of `dock`.
  std::array<Segment, 3> walls(const Pose2& dock) const;
  Vec2 entryPoint(const Pose2& dock) const;
  /// Radius of a circle around the centre that holds the whole template.
  double radius() const;
};

/// Signed distance of `point` to the nearest wall face, both given in the dock frame, for a sensor
/// at `sensor` (dock frame); `wall` receives the nearest wall's role. Negative = inside a wall.
double templateResidual(const DockTemplate& tpl, const Vec2& point, const Vec2& sensor, WallRole* wall = nullptr);

struct TemplateFitConfig {
  double loss_scale = 0.15;  ///< Cauchy loss scale (m)
  int max_iterations = 10;
  bool covariance = true;
  double min_sigma_xy = 0.01;     ///< floors added to the covariance (m)
  double min_sigma_theta = 0.003; ///< (rad)
};

struct TemplateFit {
  Pose2 dock;  ///< dock pose in the points' frame
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  double rms = 0.0;  ///< RMS of the residuals below 3 loss scales (m)
  int iterations = 0;
  bool converged = false;
};

/// Fits the template to `points` (all in one frame, the sensor at `sensor` in that frame).
TemplateFit fitDockTemplate(const DockTemplate& tpl, const std::vector<Vec2>& points, const Vec2& sensor,
                            const Pose2& initial, const TemplateFitConfig& config);

/// The slip sizes the size search may report (template.size.*): berths of any size.
struct SizeBounds {
  double min_half_width = 0.9, max_half_width = 3.0;    ///< m
  double min_side_length = 2.0, max_side_length = 8.0;  ///< m
};

/// `tpl` with half_width `hw` and side_length `len`: back_offset in proportion to the length, the
/// entry point as far outside the open face as before.
DockTemplate resized(const DockTemplate& tpl, double hw, double len);

struct SizeFit {
  DockTemplate tpl;  ///< the fitted width (resized(tpl, w, tpl.side_length))
  Pose2 dock;
  bool converged = false;
};

/// Fits the pose and the half width together from `initial`, the width within `bounds`; the
/// length stays the template's. (Range noise along a wall seen at a grazing angle scatters points
/// past its open end, so a fitted length would grow by the noise: the length is measured from the
/// rays instead, openEndLength in detector_stages.hpp.)
SizeFit fitDockSize(const DockTemplate& tpl, const std::vector<Vec2>& points, const Vec2& sensor, const Pose2& initial,
                    const TemplateFitConfig& config, const SizeBounds& bounds);

}  // namespace berth::perception
