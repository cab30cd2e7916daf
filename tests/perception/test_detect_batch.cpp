// Recorded scans without DDS: the LaserScan/Odometry CDR decoder (both byte orders, truncated and
// hostile samples), and berth_detect's batch mode on several files, a folder and a sqlite3 bag
// written here (the bag of a real recorded run over DDS, either storage: tests/ros2).
#include "berth/perception/scan_cdr.hpp"
#include "berth/record/bag.hpp"

#include "synthetic.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

namespace berth::perception {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

// Plain CDR as Fast DDS writes it: encapsulation header, then each primitive aligned to its size
// counted from the end of the header.
class CdrOut {
 public:
  explicit CdrOut(bool little) : little_(little) { b_ = {0, static_cast<std::uint8_t>(little ? 1 : 0), 0, 0}; }
  template <class T>
  CdrOut& put(T v) {
    while ((b_.size() - 4) % sizeof(T)) b_.push_back(0);
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));  // the test host is little-endian
    for (std::size_t k = 0; k < sizeof(T); ++k) b_.push_back(raw[little_ ? k : sizeof(T) - 1 - k]);
    return *this;
  }
  CdrOut& str(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    for (char c : s) b_.push_back(static_cast<std::uint8_t>(c));
    b_.push_back(0);
    return *this;
  }
  Bytes bytes() const { return b_; }

 private:
  bool little_;
  Bytes b_;
};

void putStamp(CdrOut& o, double stamp) {
  const double sec = std::floor(stamp);
  o.put<std::int32_t>(static_cast<std::int32_t>(sec)).put<std::uint32_t>(static_cast<std::uint32_t>((stamp - sec) * 1e9));
}

Bytes laserScanCdr(const test::SyntheticScan& s, double stamp, bool little = true) {
  CdrOut o(little);
  putStamp(o, stamp);
  o.str("lidar");
  const float inc = static_cast<float>(s.angle_increment);
  o.put<float>(static_cast<float>(s.angle_min)).put<float>(static_cast<float>(s.angle_min + inc * (s.ranges.size() - 1)));
  o.put<float>(inc).put<float>(0.0f).put<float>(0.1f).put<float>(0.1f).put<float>(50.0f);
  o.put<std::uint32_t>(static_cast<std::uint32_t>(s.ranges.size()));
  for (float r : s.ranges) o.put<float>(r);
  o.put<std::uint32_t>(0);
  return o.bytes();
}

Bytes odometryCdr(double stamp, const Pose2& p, bool little = true) {
  CdrOut o(little);
  putStamp(o, stamp);
  o.str("map").str("base_link");
  o.put<double>(p.x).put<double>(p.y).put<double>(0.0);
  o.put<double>(0.0).put<double>(0.0).put<double>(std::sin(p.psi / 2)).put<double>(std::cos(p.psi / 2));
  for (int i = 0; i < 36 + 6 + 36; ++i) o.put<double>(0.0);  // covariance, twist, its covariance
  return o.bytes();
}

test::SyntheticScan dockScan(const Pose2& vessel) {
  return test::castScan(test::dockBoxes(DockTemplate{}, {10.0, -5.0, 0.0}), vessel, 0.05, 3);
}

std::string decodeError(const Bytes& b) {
  try {
    decodeLaserScanCdr(b.data(), b.size());
  } catch (const CdrDecodeError& e) {
    return e.what();
  }
  return "";
}

TEST(ScanCdr, DecodesLaserScanInBothByteOrders) {
  const auto scan = dockScan({6.0, -5.0, 0.0});
  for (bool little : {true, false}) {
    const Bytes b = laserScanCdr(scan, 12.25, little);
    const StampedScan s = decodeLaserScanCdr(b.data(), b.size());
    EXPECT_DOUBLE_EQ(s.stamp, 12.25);
    EXPECT_EQ(s.frame_id, "lidar");
    EXPECT_FLOAT_EQ(static_cast<float>(s.scan.angle_min), static_cast<float>(scan.angle_min));
    EXPECT_FLOAT_EQ(static_cast<float>(s.scan.range_max), 50.0f);
    ASSERT_EQ(s.scan.ranges.size(), scan.ranges.size());
    for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
      if (std::isfinite(scan.ranges[i])) {
        ASSERT_EQ(s.scan.ranges[i], scan.ranges[i]) << i;
      }
    }
  }
}

