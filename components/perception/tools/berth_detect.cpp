// berth_detect: the perception library on recorded scans; prints one JSON line per scan.
//   berth_detect --scan FILE.json|DIR [--scan ...] [--pose x,y,psi] [--params-file F] [--param k=v]...
//   berth_detect --bag DIR [--topic /scan] [--odom-topic /odom] [--pose x,y,psi] ...
// World frame when --pose is given or (bags) the bag's odometry covers the scan, else the vessel
// frame. One detector for all scans, warmed up on the first scan before timing (--warmup N), so
// each line's time_ms is a warm per-scan time; with more than one scan a summary goes to stderr.
// Exit 2 on bad usage or input, naming the flag, file or bag and what was expected.
#include "berth/core/cli.hpp"
#include "berth/core/parameters.hpp"
#include "berth/perception/detector.hpp"
#include "berth/perception/scan_json.hpp"
#include "scan_sources.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

namespace {

using namespace berth;
using namespace berth::perception;
using tools::ScanInput;

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
std::string vec(const Vec2& v) { return "[" + num(v.x()) + ", " + num(v.y()) + "]"; }
std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o += buf;
    } else {
      o += c;
    }
  }
  return o + "\"";
}

std::string toJson(const ScanInput& in, const DockMeasurement& m, bool world) {
  std::ostringstream o;
  o << "{\"source\": " << quoted(in.source);
  if (in.stamp) o << ", \"stamp\": " << num(*in.stamp);
  o << ", \"detected\": " << (m.detected ? "true" : "false") << ", \"frame\": \"" << (world ? "world" : "vessel")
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

/// The scans the command line names: --bag, or every --scan (files and folders), with --pose.
std::vector<ScanInput> inputsOf(const cli::CommandLine& cl) {
  if (cl.has("--bag") == cl.has("--scan")) throw cli::UsageError("give --scan FILE|DIR (repeatable) or --bag DIR");
  std::vector<ScanInput> in;
  if (cl.has("--bag")) {
    tools::BagScanOptions o;
    o.scan_topic = cl.value("--topic").value_or(o.scan_topic);
    o.odom_topic = cl.value("--odom-topic").value_or(o.odom_topic);
    in = tools::readBagScans(*cl.value("--bag"), o);
  } else {
    for (const auto& f : tools::expandScanPaths(cl.values("--scan"))) in.push_back({f, std::nullopt, std::nullopt, readScanJson(f)});
  }
  if (cl.has("--pose")) {
    const auto v = *cl.numbers("--pose", 3);
    for (auto& s : in) s.pose = Pose2{v[0], v[1], v[2]};
  }
  return in;
}

std::string ms3(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

void detectAll(const DetectorConfig& cfg, const std::vector<ScanInput>& inputs, long warmup) {
  DockDetector detector(cfg);
  const Pose2 first_pose = inputs.front().pose.value_or(Pose2{});
  for (long k = 0; k < warmup; ++k) detector.detect(inputs.front().scan.view(), first_pose);
  std::vector<double> ms;
  int detected = 0;
  for (const ScanInput& in : inputs) {
    const DockMeasurement m = detector.detect(in.scan.view(), in.pose.value_or(Pose2{}));
    std::cout << toJson(in, m, in.pose.has_value()) << "\n";
    ms.push_back(m.processing_time_ms);
    detected += m.detected ? 1 : 0;
  }
  std::cout.flush();
  if (inputs.size() > 1) {
    std::cerr << "berth_detect: " << inputs.size() << " scans, " << detected << " detected; warm time per scan (ms): median "
              << ms3(quantile(ms, 0.5)) << ", p95 " << ms3(quantile(ms, 0.95)) << ", max " << ms3(quantile(ms, 1.0))
              << " (after " << warmup << " untimed warm-up detection(s) of the first scan)\n";
  }
}

int fail(const std::string& what) {
  std::cerr << "berth_detect: " << what << "\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string default_params = std::string(BERTH_CONFIG_DIR) + "/berth_perception.yaml";
  cli::CommandLine cl("berth_detect", "detect the U-shaped berth in recorded LiDAR scans; one JSON line per scan");
  cl.addOption("--scan", "FILE|DIR", "scan file (JSON: angle_min, angle_increment, range_max, ranges; see "
               "docs/perception.md) or a folder of them (*.json in name order); repeatable", true);
  cl.addOption("--bag", "DIR", "rosbag2 bag (sqlite3 or mcap): every sensor_msgs/msg/LaserScan of --topic");
  cl.addOption("--topic", "NAME", "the bag's scan topic (default /scan)");
  cl.addOption("--odom-topic", "NAME", "the bag's nav_msgs/msg/Odometry topic for the world frame (default /odom)");
  cl.addOption("--pose", "X,Y,PSI", "vessel pose at every scan (m, m, rad): output in the world frame");
  cl.addOption("--warmup", "N", "untimed detections of the first scan before the timed ones (default 1)");
  cl.addComponentFlags(default_params);
  try {
    cl.parse(argc, argv);
    params::Parameters p("berth_perception");
    const auto files = cl.values("--params-file");  // in order: a later file overrides an earlier one
    if (files.empty() && std::filesystem::exists(default_params)) p.loadFile(default_params);
    for (const auto& f : files) p.loadFile(f);
    for (const auto& a : cl.values("--param")) p.setOverride(a);
    const DetectorConfig cfg = detectorConfigFromParameters(p);
    if (cl.has("--help")) {
      std::cout << cl.usage() << "\nParameters (node berth_perception):\n" << p.help();
      return 0;
    }
    p.finalize();
    const long warmup = cl.integer("--warmup", 0, 1000).value_or(1);
    if (!cl.has("--bag") && (cl.has("--topic") || cl.has("--odom-topic"))) {
      throw cli::UsageError("--topic and --odom-topic apply to --bag only");
    }
    detectAll(cfg, inputsOf(cl), warmup);
    return 0;
  } catch (const cli::UsageError& e) {
    std::cerr << "berth_detect: " << e.what() << "\n\n" << cl.usage();
    return 2;
  } catch (const params::ParameterError& e) {
    return fail(e.what());
  } catch (const ScanFileError& e) {
    return fail(e.what());
  } catch (const tools::ScanSourceError& e) {
    return fail(e.what());
  } catch (const std::exception& e) {
    return fail(std::string("error: ") + e.what());
  }
}
