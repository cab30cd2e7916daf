#include "berth/sim/collision.hpp"

#include <algorithm>
#include <cmath>

namespace berth::sim {
namespace {

// True when the projections of a and b on `axis` are disjoint.
bool separatedOn(const Vec2& axis, const Rectangle& a, const Rectangle& b) {
  double amin = axis.dot(a[0]), amax = amin, bmin = axis.dot(b[0]), bmax = bmin;
  for (int i = 1; i < 4; ++i) {
    const double pa = axis.dot(a[i]), pb = axis.dot(b[i]);
    amin = std::min(amin, pa);
    amax = std::max(amax, pa);
    bmin = std::min(bmin, pb);
    bmax = std::max(bmax, pb);
  }
  return amax < bmin || bmax < amin;
}

// Minimum distance from the corners of `pts` to the edges of `poly`.
double cornerToEdges(const Rectangle& pts, const Rectangle& poly) {
  double best = std::numeric_limits<double>::infinity();
  for (int e = 0; e < 4; ++e) {
    const Segment s{poly[e], poly[(e + 1) % 4]};
    for (const Vec2& p : pts) best = std::min(best, s.distanceTo(p));
  }
  return best;
}

}  // namespace

bool rectanglesOverlap(const Rectangle& a, const Rectangle& b) {
  for (const Rectangle* r : {&a, &b}) {
    for (int e = 0; e < 2; ++e) {
      const Vec2 edge = (*r)[e + 1] - (*r)[e];
      if (separatedOn(Vec2{-edge.y(), edge.x()}, a, b)) return false;
    }
  }
  return true;
}

double rectangleDistance(const Rectangle& a, const Rectangle& b) {
  if (rectanglesOverlap(a, b)) return 0.0;
  // Disjoint convex polygons: the closest pair always involves a corner of one and an edge of the other.
  return std::min(cornerToEdges(a, b), cornerToEdges(b, a));
}

ClearanceResult hullClearance(const Footprint& hull, const Pose2& pose, const World& world) {
  ClearanceResult out;
  const Rectangle h = hull.corners(pose);
  const double hull_radius = 0.5 * std::hypot(hull.length, hull.beam);
  for (const Wall& w : world.walls) {
    // Bounding circles: a wall that cannot beat the best distance so far is skipped.
    const double wall_radius = 0.5 * std::hypot(w.length, w.thickness);
    const double lower = std::hypot(w.x - pose.x, w.y - pose.y) - hull_radius - wall_radius;
    if (lower > out.clearance) continue;
    const double d = rectangleDistance(h, w.corners());
    if (d <= 0.0) out.contact = true;
    out.clearance = std::min(out.clearance, d);
  }
  return out;
}

}  // namespace berth::sim
