// berth_record / berth_play: a recording of a running berth_sim holds the on-wire CDR of each
// sample (compared with an independent subscriber's bytes) in either storage (MCAP, the default,
// and sqlite3), the bag follows rosbag2's sqlite3 schema / rosbag2_storage_mcap's MCAP layout and
// metadata.yaml v5, berth_play puts the same bytes back on the wire, and berth_perception driven
// by the MCAP bag gives the detections it gives driven by the sqlite3 bag.
#include "bag_recording.hpp"
#include "berth/record/bag.hpp"
#include "berth/record/mcap.hpp"
#include "berth/record/msg_definitions.hpp"
#include "process_harness.hpp"
#include "raw_collector.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <set>

using namespace berth::testing;
using namespace std::chrono_literals;
namespace bd = berth::dds;
namespace br = berth::record;
using Bytes = std::vector<std::uint8_t>;

namespace {

std::map<std::string, std::vector<Bytes>> byTopic(const br::BagReader& bag) {
  std::map<std::int64_t, std::string> names;
  for (const auto& t : bag.topics()) names[t.id] = t.name;
  std::map<std::string, std::vector<Bytes>> out;
  for (const auto& m : bag.messages()) out[names[m.topic_id]].push_back(m.data);
  return out;
}

// `recorded` must equal `seen` but for a short prefix of either: samples sent before the recorder,
// or the test's own capture, had matched the writer (fresh-clone CI under ASan on a loaded machine
// once had the capture match /tf after both recorders).
void expectSameStream(const std::vector<Bytes>& seen, const std::vector<Bytes>& recorded, const std::string& what) {
  ASSERT_FALSE(recorded.empty()) << what;
  ASSERT_FALSE(seen.empty()) << what;
  std::size_t skip_seen = 0, skip_recorded = 0;
  const auto first = std::find(seen.begin(), seen.end(), recorded.front());
  if (first != seen.end()) {
    skip_seen = static_cast<std::size_t>(first - seen.begin());
  } else {
    const auto first_seen = std::find(recorded.begin(), recorded.end(), seen.front());
    ASSERT_NE(first_seen, recorded.end()) << what << ": no sample both on the wire and in the recording";
    skip_recorded = static_cast<std::size_t>(first_seen - recorded.begin());
  }
  EXPECT_LE(skip_seen, seen.size() / 10) << what << ": recorder missed too many leading samples";
  EXPECT_LE(skip_recorded, recorded.size() / 10) << what << ": the capture missed too many leading samples";
  ASSERT_EQ(recorded.size() - skip_recorded, seen.size() - skip_seen) << what;
  for (std::size_t i = 0; i + skip_recorded < recorded.size(); ++i) {
    ASSERT_EQ(recorded[skip_recorded + i], seen[skip_seen + i]) << what << ": sample " << i << " differs";
  }
}

struct Column {
  std::string name, type;
  bool not_null, pk;
};
std::vector<Column> columns(sqlite3* db, const std::string& table) {
  std::vector<Column> out;
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, ("PRAGMA table_info(" + table + ");").c_str(), -1, &st, nullptr);
  while (sqlite3_step(st) == SQLITE_ROW) {
    out.push_back({reinterpret_cast<const char*>(sqlite3_column_text(st, 1)),
                   reinterpret_cast<const char*>(sqlite3_column_text(st, 2)), sqlite3_column_int(st, 3) != 0,
                   sqlite3_column_int(st, 5) != 0});
  }
  sqlite3_finalize(st);
  return out;
}
std::int64_t scalar(sqlite3* db, const std::string& sql) {
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr);
  std::int64_t v = -1;
  if (sqlite3_step(st) == SQLITE_ROW) v = sqlite3_column_int64(st, 0);
  sqlite3_finalize(st);
  return v;
}

