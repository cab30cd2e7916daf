// Path length from a point to the dock entry around the dock (berth profile): the shortest path
// around the walls' bounding box, inflated by a margin, to an approach point in front of the
// opening, then on to the entry — or straight to the entry from near the berth axis, whichever is
// shorter (a min of two continuous functions, so it stays continuous). Exact for the convex
// inflated box; used by the entrance term and the terminal cost-to-go. Dock-frame coordinates.
#pragma once

#include "berth/mppi/models/dock.hpp"
#include "berth/mppi/models/lanes.hpp"

namespace berth::mppi {

struct DockPathShape {
  float inflation = 1.2f;       ///< margin around the walls' box (m)
  float approach_offset = 0.4f; ///< approach point this far in front of the inflated box (m)
  float lateral_penalty = 2.0f; ///< per m of offset from the axis on the straight leg
  float behind_penalty = 4.0f;  ///< per m beyond the entry on the straight leg
  float tie_break = 0.1f;       ///< offset of the symmetry line for the way round (m)
};

template <class S>
inline S hypotT(const S& a, const S& b) {
  using std::sqrt;
  return sqrt(a * a + b * b);
}

/// Lane version (the scalar tests call it with a one-lane packet).
inline Lane dockPathDistance(const DockContext& d, const DockPathShape& s, const Lane& xd, const Lane& yd_signed) {
  // The berth is symmetric about its axis; the way around is measured from a line 0.1 m to the
  // right of it so that, straight behind the dock, one side is always (slightly) shorter and the
  // weighted mean does not dither between two equal ways round. Continuous all the same.
  const Lane yd = (yd_signed + s.tie_break).abs();
  const Lane yd_axis = yd_signed.abs();
  const float xl = d.box_xmin - s.inflation, xh = d.box_xmax + s.inflation, yh = d.box_ymax + s.inflation;
  const float gx = xl - s.approach_offset;  // approach point G = (gx, 0)
  const float leg = std::abs(d.entry_xd - gx);                        // |G - E|
  const float cf_g = std::sqrt((xl - gx) * (xl - gx) + yh * yh);     // |Cf - G|
  const Lane to_g = hypotT<Lane>(xd - gx, yd);
  const Lane via_cf = hypotT<Lane>(xd - xl, yd - yh) + cf_g;
  const Lane via_cb = hypotT<Lane>(xd - xh, yd - yh) + (xh - xl) + cf_g;
  // q sees G when the line G -> q passes above the corner Cf (here q.x > xl > gx).
  const Lane above = (yd * (xl - gx) >= yh * (xd - gx)).select(to_g, via_cf);
  const Lane inside = (yd >= d.box_ymax).select(via_cf, (xd >= d.box_xmax).select(via_cb, to_g));
  Lane geo = (xd <= xl).select(to_g, (yd >= yh).select(above, (xd >= xh).select(via_cb, inside)));
  geo += leg;
  const Lane direct = hypotT<Lane>(xd - d.entry_xd, yd_axis) + s.lateral_penalty * yd_axis +
                      s.behind_penalty * (xd - d.entry_xd).max(0.0f);
  return geo.min(direct);
}

}  // namespace berth::mppi
