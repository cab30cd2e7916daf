// EpisodeFiles (episode_files.hpp): the episode's output files and their formats.
#include "episode_files.hpp"

#include "berth/core/log.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

namespace berth::sim_app {

namespace {

// Episode files use 4 decimals unless a field says otherwise.
std::string episodeFixed(double v, int prec = 4) { return formatFixed(v, prec); }

std::string worldJson(const sim::Simulator& sim, const Pose2& start) {
  std::string j = "{\"walls\": [";
  const auto& walls = sim.world().walls;
  for (std::size_t i = 0; i < walls.size(); ++i) {
    const auto& w = walls[i];
    j += std::string(i ? ", " : "") + "{\"x\": " + episodeFixed(w.x) + ", \"y\": " + episodeFixed(w.y) + ", \"yaw\": " + episodeFixed(w.yaw, 6) +
         ", \"length\": " + episodeFixed(w.length) + ", \"thickness\": " + episodeFixed(w.thickness) + "}";
  }
  // "docks": the berth the episode judges (the plot's dock centre); "berths": every berth, with
  // its type, size, occupancy and whether it is the target; "boats": the moored boats.
  const auto& world = sim.world();
  const DockSpec& t = world.targetDock();
  const Vec2 te = t.entryPoint();
  j += "], \"docks\": [{\"x\": " + episodeFixed(t.pose.x) + ", \"y\": " + episodeFixed(t.pose.y) + ", \"theta\": " +
       episodeFixed(t.pose.psi, 6) + ", \"entry\": [" + episodeFixed(te.x()) + ", " + episodeFixed(te.y()) + "]}], \"berths\": [";
  for (std::size_t i = 0; i < world.berths.size(); ++i) {
    const auto& b = world.berths[i];
    j += std::string(i ? ", " : "") + "{\"id\": \"" + b.id + "\", \"type\": \"" + sim::toString(b.type) + "\", \"x\": " +
         episodeFixed(b.dock.pose.x) + ", \"y\": " + episodeFixed(b.dock.pose.y) + ", \"theta\": " + episodeFixed(b.dock.pose.psi, 6) +
         ", \"length\": " + episodeFixed(b.dock.side_length) + ", \"width\": " + episodeFixed(2.0 * b.dock.half_width) +
         ", \"occupied\": " + (b.occupied ? "true" : "false") + ", \"target\": " + (i == world.target ? "true" : "false") + "}";
  }
  j += "], \"boats\": [";
  for (std::size_t i = 0; i < world.boats.size(); ++i) {
    const auto& m = world.boats[i];
    j += std::string(i ? ", " : "") + "{\"id\": \"" + m.id + "\", \"x\": " + episodeFixed(m.hull.x) + ", \"y\": " +
         episodeFixed(m.hull.y) + ", \"yaw\": " + episodeFixed(m.hull.yaw, 6) + ", \"length\": " + episodeFixed(m.hull.length) +
         ", \"beam\": " + episodeFixed(m.hull.thickness) + ", \"berth\": \"" + m.berth + "\"}";
  }
  const auto& fp = sim.config().footprint;
  j += "], \"footprint\": {\"length\": " + episodeFixed(fp.length) + ", \"beam\": " + episodeFixed(fp.beam) + "}, \"start\": [" +
       episodeFixed(start.x) + ", " + episodeFixed(start.y) + ", " + episodeFixed(start.psi, 6) + "]}";
  return j;
}

std::string timingJson(double sim_time, const RunTiming& t) {
  const FaultCounts& f = t.faults;
  return "{\"wall_time_s\": " + episodeFixed(t.wall_s, 3) + ", \"sim_time_s\": " + episodeFixed(sim_time, 3) +
         ", \"sim_per_wall\": " + episodeFixed(t.wall_s > 0 ? sim_time / t.wall_s : 0.0, 2) + ", \"mode\": \"" +
         (t.realtime ? "realtime" : "lockstep") + "\", \"rejected_commands\": " + std::to_string(f.rejected_commands) +
         ", \"clamped_commands\": " + std::to_string(f.clamped_commands) +
         ", \"dropped_scans\": " + std::to_string(f.dropped_scans) +
         ", \"late_commands\": " + std::to_string(f.late_commands) +
         ", \"missed_deadlines\": " + std::to_string(f.missed_deadlines) + "}\n";
}

}  // namespace

void EpisodeFiles::startTrajectory() { trajectory_csv_ = sim::Simulator::trajectoryCsvHeader(); }

void EpisodeFiles::addScanPointsIfDue(const sim::Simulator& sim, const std::vector<float>& ranges) {
  const double t = sim.time();
  if (t + 1e-9 < next_scan_points_t_) return;
  next_scan_points_t_ += 5.0;
  const auto& ls = sim.config().lidar;
  const Pose2 lidar_pose = sim.pose().compose(ls.mount);
  // Every second ray is enough for the plot.
  for (std::size_t i = 0; i < ranges.size(); i += 2) {
    if (!std::isfinite(ranges[i])) continue;
    const double a = ls.angle_min + static_cast<double>(i) * ls.angle_increment;
    const Vec2 w = lidar_pose.toParent({ranges[i] * std::cos(a), ranges[i] * std::sin(a)});
    scan_points_csv_ += episodeFixed(t, 2) + "," + episodeFixed(w.x(), 3) + "," + episodeFixed(w.y(), 3) + "\n";
  }
}

void EpisodeFiles::write(const std::string& dir, const sim::Simulator& sim, const Pose2& start,
                         const RunTiming& timing) const {
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/trajectory.csv") << trajectory_csv_;
  std::ofstream(dir + "/result.json") << sim.episode().metrics().toJson() << "\n";
  std::ofstream(dir + "/world.json") << worldJson(sim, start) << "\n";
  std::ofstream(dir + "/scan_points.csv") << "time,x,y\n" << scan_points_csv_;
  std::ofstream(dir + "/timing.json") << timingJson(sim.time(), timing);
}

}  // namespace berth::sim_app
