// rosbag2's sqlite3 storage: tables topics and messages, index on messages(timestamp).
#include "berth/record/storage.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <map>

namespace berth::record {

namespace {

void sqliteCheck(int rc, sqlite3* db, const std::string& what) {
  if (rc != SQLITE_OK && rc != SQLITE_DONE && rc != SQLITE_ROW) {
    throw BagError("sqlite3: " + what + ": " + (db ? sqlite3_errmsg(db) : sqlite3_errstr(rc)));
  }
}

std::string sqliteText(sqlite3_stmt* st, int column) {
  const auto* p = sqlite3_column_text(st, column);
  return p ? reinterpret_cast<const char*>(p) : "";
}

class SqliteWriter : public StorageWriter {
 public:
  explicit SqliteWriter(const std::string& path) : path_(path) {
    sqliteCheck(sqlite3_open(path_.c_str(), &db_), db_, "open " + path_);
    // rosbag2's default pragmas: no rollback journal on disk, no fsync per commit.
    exec("PRAGMA journal_mode=MEMORY;");
    exec("PRAGMA synchronous=OFF;");
    exec("CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
         "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);");
    exec("CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, "
         "data BLOB NOT NULL);");
    exec("CREATE INDEX timestamp_idx ON messages (timestamp ASC);");
    sqliteCheck(sqlite3_prepare_v2(db_, "INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?);", -1,
                                   &insert_, nullptr),
                db_, "prepare insert");
  }
  ~SqliteWriter() override {
    try {
      close();
    } catch (...) {
    }
  }

  void addTopic(const BagTopic& topic) override {
    sqlite3_stmt* st = nullptr;
    sqliteCheck(sqlite3_prepare_v2(db_,
                                   "INSERT INTO topics (id, name, type, serialization_format, offered_qos_profiles) "
                                   "VALUES (?, ?, ?, ?, ?);",
                                   -1, &st, nullptr),
                db_, "prepare topic insert");
    sqlite3_bind_int64(st, 1, topic.id);
    sqlite3_bind_text(st, 2, topic.name.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 3, topic.type.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 4, topic.serialization_format.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 5, topic.offered_qos_profiles.c_str(), -1, SQLITE_TRANSIENT);
    const int rc = sqlite3_step(st);
    sqlite3_finalize(st);
    sqliteCheck(rc, db_, "insert topic " + topic.name);
  }

  void write(std::int64_t topic_id, std::int64_t timestamp_ns, const std::uint8_t* data, std::size_t size) override {
    if (!in_transaction_) {
      exec("BEGIN TRANSACTION;");
      in_transaction_ = true;
    }
    sqlite3_reset(insert_);
    sqlite3_bind_int64(insert_, 1, topic_id);
    sqlite3_bind_int64(insert_, 2, timestamp_ns);
    sqlite3_bind_blob(insert_, 3, data, static_cast<int>(size), SQLITE_TRANSIENT);
    sqliteCheck(sqlite3_step(insert_), db_, "insert message");
  }

  void flush() override {
    if (db_ && in_transaction_) {
      exec("COMMIT;");
      in_transaction_ = false;
    }
  }

  void close() override {
    if (!db_) return;
    flush();
    sqlite3_finalize(insert_);
    insert_ = nullptr;
    sqlite3_close(db_);
    db_ = nullptr;
  }

 private:
  void exec(const char* sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
      std::string m = err ? err : "?";
      sqlite3_free(err);
      throw BagError("sqlite3: " + std::string(sql) + ": " + m);
    }
  }
  std::string path_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_ = nullptr;
  bool in_transaction_ = false;
};

// An open read-only database, closed on scope exit.
class SqliteFile {
 public:
  explicit SqliteFile(const std::string& path) : path_(path) {
    const int rc = sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr);
    if (rc != SQLITE_OK) {
      const std::string m = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
      sqlite3_close(db_);
      throw BagError("sqlite3: open " + path + ": " + m);
    }
  }
  ~SqliteFile() { sqlite3_close(db_); }
  SqliteFile(const SqliteFile&) = delete;
  SqliteFile& operator=(const SqliteFile&) = delete;
  sqlite3_stmt* prepare(const char* sql) const {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, sql, -1, &st, nullptr) != SQLITE_OK) {
      throw BagError(path_ + ": " + sqlite3_errmsg(db_));
    }
    return st;
  }

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
};

class SqliteReader : public StorageReader {
 public:
  explicit SqliteReader(const std::vector<std::string>& paths) : paths_(paths) {
    for (const auto& path : paths_) {
      const SqliteFile db(path);
      sqlite3_stmt* st = db.prepare("SELECT id, name, type, serialization_format, offered_qos_profiles FROM topics;");
      while (sqlite3_step(st) == SQLITE_ROW) {
        BagTopic t{sqlite3_column_int64(st, 0), sqliteText(st, 1), sqliteText(st, 2), sqliteText(st, 3),
                   sqliteText(st, 4)};
        const bool known =
            std::any_of(topics_.begin(), topics_.end(), [&](const BagTopic& k) { return k.name == t.name; });
        if (!known) topics_.push_back(t);
      }
      sqlite3_finalize(st);
    }
  }

  const std::vector<BagTopic>& topics() const override { return topics_; }

  std::vector<BagMessage> messages() const override {
    std::vector<BagMessage> out;
    for (const auto& path : paths_) {
      const SqliteFile db(path);
      // This file's topic ids -> the reader's (by name).
      std::map<std::int64_t, std::int64_t> ids;
      sqlite3_stmt* st = db.prepare("SELECT id, name FROM topics;");
      while (sqlite3_step(st) == SQLITE_ROW) {
        const std::string name = sqliteText(st, 1);
        for (const auto& t : topics_) {
          if (t.name == name) ids[sqlite3_column_int64(st, 0)] = t.id;
        }
      }
      sqlite3_finalize(st);
      st = db.prepare("SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id;");
      while (sqlite3_step(st) == SQLITE_ROW) {
        BagMessage m;
        const auto id = ids.find(sqlite3_column_int64(st, 0));
        m.topic_id = id != ids.end() ? id->second : -1;
        m.timestamp_ns = sqlite3_column_int64(st, 1);
        const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(st, 2));
        if (p) m.data.assign(p, p + sqlite3_column_bytes(st, 2));
        out.push_back(std::move(m));
      }
      sqlite3_finalize(st);
    }
    std::stable_sort(out.begin(), out.end(),
                     [](const BagMessage& a, const BagMessage& b) { return a.timestamp_ns < b.timestamp_ns; });
    return out;
  }

 private:
  std::vector<std::string> paths_;
  std::vector<BagTopic> topics_;
};

}  // namespace

std::unique_ptr<StorageWriter> makeSqliteWriter(const std::string& path) { return std::make_unique<SqliteWriter>(path); }

std::unique_ptr<StorageReader> makeSqliteReader(const std::vector<std::string>& paths) {
  return std::make_unique<SqliteReader>(paths);
}

}  // namespace berth::record