// The MCAP bag as rosbag2_storage_mcap writes one: metadata.yaml (storage mcap, the .mcap file,
// per-topic counts, times) agrees with the file, read here through its summary and every CRC;
// profile ros2; per type one ros2msg schema holding the complete .msg definition; per topic one
// cdr channel with the offered_qos_profiles metadata.yaml has.
void expectMcapBagLayout(const std::string& bag_dir) {
  const YAML::Node meta = YAML::LoadFile(bag_dir + "/metadata.yaml")["rosbag2_bagfile_information"];
  ASSERT_TRUE(meta);
  EXPECT_EQ(meta["version"].as<int>(), 5);
  EXPECT_EQ(meta["storage_identifier"].as<std::string>(), "mcap");
  EXPECT_EQ(meta["compression_format"].as<std::string>(), "");
  ASSERT_EQ(meta["relative_file_paths"].size(), 1u);
  EXPECT_EQ(meta["relative_file_paths"][0].as<std::string>(), "bag_0.mcap");
  ASSERT_EQ(meta["files"].size(), 1u);
  EXPECT_EQ(meta["files"][0]["path"].as<std::string>(), "bag_0.mcap");
  const br::mcap::Reader r(bag_dir + "/bag_0.mcap");
  EXPECT_EQ(r.profile(), "ros2");
  EXPECT_GE(r.chunkIndexes().size(), 1u);
  std::map<std::uint16_t, std::int64_t> counts;
  std::uint64_t t_min = UINT64_MAX, t_max = 0;
  for (const auto& m : r.messages()) {
    ++counts[m.channel_id];
    t_min = std::min(t_min, m.log_time);
    t_max = std::max(t_max, m.log_time);
    EXPECT_EQ(m.publish_time, m.log_time);
    ASSERT_GE(m.data.size(), 4u);
    EXPECT_EQ(Bytes(m.data.begin(), m.data.begin() + 4), (Bytes{0, 1, 0, 0})) << "CDR_LE encapsulation";
  }
  std::map<std::string, std::uint16_t> channel_of;
  for (const auto& [id, c] : r.channels()) {
    channel_of[c.topic] = id;
    EXPECT_EQ(c.message_encoding, "cdr") << c.topic;
    const auto& schema = r.schemas().at(c.schema_id);
    EXPECT_EQ(schema.encoding, "ros2msg") << c.topic;
    EXPECT_EQ(schema.data, br::ros2msgDefinition(schema.name)) << c.topic;
  }
  EXPECT_EQ(r.schemas().size(), std::set<std::string>([&] {
              std::set<std::string> types;
              for (const auto& [id, c] : r.channels()) types.insert(r.schemas().at(c.schema_id).name);
              return types;
            }()).size()) << "one schema per type";
  std::int64_t total = 0;
  for (const auto& t : meta["topics_with_message_count"]) {
    const auto tm = t["topic_metadata"];
    const std::string name = tm["name"].as<std::string>();
    ASSERT_TRUE(channel_of.count(name)) << name;
    const auto& c = r.channels().at(channel_of[name]);
    EXPECT_EQ(r.schemas().at(c.schema_id).name, tm["type"].as<std::string>()) << name;
    EXPECT_EQ(c.metadata.at("offered_qos_profiles"), tm["offered_qos_profiles"].as<std::string>()) << name;
    EXPECT_EQ(counts[channel_of[name]], t["message_count"].as<std::int64_t>()) << name;
    total += t["message_count"].as<std::int64_t>();
  }
  EXPECT_EQ(meta["topics_with_message_count"].size(), r.channels().size());
  EXPECT_EQ(meta["message_count"].as<std::int64_t>(), total);
  EXPECT_EQ(static_cast<std::int64_t>(r.statistics().message_count), total);
  EXPECT_EQ(meta["starting_time"]["nanoseconds_since_epoch"].as<std::uint64_t>(), t_min);
  EXPECT_EQ(meta["duration"]["nanoseconds"].as<std::uint64_t>(), t_max - t_min);
}

std::int64_t stampNs(const builtin_interfaces::msg::Time& t) {
  return std::int64_t{t.sec()} * 1000000000 + t.nanosec();
}

// The header stamp (ns) of a recorded message: CDR_LE, std_msgs/Header first (int32 sec, uint32 nanosec).
std::int64_t scanStampNs(const Bytes& d) {
  if (d.size() < 12) return -1;
  auto u32 = [&](std::size_t o) {
    return std::uint32_t(d[o]) | std::uint32_t(d[o + 1]) << 8 | std::uint32_t(d[o + 2]) << 16 | std::uint32_t(d[o + 3]) << 24;
  };
  return static_cast<std::int64_t>(static_cast<std::int32_t>(u32(4))) * 1000000000LL + u32(8);
}

