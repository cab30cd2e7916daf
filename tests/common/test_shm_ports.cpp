// Participant-id choice with shared memory (shm_ports.hpp): the port mapping, the scan of
// /proc/<pid>/maps (on a fake /proc tree) and the choice of the lowest id nobody maps.
#include "berth/common/shm_ports.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

using namespace berth::dds;
namespace fs = std::filesystem;

namespace {
class FakeProc {
 public:
  FakeProc() : root_(fs::temp_directory_path() / ("berth_fake_proc_" + std::to_string(::getpid()))) {
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  ~FakeProc() { fs::remove_all(root_); }
  void process(const std::string& pid, const std::string& maps) {
    fs::create_directories(root_ / pid);
    std::ofstream(root_ / pid / "maps") << maps;
  }
  std::string root() const { return root_.string(); }

 private:
  fs::path root_;
};
}  // namespace

TEST(ShmPorts, DefaultRtpsPortMapping) {
  EXPECT_EQ(metatrafficUnicastPort(0, 0), 7410);
  EXPECT_EQ(userUnicastPort(0, 0), 7411);
  EXPECT_EQ(metatrafficUnicastPort(0, 1), 7412);
  EXPECT_EQ(userUnicastPort(150, 2), 44915);
}

TEST(ShmPorts, MappedSegmentsOfLiveProcessesAreFound) {
  FakeProc proc;
  proc.process("101",
               "7f00-7f10 rw-s 00000000 00:19 12 /dev/shm/fastrtps_port44910\n"
               "7f10-7f20 rw-s 00000000 00:19 13 /dev/shm/fastrtps_port44911\n"
               "7f20-7f30 rw-s 00000000 00:19 14 /dev/shm/fastrtps_0a1b2c3d4e5f6071\n");
  // A segment deleted while mapped (what Fast DDS's zombie clean-up leaves behind) still counts.
  proc.process("202", "7e00-7e10 rw-s 00000000 00:19 15 /dev/shm/fastrtps_port44914 (deleted)\n");
  // Not port segments: lock files, other prefixes, a number too long for a port.
  proc.process("303",
               "1-2 rw-s 0 00:19 16 /dev/shm/fastrtps_port44916_el\n"
               "1-2 rw-s 0 00:19 17 /dev/shm/other_port44918\n"
               "1-2 rw-s 0 00:19 18 /dev/shm/fastrtps_port4491999\n"
               "1-2 r-xp 0 08:01 19 /usr/lib/libfastrtps.so.2.9\n");
  proc.process("self", "1-2 rw-s 0 00:19 20 /dev/shm/fastrtps_port44920\n");  // not a pid
  EXPECT_EQ(shmPortsMappedByLiveProcesses(proc.root()), (std::set<int>{44910, 44911, 44914}));
  EXPECT_TRUE(shmPortsMappedByLiveProcesses(proc.root() + "/missing").empty());
  EXPECT_EQ(shmPortsMappedIn(proc.root() + "/202/maps"), (std::set<int>{44914}));
  EXPECT_TRUE(shmPortsMappedIn(proc.root() + "/999/maps").empty());
}

TEST(ShmPorts, LowestIdWhosePortsNobodyMaps) {
  EXPECT_EQ(firstParticipantIdWithUnusedPorts(150, {}), 0);
  // Either port of an id being mapped rules the id out.
  EXPECT_EQ(firstParticipantIdWithUnusedPorts(150, {44910}), 1);
  EXPECT_EQ(firstParticipantIdWithUnusedPorts(150, {44911}), 1);
  EXPECT_EQ(firstParticipantIdWithUnusedPorts(150, {44910, 44911, 44913}), 2);
  // Other domains' ports do not matter.
  EXPECT_EQ(firstParticipantIdWithUnusedPorts(0, {44910, 44911}), 0);
  // Domain 232 has ids 0..62 below port 65536; all taken: -1 (Fast DDS chooses).
  std::set<int> all;
  for (int id = 0; id <= 62; ++id) all.insert(metatrafficUnicastPort(232, id));
  EXPECT_EQ(firstParticipantIdWithUnusedPorts(232, all), -1);
  all.erase(metatrafficUnicastPort(232, 62));
  EXPECT_EQ(firstParticipantIdWithUnusedPorts(232, all), 62);
}
