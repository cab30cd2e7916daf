// Where to look from when walls are in view but no dock is recognised (the controller's explore
// mode). A wall seen alone from beside a slip is ambiguous, so the vessel drives to a vantage
// point beyond the nearer end of the longest wall, `out` off its line on the vessel's side, from
// where the open face or the back wall shows; once there without a detection, to the other end.
// With `axis` on, two walls that could be a slip's side walls (parallel within ~10 degrees,
// 1.5-8 m apart, overlapping by half the shorter) give the vantage on their mid-line beyond an end
// instead: from beside its end, a long side wall hides the back of a slip of unknown size.
// Plain geometry, deterministic; the one piece of state is which end is being tried.
#pragma once

#include "berth/core/geometry.hpp"

#include <vector>

namespace berth::mppi {

struct ExploreSettings {
  double along = 2.5;    ///< vantage: this far beyond the end (m) ...
  double out = 2.0;      ///< ... and this far off the wall's line, on the vessel's side (m)
  double reached = 0.6;  ///< vantage reached within (m): try the other end next
  bool axis = false;     ///< look along a side-wall pair's mid-line (see above)
};

class ExploreVantage {
 public:
  explicit ExploreVantage(ExploreSettings settings = {}) : s_(settings) {}

  /// The vantage pose (position, heading towards the end looked around) for a vessel at
  /// `vessel` with `walls` in view (world frame); false when no wall is 0.5 m long.
  bool next(const Vec2& vessel, const std::vector<Segment>& walls, Pose2& vantage);
  /// Forget which end was being tried.
  void reset() {
    end_ = -1;
    ref_mid_ = Vec2::Zero();
  }

 private:
  ExploreSettings s_;
  int end_ = -1;  ///< which end of the reference segment is being looked around (-1: none yet)
  Vec2 ref_mid_ = Vec2::Zero();
};

/// Two of `walls` that could be a U's side walls (see ExploreVantage): their mid-line, spanning
/// both walls' extent; false when no pair qualifies (the longest overlap wins).
bool sideWallPairMidline(const std::vector<Segment>& walls, Segment& midline);

}  // namespace berth::mppi