TEST(ScanCdr, DecodesOdometryPose) {
  for (bool little : {true, false}) {
    const Bytes b = odometryCdr(3.5, {6.5, -4.0, 0.3}, little);
    const StampedPose p = decodeOdometryPoseCdr(b.data(), b.size());
    EXPECT_DOUBLE_EQ(p.stamp, 3.5);
    EXPECT_DOUBLE_EQ(p.pose.x, 6.5);
    EXPECT_DOUBLE_EQ(p.pose.y, -4.0);
    EXPECT_NEAR(p.pose.psi, 0.3, 1e-12);
  }
  const Bytes b = odometryCdr(3.0, {6.5, -4.0, 0.3});
  EXPECT_THROW(decodeOdometryPoseCdr(b.data(), 100), CdrDecodeError);  // ends inside the covariance
}

TEST(ScanCdr, BadSamplesNameTheFieldAndOffset) {
  const Bytes good = laserScanCdr(dockScan({6.0, -5.0, 0.0}), 1.0);
  EXPECT_NE(decodeError(Bytes(good.begin(), good.begin() + 2)).find("encapsulation header"), std::string::npos);
  Bytes pl = good;
  pl[1] = 3;  // PL_CDR_LE: not a final type's encoding
  EXPECT_NE(decodeError(pl).find("plain CDR"), std::string::npos);
  const std::string cut = decodeError(Bytes(good.begin(), good.begin() + 200));
  EXPECT_NE(cut.find("field ranges at byte 56: expected 3600 floats, but only 144 bytes are left"), std::string::npos)
      << cut;
  const std::string end = decodeError(Bytes(good.begin(), good.end() - 2));  // inside intensities' length
  EXPECT_NE(end.find("field intensities"), std::string::npos) << end;
  EXPECT_NE(end.find("sample ends"), std::string::npos) << end;
  // A length that promises more than the sample holds is refused before any allocation.
  Bytes huge = good;
  const std::size_t count_at = 4 + 8 + 4 + 6 + 2 + 7 * 4;  // stamp, frame_id "lidar\0" + padding, 7 floats
  const std::uint32_t n = 0xFFFFFFF0u;
  std::memcpy(huge.data() + count_at, &n, 4);
  EXPECT_NE(decodeError(huge).find("floats, but only"), std::string::npos) << decodeError(huge);
  Bytes no_nul = good;
  no_nul[4 + 12 + 5] = 'x';  // frame_id's terminating NUL
  EXPECT_NE(decodeError(no_nul).find("header.frame_id"), std::string::npos);
  CdrOut zero(true);
  zero.put<std::int32_t>(0).put<std::uint32_t>(0).str("l");
  for (int i = 0; i < 7; ++i) zero.put<float>(0.0f);  // angle_increment 0
  zero.put<std::uint32_t>(0).put<std::uint32_t>(0);
  EXPECT_NE(decodeError(zero.bytes()).find("angle_increment"), std::string::npos) << decodeError(zero.bytes());
}

struct DetectRun {
  int code;
  std::string out, err;
  std::vector<std::string> lines() const {
    std::vector<std::string> l;
    std::istringstream in(out);
    for (std::string s; std::getline(in, s);) l.push_back(s);
    return l;
  }
};