// berth_perception on a fresh domain, driven by berth_play of `bag`'s /scan and /odom with the
// recorded timing: its detections by scan stamp (ns).
std::map<std::int64_t, berth_msgs::msg::DockDetection> perceptionOnBag(ProcessGroup& procs, const std::string& bag,
                                                                      const std::string& name, std::size_t scans) {
  DomainLease domain;
  const StopAllOnExit stop(procs);  // also on an early return: nothing outlives the lease
  const std::string d = std::to_string(domain.id());
  bd::Participant part(domain.id(), "berth_test_listener");
  std::mutex m;
  std::map<std::int64_t, berth_msgs::msg::DockDetection> got;
  auto sub = part.subscribe<berth_msgs::msg::DockDetection>(
      "/dock/detection", bd::QosProfile::kDefault, [&](const berth_msgs::msg::DockDetection& det, const auto&) {
        std::lock_guard<std::mutex> l(m);
        got[stampNs(det.header().stamp())] = det;
      });
  // As for an offline replay, so that a loaded machine (fresh-clone CI, ASan, tests beside) does
  // not change the answers. node.scan_queue: every scan is answered, in order; by default only the
  // newest is (live, a late answer is worth nothing), and a replay paced at 2.5 Hz still had a scan
  // overtaken now and then. node.odom_wait_s: the first odometry can come a second late (its
  // reliable reader matched the player after the first samples: they come with a repair), and
  // after the default 0.5 s the first scan was answered "no odometry yet".
  const int perc = procs.start(name + "_perception", {"berth_perception", "--domain", d, "--param",
                                                      "node.scan_queue=100", "--param", "node.odom_wait_s=5"});
  if (!procs.waitForLog(perc, "ready", 20s)) {
    ADD_FAILURE() << "berth_perception did not start\n" << procs.log(perc);
    return {};
  }
  for (int i = 0; i < 200 && sub->matched() == 0; ++i) std::this_thread::sleep_for(50ms);
  // The bag is of a lockstep run, recorded faster than real time: paced by its /clock it plays
  // at the simulated pace, here at half of it (2.5 Hz scans); played at its receive times, the
  // whole episode would come as one burst, more than the best-effort /scan reader's history holds.
  const auto play_start = std::chrono::steady_clock::now();
  const int play = procs.start(name + "_play", {"berth_play", "--domain", d, "--bag", bag, "--topics", "/scan,/odom",
                                                "--wait-s", "10", "--pace-by-clock", "--rate", "0.5"});
  EXPECT_EQ(procs.waitExit(play, 60s).value_or(-1), 0) << procs.log(play);
  EXPECT_GE(std::chrono::steady_clock::now() - play_start, 5000ms)
      << "a 3 s episode paced by its /clock at rate 0.5 plays for at least 5 s";
  for (int i = 0; i < 100; ++i) {
    {
      std::lock_guard<std::mutex> l(m);
      if (got.size() >= scans) break;
    }
    std::this_thread::sleep_for(50ms);
  }
  procs.signal(perc, SIGTERM);
  EXPECT_TRUE(procs.waitExit(perc, 10s).has_value()) << procs.log(perc);
  EXPECT_NE(procs.log(perc).find(" 0 superseded by newer ones"), std::string::npos) << procs.log(perc);
  std::lock_guard<std::mutex> l(m);
  return got;
}

}  // namespace

TEST(Ros2Bag, OfferedQosYamlRoundTripsAndReadsRosbag2Form) {
  const auto y = br::offeredQosYaml({false, false, 5});
  const auto q = br::parseOfferedQosYaml(y);
  EXPECT_FALSE(q.reliable);
  EXPECT_FALSE(q.transient_local);
  EXPECT_EQ(q.depth, 5);
  const auto l = br::parseOfferedQosYaml(br::offeredQosYaml({true, true, 1}));
  EXPECT_TRUE(l.reliable);
  EXPECT_TRUE(l.transient_local);
  // As `ros2 bag record` (Humble, v5) writes it.
  const auto r = br::parseOfferedQosYaml(
      "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n  deadline:\n    sec: 2147483647\n"
      "    nsec: 4294967295\n  liveliness: 1\n  avoid_ros_namespace_conventions: false");
  EXPECT_TRUE(r.reliable);
  EXPECT_FALSE(r.transient_local);
  EXPECT_EQ(r.depth, 1);
  EXPECT_EQ(br::ddsTypeName("sensor_msgs/msg/LaserScan"), "sensor_msgs::msg::dds_::LaserScan_");
  EXPECT_EQ(br::rosTypeName("berth_msgs::msg::dds_::ThrustCommand_"), "berth_msgs/msg/ThrustCommand");
  EXPECT_THROW(br::ddsTypeName("LaserScan"), std::invalid_argument);
}

