#include "berth/sim/world.hpp"

#include "berth/core/parameters.hpp"

namespace berth::sim {

void World::addDock(const DockSpec& dock) {
  docks.push_back(dock);
  for (const Wall& w : dock.walls()) walls.push_back(w);
}

World World::paper() {
  World w;
  w.addDock(DockSpec{});
  return w;
}

std::vector<Wall> World::clutterObstacles() {
  return {Wall{10.0, -13.0, 0.0, 30.0, 0.3},  // quay wall, south of all start regions
          Wall{2.5, -1.0, 0.2, 3.0, 1.2}};    // moored boat, north-west of the approach
}

World World::clutter() {
  World w = paper();
  for (const Wall& o : clutterObstacles()) w.walls.push_back(o);
  return w;
}

World worldFromParameters(params::Parameters& p) {
  const std::string preset =
      p.declareString("world.preset", "paper", {"paper", "clutter"}, "obstacle preset: the one dock, or dock + clutter");
  const DockSpec d0;
  DockSpec dock;
  const auto pose = p.declareDoubleList("world.dock.pose", {d0.pose.x, d0.pose.y, d0.pose.psi}, 3, -1e4, 1e4,
                                        "dock centre and berthed heading [x m, y m, theta RAD]");
  dock.pose = {pose[0], pose[1], wrapAngle(pose[2])};
  dock.side_length = p.declareDouble("world.dock.side_length", d0.side_length, 0.1, 100.0, "side wall length (m)");
  dock.half_width = p.declareDouble("world.dock.half_width", d0.half_width, 0.1, 50.0,
                                    "berth axis to side-wall centre line (m)");
  dock.back_offset =
      p.declareDouble("world.dock.back_offset", d0.back_offset, 0.0, 100.0, "centre to back-wall centre line (m)");
  dock.thickness = p.declareDouble("world.dock.thickness", d0.thickness, 0.01, 10.0, "wall thickness (m)");
  dock.entry_distance =
      p.declareDouble("world.dock.entry_distance", d0.entry_distance, 0.0, 100.0, "centre to entry point (m)");
  const auto extra = p.declareDoubleList("world.extra_walls", {}, 0, -1e4, 1e4,
                                         "extra walls, 5 numbers each: x, y, yaw (rad), length, thickness");
  if (extra.size() % 5 != 0) {
    throw params::ParameterError("parameter 'world.extra_walls' has " + std::to_string(extra.size()) +
                                 " numbers: expected a multiple of 5 (x, y, yaw, length, thickness per wall)");
  }

  World w;
  w.addDock(dock);
  if (preset == "clutter") {
    for (const Wall& o : World::clutterObstacles()) w.walls.push_back(o);
  }
  for (std::size_t i = 0; i < extra.size(); i += 5) {
    if (extra[i + 3] <= 0.0 || extra[i + 4] <= 0.0) {
      throw params::ParameterError("parameter 'world.extra_walls': wall " + std::to_string(i / 5) +
                                   " needs a positive length and thickness");
    }
    w.walls.push_back(Wall{extra[i], extra[i + 1], extra[i + 2], extra[i + 3], extra[i + 4]});
  }
  return w;
}

}  // namespace berth::sim
