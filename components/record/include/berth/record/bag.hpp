// rosbag2 bags (sqlite3 or MCAP storage, metadata.yaml version 5) that `ros2 bag info` and
// `ros2 bag play` accept. No DDS in here: a bag stores each sample's serialized CDR as is
// (including the 4-byte encapsulation header) under a topic with its ROS 2 type name.
//
// Layout (docs/ros2.md, shared/reference/ros2-wire.md):
//   <dir>/metadata.yaml    root rosbag2_bagfile_information, version 5, storage_identifier
//                          sqlite3 or mcap
//   <dir>/<dirname>_0.db3  tables topics(id, name, type, serialization_format,
//                          offered_qos_profiles), messages(id, topic_id, timestamp, data),
//                          index on messages(timestamp); timestamps are ns since the epoch.
//   <dir>/<dirname>_0.mcap profile ros2, one schema (ros2msg) per type, one channel (cdr, with
//                          offered_qos_profiles) per topic, chunked and indexed (berth/record/mcap.hpp).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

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

/// rosbag2's storage plugins Berth writes and reads.
enum class Storage { kSqlite3, kMcap };
/// "mcap" / "sqlite3" (storage_identifier and the --storage words); throws std::invalid_argument.
Storage storageFromName(const std::string& name);
const char* storageName(Storage s);

/// Chunk compression inside an MCAP file (sqlite3 bags are never compressed).
enum class Compression { kNone, kZstd };
/// "none" / "zstd" (the --compression words); throws std::invalid_argument.
Compression compressionFromName(const std::string& name);

struct BagOptions {
  Storage storage = Storage::kSqlite3;  ///< berth_record defaults to mcap, as ROS 2 Jazzy
  Compression compression = Compression::kNone;
  std::size_t mcap_chunk_size = 768 * 1024;  ///< uncompressed bytes per MCAP chunk (rosbag2's default)
};

class StorageWriter;
class StorageReader;

/// Writes one bag. Thread-safe: write() may be called from DDS listener threads.
class BagWriter {
 public:
  /// Creates `dir` (which must not exist yet, like `ros2 bag record -o`) and the storage file
  /// <dirname>_0.db3 or <dirname>_0.mcap in it.
  explicit BagWriter(const std::string& dir, const BagOptions& options = {});
  ~BagWriter();  // close()s, swallowing errors
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  /// Adds a topic (once per name); returns its id.
  std::int64_t addTopic(const BagTopic& topic);
  void write(std::int64_t topic_id, std::int64_t timestamp_ns, const std::uint8_t* data, std::size_t size);
  /// Hands what was written to the storage (sqlite3: commits; MCAP: writes out to the OS, the
  /// open chunk stays open), so a crash loses at most the last interval / chunk.
  void flush();
  /// Finishes the storage file and writes metadata.yaml. Idempotent.
  void close();

  std::uint64_t messageCount() const;
  /// The storage file, e.g. DIR/DIR_0.mcap.
  const std::string& storagePath() const { return file_path_; }
  const BagOptions& options() const { return options_; }

 private:
  void writeMetadata() const;
  std::string dir_, file_name_, file_path_;
  BagOptions options_;
  mutable std::mutex mutex_;
  std::unique_ptr<StorageWriter> storage_;
  std::vector<BagTopic> topics_;
  std::map<std::int64_t, std::uint64_t> counts_;
  std::uint64_t total_ = 0;
  std::int64_t first_ns_ = 0, last_ns_ = 0;
};

/// Reads a bag written by BagWriter or by `ros2 bag record`: sqlite3 or MCAP storage, chosen by
/// metadata.yaml's storage_identifier (else by the files' extension), one file or more.
class BagReader {
 public:
  explicit BagReader(const std::string& dir);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  Storage storage() const { return storage_id_; }
  const std::vector<BagTopic>& topics() const;
  /// All messages of all files in timestamp order (ties: order in the files).
  std::vector<BagMessage> messages() const;

 private:
  Storage storage_id_ = Storage::kSqlite3;
  std::unique_ptr<StorageReader> storage_;
};

}  // namespace berth::record
