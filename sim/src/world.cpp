#include "berth/sim/world.hpp"

#include "berth/core/parameters.hpp"

#include <cstdlib>

namespace berth::sim {

const char* toString(BerthType t) { return t == BerthType::kSlip ? "slip" : "alongside"; }

void World::rebuildWalls() {
  walls.clear();
  for (const Berth& b : berths) {
    if (b.type != BerthType::kSlip) continue;
    const auto own = b.dock.walls();
    for (int k = 0; k < 3; ++k) {
      if (b.own_walls[k]) walls.push_back(own[k]);
    }
  }
  walls.insert(walls.end(), structures.begin(), structures.end());
  for (const MooredBoat& m : boats) walls.push_back(m.hull);
}

void World::addDock(const DockSpec& dock, const std::string& id) {
  Berth b;
  b.id = id;
  b.dock = dock;
  berths.push_back(b);
  rebuildWalls();
}

World World::paper() {
  World w;
  w.addDock(DockSpec{}, "paper");
  return w;
}

std::string worldFilePath(const std::string& name_or_path) {
  bool name = !name_or_path.empty();
  for (char c : name_or_path) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) name = false;
  }
  if (!name) return name_or_path;
  const char* env = std::getenv("BERTH_CONFIG_DIR");
  const std::string dir = (env && *env) ? env : BERTH_CONFIG_DIR;
  return dir + "/worlds/" + name_or_path + ".yaml";
}

namespace {

// world.dock.* given: reshape the target slip (an alongside berth has only its pose).
void reshapeTarget(params::Parameters& p, World& w) {
  Berth& b = w.berths.at(w.target);
  DockSpec& d = b.dock;
  const auto pose = p.declareDoubleList("world.dock.pose", {d.pose.x, d.pose.y, d.pose.psi}, 3, -1e4, 1e4,
                                        "the target berth's centre and berthed heading [x m, y m, theta RAD]");
  d.pose = {pose[0], pose[1], wrapAngle(pose[2])};
  d.side_length = p.declareDouble("world.dock.side_length", d.side_length, 0.1, 100.0, "side wall length (m)");
  d.half_width =
      p.declareDouble("world.dock.half_width", d.half_width, 0.1, 50.0, "berth axis to side-wall centre line (m)");
  d.back_offset =
      p.declareDouble("world.dock.back_offset", d.back_offset, 0.0, 100.0, "centre to back-wall centre line (m)");
  d.thickness = p.declareDouble("world.dock.thickness", d.thickness, 0.01, 10.0, "wall thickness (m)");
  d.entry_distance =
      p.declareDouble("world.dock.entry_distance", d.entry_distance, 0.0, 100.0, "centre to entry point (m)");
}

std::size_t targetIndex(params::Parameters& p, World& w, const std::string& file) {
  const std::string id = p.declareString("world.target", "", {},
                                         "the berth the episode judges (id; empty: the file's; any_free: any free berth)");
  if (id.empty()) return w.target;
  if (id == "any_free") {
    for (const Berth& b : w.berths) w.any_free_target = w.any_free_target || !b.occupied;
    if (w.any_free_target) return w.target;
    throw params::ParameterError("parameter 'world.target' = any_free: " + file + " has no free berth");
  }
  std::string ids;
  for (std::size_t i = 0; i < w.berths.size(); ++i) {
    if (w.berths[i].id == id) return i;
    ids += (i ? ", " : "") + w.berths[i].id;
  }
  ids += ", any_free";
  throw params::ParameterError("parameter 'world.target' = " + id + ": no such berth in " + file +
                               " (expected one of " + ids + ")");
}

}  // namespace

World worldFromParameters(params::Parameters& p) {
  const std::string file = p.declareString(
      "world.file", "paper", {}, "world file: NAME (config/worlds/NAME.yaml: paper, clutter, marina) or a path");
  const std::string path = worldFilePath(file);
  World w = loadWorldFile(path);
  w.target = targetIndex(p, w, path);
  reshapeTarget(p, w);
  const auto extra = p.declareDoubleList("world.extra_walls", {}, 0, -1e4, 1e4,
                                         "extra walls, 5 numbers each: x, y, yaw (rad), length, thickness");
  if (extra.size() % 5 != 0) {
    throw params::ParameterError("parameter 'world.extra_walls' has " + std::to_string(extra.size()) +
                                 " numbers: expected a multiple of 5 (x, y, yaw, length, thickness per wall)");
  }
  for (std::size_t i = 0; i < extra.size(); i += 5) {
    if (extra[i + 3] <= 0.0 || extra[i + 4] <= 0.0) {
      throw params::ParameterError("parameter 'world.extra_walls': wall " + std::to_string(i / 5) +
                                   " needs a positive length and thickness");
    }
    w.structures.push_back(Wall{extra[i], extra[i + 1], extra[i + 2], extra[i + 3], extra[i + 4]});
  }
  w.rebuildWalls();
  return w;
}

}  // namespace berth::sim
