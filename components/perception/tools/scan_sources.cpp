#include "scan_sources.hpp"

#include "berth/perception/scan_cdr.hpp"
#include "berth/record/bag.hpp"

#include <algorithm>
#include <filesystem>
#include <map>

namespace berth::perception::tools {

namespace fs = std::filesystem;
namespace br = berth::record;

std::vector<std::string> expandScanPaths(const std::vector<std::string>& paths) {
  std::vector<std::string> out;
  for (const auto& p : paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<std::string> files;
      for (const auto& e : fs::directory_iterator(p, ec)) {
        if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path().string());
      }
      if (ec) throw ScanSourceError("--scan " + p + ": cannot list the folder: " + ec.message());
      if (files.empty()) throw ScanSourceError("--scan " + p + ": the folder holds no scan files (*.json)");
      std::sort(files.begin(), files.end());
      out.insert(out.end(), files.begin(), files.end());
    } else if (fs::exists(p, ec)) {
      out.push_back(p);
    } else {
      throw ScanSourceError("--scan " + p + ": no such file or folder");
    }
  }
  return out;
}

namespace {

struct OdomSample {
  double t;
  Pose2 pose;
};

// berth_perception's rule (perception_main.cpp, poseAt): interpolated between the samples around
// t, the newest held after it, the oldest before it.
Pose2 poseAt(const std::vector<OdomSample>& odom, double t) {
  if (odom.back().t <= t) return odom.back().pose;
  if (odom.front().t >= t) return odom.front().pose;
  const auto it = std::lower_bound(odom.begin(), odom.end(), t, [](const OdomSample& s, double v) { return s.t < v; });
  const OdomSample& a = *(it - 1);
  const OdomSample& b = *it;
  const double w = (b.t - a.t) > 0 ? (t - a.t) / (b.t - a.t) : 1.0;
  return {a.pose.x + w * (b.pose.x - a.pose.x), a.pose.y + w * (b.pose.y - a.pose.y),
          wrapAngle(a.pose.psi + w * wrapAngle(b.pose.psi - a.pose.psi))};
}

std::string topicList(const std::vector<br::BagTopic>& topics) {
  std::string s;
  for (const auto& t : topics) s += (s.empty() ? "" : ", ") + t.name + " (" + t.type + ")";
  return s.empty() ? "none" : s;
}

std::int64_t topicId(const std::vector<br::BagTopic>& topics, const std::string& name, const std::string& type,
                     const std::string& bag, bool required) {
  for (const auto& t : topics) {
    if (t.name != name) continue;
    if (t.type != type) throw ScanSourceError("--bag " + bag + ": topic " + name + " has type " + t.type + ": expected " + type);
    return t.id;
  }
  if (required) throw ScanSourceError("--bag " + bag + ": no topic " + name + "; the bag has " + topicList(topics));
  return -1;
}

}  // namespace

std::vector<ScanInput> readBagScans(const std::string& bag_dir, const BagScanOptions& options) {
  std::vector<br::BagMessage> messages;
  std::vector<br::BagTopic> topics;
  try {
    br::BagReader bag(bag_dir);
    topics = bag.topics();
    messages = bag.messages();
  } catch (const br::BagError& e) {
    throw ScanSourceError("--bag " + bag_dir + ": " + e.what());
  }
  const auto scan_id = topicId(topics, options.scan_topic, "sensor_msgs/msg/LaserScan", bag_dir, true);
  const auto odom_id = options.odom_topic.empty()
                           ? -1
                           : topicId(topics, options.odom_topic, "nav_msgs/msg/Odometry", bag_dir, false);
  std::vector<OdomSample> odom;
  std::vector<ScanInput> scans;
  std::map<std::int64_t, std::size_t> seen;
  for (const auto& m : messages) {
    const std::size_t n = seen[m.topic_id]++;
    const std::string where = bag_dir + ":" + (m.topic_id == scan_id ? options.scan_topic : options.odom_topic) + "#" +
                              std::to_string(n);
    try {
      if (m.topic_id == scan_id) {
        StampedScan s = decodeLaserScanCdr(m.data.data(), m.data.size());
        scans.push_back({where, s.stamp, std::nullopt, std::move(s.scan)});
      } else if (m.topic_id == odom_id) {
        const StampedPose p = decodeOdometryPoseCdr(m.data.data(), m.data.size());
        odom.push_back({p.stamp, p.pose});
      }
    } catch (const CdrDecodeError& e) {
      throw ScanSourceError("--bag " + where + ": " + e.what());
    }
  }
  if (scans.empty()) throw ScanSourceError("--bag " + bag_dir + ": topic " + options.scan_topic + " has no messages");
  std::stable_sort(odom.begin(), odom.end(), [](const OdomSample& a, const OdomSample& b) { return a.t < b.t; });
  if (!odom.empty()) {
    for (auto& s : scans) s.pose = poseAt(odom, *s.stamp);
  }
  return scans;
}

}  // namespace berth::perception::tools
