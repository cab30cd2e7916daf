// Start-pose scenarios: named boxes in (x, y, psi) from which episode starts are drawn.
//
// File format (config/scenarios.yaml, documented at its top): a YAML map `scenarios:` of
// name -> {x: [min, max], y: [min, max], psi_deg: [min, max], description: "..."}; metres and
// degrees in the file, radians in ScenarioRegion. Every error throws ScenarioError naming the
// file, the key and what was expected.
//
// drawStart() is a pure function of (region, seed): the same seed gives the same start on every
// machine. The world-aware overload rejects starts whose hull touches or comes within
// `min_clearance` of a wall and redraws from the same stream, deterministically.
#pragma once

#include "berth/core/geometry.hpp"
#include "berth/sim/world.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace berth::sim {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ScenarioRegion {
  std::string name, description;
  double x_min = 0.0, x_max = 0.0;
  double y_min = 0.0, y_max = 0.0;
  double psi_min = 0.0, psi_max = 0.0;  ///< rad

  bool contains(const Pose2& p) const {
    return p.x >= x_min && p.x <= x_max && p.y >= y_min && p.y <= y_max && p.psi >= psi_min && p.psi <= psi_max;
  }
};

/// All regions of the file, in file order.
std::vector<ScenarioRegion> loadScenarios(const std::string& path);
/// The region called `name`; ScenarioError listing the known names otherwise.
const ScenarioRegion& findScenario(const std::vector<ScenarioRegion>& regions, const std::string& name);

/// A uniform draw from the region (no collision check). psi is not wrapped, so it stays within
/// [psi_min, psi_max].
Pose2 drawStart(const ScenarioRegion& region, std::uint64_t seed);
/// A uniform draw whose hull is at least `min_clearance` from every wall (rejection sampling,
/// up to max_attempts draws, then ScenarioError).
Pose2 drawStart(const ScenarioRegion& region, std::uint64_t seed, const World& world, const Footprint& hull,
                double min_clearance = 0.0, int max_attempts = 1000);

}  // namespace berth::sim
