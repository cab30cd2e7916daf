#include "berth/common/shm_ports.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>

namespace berth::dds {

namespace {
constexpr int kPortBase = 7400, kDomainGain = 250, kParticipantGain = 2, kOffsetD1 = 10, kOffsetD3 = 11;
constexpr int kMaxParticipantId = 119;  // ids above would run into the next domain's ports
constexpr const char* kSegmentPrefix = "/dev/shm/fastrtps_port";
}  // namespace

int metatrafficUnicastPort(int domain, int participant_id) {
  return kPortBase + kDomainGain * domain + kOffsetD1 + kParticipantGain * participant_id;
}
int userUnicastPort(int domain, int participant_id) {
  return kPortBase + kDomainGain * domain + kOffsetD3 + kParticipantGain * participant_id;
}

std::set<int> shmPortsMappedIn(const std::string& maps_file) {
  std::set<int> ports;
  const std::string prefix = kSegmentPrefix;
  std::ifstream maps(maps_file);
  std::string line;
  while (maps && std::getline(maps, line)) {
    const auto at = line.find(prefix);
    if (at == std::string::npos) continue;
    // "fastrtps_port7411" exactly, or with " (deleted)": not "fastrtps_port7411_el".
    const std::size_t begin = at + prefix.size();
    std::size_t end = begin;
    while (end < line.size() && std::isdigit(static_cast<unsigned char>(line[end]))) ++end;
    if (end == begin || end - begin > 5 || (end < line.size() && line[end] != ' ')) continue;
    ports.insert(std::stoi(line.substr(begin, end - begin)));
  }
  return ports;
}

std::set<int> shmPortsMappedByLiveProcesses(const std::string& proc_root) {
  namespace fs = std::filesystem;
  std::set<int> ports;
  std::error_code ec;
  fs::directory_iterator it(proc_root, ec);
  if (ec) return ports;
  for (const auto& entry : it) {
    const std::string pid = entry.path().filename().string();
    if (pid.empty() || !std::all_of(pid.begin(), pid.end(), [](unsigned char c) { return std::isdigit(c); })) continue;
    ports.merge(shmPortsMappedIn((entry.path() / "maps").string()));
  }
  return ports;
}

int firstParticipantIdWithUnusedPorts(int domain, const std::set<int>& mapped_ports) {
  for (int id = 0; id <= kMaxParticipantId; ++id) {
    const int meta = metatrafficUnicastPort(domain, id), user = userUnicastPort(domain, id);
    if (user > 65535) break;
    if (!mapped_ports.count(meta) && !mapped_ports.count(user)) return id;
  }
  return -1;
}

}  // namespace berth::dds
