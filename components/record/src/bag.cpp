#include "berth/record/bag.hpp"

#include <sqlite3.h>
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

// ---- writer --------------------------------------------------------------------------------
namespace {
void check(int rc, sqlite3* db, const std::string& what) {
  if (rc != SQLITE_OK && rc != SQLITE_DONE && rc != SQLITE_ROW) {
    throw BagError("sqlite3: " + what + ": " + (db ? sqlite3_errmsg(db) : sqlite3_errstr(rc)));
  }
}
}  // namespace

BagWriter::BagWriter(const std::string& dir) : dir_(dir) {
  if (fs::exists(dir_)) throw BagError("bag folder '" + dir_ + "' already exists: choose a new --out");
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw BagError("cannot create bag folder '" + dir_ + "': " + ec.message());
  db_file_ = fs::path(dir_).lexically_normal().filename().string();
  if (db_file_.empty()) db_file_ = fs::path(dir_).lexically_normal().parent_path().filename().string();
  db_file_ += "_0.db3";
  db_path_ = (fs::path(dir_) / db_file_).string();
  check(sqlite3_open(db_path_.c_str(), &db_), db_, "open " + db_path_);
  // rosbag2's default pragmas: no rollback journal on disk, no fsync per commit.
  exec("PRAGMA journal_mode=MEMORY;");
  exec("PRAGMA synchronous=OFF;");
  exec("CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
       "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);");
  exec("CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, "
       "data BLOB NOT NULL);");
  exec("CREATE INDEX timestamp_idx ON messages (timestamp ASC);");
  check(sqlite3_prepare_v2(db_, "INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?);", -1, &insert_,
                           nullptr),
        db_, "prepare insert");
}

BagWriter::~BagWriter() {
  try {
    close();
  } catch (...) {
  }
}

void BagWriter::exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    std::string m = err ? err : "?";
    sqlite3_free(err);
    throw BagError("sqlite3: " + std::string(sql) + ": " + m);
  }
}

std::int64_t BagWriter::addTopic(const BagTopic& topic) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!db_) throw BagError("bag is closed");
  for (const auto& t : topics_) {
    if (t.name == topic.name) return t.id;
  }
  sqlite3_stmt* st = nullptr;
  check(sqlite3_prepare_v2(db_,
                           "INSERT INTO topics (name, type, serialization_format, offered_qos_profiles) "
                           "VALUES (?, ?, ?, ?);",
                           -1, &st, nullptr),
        db_, "prepare topic insert");
  sqlite3_bind_text(st, 1, topic.name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st, 2, topic.type.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st, 3, topic.serialization_format.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st, 4, topic.offered_qos_profiles.c_str(), -1, SQLITE_TRANSIENT);
  const int rc = sqlite3_step(st);
  sqlite3_finalize(st);
  check(rc, db_, "insert topic " + topic.name);
  BagTopic t = topic;
  t.id = sqlite3_last_insert_rowid(db_);
  topics_.push_back(t);
  counts_[t.id] = 0;
  return t.id;
}

void BagWriter::write(std::int64_t topic_id, std::int64_t timestamp_ns, const std::uint8_t* data, std::size_t size) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!db_) throw BagError("bag is closed");
  if (!counts_.count(topic_id)) throw BagError("write to unknown topic id " + std::to_string(topic_id));
  if (!in_transaction_) {
    exec("BEGIN TRANSACTION;");
    in_transaction_ = true;
  }
  sqlite3_reset(insert_);
  sqlite3_bind_int64(insert_, 1, topic_id);
  sqlite3_bind_int64(insert_, 2, timestamp_ns);
  sqlite3_bind_blob(insert_, 3, data, static_cast<int>(size), SQLITE_TRANSIENT);
  check(sqlite3_step(insert_), db_, "insert message");
  if (total_ == 0 || timestamp_ns < first_ns_) first_ns_ = timestamp_ns;
  if (total_ == 0 || timestamp_ns > last_ns_) last_ns_ = timestamp_ns;
  ++total_;
  ++counts_[topic_id];
}

void BagWriter::flush() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (db_ && in_transaction_) {
    exec("COMMIT;");
    in_transaction_ = false;
  }
}

std::uint64_t BagWriter::messageCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return total_;
}

