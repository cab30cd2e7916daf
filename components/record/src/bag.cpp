#include "berth/record/bag.hpp"

#include "berth/record/storage.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace berth::record {

namespace fs = std::filesystem;

// ---- offered QoS ---------------------------------------------------------------------------
namespace {
// rmw enums as rosbag2 writes them: history 1 keep_last; reliability 1 reliable, 2 best effort;
// durability 1 transient_local, 2 volatile; liveliness 1 automatic. Infinite durations as
// rosbag2 v5 writes them (RMW_DURATION_INFINITE split into sec/nsec).
constexpr const char* kInfinite = "\n    sec: 2147483647\n    nsec: 4294967295";

std::string yamlQuoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out + "\"";
}
}  // namespace

std::string offeredQosYaml(const OfferedQos& q) {
  std::ostringstream s;
  s << "- history: 1\n  depth: " << q.depth << "\n  reliability: " << (q.reliable ? 1 : 2)
    << "\n  durability: " << (q.transient_local ? 1 : 2) << "\n  deadline:" << kInfinite << "\n  lifespan:" << kInfinite
    << "\n  liveliness: 1\n  liveliness_lease_duration:" << kInfinite << "\n  avoid_ros_namespace_conventions: false";
  return s.str();
}

OfferedQos parseOfferedQosYaml(const std::string& yaml) {
  OfferedQos q;
  if (yaml.empty()) return q;
  const YAML::Node n = YAML::Load(yaml);
  if (!n.IsSequence() || n.size() == 0) return q;
  const YAML::Node p = n[0];
  auto enumOf = [](const YAML::Node& v, int def) {
    if (!v) return def;
    try {
      return v.as<int>();
    } catch (const YAML::Exception&) {  // newer rosbag2 writes names
      const auto s = v.as<std::string>();
      if (s == "reliable" || s == "transient_local") return 1;
      if (s == "best_effort" || s == "volatile") return 2;
      return def;
    }
  };
  q.reliable = enumOf(p["reliability"], 1) != 2;
  q.transient_local = enumOf(p["durability"], 2) == 1;
  if (p["depth"]) q.depth = std::max(1, p["depth"].as<int>());
  return q;
}

// ---- names ---------------------------------------------------------------------------------
Storage storageFromName(const std::string& name) {
  if (name == "mcap") return Storage::kMcap;
  if (name == "sqlite3") return Storage::kSqlite3;
  throw std::invalid_argument("storage '" + name + "': expected mcap or sqlite3");
}

const char* storageName(Storage s) { return s == Storage::kMcap ? "mcap" : "sqlite3"; }

Compression compressionFromName(const std::string& name) {
  if (name == "none") return Compression::kNone;
  if (name == "zstd") return Compression::kZstd;
  throw std::invalid_argument("compression '" + name + "': expected none or zstd");
}

// ---- writer --------------------------------------------------------------------------------
BagWriter::BagWriter(const std::string& dir, const BagOptions& options) : dir_(dir), options_(options) {
  if (options_.storage == Storage::kSqlite3 && options_.compression != Compression::kNone) {
    throw BagError("compression is for the mcap storage only (sqlite3 bags are written uncompressed)");
  }
  if (fs::exists(dir_)) throw BagError("bag folder '" + dir_ + "' already exists: choose a new --out");
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw BagError("cannot create bag folder '" + dir_ + "': " + ec.message());
  file_name_ = fs::path(dir_).lexically_normal().filename().string();
  if (file_name_.empty()) file_name_ = fs::path(dir_).lexically_normal().parent_path().filename().string();
  file_name_ += options_.storage == Storage::kMcap ? "_0.mcap" : "_0.db3";
  file_path_ = (fs::path(dir_) / file_name_).string();
  storage_ = options_.storage == Storage::kMcap ? makeMcapWriter(file_path_, options_) : makeSqliteWriter(file_path_);
}

BagWriter::~BagWriter() {
  try {
    close();
  } catch (...) {
  }
}

std::int64_t BagWriter::addTopic(const BagTopic& topic) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!storage_) throw BagError("bag is closed");
  for (const auto& t : topics_) {
    if (t.name == topic.name) return t.id;
  }
  BagTopic t = topic;
  t.id = static_cast<std::int64_t>(topics_.size() + 1);
  storage_->addTopic(t);
  topics_.push_back(t);
  counts_[t.id] = 0;
  return t.id;
}

void BagWriter::write(std::int64_t topic_id, std::int64_t timestamp_ns, const std::uint8_t* data, std::size_t size) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!storage_) throw BagError("bag is closed");
  if (!counts_.count(topic_id)) throw BagError("write to unknown topic id " + std::to_string(topic_id));
  storage_->write(topic_id, timestamp_ns, data, size);
  if (total_ == 0 || timestamp_ns < first_ns_) first_ns_ = timestamp_ns;
  if (total_ == 0 || timestamp_ns > last_ns_) last_ns_ = timestamp_ns;
  ++total_;
  ++counts_[topic_id];
}

