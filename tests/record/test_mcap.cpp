// berth_bag's MCAP storage without DDS: round trips through BagWriter / BagReader, chunking, zstd,
// the bytes of a tiny file against the MCAP specification, and corrupt or truncated files (a clear
// McapError, never a crash), plus the ros2msg schema text of every recorded type.
#include "berth/record/bag.hpp"
#include "berth/record/mcap.hpp"
#include "berth/record/msg_definitions.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <unistd.h>

namespace berth::record {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

Bytes readBytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}
void writeBytes(const fs::path& p, const Bytes& b) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}
std::uint64_t le(const Bytes& b, std::size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(b.at(at + static_cast<std::size_t>(i))) << (8 * i);
  return v;
}
void putLe(Bytes& b, std::size_t at, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) b.at(at + static_cast<std::size_t>(i)) = static_cast<std::uint8_t>(v >> (8 * i));
}
Bytes payload(int k, std::size_t size) {
  Bytes b(size);
  for (std::size_t i = 0; i < size; ++i) b[i] = static_cast<std::uint8_t>((k * 31 + static_cast<int>(i % 7)) & 0xFF);
  return b;
}

// The message of a McapError thrown by reading `path` ("" if none was thrown).
std::string mcapError(const fs::path& path) {
  try {
    mcap::Reader r(path.string());
  } catch (const mcap::McapError& e) {
    return e.what();
  }
  return "";
}

class Mcap : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("berth_mcap_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  // A tiny file: one schema, one channel, two messages in one chunk.
  fs::path tinyFile(Compression c = Compression::kNone) {
    const fs::path p = dir_ / "tiny.mcap";
    mcap::WriterOptions o;
    o.compression = c;
    mcap::Writer w(p.string(), o);
    const auto s = w.addSchema("std_msgs/msg/ColorRGBA", "ros2msg", "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n");
    const auto ch = w.addChannel(s, "/color", "cdr", {{"offered_qos_profiles", "- depth: 1"}});
    const Bytes a = payload(1, 20), b = payload(2, 20);
    w.write(ch, 100, 100, a.data(), a.size());
    w.write(ch, 90, 95, b.data(), b.size());
    w.close();
    return p;
  }
  fs::path dir_;
};

TEST(McapCrc, IsZlibsCrc32) {
  const std::string check = "123456789";
  EXPECT_EQ(mcap::crc32(reinterpret_cast<const std::uint8_t*>(check.data()), check.size()), 0xCBF43926u);
  const auto* p = reinterpret_cast<const std::uint8_t*>(check.data());
  EXPECT_EQ(mcap::crc32(p + 4, 5, mcap::crc32(p, 4)), 0xCBF43926u);  // chained
  EXPECT_EQ(mcap::crc32(p, 0), 0u);
}