TEST(Ros2Bag, RecordThenPlayKeepsOnWireBytes) {
  ProcessGroup procs(testOutputDir("ros2_bag_roundtrip"));
  const std::string bag_dir = procs.logDir() + "/bag";
  {
    DomainLease domain;
    const StopAllOnExit stop(procs);  // the block's processes end before its lease
    RawCollector capture(domain.id());
    capture.subscribe("/odom", "nav_msgs/msg/Odometry", bd::QosProfile::kDefault);
    capture.subscribe("/cmd_thrust", "berth_msgs/msg/ThrustCommand", bd::QosProfile::kDefault);
    recordSimRun(procs, domain, {{bag_dir, {}}}, &capture);  // the default storage: MCAP
    if (HasFatalFailure()) return;
    expectMcapBagLayout(bag_dir);
    br::BagReader bag(bag_dir);
    EXPECT_EQ(bag.storage(), br::Storage::kMcap);
    auto recorded = byTopic(bag);
    EXPECT_GT(recorded["/odom"].size(), 100u);  // 3 s at 50 Hz
    expectSameStream(capture.samples("/odom"), recorded["/odom"], "/odom");
    expectSameStream(capture.samples("/cmd_thrust"), recorded["/cmd_thrust"], "/cmd_thrust");
    // The bytes decode as the type the bag names.
    nav_msgs::msg::OdometryPubSubType t;
    nav_msgs::msg::Odometry o;
    eprosima::fastrtps::rtps::SerializedPayload_t p(static_cast<std::uint32_t>(recorded["/odom"].back().size()));
    std::memcpy(p.data, recorded["/odom"].back().data(), recorded["/odom"].back().size());
    p.length = static_cast<std::uint32_t>(recorded["/odom"].back().size());
    ASSERT_TRUE(t.deserialize(&p, &o));
    EXPECT_EQ(o.header().frame_id(), "map");
    EXPECT_EQ(o.child_frame_id(), "base_link");
    EXPECT_GT(bd::fromTimeMsg(o.header().stamp()), 2.5);
  }
  br::BagReader bag(bag_dir);
  auto recorded = byTopic(bag);
  ASSERT_FALSE(recorded["/tf_static"].empty());
  ASSERT_FALSE(recorded["/episode"].empty());

  // --fast into a fresh domain: every reliable sample arrives, byte for byte, in order.
  {
    DomainLease domain;
    const StopAllOnExit stop(procs);  // the block's processes end before its lease
    RawCollector sink(domain.id());
    sink.subscribe("/odom", "nav_msgs/msg/Odometry", bd::QosProfile::kDefault);
    sink.subscribe("/cmd_thrust", "berth_msgs/msg/ThrustCommand", bd::QosProfile::kDefault);
    sink.subscribe("/tf_static", "tf2_msgs/msg/TFMessage", bd::QosProfile::kLatched);
    sink.subscribe("/scan", "sensor_msgs/msg/LaserScan", bd::QosProfile::kSensorData);
    const int play = procs.start("play_fast", {"berth_play", "--domain", std::to_string(domain.id()), "--bag", bag_dir,
                                               "--fast", "--wait-s", "10", "--topics",
                                               "/odom,/cmd_thrust,/tf_static,/scan"});
    const auto rc = procs.waitExit(play, 60s);
    ASSERT_TRUE(rc.has_value()) << procs.log(play);
    ASSERT_EQ(*rc, 0) << procs.log(play);
    sink.waitCount("/odom", recorded["/odom"].size(), 5s);
    sink.waitCount("/cmd_thrust", recorded["/cmd_thrust"].size(), 5s);
    EXPECT_EQ(sink.samples("/odom"), recorded["/odom"]);
    EXPECT_EQ(sink.samples("/cmd_thrust"), recorded["/cmd_thrust"]);
    ASSERT_FALSE(sink.samples("/tf_static").empty());
    EXPECT_EQ(sink.samples("/tf_static").back(), recorded["/tf_static"].back());
    for (const auto& s : sink.samples("/scan")) {  // best effort: a subset, never altered
      EXPECT_NE(std::find(recorded["/scan"].begin(), recorded["/scan"].end(), s), recorded["/scan"].end());
    }
  }

  // Original timing: the replay takes as long as the recording spanned.
  {
    DomainLease domain;
    const StopAllOnExit stop(procs);  // the block's processes end before its lease
    RawCollector sink(domain.id());
    sink.subscribe("/odom", "nav_msgs/msg/Odometry", bd::QosProfile::kDefault);
    std::int64_t first = 0, last = 0;
    std::int64_t odom_id = -1;
    for (const auto& t : bag.topics()) {
      if (t.name == "/odom") odom_id = t.id;
    }
    for (const auto& m : bag.messages()) {
      if (m.topic_id != odom_id) continue;
      if (!first) first = m.timestamp_ns;
      last = m.timestamp_ns;
    }
    const double span = 1e-9 * static_cast<double>(last - first);
    const int play = procs.start("play_timed", {"berth_play", "--domain", std::to_string(domain.id()), "--bag", bag_dir,
                                                "--wait-s", "10", "--topics", "/odom"});
    ASSERT_TRUE(sink.waitCount("/odom", 1, 15s)) << procs.log(play);
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(sink.waitCount("/odom", recorded["/odom"].size(), 30s)) << procs.log(play);
    const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_NEAR(took, span, 0.25 * span + 0.05) << "recorded span " << span << " s";
    EXPECT_EQ(procs.waitExit(play, 10s).value_or(-1), 0) << procs.log(play);
    EXPECT_EQ(sink.samples("/odom"), recorded["/odom"]);
  }
}