DetectRun detect(const std::string& args) {
  const fs::path out = fs::temp_directory_path() / ("batch_out_" + std::to_string(::getpid()));
  const fs::path err = fs::temp_directory_path() / ("batch_err_" + std::to_string(::getpid()));
  const std::string cmd = std::string(BERTH_DETECT_EXE) + " " + args + " >" + out.string() + " 2>" + err.string();
  const int st = std::system(cmd.c_str());
  auto slurp = [](const fs::path& p) {
    std::stringstream ss;
    ss << std::ifstream(p).rdbuf();
    return ss.str();
  };
  DetectRun r{WIFEXITED(st) ? WEXITSTATUS(st) : -1, slurp(out), slurp(err)};
  fs::remove(out);
  fs::remove(err);
  return r;
}

/// The first number after `"key": [` (or `"key": `) in a JSON line.
double numberAfter(const std::string& line, const std::string& key) {
  auto at = line.find("\"" + key + "\": ");
  if (at == std::string::npos) return std::nan("");
  at += key.size() + 4;
  if (line[at] == '[') ++at;
  return std::strtod(line.c_str() + at, nullptr);
}

class DetectBatch : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("berth_detect_batch_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "scans");
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string writeScan(const std::string& name, const Pose2& vessel) {
    const auto s = dockScan(vessel);
    std::ofstream o(dir_ / "scans" / name);
    o.precision(9);
    o << "{\"angle_min\": " << s.angle_min << ", \"angle_increment\": " << s.angle_increment << ", \"range_max\": 50, \"ranges\": [";
    for (std::size_t i = 0; i < s.ranges.size(); ++i) {
      o << (i ? ", " : "");
      if (std::isfinite(s.ranges[i])) {
        o << s.ranges[i];
      } else {
        o << "null";
      }
    }
    o << "]}";
    return (dir_ / "scans" / name).string();
  }
  fs::path dir_;
};

TEST_F(DetectBatch, FolderAndSeveralFilesGiveOneLinePerScanInOrder) {
  writeScan("b.json", {6.0, -5.0, 0.0});
  writeScan("a.json", {5.0, -4.5, 0.1});
  writeScan("c.json", {6.5, -5.5, -0.1});
  std::ofstream(dir_ / "scans" / "notes.txt") << "not a scan";
  DetectRun r = detect("--scan " + (dir_ / "scans").string() + " --warmup 2");
  ASSERT_EQ(r.code, 0) << r.err;
  auto lines = r.lines();
  ASSERT_EQ(lines.size(), 3u) << r.out;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string name = std::string(1, static_cast<char>('a' + i)) + ".json\"";
    EXPECT_NE(lines[i].find(name), std::string::npos) << lines[i];
    EXPECT_NE(lines[i].find("\"detected\": true"), std::string::npos) << lines[i];
    EXPECT_NE(lines[i].find("\"frame\": \"vessel\""), std::string::npos) << lines[i];
    EXPECT_NE(lines[i].find("\"time_ms\": "), std::string::npos) << lines[i];
  }
  EXPECT_NE(r.err.find("3 scans, 3 detected; warm time per scan (ms): median"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("after 2 untimed warm-up"), std::string::npos) << r.err;
  // Files and folders mixed, as given; --pose puts every scan in the world frame.
  const std::string b = (dir_ / "scans" / "b.json").string();
  r = detect("--scan " + b + " --scan " + (dir_ / "scans").string() + " --pose 6,-5,0");
  ASSERT_EQ(r.code, 0) << r.err;
  lines = r.lines();
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_NEAR(numberAfter(lines[0], "center"), 10.0, 0.05) << lines[0];
  EXPECT_NE(lines[0].find("\"frame\": \"world\""), std::string::npos) << lines[0];
}