void BagWriter::flush() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (storage_) storage_->flush();
}

std::uint64_t BagWriter::messageCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return total_;
}

void BagWriter::close() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!storage_) return;
  auto storage = std::move(storage_);
  storage->close();
  writeMetadata();
}

// metadata.yaml as rosbag2 writes it (version 5). An MCAP file's chunk compression is inside the
// storage, as with rosbag2_storage_mcap's presets: compression_format / _mode stay "" (they name
// rosbag2's own per-file or per-message compression, which a player would undo).
void BagWriter::writeMetadata() const {
  const std::int64_t duration = total_ ? last_ns_ - first_ns_ : 0;
  std::ostringstream y;
  y << "rosbag2_bagfile_information:\n"
    << "  version: 5\n"
    << "  storage_identifier: " << storageName(options_.storage) << "\n"
    << "  duration:\n    nanoseconds: " << duration << "\n"
    << "  starting_time:\n    nanoseconds_since_epoch: " << first_ns_ << "\n"
    << "  message_count: " << total_ << "\n"
    << "  topics_with_message_count:\n";
  for (const auto& t : topics_) {
    y << "    - topic_metadata:\n"
      << "        name: " << t.name << "\n"
      << "        type: " << t.type << "\n"
      << "        serialization_format: " << t.serialization_format << "\n"
      << "        offered_qos_profiles: " << yamlQuoted(t.offered_qos_profiles) << "\n"
      << "      message_count: " << counts_.at(t.id) << "\n";
  }
  if (topics_.empty()) y << "    []\n";
  y << "  compression_format: \"\"\n"
    << "  compression_mode: \"\"\n"
    << "  relative_file_paths:\n    - " << file_name_ << "\n"
    << "  files:\n    - path: " << file_name_ << "\n"
    << "      starting_time:\n        nanoseconds_since_epoch: " << first_ns_ << "\n"
    << "      duration:\n        nanoseconds: " << duration << "\n"
    << "      message_count: " << total_ << "\n";
  // Written to a temporary name and renamed, so a reader never sees half a file.
  const fs::path tmp = fs::path(dir_) / "metadata.yaml.tmp";
  {
    std::ofstream out(tmp);
    out << y.str();
    if (!out) throw BagError("cannot write " + tmp.string());
  }
  fs::rename(tmp, fs::path(dir_) / "metadata.yaml");
}

// ---- reader --------------------------------------------------------------------------------
namespace {
// The storage of a bag: metadata.yaml's storage_identifier, else the files' extension.
Storage bagStorage(const YAML::Node& root, const std::vector<std::string>& files, const std::string& meta) {
  const auto id = root["storage_identifier"] ? root["storage_identifier"].as<std::string>() : "";
  if (!id.empty()) {
    try {
      return storageFromName(id);
    } catch (const std::invalid_argument&) {
      throw BagError(meta + ": storage_identifier '" + id + "': expected mcap or sqlite3");
    }
  }
  const auto ext = fs::path(files.front()).extension().string();
  if (ext == ".mcap") return Storage::kMcap;
  if (ext == ".db3") return Storage::kSqlite3;
  throw BagError(meta + ": no storage_identifier, and '" + files.front() + "' is neither .mcap nor .db3");
}
}  // namespace

BagReader::BagReader(const std::string& dir) {
  const fs::path meta = fs::path(dir) / "metadata.yaml";
  if (!fs::exists(meta)) throw BagError("'" + dir + "' is not a bag: no metadata.yaml");
  YAML::Node root;
  std::vector<std::string> files;
  try {
    root = YAML::LoadFile(meta.string())["rosbag2_bagfile_information"];
    if (!root) throw BagError(meta.string() + ": no rosbag2_bagfile_information");
    if (root["compression_format"] && !root["compression_format"].as<std::string>().empty()) {
      throw BagError(meta.string() + ": rosbag2-compressed bags (compression_format '" +
                     root["compression_format"].as<std::string>() + "') are not supported");
    }
    for (const auto& f : root["relative_file_paths"]) files.push_back((fs::path(dir) / f.as<std::string>()).string());
  } catch (const YAML::Exception& e) {
    throw BagError(meta.string() + ": " + e.what());
  }
  if (files.empty()) throw BagError(meta.string() + ": no relative_file_paths");
  storage_id_ = bagStorage(root, files, meta.string());
  storage_ = storage_id_ == Storage::kMcap ? makeMcapReader(files) : makeSqliteReader(files);
}

BagReader::~BagReader() = default;

const std::vector<BagTopic>& BagReader::topics() const { return storage_->topics(); }

std::vector<BagMessage> BagReader::messages() const { return storage_->messages(); }

}  // namespace berth::record
