// berth_detect: the perception library on one scan file; prints one JSON object.
//   berth_detect --scan FILE.json [--pose x,y,psi] [--params-file F] [--param k=v]...
// World frame when --pose is given, else the vessel frame. Exit 2 on bad usage or input.
#include "berth/core/cli.hpp"
#include "berth/core/parameters.hpp"
#include "berth/perception/detector.hpp"
#include "berth/perception/scan_json.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

namespace {

using namespace berth;
using namespace berth::perception;

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
std::string vec(const Vec2& v) { return "[" + num(v.x()) + ", " + num(v.y()) + "]"; }

std::string toJson(const DockMeasurement& m, bool world) {
  std::ostringstream o;
  o << "{\"detected\": " << (m.detected ? "true" : "false") << ", \"frame\": \"" << (world ? "world" : "vessel")
    << "\", \"center\": " << vec(m.dock.position()) << ", \"orientation\": " << num(m.dock.psi)
    << ", \"entry\": " << vec(m.entry) << ", \"quality\": " << num(m.quality) << ", \"visible_walls\": "
    << m.visible_walls << ", \"num_points\": " << m.num_points << ", \"min_clearance\": " << num(m.min_clearance)
    << ", \"walls\": [";
  for (std::size_t k = 0; k < m.walls.size(); ++k) {
    const DockWall& w = m.walls[k];
    o << (k ? ", " : "") << "{\"role\": \"" << wallRoleName(w.role) << "\", \"a\": " << vec(w.segment.a)
      << ", \"b\": " << vec(w.segment.b) << ", \"clearance\": " << num(w.clearance) << ", \"num_points\": " << w.num_points
      << ", \"visible\": " << (w.visible ? "true" : "false") << "}";
  }
  o << "], \"covariance\": [";
  for (int i = 0; i < 9; ++i) o << (i ? ", " : "") << num(m.covariance(i / 3, i % 3));
  o << "], \"scan_points\": " << m.scan_points << ", \"clusters\": " << m.clusters << ", \"hypotheses\": " << m.hypotheses
    << ", \"fit_rms\": " << num(m.fit_rms) << ", \"time_ms\": " << num(m.processing_time_ms) << "}";
  return o.str();
}

}  // namespace

int main(int argc, char** argv) {
  const std::string default_params = std::string(BERTH_CONFIG_DIR) + "/berth_perception.yaml";
  cli::CommandLine cl("berth_detect", "detect the U-shaped berth in one LiDAR scan file and print it as JSON");
  cl.addOption("--scan", "FILE", "scan file (JSON: angle_min, angle_increment, range_max, ranges; see docs/perception.md)");
  cl.addOption("--pose", "X,Y,PSI", "vessel pose at the scan (m, m, rad): output in the world frame");
  cl.addComponentFlags(default_params);
  try {
    cl.parse(argc, argv);
    params::Parameters p("berth_perception");
    const std::string pfile = cl.value("--params-file").value_or(default_params);
    if (cl.has("--params-file") || std::filesystem::exists(pfile)) p.loadFile(pfile);
    for (const auto& a : cl.values("--param")) p.setOverride(a);
    const DetectorConfig cfg = detectorConfigFromParameters(p);
    if (cl.has("--help")) {
      std::cout << cl.usage() << "\nParameters (node berth_perception):\n" << p.help();
      return 0;
    }
    p.finalize();
    if (!cl.has("--scan")) throw cli::UsageError("--scan FILE is required");
    Pose2 pose;
    const bool world = cl.has("--pose");
    if (world) {
      const auto v = *cl.numbers("--pose", 3);
      pose = {v[0], v[1], v[2]};
    }
    const ScanData scan = readScanJson(*cl.value("--scan"));
    DockDetector detector(cfg);
    const DockMeasurement m = detector.detect(scan.view(), pose);
    std::cout << toJson(m, world) << "\n";
    return 0;
  } catch (const cli::UsageError& e) {
    std::cerr << "berth_detect: " << e.what() << "\n\n" << cl.usage();
    return 2;
  } catch (const params::ParameterError& e) {
    std::cerr << "berth_detect: " << e.what() << "\n";
    return 2;
  } catch (const ScanFileError& e) {
    std::cerr << "berth_detect: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "berth_detect: error: " << e.what() << "\n";
    return 2;
  }
}