TEST_F(DetectBatch, BadFoldersAndFilesExitTwoNamingThem) {
  fs::create_directories(dir_ / "empty");
  DetectRun r = detect("--scan " + (dir_ / "empty").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("holds no scan files"), std::string::npos) << r.err;
  writeScan("a.json", {6.0, -5.0, 0.0});
  std::ofstream(dir_ / "scans" / "b.json") << "{\"angle_min\": 0, ";
  r = detect("--scan " + (dir_ / "scans").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("b.json"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");  // every file is read before the first detection
  EXPECT_EQ(detect("--scan " + (dir_ / "scans" / "a.json").string() + " --bag " + dir_.string()).code, 2);
  EXPECT_EQ(detect("--scan " + (dir_ / "scans" / "a.json").string() + " --topic /x").code, 2);
  EXPECT_EQ(detect("--scan " + (dir_ / "scans" / "a.json").string() + " --warmup -1").code, 2);
}

// A bag as berth_record writes it, with the scans of a vessel moving towards the dock and its
// odometry: every scan gets the pose interpolated at its stamp, so the dock is found in the world.
TEST_F(DetectBatch, SqliteBagGivesWorldFrameDetections) {
  const std::string bag = (dir_ / "bag").string();
  {
    record::BagWriter w(bag);
    const auto scan_id = w.addTopic({0, "/scan", "sensor_msgs/msg/LaserScan", "cdr", ""});
    const auto odom_id = w.addTopic({0, "/odom", "nav_msgs/msg/Odometry", "cdr", ""});
    for (int k = 0; k < 5; ++k) {
      const double t = 1.0 + k;
      const Pose2 at{4.0 + 0.4 * k, -5.0, 0.0};
      const Bytes o0 = odometryCdr(t - 0.5, {at.x - 0.2, at.y, 0.0});
      const Bytes o1 = odometryCdr(t + 0.5, {at.x + 0.2, at.y, 0.0});
      const Bytes s = laserScanCdr(dockScan(at), t);
      w.write(odom_id, k * 10, o0.data(), o0.size());
      w.write(scan_id, k * 10 + 1, s.data(), s.size());
      w.write(odom_id, k * 10 + 2, o1.data(), o1.size());
    }
    w.close();
  }
  DetectRun r = detect("--bag " + bag);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto lines = r.lines();
  ASSERT_EQ(lines.size(), 5u) << r.out;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    EXPECT_NE(lines[k].find(bag + ":/scan#" + std::to_string(k) + "\""), std::string::npos) << lines[k];
    EXPECT_NE(lines[k].find("\"stamp\": " + std::to_string(k + 1)), std::string::npos) << lines[k];
    EXPECT_NE(lines[k].find("\"frame\": \"world\""), std::string::npos) << lines[k];
    EXPECT_NEAR(numberAfter(lines[k], "center"), 10.0, 0.05) << lines[k];
  }
  r = detect("--bag " + bag + " --odom-topic ''");  // no odometry: the vessel frame
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.lines()[0].find("\"frame\": \"vessel\""), std::string::npos) << r.out;
  EXPECT_NEAR(numberAfter(r.lines()[0], "center"), 6.0, 0.05) << r.out;
  r = detect("--bag " + bag + " --topic /odom");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("topic /odom has type nav_msgs/msg/Odometry: expected sensor_msgs/msg/LaserScan"),
            std::string::npos) << r.err;
  r = detect("--bag " + bag + " --topic /lidar");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no topic /lidar; the bag has /scan (sensor_msgs/msg/LaserScan), /odom"), std::string::npos)
      << r.err;
}

TEST_F(DetectBatch, CorruptBagSampleExitsTwoNamingIt) {
  const std::string bag = (dir_ / "bag").string();
  {
    record::BagWriter w(bag);
    const auto id = w.addTopic({0, "/scan", "sensor_msgs/msg/LaserScan", "cdr", ""});
    const Bytes s = laserScanCdr(dockScan({6.0, -5.0, 0.0}), 1.0);
    w.write(id, 1, s.data(), s.size());
    w.write(id, 2, s.data(), 100);  // cut inside the ranges
    w.close();
  }
  const DetectRun r = detect("--bag " + bag);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(bag + ":/scan#1: sensor_msgs/msg/LaserScan CDR: field ranges"), std::string::npos) << r.err;
  EXPECT_EQ(detect("--bag " + (dir_ / "nothing").string()).code, 2);
}

}  // namespace
}  // namespace berth::perception
