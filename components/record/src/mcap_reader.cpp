#include "berth/record/mcap.hpp"
#include "mcap_records.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>

namespace berth::record::mcap {

using detail::In;
using detail::nextRecord;

namespace {
constexpr std::uint64_t kMcapFooterRecordSize = 1 + 8 + 20;
constexpr std::uint64_t kMcapDataEndRecordSize = 1 + 8 + 4;
// A chunk's uncompressed size is taken from the file: bound it before allocating.
constexpr std::uint64_t kMcapMaxChunkBytes = std::uint64_t{1} << 30;

std::string mcapHex32(std::uint32_t v) {
  char buf[11];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

std::uint64_t mcapReadLe(const std::vector<std::uint8_t>& b, std::uint64_t at, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(b[at + static_cast<std::uint64_t>(i)]) << (8 * i);
  return v;
}

// The record at `at` must be `op` with content length `len` (fixed-size records).
void mcapExpectFixedRecord(const std::string& path, const std::vector<std::uint8_t>& b, std::uint64_t at, Opcode op,
                       std::uint64_t len, const char* name) {
  if (b[at] != op || mcapReadLe(b, at + 1, 8) != len) {
    throw McapError(path, at, std::string("expected the ") + name + " record (opcode " + std::to_string(op) +
                                  ", length " + std::to_string(len) + ")");
  }
}
/// A Message record's body (the rest of `content`); its channel must be one of `channels` (a
/// map keyed by channel id), else McapError at `at` in `file`.
template <class ChannelMap>
Message mcapDecodeMessage(In& content, const ChannelMap& channels, const std::string& file, std::uint64_t at) {
  Message m;
  m.channel_id = content.u16();
  m.sequence = content.u32();
  m.log_time = content.u64();
  m.publish_time = content.u64();
  m.data.assign(content.here(), content.here() + content.left());
  if (!channels.count(m.channel_id)) {
    throw McapError(file, at, "message on channel " + std::to_string(m.channel_id) + ", which the summary lacks");
  }
  return m;
}

}  // namespace

Reader::Reader(const std::string& path) : path_(path) {
  std::ifstream f(path_, std::ios::binary | std::ios::ate);
  if (!f) throw BagError("cannot open " + path_);
  bytes_.resize(static_cast<std::size_t>(f.tellg()));
  f.seekg(0);
  if (!f.read(reinterpret_cast<char*>(bytes_.data()), static_cast<std::streamsize>(bytes_.size()))) {
    throw BagError("cannot read " + path_);
  }
  const std::uint64_t n = bytes_.size();
  if (n < 8 || std::memcmp(bytes_.data(), kMagic, 8) != 0) {
    throw McapError(path_, 0, "expected the MCAP magic \\x89MCAP0\\r\\n (not an MCAP file)");
  }
  In all(path_, 8, bytes_.data() + 8, n - 8);
  auto header = nextRecord(all);
  if (header.opcode != kHeader) throw McapError(path_, 8, "expected the Header record (opcode 1) after the magic");
  profile_ = header.content.str("header profile");
  library_ = header.content.str("header library");
  const std::uint64_t min_tail = kMcapDataEndRecordSize + kMcapFooterRecordSize + 8;
  if (n < all.offset() + min_tail || std::memcmp(bytes_.data() + n - 8, kMagic, 8) != 0) {
    throw McapError(path_, n < 8 ? 0 : n - 8,
                    "expected a Footer record and the closing MCAP magic at the end (truncated or unfinished file?)");
  }
  const std::uint64_t footer = n - 8 - kMcapFooterRecordSize;
  mcapExpectFixedRecord(path_, bytes_, footer, kFooter, 20, "Footer");
  const std::uint64_t summary_start = mcapReadLe(bytes_, footer + 9, 8);
  const std::uint64_t offsets_start = mcapReadLe(bytes_, footer + 17, 8);
  const auto summary_crc = static_cast<std::uint32_t>(mcapReadLe(bytes_, footer + 25, 4));
  if (summary_start == 0) throw McapError(path_, footer, "the footer names no summary section (unindexed file)");
  if (summary_start < all.offset() + kMcapDataEndRecordSize || summary_start > footer ||
      (offsets_start != 0 && (offsets_start < summary_start || offsets_start > footer))) {
    throw McapError(path_, footer, "footer: summary_start " + std::to_string(summary_start) +
                                       " / summary_offset_start " + std::to_string(offsets_start) +
                                       " do not lie between the header and the footer");
  }
  const std::uint32_t got_summary = crc32(bytes_.data() + summary_start, footer + 25 - summary_start);
  if (summary_crc != 0 && got_summary != summary_crc) {
    throw McapError(path_, summary_start, "summary CRC mismatch: the footer says " + mcapHex32(summary_crc) +
                                              ", the bytes give " + mcapHex32(got_summary));
  }
  data_end_ = summary_start - kMcapDataEndRecordSize;
  mcapExpectFixedRecord(path_, bytes_, data_end_, kDataEnd, 4, "DataEnd");
  const auto data_crc = static_cast<std::uint32_t>(mcapReadLe(bytes_, data_end_ + 9, 4));
  const std::uint32_t got_data = crc32(bytes_.data(), data_end_);
  if (data_crc != 0 && got_data != data_crc) {
    throw McapError(path_, data_end_, "data section CRC mismatch: DataEnd says " + mcapHex32(data_crc) +
                                          ", the bytes give " + mcapHex32(got_data));
  }
  readSummary(summary_start, offsets_start ? offsets_start : footer);
  if (offsets_start) checkSummaryOffsets(offsets_start, footer, summary_start);
  for (const auto& ci : chunk_indexes_) readChunk(ci);
  scanDataSection(all.offset());
  if (have_stats_) {
    std::map<std::uint16_t, std::uint64_t> counts;
    for (const auto& m : messages_) ++counts[m.channel_id];
    if (stats_.message_count != messages_.size() || stats_.chunk_count != chunk_indexes_.size() ||
        (!stats_.channel_message_counts.empty() && stats_.channel_message_counts != counts)) {
      throw McapError(path_, summary_start, "Statistics say " + std::to_string(stats_.message_count) +
                                                " messages in " + std::to_string(stats_.chunk_count) +
                                                " chunks; the indexed chunks hold " +
                                                std::to_string(messages_.size()) + " in " +
                                                std::to_string(chunk_indexes_.size()) + " (or per-channel counts differ)");
    }
  }
  std::stable_sort(messages_.begin(), messages_.end(),
                   [](const Message& a, const Message& b) { return a.log_time < b.log_time; });
}

void Reader::readSummary(std::uint64_t start, std::uint64_t end) {
  In in(path_, start, bytes_.data() + start, end - start);
  while (in.left() > 0) {
    auto r = nextRecord(in);
    if (r.opcode == kSchema) {
      auto s = detail::decodeSchema(r.content);
      schemas_[s.id] = std::move(s);
    } else if (r.opcode == kChannel) {
      auto c = detail::decodeChannel(r.content);
      if (c.schema_id != 0 && !schemas_.count(c.schema_id)) {
        throw McapError(path_, r.start, "channel " + c.topic + " names schema " + std::to_string(c.schema_id) +
                                            ", which the summary lacks");
      }
      channels_[c.id] = std::move(c);
    } else if (r.opcode == kStatistics) {
      stats_ = detail::decodeStatistics(r.content);
      have_stats_ = true;
    } else if (r.opcode == kChunkIndex) {
      chunk_indexes_.push_back(detail::decodeChunkIndex(r.content));
    } else if (r.opcode == kFooter || r.opcode == kHeader || r.opcode == kDataEnd || r.opcode == kMessage ||
               r.opcode == kChunk) {
      throw McapError(path_, r.start, "a record with opcode " + std::to_string(r.opcode) + " in the summary section");
    }  // other records (attachment / metadata indexes, summary offsets) are not needed here
  }
}

// Walks the data section record by record (every length must fit): each Chunk must be one the
// summary indexes; Messages outside chunks (valid MCAP, though rosbag2 writes none) are read too.
void Reader::scanDataSection(std::uint64_t start) {
  std::uint64_t indexed = 0;
  In in(path_, start, bytes_.data() + start, data_end_ - start);
  while (in.left() > 0) {
    auto r = nextRecord(in);
    if (r.opcode == kChunk) {
      const bool known = std::any_of(chunk_indexes_.begin(), chunk_indexes_.end(),
                                     [&](const ChunkIndex& ci) { return ci.chunk_start_offset == r.start; });
      if (!known) throw McapError(path_, r.start, "a chunk that no ChunkIndex of the summary names");
      ++indexed;
    } else if (r.opcode == kMessage) {
      messages_.push_back(mcapDecodeMessage(r.content, channels_, path_, r.start));
    } else if (r.opcode == kHeader || r.opcode == kFooter || r.opcode == kDataEnd) {
      throw McapError(path_, r.start, "record opcode " + std::to_string(r.opcode) + " inside the data section");
    }
  }
  if (indexed != chunk_indexes_.size()) {
    throw McapError(path_, start, "the summary indexes " + std::to_string(chunk_indexes_.size()) +
                                      " chunks, the data section holds " + std::to_string(indexed));
  }
}

// Each SummaryOffset names a group of records of its opcode inside the summary section.
void Reader::checkSummaryOffsets(std::uint64_t start, std::uint64_t end, std::uint64_t summary_start) const {
  In in(path_, start, bytes_.data() + start, end - start);
  while (in.left() > 0) {
    auto r = nextRecord(in);
    if (r.opcode != kSummaryOffset) {
      throw McapError(path_, r.start, "expected a SummaryOffset record (opcode 14) in the summary offset section");
    }
    const std::uint8_t op = r.content.u8();
    const std::uint64_t group = r.content.u64(), length = r.content.u64();
    if (group < summary_start || group >= start || length > start - group || bytes_[group] != op) {
      throw McapError(path_, r.start, "summary offset of opcode " + std::to_string(op) + " points at byte " +
                                          std::to_string(group) + ", not at a group of such records in the summary");
    }
  }
}

namespace {
// The records of a chunk: Schema and Channel copies must agree with the summary, every Message
// must name a known channel and lie in the chunk's time range. Returns the (log_time, offset)
// of each message per channel, for the message index check.
std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> readMcapChunkRecords(
    In in, const ChunkIndex& ci, const std::map<std::uint16_t, Schema>& schemas,
    const std::map<std::uint16_t, Channel>& channels, std::vector<Message>& out) {
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> seen;
  while (in.left() > 0) {
    auto r = nextRecord(in);
    if (r.opcode == kSchema) {
      const auto s = detail::decodeSchema(r.content);
      const auto it = schemas.find(s.id);
      if (it == schemas.end() || it->second.name != s.name || it->second.data != s.data) {
        throw McapError(in.file(), r.start, "schema " + std::to_string(s.id) + " differs from the summary's copy");
      }
    } else if (r.opcode == kChannel) {
      const auto c = detail::decodeChannel(r.content);
      const auto it = channels.find(c.id);
      if (it == channels.end() || it->second.topic != c.topic || it->second.metadata != c.metadata) {
        throw McapError(in.file(), r.start, "channel " + std::to_string(c.id) + " differs from the summary's copy");
      }
    } else if (r.opcode == kMessage) {
      Message m = mcapDecodeMessage(r.content, channels, in.file(), r.start);
      if (m.log_time < ci.message_start_time || m.log_time > ci.message_end_time) {
        throw McapError(in.file(), r.start, "message log_time " + std::to_string(m.log_time) +
                                                " outside the chunk's [message_start_time, message_end_time]");
      }
      seen[m.channel_id].emplace_back(m.log_time, r.start);
      out.push_back(std::move(m));
    } else {
      throw McapError(in.file(), r.start, "record opcode " + std::to_string(r.opcode) + " inside a chunk");
    }
  }
  return seen;
}
}  // namespace

void Reader::readChunk(const ChunkIndex& ci) {
  const std::uint64_t at = ci.chunk_start_offset;
  if (at < 8 || at > data_end_ || ci.chunk_length > data_end_ - at) {
    throw McapError(path_, at, "chunk index points at [" + std::to_string(at) + ", +" + std::to_string(ci.chunk_length) +
                                   ") outside the data section");
  }
  In span(path_, at, bytes_.data() + at, ci.chunk_length);
  auto r = nextRecord(span);
  if (r.opcode != kChunk || 9 + r.length != ci.chunk_length) {
    throw McapError(path_, at, "expected a Chunk record (opcode 6) of " + std::to_string(ci.chunk_length) +
                                   " bytes, as its chunk index says");
  }
  In c = r.content;
  c.u64();  // message_start_time / message_end_time: checked per message against the index
  c.u64();
  const std::uint64_t uncompressed_size = c.u64();
  const std::uint32_t crc = c.u32();
  const std::string compression = c.str("chunk compression");
  const std::uint64_t records_size = c.u64();
  In records = c.sub(records_size, "chunk records");
  if (compression != ci.compression || uncompressed_size != ci.uncompressed_size || records_size != ci.compressed_size) {
    throw McapError(path_, at, "chunk header (compression '" + compression + "', " + std::to_string(records_size) +
                                   " -> " + std::to_string(uncompressed_size) + " bytes) disagrees with its chunk index");
  }
  std::vector<std::uint8_t> inflated;
  const std::uint8_t* plain = records.here();
  if (compression == "zstd") {
    if (uncompressed_size > kMcapMaxChunkBytes) throw McapError(path_, at, "chunk uncompressed_size over 1 GiB");
    inflated = detail::zstdDecompress(records.here(), records.left(), uncompressed_size, path_, records.offset());
    plain = inflated.data();
  } else if (!compression.empty()) {
    throw McapError(path_, at, "chunk compression '" + compression + "': expected \"\" or zstd");
  } else if (records_size != uncompressed_size) {
    throw McapError(path_, at, "uncompressed chunk of " + std::to_string(records_size) + " bytes says uncompressed_size " +
                                   std::to_string(uncompressed_size));
  }
  const std::uint32_t got = crc32(plain, static_cast<std::size_t>(uncompressed_size));
  if (crc != 0 && got != crc) {
    throw McapError(path_, at, "chunk uncompressed_crc mismatch: the chunk says " + mcapHex32(crc) +
                                   ", its records give " + mcapHex32(got));
  }
  const std::string where = path_ + ": chunk at byte " + std::to_string(at) + ", uncompressed records";
  const auto seen = readMcapChunkRecords(In(where, 0, plain, static_cast<std::size_t>(uncompressed_size)), ci, schemas_,
                                     channels_, messages_);
  checkMessageIndexes(ci, seen);
}

// Every MessageIndex after the chunk lists exactly the (log_time, offset) of its channel's messages.
void Reader::checkMessageIndexes(const ChunkIndex& ci, const IndexEntries& seen) const {
  if (ci.message_index_offsets.empty()) return;  // "no message indexing available"
  const std::uint64_t from = ci.chunk_start_offset + ci.chunk_length;
  if (ci.message_index_length > data_end_ - from) {
    throw McapError(path_, from, "message_index_length runs past the data section");
  }
  for (const auto& [channel, offset] : ci.message_index_offsets) {
    if (offset < from || offset >= from + ci.message_index_length) {
      throw McapError(path_, offset, "message index of channel " + std::to_string(channel) +
                                         " lies outside the chunk's message index records");
    }
    In in(path_, offset, bytes_.data() + offset, from + ci.message_index_length - offset);
    auto r = nextRecord(in);
    if (r.opcode != kMessageIndex || r.content.u16() != channel) {
      throw McapError(path_, offset, "expected the MessageIndex record (opcode 7) of channel " + std::to_string(channel));
    }
    In entries = r.content.sub(r.content.u32(), "message index records");
    std::vector<std::pair<std::uint64_t, std::uint64_t>> listed;
    while (entries.left() > 0) {
      const std::uint64_t t = entries.u64();
      listed.emplace_back(t, entries.u64());
    }
    const auto it = seen.find(channel);
    if (it == seen.end() || it->second != listed) {
      throw McapError(path_, offset, "message index of channel " + std::to_string(channel) +
                                         " does not list the chunk's messages of that channel");
    }
  }
  if (seen.size() != ci.message_index_offsets.size()) {
    throw McapError(path_, from, "the chunk has messages on a channel without a message index");
  }
}

}  // namespace berth::record::mcap