TEST(Ros2Bag, BagFollowsRosbag2SqliteSchemaAndMetadataV5) {
  ProcessGroup procs(testOutputDir("ros2_bag_schema"));
  const std::string bag_dir = procs.logDir() + "/bag";
  DomainLease domain;
  recordSimRun(procs, domain, {{bag_dir, {"--storage", "sqlite3"}}}, nullptr);
  if (HasFatalFailure()) return;

  const YAML::Node meta = YAML::LoadFile(bag_dir + "/metadata.yaml")["rosbag2_bagfile_information"];
  ASSERT_TRUE(meta);
  EXPECT_EQ(meta["version"].as<int>(), 5);
  EXPECT_EQ(meta["storage_identifier"].as<std::string>(), "sqlite3");
  EXPECT_EQ(meta["compression_format"].as<std::string>(), "");
  EXPECT_EQ(meta["compression_mode"].as<std::string>(), "");
  ASSERT_EQ(meta["relative_file_paths"].size(), 1u);
  const std::string db_file = meta["relative_file_paths"][0].as<std::string>();
  EXPECT_EQ(db_file, "bag_0.db3");
  ASSERT_EQ(meta["files"].size(), 1u);
  EXPECT_EQ(meta["files"][0]["path"].as<std::string>(), db_file);

  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2((bag_dir + "/" + db_file).c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  const auto topics = columns(db, "topics");
  const std::vector<std::pair<std::string, std::string>> want_topics = {
      {"id", "INTEGER"}, {"name", "TEXT"}, {"type", "TEXT"}, {"serialization_format", "TEXT"},
      {"offered_qos_profiles", "TEXT"}};
  ASSERT_EQ(topics.size(), want_topics.size());
  for (std::size_t i = 0; i < topics.size(); ++i) {
    EXPECT_EQ(topics[i].name, want_topics[i].first);
    EXPECT_EQ(topics[i].type, want_topics[i].second);
    EXPECT_EQ(topics[i].pk, i == 0) << topics[i].name;
    if (i > 0) {
      EXPECT_TRUE(topics[i].not_null) << topics[i].name;
    }
  }
  const auto messages = columns(db, "messages");
  const std::vector<std::pair<std::string, std::string>> want_messages = {
      {"id", "INTEGER"}, {"topic_id", "INTEGER"}, {"timestamp", "INTEGER"}, {"data", "BLOB"}};
  ASSERT_EQ(messages.size(), want_messages.size());
  for (std::size_t i = 0; i < messages.size(); ++i) {
    EXPECT_EQ(messages[i].name, want_messages[i].first);
    EXPECT_EQ(messages[i].type, want_messages[i].second);
    EXPECT_EQ(messages[i].pk, i == 0) << messages[i].name;
    if (i > 0) {
      EXPECT_TRUE(messages[i].not_null) << messages[i].name;
    }
  }
  // An index whose only column is messages.timestamp.
  bool ts_index = false;
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(db, "SELECT il.name FROM pragma_index_list('messages') il;", -1, &st, nullptr);
  std::vector<std::string> indexes;
  while (sqlite3_step(st) == SQLITE_ROW) indexes.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)));
  sqlite3_finalize(st);
  for (const auto& ix : indexes) {
    sqlite3_prepare_v2(db, ("SELECT name FROM pragma_index_info('" + ix + "');").c_str(), -1, &st, nullptr);
    std::vector<std::string> cols;
    while (sqlite3_step(st) == SQLITE_ROW) cols.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)));
    sqlite3_finalize(st);
    ts_index = ts_index || cols == std::vector<std::string>{"timestamp"};
  }
  EXPECT_TRUE(ts_index) << "no index on messages(timestamp)";

  // Counts, times and topics: metadata.yaml agrees with the database.
  const std::int64_t total = scalar(db, "SELECT COUNT(*) FROM messages;");
  EXPECT_GT(total, 100);
  EXPECT_EQ(meta["message_count"].as<std::int64_t>(), total);
  EXPECT_EQ(meta["files"][0]["message_count"].as<std::int64_t>(), total);
  const std::int64_t t_min = scalar(db, "SELECT MIN(timestamp) FROM messages;");
  const std::int64_t t_max = scalar(db, "SELECT MAX(timestamp) FROM messages;");
  EXPECT_EQ(meta["starting_time"]["nanoseconds_since_epoch"].as<std::int64_t>(), t_min);
  EXPECT_EQ(meta["duration"]["nanoseconds"].as<std::int64_t>(), t_max - t_min);
  EXPECT_EQ(meta["files"][0]["starting_time"]["nanoseconds_since_epoch"].as<std::int64_t>(), t_min);
  const auto now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  EXPECT_LT(now_ns - t_min, std::int64_t{600} * 1000000000) << "timestamps are not ns since the epoch";
  EXPECT_EQ(scalar(db, "SELECT COUNT(*) FROM messages WHERE substr(data, 1, 4) != x'00010000';"), 0)
      << "data must start with the CDR_LE encapsulation header";
  EXPECT_EQ(scalar(db, "SELECT COUNT(*) FROM messages WHERE topic_id NOT IN (SELECT id FROM topics);"), 0);

  std::map<std::string, std::string> types;
  std::set<std::string> meta_topics;
  for (const auto& t : meta["topics_with_message_count"]) {
    const auto tm = t["topic_metadata"];
    const std::string name = tm["name"].as<std::string>();
    meta_topics.insert(name);
    types[name] = tm["type"].as<std::string>();
    EXPECT_EQ(tm["serialization_format"].as<std::string>(), "cdr");
    const auto qos = YAML::Load(tm["offered_qos_profiles"].as<std::string>());
    ASSERT_TRUE(qos.IsSequence()) << name;
    EXPECT_TRUE(qos[0]["reliability"]) << name;
    const std::int64_t n = scalar(
        db, "SELECT COUNT(*) FROM messages m JOIN topics t ON m.topic_id = t.id WHERE t.name = '" + name + "';");
    EXPECT_EQ(t["message_count"].as<std::int64_t>(), n) << name;
    EXPECT_EQ(scalar(db, "SELECT COUNT(*) FROM topics WHERE name = '" + name + "' AND type = '" + types[name] +
                             "' AND serialization_format = 'cdr';"),
              1)
        << name;
  }
  EXPECT_EQ(static_cast<std::int64_t>(meta_topics.size()), scalar(db, "SELECT COUNT(*) FROM topics;"));
  EXPECT_EQ(types["/scan"], "sensor_msgs/msg/LaserScan");
  EXPECT_EQ(types["/odom"], "nav_msgs/msg/Odometry");
  EXPECT_EQ(types["/tf"], "tf2_msgs/msg/TFMessage");
  EXPECT_EQ(types["/tf_static"], "tf2_msgs/msg/TFMessage");
  EXPECT_EQ(types["/clock"], "rosgraph_msgs/msg/Clock");
  EXPECT_EQ(types["/episode"], "berth_msgs/msg/EpisodeStatus");
  EXPECT_EQ(types["/cmd_thrust"], "berth_msgs/msg/ThrustCommand");
  const auto tf_static_qos = br::parseOfferedQosYaml(
      meta["topics_with_message_count"].size() ? [&] {
        for (const auto& t : meta["topics_with_message_count"]) {
          if (t["topic_metadata"]["name"].as<std::string>() == "/tf_static")
            return t["topic_metadata"]["offered_qos_profiles"].as<std::string>();
        }
        return std::string();
      }()
                                               : std::string());
  EXPECT_TRUE(tf_static_qos.transient_local);
  sqlite3_close(db);
}

