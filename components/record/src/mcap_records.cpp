#include "mcap_records.hpp"

#include <zstd.h>

#include <array>
#include <stdexcept>

namespace berth::record::mcap {

namespace {
// Slicing-by-8 tables: table[0] is the classic byte table, table[k][i] the CRC of byte i followed
// by k zero bytes, so eight input bytes are folded in per step.
using CrcTables = std::array<std::array<std::uint32_t, 256>, 8>;
constexpr CrcTables makeCrcTables() {
  CrcTables t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[0][i] = c;
  }
  for (std::size_t k = 1; k < 8; ++k) {
    for (std::size_t i = 0; i < 256; ++i) t[k][i] = (t[k - 1][i] >> 8) ^ t[0][t[k - 1][i] & 0xFFu];
  }
  return t;
}
constexpr CrcTables kMcapCrcTables = makeCrcTables();

std::string mcapHexOpcode(std::uint8_t op) {
  const char* digits = "0123456789ABCDEF";
  return std::string("0x") + digits[op >> 4] + digits[op & 0xF];
}
}  // namespace

std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc) {
  const auto& t = kMcapCrcTables;
  crc = ~crc;
  for (; size >= 8; size -= 8, data += 8) {
    const std::uint32_t lo = crc ^ (static_cast<std::uint32_t>(data[0]) | static_cast<std::uint32_t>(data[1]) << 8 |
                                    static_cast<std::uint32_t>(data[2]) << 16 | static_cast<std::uint32_t>(data[3]) << 24);
    crc = t[7][lo & 0xFFu] ^ t[6][(lo >> 8) & 0xFFu] ^ t[5][(lo >> 16) & 0xFFu] ^ t[4][lo >> 24] ^ t[3][data[4]] ^
          t[2][data[5]] ^ t[1][data[6]] ^ t[0][data[7]];
  }
  for (std::size_t i = 0; i < size; ++i) crc = t[0][(crc ^ data[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

McapError::McapError(const std::string& file, std::uint64_t offset, const std::string& what)
    : BagError(file + ": byte " + std::to_string(offset) + ": " + what) {}

const char* chunkCompressionName(Compression c) { return c == Compression::kZstd ? "zstd" : ""; }

namespace detail {

// ---- writing -------------------------------------------------------------------------------
void Out::le(std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) buf_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

void Out::str(const std::string& s) {
  u32(static_cast<std::uint32_t>(s.size()));
  raw(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
}

void Out::stringMap(const std::map<std::string, std::string>& m) {
  std::uint32_t n = 0;
  for (const auto& [k, v] : m) n += static_cast<std::uint32_t>(8 + k.size() + v.size());
  u32(n);
  for (const auto& [k, v] : m) {
    str(k);
    str(v);
  }
}

void Out::countMap(const std::map<std::uint16_t, std::uint64_t>& m) {
  u32(static_cast<std::uint32_t>(m.size() * 10));
  for (const auto& [k, v] : m) {
    u16(k);
    u64(v);
  }
}

std::size_t Out::beginRecord(Opcode op) {
  u8(op);
  const std::size_t at = buf_.size();
  u64(0);
  return at;
}

void Out::endRecord(std::size_t at) {
  const std::uint64_t len = buf_.size() - at - 8;
  for (int i = 0; i < 8; ++i) buf_[at + i] = static_cast<std::uint8_t>(len >> (8 * i));
}

void encodeSchema(Out& o, const Schema& s) {
  const auto r = o.beginRecord(kSchema);
  o.u16(s.id);
  o.str(s.name);
  o.str(s.encoding);
  o.str(s.data);  // uint32-prefixed bytes: the same layout as a string
  o.endRecord(r);
}

void encodeChannel(Out& o, const Channel& c) {
  const auto r = o.beginRecord(kChannel);
  o.u16(c.id);
  o.u16(c.schema_id);
  o.str(c.topic);
  o.str(c.message_encoding);
  o.stringMap(c.metadata);
  o.endRecord(r);
}

void encodeStatistics(Out& o, const Statistics& s) {
  const auto r = o.beginRecord(kStatistics);
  o.u64(s.message_count);
  o.u16(s.schema_count);
  o.u32(s.channel_count);
  o.u32(s.attachment_count);
  o.u32(s.metadata_count);
  o.u32(s.chunk_count);
  o.u64(s.message_start_time);
  o.u64(s.message_end_time);
  o.countMap(s.channel_message_counts);
  o.endRecord(r);
}

void encodeChunkIndex(Out& o, const ChunkIndex& ci) {
  const auto r = o.beginRecord(kChunkIndex);
  o.u64(ci.message_start_time);
  o.u64(ci.message_end_time);
  o.u64(ci.chunk_start_offset);
  o.u64(ci.chunk_length);
  o.countMap(ci.message_index_offsets);
  o.u64(ci.message_index_length);
  o.str(ci.compression);
  o.u64(ci.compressed_size);
  o.u64(ci.uncompressed_size);
  o.endRecord(r);
}

// ---- reading -------------------------------------------------------------------------------
void In::fail(const std::string& what) const { throw McapError(file_, offset(), what); }

std::uint64_t In::le(int n, const char* what) {
  if (left() < static_cast<std::size_t>(n)) {
    fail(std::string("expected a ") + what + " (" + std::to_string(n) + " bytes), only " + std::to_string(left()) +
         " left in the record");
  }
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(data_[pos_ + i]) << (8 * i);
  pos_ += static_cast<std::size_t>(n);
  return v;
}

In In::sub(std::uint64_t n, const char* field) {
  if (n > left()) {
    fail(std::string("field ") + field + " says " + std::to_string(n) + " bytes, only " + std::to_string(left()) +
         " left in the record");
  }
  In s(file_, offset(), here(), static_cast<std::size_t>(n));
  pos_ += static_cast<std::size_t>(n);
  return s;
}

std::string In::str(const char* field) {
  In s = sub(u32(), field);
  return std::string(reinterpret_cast<const char*>(s.here()), s.left());
}

std::map<std::string, std::string> In::stringMap(const char* field) {
  In s = sub(u32(), field);
  std::map<std::string, std::string> m;
  while (s.left() > 0) {
    std::string k = s.str(field);
    m[k] = s.str(field);
  }
  return m;
}

std::map<std::uint16_t, std::uint64_t> In::countMap(const char* field) {
  In s = sub(u32(), field);
  std::map<std::uint16_t, std::uint64_t> m;
  while (s.left() > 0) {
    const std::uint16_t k = s.u16();
    m[k] = s.u64();
  }
  return m;
}

Record nextRecord(In& in) {
  const std::uint64_t start = in.offset();
  if (in.left() < 9) in.fail("expected a record (opcode and uint64 length), only " + std::to_string(in.left()) + " bytes left");
  const std::uint8_t op = in.u8();
  if (op == 0) throw McapError(in.file(), start, "opcode 0 is not a valid record");
  const std::uint64_t len = in.u64();
  if (len > in.left()) {
    throw McapError(in.file(), start, "record opcode " + mcapHexOpcode(op) + " says " + std::to_string(len) +
                                          " content bytes, only " + std::to_string(in.left()) + " left");
  }
  return Record{op, start, len, in.sub(len, "record content")};
}

Schema decodeSchema(In in) {
  Schema s;
  s.id = in.u16();
  s.name = in.str("schema name");
  s.encoding = in.str("schema encoding");
  s.data = in.str("schema data");
  if (s.id == 0) in.fail("schema id 0 is invalid");
  return s;
}

Channel decodeChannel(In in) {
  Channel c;
  c.id = in.u16();
  c.schema_id = in.u16();
  c.topic = in.str("channel topic");
  c.message_encoding = in.str("channel message_encoding");
  c.metadata = in.stringMap("channel metadata");
  return c;
}

Statistics decodeStatistics(In in) {
  Statistics s;
  s.message_count = in.u64();
  s.schema_count = in.u16();
  s.channel_count = in.u32();
  s.attachment_count = in.u32();
  s.metadata_count = in.u32();
  s.chunk_count = in.u32();
  s.message_start_time = in.u64();
  s.message_end_time = in.u64();
  s.channel_message_counts = in.countMap("statistics channel_message_counts");
  return s;
}

ChunkIndex decodeChunkIndex(In in) {
  ChunkIndex ci;
  ci.message_start_time = in.u64();
  ci.message_end_time = in.u64();
  ci.chunk_start_offset = in.u64();
  ci.chunk_length = in.u64();
  ci.message_index_offsets = in.countMap("chunk index message_index_offsets");
  ci.message_index_length = in.u64();
  ci.compression = in.str("chunk index compression");
  ci.compressed_size = in.u64();
  ci.uncompressed_size = in.u64();
  return ci;
}

// ---- zstd ----------------------------------------------------------------------------------
std::vector<std::uint8_t> zstdCompress(const std::vector<std::uint8_t>& in, int level) {
  std::vector<std::uint8_t> out(ZSTD_compressBound(in.size()));
  const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), level);
  if (ZSTD_isError(n)) throw BagError(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
  out.resize(n);
  return out;
}

std::vector<std::uint8_t> zstdDecompress(const std::uint8_t* p, std::size_t n, std::uint64_t size,
                                         const std::string& file, std::uint64_t offset) {
  const unsigned long long framed = ZSTD_getFrameContentSize(p, n);
  if (framed == ZSTD_CONTENTSIZE_ERROR) throw McapError(file, offset, "expected a zstd frame in the chunk records");
  if (framed != ZSTD_CONTENTSIZE_UNKNOWN && framed != size) {
    throw McapError(file, offset, "zstd frame holds " + std::to_string(framed) + " bytes, the chunk says " +
                                      std::to_string(size));
  }
  std::vector<std::uint8_t> out(static_cast<std::size_t>(size));
  const std::size_t got = ZSTD_decompress(out.data(), out.size(), p, n);
  if (ZSTD_isError(got)) throw McapError(file, offset, std::string("zstd: ") + ZSTD_getErrorName(got));
  if (got != size) {
    throw McapError(file, offset, "zstd gave " + std::to_string(got) + " bytes, the chunk says " + std::to_string(size));
  }
  return out;
}

}  // namespace detail
}  // namespace berth::record::mcap
