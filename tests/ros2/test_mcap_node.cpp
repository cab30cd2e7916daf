// A reader nobody here wrote: one berth_sim run recorded over DDS into two MCAP bags at once
// (uncompressed with rosbag2's chunk size; zstd in 64 KiB chunks), then tests/ros2/mcap_check.mjs
// opens each with Foxglove's @mcap/core McapIndexedReader (installed into the build folder by
// ctest's Npm.InstallMcapReaders) and checks profile, schemas, channels, every message with its
// CRCs, and per-topic counts against metadata.yaml.
#include "bag_recording.hpp"
#include "berth/record/bag.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

#include <sys/wait.h>

using namespace berth::testing;

namespace {

int shell(const std::string& cmd) {
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

}  // namespace

TEST(McapNode, RecordedBagsPassFoxglovesIndexedReader) {
  ASSERT_EQ(shell("command -v node >/dev/null 2>&1"), 0)
      << "node (Node.js) is not installed: the MCAP check runs Foxglove's npm reader under node. "
         "launch_scripts/common.sh installs Debian's nodejs + npm when node is missing";
  ASSERT_EQ(shell("test -d " BERTH_NPM_MODULES "/@mcap/core"), 0)
      << BERTH_NPM_MODULES << " has no @mcap/core: ctest's Npm.InstallMcapReaders (the fixture) did not run or failed";
  ProcessGroup procs(testOutputDir("mcap_node"));
  const std::string plain = procs.logDir() + "/plain", zstd = procs.logDir() + "/zstd";
  {
    DomainLease domain;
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