// One run recorded by two berth_record at once, MCAP (the default) and sqlite3: each holds every
// sample the test's own subscriber saw; the two hold the same samples; and berth_perception
// driven by the MCAP bag answers every scan as it does driven by the sqlite3 bag.
TEST(Ros2Bag, McapAndSqliteRecordingsLoseNothingAndDriveThePerceptionAlike) {
  ProcessGroup procs(testOutputDir("ros2_bag_storages"));
  const std::string mcap_dir = procs.logDir() + "/mcap", sqlite_dir = procs.logDir() + "/sqlite";
  std::map<std::string, std::vector<Bytes>> seen;
  {
    DomainLease domain;
    const StopAllOnExit stop(procs);  // the block's processes end before its lease
    RawCollector capture(domain.id());
    for (const auto& [topic, type, qos] : {std::tuple{"/odom", "nav_msgs/msg/Odometry", bd::QosProfile::kDefault},
                                           {"/tf", "tf2_msgs/msg/TFMessage", bd::QosProfile::kDefault},
                                           {"/cmd_thrust", "berth_msgs/msg/ThrustCommand", bd::QosProfile::kDefault}}) {
      capture.subscribe(topic, type, qos);
    }
    recordSimRun(procs, domain, {{mcap_dir, {}}, {sqlite_dir, {"--storage", "sqlite3"}}}, &capture);
    if (HasFatalFailure()) return;
    for (const char* t : {"/odom", "/tf", "/cmd_thrust"}) seen[t] = capture.samples(t);
  }
  const br::BagReader mcap_bag(mcap_dir), sqlite_bag(sqlite_dir);
  ASSERT_EQ(mcap_bag.storage(), br::Storage::kMcap);
  ASSERT_EQ(sqlite_bag.storage(), br::Storage::kSqlite3);
  auto in_mcap = byTopic(mcap_bag), in_sqlite = byTopic(sqlite_bag);
  for (const char* t : {"/odom", "/tf", "/cmd_thrust"}) {
    expectSameStream(seen[t], in_mcap[t], std::string("mcap ") + t);
    expectSameStream(seen[t], in_sqlite[t], std::string("sqlite3 ") + t);
  }
  for (const auto& [topic, samples] : in_sqlite) {
    if (topic == "/scan") continue;  // best effort: compared below by count
    EXPECT_EQ(in_mcap[topic], samples) << topic;
  }
  const std::size_t scans = in_sqlite["/scan"].size();
  ASSERT_GE(scans, 10u);
  EXPECT_EQ(in_mcap["/scan"].size(), scans);

  const auto from_sqlite = perceptionOnBag(procs, sqlite_dir, "sqlite", scans);
  if (HasFailure()) return;
  const auto from_mcap = perceptionOnBag(procs, mcap_dir, "mcap", scans);
  // Which scans went unanswered (the first ones: a discovery race; scattered: the perception was
  // too slow for the pace), for the failure message.
  auto missing = [&](const std::map<std::int64_t, berth_msgs::msg::DockDetection>& got) {
    std::string m;
    for (const auto& s : in_sqlite["/scan"]) {
      const std::int64_t stamp = scanStampNs(s);
      if (!got.count(stamp)) m += " " + std::to_string(static_cast<double>(stamp) * 1e-9);
    }
    return m.empty() ? std::string(" none") : m;
  };
  EXPECT_GE(from_sqlite.size(), scans * 9 / 10) << "unanswered scans (sim time, s):" << missing(from_sqlite);
  EXPECT_GE(from_mcap.size(), scans * 9 / 10) << "unanswered scans (sim time, s):" << missing(from_mcap);
  // The two replays need not give bit-equal estimates: each pairs a scan with the odometry that
  // has arrived by then (two DDS streams, so their interleaving varies), and the replay's /scan is
  // best effort, so under load or ASan one replay can miss a scan and its tracker has one
  // measurement fewer. Fresh-clone CI runs saw 1-5 mm with the same scans answered and up to
  // 1.4 cm after a missed one; a wrong replay is off by far more, or not detected.
  std::size_t common = 0, detected = 0, same_history = 0;
  bool histories_equal = true;
  for (const auto& s : in_sqlite["/scan"]) {
    const std::int64_t stamp = scanStampNs(s);
    const auto a = from_sqlite.find(stamp);
    const auto b = from_mcap.find(stamp);
    if ((a == from_sqlite.end()) != (b == from_mcap.end())) histories_equal = false;
    if (a == from_sqlite.end() || b == from_mcap.end()) continue;
    ++common;
    EXPECT_EQ(a->second.detected(), b->second.detected()) << stamp;
    if (!a->second.detected() || !b->second.detected()) continue;
    ++detected;
    same_history += histories_equal;
    const double tol = 0.05;
    EXPECT_LT(std::hypot(a->second.center().x() - b->second.center().x(),
                         a->second.center().y() - b->second.center().y()),
              tol)
        << stamp << (histories_equal ? " (same scans answered so far)" : " (after a scan one replay missed)");
    EXPECT_NEAR(a->second.orientation(), b->second.orientation(), 0.02) << stamp;
  }
  std::printf("[bag replay] %zu scans answered by both, %zu with the dock, %zu of those with the same history\n"
              "[bag replay] unanswered (sim time, s): sqlite3%s; mcap%s\n",
              common, detected, same_history, missing(from_sqlite).c_str(), missing(from_mcap).c_str());
  EXPECT_GE(common, scans * 9 / 10);
  EXPECT_GE(detected, common / 2) << "the dock was seen in at least half the scans";
}

