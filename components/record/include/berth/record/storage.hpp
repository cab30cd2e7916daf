// The two storages behind BagWriter / BagReader (sqlite3 and MCAP): one interface each way, so
// the bag folder, metadata.yaml, counts and times are handled once in bag.cpp.
#pragma once

#include "berth/record/bag.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace berth::record {

/// One storage file being written. Not thread-safe (BagWriter serializes the calls).
class StorageWriter {
 public:
  virtual ~StorageWriter() = default;
  /// `topic.id` is the bag's id for it (from 1).
  virtual void addTopic(const BagTopic& topic) = 0;
  virtual void write(std::int64_t topic_id, std::int64_t timestamp_ns, const std::uint8_t* data, std::size_t size) = 0;
  virtual void flush() = 0;
  virtual void close() = 0;
};

/// The storage files of one bag being read.
class StorageReader {
 public:
  virtual ~StorageReader() = default;
  /// One entry per topic name over all files (ids as in the first file naming it).
  virtual const std::vector<BagTopic>& topics() const = 0;
  /// All messages of all files in timestamp order (ties: order in the files).
  virtual std::vector<BagMessage> messages() const = 0;
};

std::unique_ptr<StorageWriter> makeSqliteWriter(const std::string& path);
std::unique_ptr<StorageWriter> makeMcapWriter(const std::string& path, const BagOptions& options);
std::unique_ptr<StorageReader> makeSqliteReader(const std::vector<std::string>& paths);
std::unique_ptr<StorageReader> makeMcapReader(const std::vector<std::string>& paths);

}  // namespace berth::record
