// A reader nobody here wrote: one berth_sim run recorded over DDS into two MCAP bags at once
// (uncompressed with rosbag2's chunk size; zstd in 64 KiB chunks), then tests/ros2/mcap_check.mjs
// opens each with Foxglove's @mcap/core McapIndexedReader (installed into the build folder by
// ctest's Npm.InstallMcapReaders) and checks profile, schemas, channels, every message with its
// CRCs, and per-topic counts against metadata.yaml. And the other direction: Foxglove's
// McapWriter (tests/ros2/mcap_write.mjs) writes files that Berth's reader must read back whole.
#include "bag_recording.hpp"
#include "berth/record/bag.hpp"
#include "berth/record/mcap.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

#include <sys/wait.h>

using namespace berth::testing;

namespace {

int shell(const std::string& cmd) {
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

void expectNodeAndModules() {
  ASSERT_EQ(shell("command -v node >/dev/null 2>&1"), 0)
      << "node (Node.js) is not installed: the MCAP check runs Foxglove's npm reader under node. "
         "launch_scripts/common.sh installs Debian's nodejs + npm when node is missing";
  ASSERT_EQ(shell("test -d " BERTH_NPM_MODULES "/@mcap/core"), 0)
      << BERTH_NPM_MODULES << " has no @mcap/core: ctest's Npm.InstallMcapReaders (the fixture) did not run or failed";
}

}  // namespace

TEST(McapNode, RecordedBagsPassFoxglovesIndexedReader) {
  expectNodeAndModules();
  if (HasFatalFailure()) return;
  ProcessGroup procs(testOutputDir("mcap_node"));
  const std::string plain = procs.logDir() + "/plain", zstd = procs.logDir() + "/zstd";
  {
    DomainLease domain;
    const StopAllOnExit stop(procs);  // the block's processes end before its lease
    recordSimRun(procs, domain,
                 {{plain, {}}, {zstd, {"--storage", "mcap", "--compression", "zstd", "--chunk-size-kib", "64"}}},
                 nullptr);
    if (HasFatalFailure()) return;
  }
  EXPECT_EQ(berth::record::BagReader(plain).messages().size(), berth::record::BagReader(zstd).messages().size());
  const std::string out = procs.logDir() + "/mcap_check.out";
  const int rc = shell("node " BERTH_MCAP_CHECK " " BERTH_NPM_MODULES " " + plain + " " + zstd + " >" + out + " 2>&1");
  const std::string text = readTextFile(out);
  EXPECT_EQ(rc, 0) << text;
  EXPECT_NE(text.find(plain + ": ok: profile ros2"), std::string::npos) << text;
  EXPECT_NE(text.find("chunks (zstd), CRCs valid"), std::string::npos) << text;
}

TEST(McapNode, FoxglovesWriterFilesReadBack) {
  expectNodeAndModules();
  if (HasFatalFailure()) return;
  ProcessGroup procs(testOutputDir("mcap_node_foreign"));
  for (const std::string compression : {"none", "zstd", "unchunked"}) {
    const std::string file = procs.logDir() + "/foreign_" + compression + ".mcap";
    const std::string log = file + ".log";
    ASSERT_EQ(shell("node " BERTH_MCAP_WRITE " " BERTH_NPM_MODULES " " + file + " " + compression + " 2000 >" + log +
                    " 2>&1"),
              0)
        << readTextFile(log);
    const berth::record::mcap::Reader r(file);
    EXPECT_EQ(r.profile(), "ros2");
    EXPECT_EQ(r.chunkIndexes().size() > 10, compression != "unchunked") << compression;
    for (const auto& ci : r.chunkIndexes()) EXPECT_EQ(ci.compression, compression == "zstd" ? "zstd" : "");
    ASSERT_EQ(r.schemas().size(), 1u);
    EXPECT_EQ(r.schemas().begin()->second.data, "uint8[] data\n");
    ASSERT_EQ(r.channels().size(), 2u);
    std::map<std::string, std::uint16_t> id;
    for (const auto& [cid, c] : r.channels()) id[c.topic] = cid;
    EXPECT_EQ(r.channels().at(id["/b"]).metadata.at("offered_qos_profiles"), "- depth: 1");
    EXPECT_EQ(r.statistics().message_count, 2000u);
    ASSERT_EQ(r.messages().size(), 2000u);
    for (std::size_t k = 0; k < r.messages().size(); ++k) {
      const auto& m = r.messages()[k];
      ASSERT_EQ(m.log_time, 1000 + k);
      EXPECT_EQ(m.publish_time, 2000 + k);
      EXPECT_EQ(m.sequence, k);
      EXPECT_EQ(m.channel_id, k % 3 == 0 ? id["/b"] : id["/a"]);
      std::vector<std::uint8_t> want(20 + k % 13);
      for (std::size_t i = 0; i < want.size(); ++i) want[i] = static_cast<std::uint8_t>((31 * k + i % 7) & 0xFF);
      ASSERT_EQ(m.data, want) << compression << " message " << k;
    }
  }
}
