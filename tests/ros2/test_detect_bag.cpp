// berth_detect --bag on a real recording: berth_record records a running berth_sim over DDS (the
// LaserScan and Odometry CDR as Fast DDS serialized them), then berth_detect — which links no DDS
// — gives one JSON line per recorded scan, in bag order, with the scan's stamp and the dock found
// in the world frame at the simulator's dock (10, -5) from the bag's odometry. Both storages.
#include "berth/record/bag.hpp"
#include "process_harness.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <sys/wait.h>

using namespace berth::testing;
using namespace std::chrono_literals;
namespace br = berth::record;

namespace {

// berth_sim in front of the berth, the constant-thrust controller holding still, berth_record.
void recordFrontRun(ProcessGroup& procs, const DomainLease& domain, const std::string& bag_dir,
                    const std::vector<std::string>& record_flags) {
  const StopAllOnExit stop(procs);  // nothing of this run outlives the caller's lease
  std::vector<std::string> rec_argv = {"berth_record", "--domain", std::to_string(domain.id()), "--out", bag_dir};
  rec_argv.insert(rec_argv.end(), record_flags.begin(), record_flags.end());
  const int rec = procs.start("record", rec_argv);
  ASSERT_TRUE(procs.waitForLog(rec, "ready", 10s)) << procs.log(rec);
  const int sim = procs.start(
      "sim", {"berth_sim", "--domain", std::to_string(domain.id()), "--out", procs.logDir() + "/run", "--start",
              "6,-5,0", "--param", "lockstep.require_perception=false", "--param", "episode.max_time=3", "--param",
              "linger_s=0.5", "--param", "lockstep.startup_timeout_s=20"});
  for (const char* topic : {"/scan", "/odom"}) {
    ASSERT_TRUE(procs.waitForLog(rec, std::string("recording ") + topic + ": publisher matched", 15s))
        << topic << "\n" << procs.log(rec) << procs.log(sim);
  }
  const int ctl = procs.start("controller", {"berth_test_controller", "--domain", std::to_string(domain.id()),
                                             "--thrust", "0,0,0,0", "--wait-readers", "2"});
  ASSERT_TRUE(procs.waitForLog(ctl, "ready", 10s)) << procs.log(ctl);
  const auto code = procs.waitExit(sim, 60s);
  ASSERT_TRUE(code.has_value()) << procs.log(sim);
  ASSERT_EQ(*code, 0) << procs.log(sim);
  std::this_thread::sleep_for(300ms);
  procs.signal(rec, SIGTERM);
  const auto rc = procs.waitExit(rec, 10s);
  ASSERT_TRUE(rc.has_value() && *rc == 0) << procs.log(rec);
}

std::size_t scanCount(const std::string& bag_dir) {
  const br::BagReader bag(bag_dir);
  std::int64_t id = -1;
  for (const auto& t : bag.topics()) {
    if (t.name == "/scan") id = t.id;
  }
  std::size_t n = 0;
  for (const auto& m : bag.messages()) n += m.topic_id == id ? 1 : 0;
  return n;
}

double numberAfter(const std::string& line, const std::string& key) {
  auto at = line.find("\"" + key + "\": ");
  if (at == std::string::npos) return std::nan("");
  at += key.size() + 4;
  if (line[at] == '[') ++at;
  return std::strtod(line.c_str() + at, nullptr);
}

void expectDetectionsOfTheBag(const std::string& dir, const std::string& bag_dir) {
  const std::string out = dir + "/detect.jsonl", err = dir + "/detect.err";
  const std::string cmd = binDir() + "/berth_detect --bag " + bag_dir + " >" + out + " 2>" + err;
  const int st = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << readTextFile(err);
  std::vector<std::string> lines;
  std::istringstream in(readTextFile(out));
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  const std::size_t scans = scanCount(bag_dir);
  ASSERT_GE(scans, 10u);  // 3 s at 5 Hz, minus what the recorder may have missed at the start
  ASSERT_EQ(lines.size(), scans) << readTextFile(err);
  std::size_t near = 0;
  double last_stamp = -1.0;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const std::string& l = lines[k];
    EXPECT_NE(l.find(":/scan#" + std::to_string(k) + "\""), std::string::npos) << l;
    EXPECT_NE(l.find("\"frame\": \"world\""), std::string::npos) << l;  // from the bag's /odom
    const double stamp = numberAfter(l, "stamp");
    EXPECT_GT(stamp, last_stamp) << l;
    last_stamp = stamp;
    const auto c = l.find("\"center\": [");
    ASSERT_NE(c, std::string::npos) << l;
    const double x = numberAfter(l, "center");
    const double y = std::strtod(l.c_str() + l.find(',', c) + 1, nullptr);
    if (l.find("\"detected\": true") != std::string::npos && std::hypot(x - 10.0, y + 5.0) < 0.15) ++near;
  }
  EXPECT_GE(near, lines.size() * 9 / 10) << "scans with the dock within 0.15 m of (10, -5)";
  EXPECT_NE(readTextFile(err).find(std::to_string(scans) + " scans, "), std::string::npos) << readTextFile(err);
}

TEST(DetectBag, RecordedRunGivesOneWorldFrameDetectionPerScan) {
  DomainLease domain;  // first: released after every process of the test has stopped
  ProcessGroup procs(testOutputDir("detect_bag_sqlite3"));
  const std::string bag_dir = procs.logDir() + "/bag";
  recordFrontRun(procs, domain, bag_dir, {"--storage", "sqlite3"});
  if (HasFatalFailure()) return;
  ASSERT_EQ(br::BagReader(bag_dir).storage(), br::Storage::kSqlite3);
  expectDetectionsOfTheBag(procs.logDir(), bag_dir);
}

// The same on an MCAP recording (berth_record's default storage), zstd-compressed in small chunks
// so the scans span several chunks.
TEST(DetectBag, McapRecordingGivesOneWorldFrameDetectionPerScan) {
  DomainLease domain;  // first: released after every process of the test has stopped
  ProcessGroup procs(testOutputDir("detect_bag_mcap"));
  const std::string bag_dir = procs.logDir() + "/bag";
  recordFrontRun(procs, domain, bag_dir, {"--storage", "mcap", "--compression", "zstd", "--chunk-size-kib", "64"});
  if (HasFatalFailure()) return;
  ASSERT_EQ(br::BagReader(bag_dir).storage(), br::Storage::kMcap);
  expectDetectionsOfTheBag(procs.logDir(), bag_dir);
}

}  // namespace
