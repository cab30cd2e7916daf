// Multi-process test harness: starts Berth components as real child processes on a private DDS
// domain, waits for their readiness line, collects exit codes and logs, and always kills and
// reaps every child — on success, on a failed assertion, and when the test process itself dies
// (children get PR_SET_PDEATHSIG = SIGKILL), so no test leaves orphans.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace berth::testing {

/// Directory of the built executables (build/bin).
std::string binDir();

/// Exclusive lease on a DDS domain id for the lifetime of the object (flock on a file in /tmp),
/// so tests run in parallel never share a domain.
class DomainLease {
 public:
  DomainLease();
  ~DomainLease();
  DomainLease(const DomainLease&) = delete;
  DomainLease& operator=(const DomainLease&) = delete;
  int id() const { return id_; }

 private:
  int id_ = -1;
  int fd_ = -1;
};

class ProcessGroup {
 public:
  /// Logs go to `log_dir/<name>.log` (created).
  explicit ProcessGroup(std::string log_dir);
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  /// Starts `argv[0]` (a path, or a name under binDir()) with stdout+stderr to its log.
  /// Returns the index of the process.
  int start(const std::string& name, const std::vector<std::string>& argv,
            const std::vector<std::string>& extra_env = {});
  /// Waits until the log of process `i` contains `text`; false on timeout or if it exited.
  bool waitForLog(int i, const std::string& text, std::chrono::milliseconds timeout);
  /// Waits for process `i` to exit; its exit code (128 + signal when killed), or nullopt on timeout.
  std::optional<int> waitExit(int i, std::chrono::milliseconds timeout);
  void signal(int i, int sig);
  bool running(int i);
  /// The process id of process `i` (valid until it is reaped).
  int pid(int i) const { return children_.at(i).pid; }
  std::string log(int i) const;
  const std::string& logDir() const { return log_dir_; }
  /// SIGTERM everything still running, SIGKILL after a grace period, reap all.
  void stopAll(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));

 private:
  struct Child {
    std::string name, log_path;
    int pid = -1;
    std::optional<int> exit_code;
  };
  void reap(Child& c, bool block);
  std::string log_dir_;
  std::vector<Child> children_;
};

/// Stops every process of a group when it goes out of scope, also on an early return (a failed
/// ASSERT). Declare it after the DomainLease those processes use when the group outlives the
/// lease: a process left running on a released domain would take part in the next test that
/// leases it (a constant-thrust test controller once answered another test's docking).
class StopAllOnExit {
 public:
  explicit StopAllOnExit(ProcessGroup& group) : group_(group) {}
  ~StopAllOnExit() { group_.stopAll(); }
  StopAllOnExit(const StopAllOnExit&) = delete;
  StopAllOnExit& operator=(const StopAllOnExit&) = delete;

 private:
  ProcessGroup& group_;
};

/// A fresh directory under the build tree's test output folder, named after the running test.
std::string testOutputDir(const std::string& name);

/// The whole file as text ("" when it cannot be read).
std::string readTextFile(const std::string& path);
/// Rows of a CSV with one header line (e.g. trajectory.csv) as numbers, the header skipped.
std::vector<std::vector<double>> csvRows(const std::string& csv);

}  // namespace berth::testing