TEST_F(Mcap, BagRoundTripOfSeveralTopics) {
  const std::string bag = (dir_ / "bag").string();
  std::vector<std::tuple<std::string, std::int64_t, Bytes>> written;
  {
    BagWriter w(bag, {Storage::kMcap, Compression::kNone, 768 * 1024});
    const auto scan = w.addTopic({0, "/scan", "sensor_msgs/msg/LaserScan", "cdr", offeredQosYaml({false, false, 5})});
    const auto odom = w.addTopic({0, "/odom", "nav_msgs/msg/Odometry", "cdr", offeredQosYaml({true, false, 10})});
    const auto ep = w.addTopic({0, "/episode", "berth_msgs/msg/EpisodeStatus", "cdr", offeredQosYaml({true, true, 1})});
    EXPECT_EQ(w.addTopic({0, "/scan", "sensor_msgs/msg/LaserScan", "cdr", ""}), scan);
    for (int k = 0; k < 30; ++k) {
      const std::int64_t t = 1'000'000'000LL * 1700000000 + 1000 * k;
      const auto id = k % 3 == 0 ? scan : (k % 3 == 1 ? odom : ep);
      const std::int64_t ts = k % 5 == 4 ? t - 1500 : t;  // a few out of order, as listener threads deliver
      const Bytes b = payload(k, 8 + static_cast<std::size_t>(k));
      w.write(id, ts, b.data(), b.size());
      written.emplace_back(id == scan ? "/scan" : id == odom ? "/odom" : "/episode", ts, b);
    }
    EXPECT_EQ(w.messageCount(), 30u);
    EXPECT_EQ(w.storagePath(), bag + "/bag_0.mcap");
  }
  std::stable_sort(written.begin(), written.end(),
                   [](const auto& a, const auto& b) { return std::get<1>(a) < std::get<1>(b); });
  const BagReader r(bag);
  EXPECT_EQ(r.storage(), Storage::kMcap);
  ASSERT_EQ(r.topics().size(), 3u);
  std::map<std::int64_t, std::string> names;
  for (const auto& t : r.topics()) {
    names[t.id] = t.name;
    EXPECT_EQ(t.serialization_format, "cdr");
  }
  EXPECT_EQ(r.topics()[0].name, "/scan");
  EXPECT_EQ(r.topics()[0].type, "sensor_msgs/msg/LaserScan");
  EXPECT_FALSE(parseOfferedQosYaml(r.topics()[0].offered_qos_profiles).reliable);
  EXPECT_TRUE(parseOfferedQosYaml(r.topics()[2].offered_qos_profiles).transient_local);
  const auto messages = r.messages();
  ASSERT_EQ(messages.size(), written.size());
  for (std::size_t i = 0; i < messages.size(); ++i) {
    EXPECT_EQ(names[messages[i].topic_id], std::get<0>(written[i])) << i;
    EXPECT_EQ(messages[i].timestamp_ns, std::get<1>(written[i])) << i;
    EXPECT_EQ(messages[i].data, std::get<2>(written[i])) << i;
  }
  // The storage is found by the file's extension too, without storage_identifier.
  std::ifstream in(bag + "/metadata.yaml");
  std::string meta((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(meta.find("storage_identifier: mcap\n"), std::string::npos) << meta;
  EXPECT_NE(meta.find("relative_file_paths:\n    - bag_0.mcap\n"), std::string::npos) << meta;
  meta.erase(meta.find("  storage_identifier: mcap\n"), std::string("  storage_identifier: mcap\n").size());
  writeBytes(bag + "/metadata.yaml", Bytes(meta.begin(), meta.end()));
  EXPECT_EQ(BagReader(bag).messages().size(), 30u);
}

TEST_F(Mcap, ManyMessagesAcrossChunksWithAndWithoutZstd) {
  std::map<Compression, std::uint64_t> sizes;
  for (const Compression c : {Compression::kNone, Compression::kZstd}) {
    const fs::path p = dir_ / (c == Compression::kZstd ? "z.mcap" : "plain.mcap");
    mcap::WriterOptions o;
    o.compression = c;
    o.chunk_size = 4096;
    {
      mcap::Writer w(p.string(), o);
      const auto s = w.addSchema("a/msg/A", "ros2msg", "uint8[] data\n");
      const auto a = w.addChannel(s, "/a", "cdr", {});
      const auto b = w.addChannel(s, "/b", "cdr", {{"k", "v"}});
      for (int k = 0; k < 3000; ++k) {
        const Bytes d = payload(k, 50 + static_cast<std::size_t>(k % 13));
        w.write(k % 4 == 0 ? b : a, 1000 + static_cast<std::uint64_t>(k), 7, d.data(), d.size());
      }
      w.close();
      sizes[c] = w.bytesWritten();
    }
    EXPECT_EQ(fs::file_size(p), sizes[c]);
    const mcap::Reader r(p.string());
    EXPECT_EQ(r.profile(), "ros2");
    EXPECT_GT(r.chunkIndexes().size(), 20u);
    for (const auto& ci : r.chunkIndexes()) {
      EXPECT_EQ(ci.compression, c == Compression::kZstd ? "zstd" : "");
      EXPECT_LE(ci.uncompressed_size, 4096u + 200u);  // a chunk closes at the first message past 4 KiB
    }
    EXPECT_EQ(r.statistics().message_count, 3000u);
    EXPECT_EQ(r.statistics().chunk_count, r.chunkIndexes().size());
    EXPECT_EQ(r.statistics().channel_message_counts.at(1), 750u);
    EXPECT_EQ(r.channels().at(1).metadata.at("k"), "v");
    ASSERT_EQ(r.messages().size(), 3000u);
    std::map<std::uint16_t, std::uint32_t> next_sequence;
    for (std::size_t k = 0; k < r.messages().size(); ++k) {
      const auto& m = r.messages()[k];
      EXPECT_EQ(m.log_time, 1000 + k);
      EXPECT_EQ(m.publish_time, 7u);
      EXPECT_EQ(m.channel_id, k % 4 == 0 ? 1 : 0);
      EXPECT_EQ(m.sequence, next_sequence[m.channel_id]++);
      ASSERT_EQ(m.data, payload(static_cast<int>(k), 50 + k % 13)) << k;
    }
  }
  EXPECT_LT(sizes[Compression::kZstd] * 2, sizes[Compression::kNone]);  // repetitive payloads
}

// The layout of a tiny file, byte by byte, as the specification puts it.
TEST_F(Mcap, TinyFileBytesFollowTheSpecification) {
  const Bytes b = readBytes(tinyFile());
  const std::size_t n = b.size();
  ASSERT_GT(n, 100u);
  const Bytes magic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  EXPECT_EQ(Bytes(b.begin(), b.begin() + 8), magic);
  EXPECT_EQ(Bytes(b.end() - 8, b.end()), magic);
  // Header: opcode 1, length, profile "ros2", library.
  EXPECT_EQ(b[8], 0x01);
  const std::size_t header_len = le(b, 9, 8);
  EXPECT_EQ(le(b, 17, 4), 4u);
  EXPECT_EQ(std::string(b.begin() + 21, b.begin() + 25), "ros2");
  // The first record after the header is the chunk, holding schema, channel, 2 messages.
  const std::size_t chunk = 17 + header_len;
  EXPECT_EQ(b[chunk], 0x06);
  EXPECT_EQ(le(b, chunk + 9, 8), 90u);   // message_start_time
  EXPECT_EQ(le(b, chunk + 17, 8), 100u);  // message_end_time
  // Footer: opcode 2, length 20, then the closing magic.
  const std::size_t footer = n - 8 - 29;
  EXPECT_EQ(b[footer], 0x02);
  EXPECT_EQ(le(b, footer + 1, 8), 20u);
  const std::size_t summary_start = le(b, footer + 9, 8), offsets_start = le(b, footer + 17, 8);
  ASSERT_GT(summary_start, chunk);
  ASSERT_GT(offsets_start, summary_start);
  ASSERT_LT(offsets_start, footer);
  EXPECT_EQ(b[summary_start - 13], 0x0F);  // DataEnd just before the summary, its CRC over the data
  EXPECT_EQ(le(b, summary_start - 12, 8), 4u);
  EXPECT_EQ(le(b, summary_start - 4, 4), mcap::crc32(b.data(), summary_start - 13));
  EXPECT_EQ(b[summary_start], 0x03);  // summary: Schema, Channel, Statistics, ChunkIndex groups
  EXPECT_EQ(le(b, footer + 25, 4), mcap::crc32(b.data() + summary_start, footer + 25 - summary_start));
  std::vector<int> group_ops;
  for (std::size_t at = offsets_start; at < footer; at += 9 + le(b, at + 1, 8)) {
    ASSERT_EQ(b[at], 0x0E);
    group_ops.push_back(b[at + 9]);
    EXPECT_EQ(b[le(b, at + 10, 8)], b[at + 9]) << "a summary offset points at a record of its group";
  }
  EXPECT_EQ(group_ops, (std::vector<int>{0x03, 0x04, 0x0B, 0x08}));
  // After the chunk: one MessageIndex (channel 0, 2 entries of 16 bytes).
  const std::size_t index = chunk + 9 + le(b, chunk + 1, 8);
  EXPECT_EQ(b[index], 0x07);
  EXPECT_EQ(le(b, index + 9, 2), 0u);
  EXPECT_EQ(le(b, index + 11, 4), 32u);
  const mcap::Reader r(tinyFile().string());
  ASSERT_EQ(r.messages().size(), 2u);
  EXPECT_EQ(r.messages()[0].log_time, 90u);  // log-time order
  EXPECT_EQ(r.messages()[0].publish_time, 95u);
  EXPECT_EQ(r.schemas().at(1).encoding, "ros2msg");
  EXPECT_EQ(r.channels().at(0).message_encoding, "cdr");
}

TEST_F(Mcap, CorruptAndTruncatedFilesGiveClearErrors) {
  const fs::path good = tinyFile();
  const Bytes b = readBytes(good);
  const fs::path bad = dir_ / "bad.mcap";
  auto errorOf = [&](const Bytes& bytes) {
    writeBytes(bad, bytes);
    return mcapError(bad);
  };
  // Every truncation: an error naming the file and a byte offset, never a crash.
  for (std::size_t len = 0; len < b.size(); ++len) {
    const std::string e = errorOf(Bytes(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(len)));
    ASSERT_NE(e.find(bad.string() + ": byte "), std::string::npos) << len << ": " << e;
  }
  EXPECT_NE(errorOf(Bytes(b.begin(), b.end() - 1)).find("closing MCAP magic"), std::string::npos);
  const std::size_t footer = b.size() - 37, summary_start = le(b, footer + 9, 8);
  const std::size_t chunk = 17 + le(b, 9, 8);
  // Summary CRC.
  Bytes s = b;
  s[summary_start + 12] ^= 0x20;
  EXPECT_NE(errorOf(s).find("summary CRC mismatch"), std::string::npos) << errorOf(s);
  // Data section CRC, then (with the data CRC off) the chunk's own CRC.
  Bytes d = b;
  d[chunk + 80] ^= 0x01;
  EXPECT_NE(errorOf(d).find("data section CRC mismatch"), std::string::npos) << errorOf(d);
  putLe(d, summary_start - 4, 0, 4);
  EXPECT_NE(errorOf(d).find("uncompressed_crc mismatch"), std::string::npos) << errorOf(d);
  // Record lengths: the header's too long, a message's inside the chunk too long (CRCs off).
  Bytes h = b;
  putLe(h, 9, 1u << 30, 8);
  EXPECT_NE(errorOf(h).find("byte 8: record opcode 0x01 says 1073741824 content bytes"), std::string::npos)
      << errorOf(h);
  Bytes m = b;
  putLe(m, summary_start - 4, 0, 4);
  putLe(m, chunk + 33, 0, 4);  // uncompressed_crc 0: not checked
  const std::size_t records = chunk + 9 + 8 + 8 + 8 + 4 + 4 + 8;
  const std::size_t schema_len = le(m, records + 1, 8);
  const std::size_t channel = records + 9 + schema_len;
  const std::size_t message = channel + 9 + le(m, channel + 1, 8);
  ASSERT_EQ(m[message], 0x05);
  putLe(m, message + 1, 5000, 8);
  EXPECT_NE(errorOf(m).find("chunk at byte " + std::to_string(chunk) + ", uncompressed records: byte "),
            std::string::npos) << errorOf(m);
  EXPECT_NE(errorOf(m).find("says 5000 content bytes"), std::string::npos) << errorOf(m);
  // A chunk index pointing elsewhere, the wrong magic: errors, and BagReader passes them on.
  Bytes g = b;
  g[0] = 'X';
  EXPECT_NE(errorOf(g).find("byte 0: expected the MCAP magic"), std::string::npos);
  // zstd: a damaged frame is reported as such.
  const Bytes z = readBytes(tinyFile(Compression::kZstd));
  Bytes zc = z;
  putLe(zc, le(zc, zc.size() - 37 + 9, 8) - 4, 0, 4);
  zc[chunk + 9 + 8 + 8 + 8 + 4 + 4 + 4 + 8 + 6] ^= 0xFF;
  const std::string ze = errorOf(zc);
  EXPECT_TRUE(ze.find(": byte ") != std::string::npos &&
              (ze.find("zstd") != std::string::npos || ze.find("uncompressed_crc mismatch") != std::string::npos))
      << ze;
}

TEST_F(Mcap, BagReaderAndWriterRejectWhatTheyCannotDo) {
  EXPECT_THROW(BagWriter((dir_ / "x").string(), {Storage::kSqlite3, Compression::kZstd, 1024}), BagError);
  EXPECT_EQ(storageFromName("mcap"), Storage::kMcap);
  EXPECT_EQ(storageFromName("sqlite3"), Storage::kSqlite3);
  EXPECT_THROW(storageFromName("db3"), std::invalid_argument);
  EXPECT_THROW(compressionFromName("lz4"), std::invalid_argument);
  const std::string bag = (dir_ / "bag").string();
  {
    BagWriter w(bag, {Storage::kMcap, Compression::kZstd, 1024});
    const auto id = w.addTopic({0, "/x", "unknown_msgs/msg/X", "cdr", ""});
    const Bytes d = payload(3, 10);
    w.write(id, 5, d.data(), d.size());
  }
  const mcap::Reader r(bag + "/bag_0.mcap");
  EXPECT_EQ(r.schemas().at(1).encoding, "");  // no .msg for the type: an empty schema
  Bytes b = readBytes(bag + "/bag_0.mcap");
  b.resize(b.size() - 3);
  writeBytes(bag + "/bag_0.mcap", b);
  try {
    BagReader broken(bag);
    FAIL() << "a truncated MCAP file was read";
  } catch (const BagError& e) {
    EXPECT_NE(std::string(e.what()).find("bag_0.mcap: byte "), std::string::npos) << e.what();
  }
}

TEST(MsgDefinitions, CompleteTextOfEveryRecordedTypeAsRosbag2WritesIt) {
  for (const char* type : {"rosgraph_msgs/msg/Clock", "sensor_msgs/msg/LaserScan", "nav_msgs/msg/Odometry",
                           "tf2_msgs/msg/TFMessage", "berth_msgs/msg/EpisodeStatus", "berth_msgs/msg/ThrustCommand",
                           "berth_msgs/msg/DockDetection", "visualization_msgs/msg/MarkerArray", "nav_msgs/msg/Path"}) {
    const std::string full = ros2msgDefinition(type);
    ASSERT_NE(msgText(type), nullptr) << type;
    EXPECT_EQ(full.rfind(*msgText(type), 0), 0u) << type;  // its own text first
  }
  const std::string sep = "\n" + std::string(80, '=') + "\nMSG: ";
  std::vector<std::string> order;
  const std::string odom = ros2msgDefinition("nav_msgs/msg/Odometry");
  for (auto at = odom.find(sep); at != std::string::npos; at = odom.find(sep, at + 1)) {
    const auto from = at + sep.size();
    order.push_back(odom.substr(from, odom.find('\n', from) - from));
  }
  // "MSG: pkg/Name", as rosbag2 writes it (and Foxglove's ros2msg parser requires: FoxgloveBridge.*).
  EXPECT_EQ(order, (std::vector<std::string>{
                       "geometry_msgs/PoseWithCovariance", "geometry_msgs/Pose", "geometry_msgs/Point",
                       "geometry_msgs/Quaternion", "geometry_msgs/TwistWithCovariance",
                       "geometry_msgs/Twist", "geometry_msgs/Vector3", "std_msgs/Header",
                       "builtin_interfaces/Time"}));
  EXPECT_NE(odom.find(sep + "std_msgs/Header\n" + *msgText("std_msgs/msg/Header")), std::string::npos);
  EXPECT_EQ(msgDependencies("int32 A=1\nstd_msgs/Header header # c\nPoint[<=3] p\nstring<=5 s\nfloat64[9] c\n",
                            "geometry_msgs"),
            (std::set<std::string>{"geometry_msgs/msg/Point", "std_msgs/msg/Header"}));
  const std::string markers = ros2msgDefinition("visualization_msgs/msg/MarkerArray");
  for (const char* dep : {"visualization_msgs/Marker", "sensor_msgs/CompressedImage",
                          "visualization_msgs/MeshFile", "visualization_msgs/UVCoordinate"}) {
    EXPECT_NE(markers.find(sep + dep + "\n"), std::string::npos) << dep;
  }
  EXPECT_THROW(ros2msgDefinition("nope_msgs/msg/Nope"), BagError);
}

}  // namespace
}  // namespace berth::record
