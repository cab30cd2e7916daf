// Private: the template residual and its gradient (one definition, used by the scoring and by
// the Ceres cost).
#pragma once

#include "berth/perception/dock_model.hpp"

#include <array>
#include <cmath>

namespace berth::perception::detail {

/// For each wall (by WallRole): +1 when the sensor is on the wall's positive perpendicular side
/// (towards +y for the side walls, +x for the back wall), else -1. It picks the face a LiDAR sees.
inline std::array<double, 3> sensorSides(const DockTemplate& tpl, const Vec2& sensor_dock) {
  return {sensor_dock.y() >= tpl.half_width ? 1.0 : -1.0, sensor_dock.y() >= -tpl.half_width ? 1.0 : -1.0,
          sensor_dock.x() >= tpl.back_offset ? 1.0 : -1.0};
}

/// Signed distance of the dock-frame point (px, py) to the nearest visible wall face; its
/// gradient with respect to (px, py) into (gx, gy) when given, and with respect to half_width into
/// g_hw when given (the size fit's parameter).
inline double templateFaceResidual(const DockTemplate& tpl, const std::array<double, 3>& side, double px, double py,
                                   int* nearest = nullptr, double* gx = nullptr, double* gy = nullptr,
                                   double* g_hw = nullptr) {
  const double ht = 0.5 * tpl.wall_thickness;
  const double hl = 0.5 * tpl.side_length;
  const double hb = tpl.half_width + ht;
  const double along[3] = {px, px, py};
  const double perp[3] = {py - tpl.half_width, py + tpl.half_width, px - tpl.back_offset};
  const double lo[3] = {-hl, -hl, -hb}, hi[3] = {hl, hl, hb};
  double best = 0.0, best_abs = 1e300, bdu = 0.0, bdv = 0.0, bds = 0.0;
  int bk = 0;
  for (int k = 0; k < 3; ++k) {
    const double u = along[k], v = perp[k];
    double r, dr_du, dr_dv, dr_dspan;  // dr_dspan: with respect to the wall's half extent
    if (u >= lo[k] && u <= hi[k]) {
      r = side[static_cast<std::size_t>(k)] * v - ht;
      dr_du = 0.0;
      dr_dv = side[static_cast<std::size_t>(k)];
      dr_dspan = 0.0;
    } else {
      const double du = u < lo[k] ? lo[k] - u : u - hi[k];
      const double av = std::abs(v);
      const double dv = av > ht ? av - ht : 0.0;
      r = std::sqrt(du * du + dv * dv);
      dr_du = (u < lo[k] ? -du : du) / r;
      dr_dv = (v < 0 ? -dv : dv) / r;
      dr_dspan = -du / r;
    }
    if (std::abs(r) < best_abs) {
      best_abs = std::abs(r);
      best = r;
      bk = k;
      bdu = dr_du;
      bdv = dr_dv;
      bds = dr_dspan;
    }
  }
  if (nearest) *nearest = bk;
  // Left: v = py - w; right: v = py + w. Back: spans w + t/2.
  if (g_hw) *g_hw = bk == 0 ? -bdv : (bk == 1 ? bdv : bds);
  if (gx && gy) {
    if (bk == 2) {
      *gx = bdv;
      *gy = bdu;
    } else {
      *gx = bdu;
      *gy = bdv;
    }
  }
  return best;
}

}  // namespace berth::perception::detail
