#include "berth/record/mcap.hpp"
#include "mcap_records.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <tuple>

namespace berth::record::mcap {

using detail::Out;

Writer::Writer(const std::string& path, const WriterOptions& options) : path_(path), options_(options) {
  file_ = std::fopen(path_.c_str(), "wb");
  if (!file_) throw BagError("cannot create " + path_ + ": " + std::strerror(errno));
  std::vector<std::uint8_t> head(kMagic, kMagic + 8);
  Out o(head);
  const auto r = o.beginRecord(kHeader);
  o.str(options_.profile);
  o.str(options_.library);
  o.endRecord(r);
  out(head);
}

Writer::~Writer() {
  try {
    close();
  } catch (...) {
  }
}

void Writer::out(const std::vector<std::uint8_t>& bytes) {
  if (bytes.empty()) return;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    throw BagError("cannot write " + path_ + ": " + std::strerror(errno));
  }
  data_crc_ = crc32(bytes.data(), bytes.size(), data_crc_);
  offset_ += bytes.size();
}

std::uint16_t Writer::addSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  if (!file_) throw BagError(path_ + " is closed");
  if (schemas_.size() >= 0xFFFE) throw BagError(path_ + ": too many schemas");
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data};
  Out o(chunk_);
  encodeSchema(o, s);
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

std::uint16_t Writer::addChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                 const std::map<std::string, std::string>& metadata) {
  if (!file_) throw BagError(path_ + " is closed");
  if (schema_id > schemas_.size()) throw BagError(path_ + ": channel " + topic + " names unknown schema id");
  if (channels_.size() >= 0xFFFF) throw BagError(path_ + ": too many channels");
  Channel c{static_cast<std::uint16_t>(channels_.size()), schema_id, topic, message_encoding, metadata};
  Out o(chunk_);
  encodeChannel(o, c);
  channels_.push_back(std::move(c));
  channel_sequence_.push_back(0);
  return channels_.back().id;
}

void Writer::write(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time,
                   const std::uint8_t* data, std::size_t size) {
  if (!file_) throw BagError(path_ + " is closed");
  if (channel_id >= channels_.size()) throw BagError(path_ + ": write to unknown channel id " + std::to_string(channel_id));
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
  Out o(chunk_);
  const auto r = o.beginRecord(kMessage);
  o.u16(channel_id);
  o.u32(channel_sequence_[channel_id]++);
  o.u64(log_time);
  o.u64(publish_time);
  o.raw(data, size);
  o.endRecord(r);
  chunk_start_ = chunk_has_messages_ ? std::min(chunk_start_, log_time) : log_time;
  chunk_end_ = chunk_has_messages_ ? std::max(chunk_end_, log_time) : log_time;
  chunk_has_messages_ = true;
  stats_.message_start_time = stats_.message_count ? std::min(stats_.message_start_time, log_time) : log_time;
  stats_.message_end_time = stats_.message_count ? std::max(stats_.message_end_time, log_time) : log_time;
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
  if (chunk_.size() >= options_.chunk_size) flushChunk();
}

void Writer::flushChunk() {
  if (!file_) return;
  if (!chunk_.empty()) {
    ChunkIndex ci;
    ci.message_start_time = chunk_has_messages_ ? chunk_start_ : 0;
    ci.message_end_time = chunk_has_messages_ ? chunk_end_ : 0;
    ci.chunk_start_offset = offset_;
    ci.compression = chunkCompressionName(options_.compression);
    ci.uncompressed_size = chunk_.size();
    const std::uint32_t crc = crc32(chunk_.data(), chunk_.size());
    std::vector<std::uint8_t> packed;
    if (options_.compression == Compression::kZstd) packed = detail::zstdCompress(chunk_, options_.zstd_level);
    const std::vector<std::uint8_t>& records = options_.compression == Compression::kZstd ? packed : chunk_;
    ci.compressed_size = records.size();
    std::vector<std::uint8_t> rec;
    rec.reserve(records.size() + 64);
    Out o(rec);
    const auto r = o.beginRecord(kChunk);
    o.u64(ci.message_start_time);
    o.u64(ci.message_end_time);
    o.u64(ci.uncompressed_size);
    o.u32(crc);
    o.str(ci.compression);
    o.u64(records.size());
    o.raw(records.data(), records.size());
    o.endRecord(r);
    out(rec);
    ci.chunk_length = rec.size();
    // One MessageIndex per channel with messages in this chunk, in channel id order.
    std::vector<std::uint8_t> idx;
    Out oi(idx);
    for (const auto& [channel, entries] : chunk_index_) {
      ci.message_index_offsets[channel] = offset_ + idx.size();
      const auto ir = oi.beginRecord(kMessageIndex);
      oi.u16(channel);
      oi.u32(static_cast<std::uint32_t>(entries.size() * 16));
      for (const auto& [t, at] : entries) {
        oi.u64(t);
        oi.u64(at);
      }
      oi.endRecord(ir);
    }
    out(idx);
    ci.message_index_length = idx.size();
    chunk_indexes_.push_back(std::move(ci));
    ++stats_.chunk_count;
    chunk_.clear();
    chunk_index_.clear();
    chunk_has_messages_ = false;
  }
}

void Writer::flush() {
  if (file_) std::fflush(file_);
}

// DataEnd, then the summary section (one group per record kind), the summary offsets, the footer.
void Writer::writeSummary() {
  std::vector<std::uint8_t> end;
  Out oe(end);
  const auto er = oe.beginRecord(kDataEnd);
  oe.u32(data_crc_);
  oe.endRecord(er);
  out(end);

  const std::uint64_t summary_start = offset_;
  std::vector<std::uint8_t> sum;
  Out o(sum);
  std::vector<std::tuple<Opcode, std::uint64_t, std::uint64_t>> groups;
  auto group = [&](Opcode op, auto&& body) {
    const std::size_t from = sum.size();
    body();
    if (sum.size() > from) groups.emplace_back(op, summary_start + from, sum.size() - from);
  };
  group(kSchema, [&] { for (const auto& s : schemas_) encodeSchema(o, s); });
  group(kChannel, [&] { for (const auto& c : channels_) encodeChannel(o, c); });
  stats_.schema_count = static_cast<std::uint16_t>(schemas_.size());
  stats_.channel_count = static_cast<std::uint32_t>(channels_.size());
  group(kStatistics, [&] { encodeStatistics(o, stats_); });
  group(kChunkIndex, [&] { for (const auto& ci : chunk_indexes_) encodeChunkIndex(o, ci); });
  const std::uint64_t offsets_start = summary_start + sum.size();
  for (const auto& [op, start, length] : groups) {
    const auto r = o.beginRecord(kSummaryOffset);
    o.u8(op);
    o.u64(start);
    o.u64(length);
    o.endRecord(r);
  }
  o.u8(kFooter);  // fixed length, written out: the CRC below covers it
  o.u64(20);
  o.u64(summary_start);
  o.u64(offsets_start);
  o.u32(crc32(sum.data(), sum.size()));  // everything from summary_start up to this field
  o.raw(kMagic, 8);
  out(sum);
}

void Writer::close() {
  if (!file_) return;
  flushChunk();
  writeSummary();
  const bool ok = std::fflush(file_) == 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok || !closed) throw BagError("cannot finish " + path_ + ": " + std::strerror(errno));
}

}  // namespace berth::record::mcap
