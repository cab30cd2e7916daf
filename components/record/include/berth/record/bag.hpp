// rosbag2 bags (sqlite3 storage, metadata.yaml version 5) that `ros2 bag info` and
// `ros2 bag play` accept. No DDS in here: a bag stores each sample's serialized CDR as is
// (including the 4-byte encapsulation header) under a topic with its ROS 2 type name.
//
// Layout (docs/ros2.md, shared/reference/ros2-wire.md):
//   <dir>/metadata.yaml   root rosbag2_bagfile_information, version 5, storage sqlite3
//   <dir>/<dirname>_0.db3 tables topics(id, name, type, serialization_format,
//                         offered_qos_profiles), messages(id, topic_id, timestamp, data),
//                         index on messages(timestamp); timestamps are ns since the epoch.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace berth::record {

class BagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The QoS a publisher offered, in the terms of rosbag2's offered_qos_profiles.
struct OfferedQos {
  bool reliable = true;
  bool transient_local = false;
  int depth = 10;
};
/// One-profile YAML list in rosbag2's v5 form (history/depth/reliability/durability/deadline...).
std::string offeredQosYaml(const OfferedQos& q);
/// Reads the first profile back (as written by rosbag2 or offeredQosYaml); defaults if empty.
OfferedQos parseOfferedQosYaml(const std::string& yaml);

struct BagTopic {
  std::int64_t id = 0;
  std::string name;  ///< ROS 2 name, e.g. /scan
  std::string type;  ///< ROS 2 type, e.g. sensor_msgs/msg/LaserScan
  std::string serialization_format = "cdr";
  std::string offered_qos_profiles;
};

struct BagMessage {
  std::int64_t topic_id = 0;
  std::int64_t timestamp_ns = 0;
  std::vector<std::uint8_t> data;
};

/// Writes one bag. Thread-safe: write() may be called from DDS listener threads.
class BagWriter {
 public:
  /// Creates `dir` (which must not exist yet, like `ros2 bag record -o`) and the .db3 in it.
  explicit BagWriter(const std::string& dir);
  ~BagWriter();  // close()s, swallowing errors
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  /// Adds a topic (once per name); returns its id.
  std::int64_t addTopic(const BagTopic& topic);
  void write(std::int64_t topic_id, std::int64_t timestamp_ns, const std::uint8_t* data, std::size_t size);
  /// Commits what was written so far (a crash then loses at most the last interval).
  void flush();
  /// Commits, closes the database and writes metadata.yaml. Idempotent.
  void close();

  std::uint64_t messageCount() const;
  const std::string& dbPath() const { return db_path_; }

 private:
  void exec(const char* sql);
  std::string dir_, db_file_, db_path_;
  mutable std::mutex mutex_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_ = nullptr;
  std::vector<BagTopic> topics_;
  std::map<std::int64_t, std::uint64_t> counts_;
  std::uint64_t total_ = 0;
  std::int64_t first_ns_ = 0, last_ns_ = 0;
  bool in_transaction_ = false;
};

/// Reads a bag written by BagWriter or by `ros2 bag record` (sqlite3 storage, one file or more).
class BagReader {
 public:
  explicit BagReader(const std::string& dir);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  const std::vector<BagTopic>& topics() const { return topics_; }
  /// All messages of all files in timestamp order (ties: insertion order).
  std::vector<BagMessage> messages() const;

 private:
  std::vector<std::string> db_paths_;
  std::vector<BagTopic> topics_;  // ids as in the first file
};

}  // namespace berth::record