void BagWriter::close() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!db_) return;
  if (in_transaction_) exec("COMMIT;");
  in_transaction_ = false;
  sqlite3_finalize(insert_);
  insert_ = nullptr;
  sqlite3_close(db_);
  db_ = nullptr;

  const std::int64_t duration = total_ ? last_ns_ - first_ns_ : 0;
  std::ostringstream y;
  y << "rosbag2_bagfile_information:\n"
    << "  version: 5\n"
    << "  storage_identifier: sqlite3\n"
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
      << "      message_count: " << counts_[t.id] << "\n";
  }
  if (topics_.empty()) y << "    []\n";
  y << "  compression_format: \"\"\n"
    << "  compression_mode: \"\"\n"
    << "  relative_file_paths:\n    - " << db_file_ << "\n"
    << "  files:\n    - path: " << db_file_ << "\n"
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
BagReader::BagReader(const std::string& dir) {
  const fs::path meta = fs::path(dir) / "metadata.yaml";
  if (!fs::exists(meta)) throw BagError("'" + dir + "' is not a bag: no metadata.yaml");
  YAML::Node root;
  try {
    root = YAML::LoadFile(meta.string())["rosbag2_bagfile_information"];
  } catch (const YAML::Exception& e) {
    throw BagError(meta.string() + ": " + e.what());
  }
  if (!root) throw BagError(meta.string() + ": no rosbag2_bagfile_information");
  const auto storage = root["storage_identifier"] ? root["storage_identifier"].as<std::string>() : "";
  if (storage != "sqlite3") throw BagError(meta.string() + ": storage '" + storage + "' is not sqlite3");
  if (root["compression_format"] && !root["compression_format"].as<std::string>().empty()) {
    throw BagError(meta.string() + ": compressed bags are not supported");
  }
  for (const auto& f : root["relative_file_paths"]) db_paths_.push_back((fs::path(dir) / f.as<std::string>()).string());
  if (db_paths_.empty()) throw BagError(meta.string() + ": no relative_file_paths");
  for (const auto& path : db_paths_) {
    sqlite3* db = nullptr;
    check(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), db, "open " + path);
    sqlite3_stmt* st = nullptr;
    const int rc = sqlite3_prepare_v2(db, "SELECT id, name, type, serialization_format, offered_qos_profiles FROM topics;",
                                      -1, &st, nullptr);
    if (rc != SQLITE_OK) {
      const std::string m = sqlite3_errmsg(db);
      sqlite3_close(db);
      throw BagError(path + ": " + m);
    }
    while (sqlite3_step(st) == SQLITE_ROW) {
      BagTopic t;
      t.id = sqlite3_column_int64(st, 0);
      t.name = reinterpret_cast<const char*>(sqlite3_column_text(st, 1));
      t.type = reinterpret_cast<const char*>(sqlite3_column_text(st, 2));
      t.serialization_format = reinterpret_cast<const char*>(sqlite3_column_text(st, 3));
      t.offered_qos_profiles = reinterpret_cast<const char*>(sqlite3_column_text(st, 4));
      const bool known = std::any_of(topics_.begin(), topics_.end(), [&](const BagTopic& k) { return k.name == t.name; });
      if (!known) topics_.push_back(t);
    }
    sqlite3_finalize(st);
    sqlite3_close(db);
  }
}

BagReader::~BagReader() = default;

std::vector<BagMessage> BagReader::messages() const {
  std::vector<BagMessage> out;
  for (const auto& path : db_paths_) {
    sqlite3* db = nullptr;
    check(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), db, "open " + path);
    // This file's topic ids -> the reader's (by name).
    std::map<std::int64_t, std::int64_t> ids;
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(db, "SELECT id, name FROM topics;", -1, &st, nullptr);
    while (sqlite3_step(st) == SQLITE_ROW) {
      const std::string name = reinterpret_cast<const char*>(sqlite3_column_text(st, 1));
      for (const auto& t : topics_) {
        if (t.name == name) ids[sqlite3_column_int64(st, 0)] = t.id;
      }
    }
    sqlite3_finalize(st);
    check(sqlite3_prepare_v2(db, "SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id;", -1, &st,
                             nullptr),
          db, "select messages from " + path);
    while (sqlite3_step(st) == SQLITE_ROW) {
      BagMessage m;
      m.topic_id = ids.count(sqlite3_column_int64(st, 0)) ? ids[sqlite3_column_int64(st, 0)] : -1;
      m.timestamp_ns = sqlite3_column_int64(st, 1);
      const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(st, 2));
      m.data.assign(p, p + sqlite3_column_bytes(st, 2));
      out.push_back(std::move(m));
    }
    sqlite3_finalize(st);
    sqlite3_close(db);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const BagMessage& a, const BagMessage& b) { return a.timestamp_ns < b.timestamp_ns; });
  return out;
}

}  // namespace berth::record
