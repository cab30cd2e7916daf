#include "docking_harness.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

namespace berth::testing {

double DockingRun::num(const std::string& key) const {
  const std::regex re("\"" + key + "\":\\s*(-?[0-9.eE+-]+|null|true|false)");
  std::smatch m;
  if (!std::regex_search(result_json, m, re)) return std::nan("");
  const std::string v = m[1];
  if (v == "true") return 1.0;
  if (v == "false") return 0.0;
  if (v == "null") return std::nan("");
  return std::strtod(v.c_str(), nullptr);
}

std::string DockingRun::str(const std::string& key) const {
  const std::regex re("\"" + key + "\":\\s*\"([^\"]*)\"");
  std::smatch m;
  return std::regex_search(result_json, m, re) ? std::string(m[1]) : std::string();
}

DockingRun runDocking(const std::string& name, const DockingOptions& opts) {
  using namespace std::chrono_literals;
  DomainLease domain;
  const std::string d = std::to_string(domain.id());
  ProcessGroup procs(testOutputDir(name));
  DockingRun run;
  run.out_dir = procs.logDir() + "/run";
  int perc = -1, mppi = -1;
  if (opts.with_perception) {
    std::vector<std::string> a = {"berth_perception", "--domain", d, "--out", run.out_dir};
    a.insert(a.end(), opts.perception_args.begin(), opts.perception_args.end());
    perc = procs.start("perception", a);
  }
  if (opts.with_mppi) {
    std::vector<std::string> a = {"berth_mppi", "--domain", d};
    if (!opts.with_perception) a.insert(a.end(), {"--true-dock", "10,-5,0"});
    a.insert(a.end(), opts.mppi_args.begin(), opts.mppi_args.end());
    mppi = procs.start("mppi", a);
  }
  std::vector<std::string> s = {"berth_sim", "--domain", d, "--out", run.out_dir, "--param", "linger_s=0"};
  if (!opts.with_perception) s.insert(s.end(), {"--param", "lockstep.require_perception=false"});
  s.insert(s.end(), opts.sim_args.begin(), opts.sim_args.end());
  const int sim = procs.start("sim", s);
  run.sim_exit = procs.waitExit(sim, std::chrono::seconds(opts.timeout_s)).value_or(-1);
  procs.stopAll();
  run.sim_log = procs.log(sim);
  if (mppi >= 0) run.mppi_log = procs.log(mppi);
  if (perc >= 0) run.perception_log = procs.log(perc);
  run.result_json = readTextFile(run.out_dir + "/result.json");
  run.trajectory_csv = readTextFile(run.out_dir + "/trajectory.csv");
  return run;
}

}  // namespace berth::testing
