// Private to berth_bag: MCAP's serialization (little-endian integers, uint32-prefixed strings,
// maps and arrays) and the record encoders / decoders shared by mcap_writer.cpp and
// mcap_reader.cpp. Reads are bounded: every field read past the end of its record throws.
#pragma once

#include "berth/record/mcap.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace berth::record::mcap::detail {

/// Appends MCAP fields to a byte vector.
class Out {
 public:
  explicit Out(std::vector<std::uint8_t>& buf) : buf_(buf) {}
  void u8(std::uint8_t v) { buf_.push_back(v); }
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void raw(const std::uint8_t* p, std::size_t n) { buf_.insert(buf_.end(), p, p + n); }
  void str(const std::string& s);
  void stringMap(const std::map<std::string, std::string>& m);
  void countMap(const std::map<std::uint16_t, std::uint64_t>& m);
  /// Opcode and a length placeholder; endRecord() fills the length in.
  std::size_t beginRecord(Opcode op);
  void endRecord(std::size_t at);

 private:
  void le(std::uint64_t v, int n);
  std::vector<std::uint8_t>& buf_;
};

/// Reads MCAP fields from [data, data + size); `base` is data's offset in the file (for errors).
class In {
 public:
  In(const std::string& file, std::uint64_t base, const std::uint8_t* data, std::size_t size)
      : file_(file), base_(base), data_(data), size_(size) {}
  std::uint8_t u8() { return static_cast<std::uint8_t>(le(1, "uint8")); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(le(2, "uint16")); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(le(4, "uint32")); }
  std::uint64_t u64() { return le(8, "uint64"); }
  std::string str(const char* field);
  /// n bytes as a sub-reader (throws if fewer are left).
  In sub(std::uint64_t n, const char* field);
  std::map<std::string, std::string> stringMap(const char* field);
  std::map<std::uint16_t, std::uint64_t> countMap(const char* field);
  const std::uint8_t* here() const { return data_ + pos_; }
  std::size_t left() const { return size_ - pos_; }
  std::size_t pos() const { return pos_; }
  std::uint64_t offset() const { return base_ + pos_; }
  const std::string& file() const { return file_; }
  [[noreturn]] void fail(const std::string& what) const;

 private:
  std::uint64_t le(int n, const char* what);
  const std::string& file_;
  std::uint64_t base_;
  const std::uint8_t* data_;
  std::size_t size_, pos_ = 0;
};

/// One record of a record sequence: its opcode, its content, where it starts.
struct Record {
  std::uint8_t opcode = 0;
  std::uint64_t start = 0;   ///< file offset (or chunk offset) of the opcode byte
  std::uint64_t length = 0;  ///< content length
  In content;
};
/// Reads the next record header of `in` and returns it with its content (bounded by `in`).
Record nextRecord(In& in);

void encodeSchema(Out& o, const Schema& s);
void encodeChannel(Out& o, const Channel& c);
void encodeStatistics(Out& o, const Statistics& s);
void encodeChunkIndex(Out& o, const ChunkIndex& ci);
Schema decodeSchema(In in);
Channel decodeChannel(In in);
Statistics decodeStatistics(In in);
ChunkIndex decodeChunkIndex(In in);

std::vector<std::uint8_t> zstdCompress(const std::vector<std::uint8_t>& in, int level);
/// Throws McapError (at `offset` of `file`) unless the frame decodes to exactly `size` bytes.
std::vector<std::uint8_t> zstdDecompress(const std::uint8_t* p, std::size_t n, std::uint64_t size,
                                         const std::string& file, std::uint64_t offset);

}  // namespace berth::record::mcap::detail