TEST(Ros2Bag, RecordRejectsBadUsage) {
  ProcessGroup procs(testOutputDir("ros2_bag_usage"));
  const int a = procs.start("noout", {"berth_record", "--domain", "0"});
  EXPECT_EQ(procs.waitExit(a, 10s).value_or(-1), 2) << procs.log(a);
  EXPECT_NE(procs.log(a).find("--out DIR is required"), std::string::npos) << procs.log(a);
  const int h = procs.start("help", {"berth_record", "--help"});
  EXPECT_EQ(procs.waitExit(h, 10s).value_or(-1), 0);
  EXPECT_NE(procs.log(h).find("--out"), std::string::npos) << procs.log(h);
  std::filesystem::create_directories(procs.logDir() + "/exists");
  const int e = procs.start("exists", {"berth_record", "--domain", "0", "--out", procs.logDir() + "/exists"});
  EXPECT_EQ(procs.waitExit(e, 10s).value_or(-1), 1) << procs.log(e);
  EXPECT_NE(procs.log(e).find("already exists"), std::string::npos) << procs.log(e);
  for (const auto& [flag, value, expected] :
       {std::tuple{"--storage", "db3", "--storage: storage 'db3': expected mcap or sqlite3"},
        {"--compression", "lz4", "--compression: compression 'lz4': expected none or zstd"}}) {
    const int b = procs.start(std::string("bad") + flag, {"berth_record", "--domain", "0", "--out",
                                                          procs.logDir() + "/bad", flag, value});
    EXPECT_EQ(procs.waitExit(b, 10s).value_or(-1), 2) << procs.log(b);
    EXPECT_NE(procs.log(b).find(expected), std::string::npos) << procs.log(b);
  }
  const int z = procs.start("sqlite_zstd", {"berth_record", "--domain", "0", "--out", procs.logDir() + "/bad",
                                            "--storage", "sqlite3", "--compression", "zstd"});
  EXPECT_EQ(procs.waitExit(z, 10s).value_or(-1), 2) << procs.log(z);
  EXPECT_NE(procs.log(z).find("only with --storage mcap"), std::string::npos) << procs.log(z);
  EXPECT_FALSE(std::filesystem::exists(procs.logDir() + "/bad"));
  const int p = procs.start("nobag", {"berth_play", "--domain", "0", "--bag", procs.logDir() + "/none"});
  EXPECT_EQ(procs.waitExit(p, 10s).value_or(-1), 1) << procs.log(p);
  EXPECT_NE(procs.log(p).find("no metadata.yaml"), std::string::npos) << procs.log(p);
  for (const auto& [args, expected] :
       {std::pair{std::vector<std::string>{"--rate", "0"}, "--rate: expected a number in (0, 1000]"},
        {{"--rate", "2", "--fast"}, "--rate: not with --fast"},
        {{"--fast", "--pace-by-clock"}, "--fast and --pace-by-clock: give one of them"}}) {
    std::vector<std::string> argv = {"berth_play", "--domain", "0", "--bag", procs.logDir() + "/none"};
    argv.insert(argv.end(), args.begin(), args.end());
    const int b = procs.start("badplay", argv);
    EXPECT_EQ(procs.waitExit(b, 10s).value_or(-1), 2) << procs.log(b);
    EXPECT_NE(procs.log(b).find(expected), std::string::npos) << procs.log(b);
  }
}
