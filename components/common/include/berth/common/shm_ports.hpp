// Choosing a participant id whose shared-memory ports nobody still uses.
//
// Fast DDS 2.9 gives a new participant the lowest free participant id, and "free" includes the
// ports of a process that died without closing them (kill -9). Opening such a port, Fast DDS
// finds its segment a zombie and deletes it, but processes still running keep the old segment
// mapped and keep writing into it: the restarted process is matched and receives nothing
// (eProsima/Fast-DDS#4728, fixed after 2.9). A port segment that a live process has mapped is
// visible in that process's /proc/<pid>/maps, so Berth picks, before creating a participant, the
// lowest id whose two unicast ports (metatraffic and user) no live process maps. The dead
// process's segments are left alone; the running writers drop the dead reader when its lease
// ends.
//
// Plain C++ (files under /proc and /dev/shm), no DDS: tested with a fake /proc tree.
#pragma once

#include <set>
#include <string>

namespace berth::dds {

/// Fast DDS's default RTPS port mapping (DDS-RTPS 2.x 9.6.1.1: PB 7400, DG 250, PG 2, d1 10,
/// d3 11): the two unicast ports of participant `participant_id` on `domain`.
int metatrafficUnicastPort(int domain, int participant_id);
int userUnicastPort(int domain, int participant_id);

/// Ports of the Fast DDS shared-memory segments (`/dev/shm/fastrtps_port<N>`) mapped in one
/// process's `maps` file (e.g. /proc/1234/maps); empty when it cannot be read.
std::set<int> shmPortsMappedIn(const std::string& maps_file);

/// Ports of the Fast DDS shared-memory segments (`/dev/shm/fastrtps_port<N>`) that some
/// process under `proc_root` maps. Processes whose maps cannot be read (another user's, or
/// gone meanwhile) are skipped.
std::set<int> shmPortsMappedByLiveProcesses(const std::string& proc_root = "/proc");

/// The lowest participant id in [0, 119] whose unicast ports are both outside `mapped_ports`
/// and within the 16-bit port range, or -1 if there is none (then Fast DDS chooses).
int firstParticipantIdWithUnusedPorts(int domain, const std::set<int>& mapped_ports);

}  // namespace berth::dds
