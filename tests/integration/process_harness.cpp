#include "process_harness.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <tuple>
#include <vector>

extern char** environ;

namespace berth::testing {

std::string binDir() { return BERTH_BIN_DIR; }

std::string testOutputDir(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(BERTH_TEST_OUT_DIR) / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

std::string readTextFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::vector<double>> csvRows(const std::string& csv) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::istringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) r.push_back(std::strtod(cell.c_str(), nullptr));
    rows.push_back(r);
  }
  return rows;
}

DomainLease::DomainLease() {
  // One pool with the launch scripts (berth_lock_domain: the same lock files), domains 1..99:
  // their ports (7400 + 250 d + ...) stay below Linux's ephemeral range (32768-60999), where any
  // process's outgoing socket may hold a port a participant needs (a test on domain 135 once
  // discovered nothing for 60 s). The free domain released longest ago is taken (a lock file's
  // mtime is its last lease or release): a domain a test has just left is not handed to the
  // next one at once, so whatever of that test may still be on the wire cannot reach another.
  struct Candidate {
    std::int64_t released_ns;
    int domain;
  };
  std::vector<Candidate> order;
  for (int d = 1; d <= 99; ++d) {
    struct stat st {};
    const std::string path = "/tmp/berth-run-domain-" + std::to_string(d) + ".lock";
    const std::int64_t t = ::stat(path.c_str(), &st) == 0
                               ? static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec
                               : 0;
    order.push_back({t, d});
  }
  std::sort(order.begin(), order.end(),
            [](const Candidate& a, const Candidate& b) { return std::tie(a.released_ns, a.domain) < std::tie(b.released_ns, b.domain); });
  for (const Candidate& c : order) {
    const std::string path = "/tmp/berth-run-domain-" + std::to_string(c.domain) + ".lock";
    const int fd = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      id_ = c.domain;
      fd_ = fd;
      ::futimens(fd_, nullptr);  // taken now: not the oldest for a test starting beside this one
      return;
    }
    ::close(fd);
  }
  throw std::runtime_error("DomainLease: all DDS domains 1..99 are in use");
}

DomainLease::~DomainLease() {
  if (fd_ < 0) return;
  ::futimens(fd_, nullptr);  // the release time orders the next leases
  ::close(fd_);
}

ProcessGroup::ProcessGroup(std::string log_dir) : log_dir_(std::move(log_dir)) {
  std::filesystem::create_directories(log_dir_);
}

ProcessGroup::~ProcessGroup() { stopAll(); }

int ProcessGroup::start(const std::string& name, const std::vector<std::string>& argv,
                        const std::vector<std::string>& extra_env) {
  if (argv.empty()) throw std::invalid_argument("ProcessGroup::start: empty argv");
  Child c;
  c.name = name;
  c.log_path = log_dir_ + "/" + name + ".log";
  std::string exe = argv[0];
  if (exe.find('/') == std::string::npos) exe = binDir() + "/" + exe;
  if (::access(exe.c_str(), X_OK) != 0) throw std::runtime_error("ProcessGroup: not executable: " + exe);

  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    ::setpgid(0, 0);
    const int fd = ::open(c.log_path.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    for (const auto& e : extra_env) ::putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> args;
    args.push_back(const_cast<char*>(exe.c_str()));
    for (std::size_t i = 1; i < argv.size(); ++i) args.push_back(const_cast<char*>(argv[i].c_str()));
    args.push_back(nullptr);
    ::execve(exe.c_str(), args.data(), environ);
    ::_exit(127);
  }
  c.pid = pid;
  children_.push_back(c);
  return static_cast<int>(children_.size()) - 1;
}

void ProcessGroup::reap(Child& c, bool block) {
  if (c.exit_code || c.pid <= 0) return;
  int status = 0;
  const pid_t r = ::waitpid(c.pid, &status, block ? 0 : WNOHANG);
  if (r == c.pid) {
    c.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
}

bool ProcessGroup::running(int i) {
  reap(children_.at(i), false);
  return !children_.at(i).exit_code.has_value();
}

std::string ProcessGroup::log(int i) const {
  std::ifstream in(children_.at(i).log_path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool ProcessGroup::waitForLog(int i, const std::string& text, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (log(i).find(text) != std::string::npos) return true;
    if (!running(i)) return log(i).find(text) != std::string::npos;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

std::optional<int> ProcessGroup::waitExit(int i, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (true) {
    if (!running(i)) return children_.at(i).exit_code;
    if (std::chrono::steady_clock::now() >= end) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void ProcessGroup::signal(int i, int sig) {
  if (running(i)) ::kill(children_.at(i).pid, sig);
}

void ProcessGroup::stopAll(std::chrono::milliseconds grace) {
  for (auto& c : children_) {
    reap(c, false);
    if (!c.exit_code) ::kill(c.pid, SIGTERM);
  }
  const auto end = std::chrono::steady_clock::now() + grace;
  for (auto& c : children_) {
    while (!c.exit_code && std::chrono::steady_clock::now() < end) {
      reap(c, false);
      if (!c.exit_code) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (!c.exit_code) {
      ::kill(-c.pid, SIGKILL);
      ::kill(c.pid, SIGKILL);
      reap(c, true);
    }
  }
}

}  // namespace berth::testing
