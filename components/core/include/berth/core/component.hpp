// The start-up every Berth executable shares: command line, parameter file, overrides, domain
// id, --help, and the mapping of failures to exit codes:
//   usage error (bad flag, bad number)     -> usage text on stderr, exit 2
//   parameter error (file, key, value)     -> the message on stderr, exit 2
//   any other exception (DDS, I/O)          -> the message on stderr, exit 1
// No DDS in here: the body creates its participant itself.
#pragma once

#include "berth/core/cli.hpp"
#include "berth/core/parameters.hpp"

#include <functional>
#include <string>

namespace berth {

class ComponentContext {
 public:
  ComponentContext(cli::CommandLine& cl, params::Parameters& p, int domain, bool help, bool check_only = false)
      : cl_(cl), params_(p), domain_(domain), help_(help), check_only_(check_only) {}
  cli::CommandLine& commandLine() { return cl_; }
  params::Parameters& params() { return params_; }
  int domainId() const { return domain_; }
  /// Call after every parameter is declared: prints the help and exits 0 under --help,
  /// otherwise rejects unknown keys (ParameterError); under --check-config, a valid
  /// configuration then exits 0 before the component starts anything.
  void finishParameters();

 private:
  cli::CommandLine& cl_;
  params::Parameters& params_;
  int domain_;
  bool help_;
  bool check_only_;
};

struct ComponentInfo {
  std::string node_name;     ///< ROS 2 node name, also the parameter file's top-level key
  std::string summary;       ///< one paragraph for --help
  bool takes_params = true;  ///< false: a tool without a parameter file
};

/// Runs `body` with the standard start-up and error handling; returns the process exit code.
int runComponent(int argc, char** argv, const ComponentInfo& info,
                 const std::function<void(cli::CommandLine&)>& add_flags,
                 const std::function<int(ComponentContext&)>& body);

/// Default parameter file of a node: $BERTH_CONFIG_DIR/<node>.yaml (env var, else the source tree).
std::string defaultParamsFile(const std::string& node_name);

}  // namespace berth
