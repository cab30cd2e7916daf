// A scan of one of the simulator's worlds as the detector takes it (the perception tests' fixture).
#pragma once

#include "berth/perception/scan.hpp"
#include "berth/testing/scenes.hpp"

#include <vector>

namespace berth::perception::test {

/// The simulator's LiDAR and the ranges of its last scan.
struct SimScan {
  testing::SceneLidar lidar;
  std::vector<float> ranges;
  /// A scan of `w` from `pose`; the view stays valid until the next take().
  ScanView take(const testing::Scene& w, const Pose2& pose, Rng& rng) {
    lidar.scan(w, pose, rng, ranges);
    return {lidar.angleMin(), lidar.angleIncrement(), lidar.rangeMin(), lidar.rangeMax(), ranges.data(), ranges.size()};
  }
};

}  // namespace berth::perception::test
