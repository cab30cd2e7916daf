// MCAP files (https://mcap.dev/spec, magic "\x89MCAP0\r\n"), written and read without any MCAP
// library: what rosbag2_storage_mcap writes and reads for a ROS 2 bag. No DDS in here.
//
// Writer layout (docs/ros2.md): Header (profile "ros2"), then Chunk records of about
// chunk_size uncompressed bytes (Schema and Channel records go into the chunk that first needs
// them, then Message records), each followed by one MessageIndex record per channel in it;
// DataEnd (CRC32 of the data section); the summary section: every Schema, every Channel,
// Statistics, one ChunkIndex per chunk; one SummaryOffset per summary group; Footer
// (summary_start, summary_offset_start, summary CRC); magic again.
//
// The reader goes through the footer and the summary (the indexed path), checks every CRC,
// every index against the records it points at, and reads each chunk (uncompressed or zstd).
// Any inconsistency throws McapError naming the file, the byte offset and what was expected.
#pragma once

#include "berth/record/bag.hpp"

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace berth::record::mcap {

/// The 8 magic bytes at both ends of an MCAP file.
inline constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Opcode : std::uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kMessageIndex = 0x07, kChunkIndex = 0x08, kAttachment = 0x09, kAttachmentIndex = 0x0A,
  kStatistics = 0x0B, kMetadata = 0x0C, kMetadataIndex = 0x0D, kSummaryOffset = 0x0E, kDataEnd = 0x0F,
};

/// CRC-32 (ISO-HDLC, as zlib's crc32): chain by passing the previous result.
std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc = 0);

/// What a corrupt or truncated file raises: "FILE: byte OFFSET: WHAT".
class McapError : public BagError {
 public:
  McapError(const std::string& file, std::uint64_t offset, const std::string& what);
};

/// The chunk record's compression field: "" or "zstd".
const char* chunkCompressionName(Compression c);

struct Schema {
  std::uint16_t id = 0;
  std::string name, encoding, data;
};

struct Channel {
  std::uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;
  std::map<std::string, std::string> metadata;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0, publish_time = 0;  ///< ns
  std::vector<std::uint8_t> data;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0, attachment_count = 0, metadata_count = 0, chunk_count = 0;
  std::uint64_t message_start_time = 0, message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

struct ChunkIndex {
  std::uint64_t message_start_time = 0, message_end_time = 0;
  std::uint64_t chunk_start_offset = 0, chunk_length = 0;
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0, uncompressed_size = 0;
};

struct WriterOptions {
  std::string profile = "ros2";
  std::string library = "berth_record";
  Compression compression = Compression::kNone;
  std::size_t chunk_size = 768 * 1024;  ///< uncompressed bytes per chunk (rosbag2's default)
  int zstd_level = 1;
};

/// Writes one MCAP file, streaming: chunks go to disk as they fill. Not thread-safe.
class Writer {
 public:
  Writer(const std::string& path, const WriterOptions& options);
  ~Writer();  // close()s, swallowing errors
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Ids are assigned from 1 (schemas) and 0 (channels) upwards.
  std::uint16_t addSchema(const std::string& name, const std::string& encoding, const std::string& data);
  std::uint16_t addChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                           const std::map<std::string, std::string>& metadata);
  void write(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time, const std::uint8_t* data,
             std::size_t size);
  /// Writes the open chunk (if any) to the file now, however small.
  void flushChunk();
  /// Hands what was written to the OS (the open chunk stays open: chunks keep their size).
  void flush();
  /// Last chunk, DataEnd, summary, footer, magic. Idempotent.
  void close();

  const Statistics& statistics() const { return stats_; }
  std::uint64_t bytesWritten() const { return offset_; }

 private:
  void out(const std::vector<std::uint8_t>& bytes);
  void writeSummary();

  std::string path_;
  WriterOptions options_;
  std::FILE* file_ = nullptr;
  std::uint64_t offset_ = 0;   // bytes written so far
  std::uint32_t data_crc_ = 0;  // CRC of everything written so far
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<ChunkIndex> chunk_indexes_;
  Statistics stats_;
  // The open chunk.
  std::vector<std::uint8_t> chunk_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::vector<std::uint32_t> channel_sequence_;  // next sequence per channel id
};

/// Reads a whole MCAP file through its summary; every check of the header comment is made here,
/// and the data section is walked record by record (messages outside chunks are read too).
class Reader {
 public:
  explicit Reader(const std::string& path);

  const std::string& profile() const { return profile_; }
  const std::string& library() const { return library_; }
  const std::map<std::uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<std::uint16_t, Channel>& channels() const { return channels_; }
  const Statistics& statistics() const { return stats_; }
  const std::vector<ChunkIndex>& chunkIndexes() const { return chunk_indexes_; }
  /// Every message of every chunk, in log-time order (ties: file order).
  const std::vector<Message>& messages() const { return messages_; }

 private:
  using IndexEntries = std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>>;
  void readSummary(std::uint64_t start, std::uint64_t end);
  void checkSummaryOffsets(std::uint64_t start, std::uint64_t end, std::uint64_t summary_start) const;
  void readChunk(const ChunkIndex& ci);
  void scanDataSection(std::uint64_t start);
  void checkMessageIndexes(const ChunkIndex& ci, const IndexEntries& seen) const;

  std::string path_;
  std::vector<std::uint8_t> bytes_;
  std::uint64_t data_end_ = 0;  // offset of the DataEnd record
  std::string profile_, library_;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  Statistics stats_;
  bool have_stats_ = false;
  std::vector<ChunkIndex> chunk_indexes_;
  std::vector<Message> messages_;
};

}  // namespace berth::record::mcap
