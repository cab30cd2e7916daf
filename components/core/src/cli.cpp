#include "berth/core/cli.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace berth::cli {

CommandLine::CommandLine(std::string program, std::string summary)
    : program_(std::move(program)), summary_(std::move(summary)) {}

void CommandLine::addOption(const std::string& name, const std::string& metavar, const std::string& help,
                            bool repeatable) {
  order_.push_back(name);
  flags_[name] = Flag{metavar, help, true, repeatable};
}

void CommandLine::addSwitch(const std::string& name, const std::string& help) {
  order_.push_back(name);
  flags_[name] = Flag{"", help, false, false};
}

void CommandLine::addComponentFlags(const std::string& default_params) {
  addOption("--params-file", "FILE",
            "ROS 2 parameter file (default " + default_params +
                "); repeatable: later files override earlier ones (e.g. the defaults, then an identified model)",
            true);
  addOption("--param", "KEY=VALUE", "override one parameter (repeatable)", true);
  addOption("--domain", "N", "DDS domain id (default: $ROS_DOMAIN_ID, else 0)");
  addSwitch("--help", "print this help and the parameters, then exit");
  addSwitch("--check-config",
            "check the command line, the parameter file and the overrides (unknown keys, types, ranges), "
            "then exit: 0 when valid, 2 with the reason otherwise; starts nothing");
}

void CommandLine::parse(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    std::string val;
    bool inline_val = false;
    if (auto eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string::npos) {
      val = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      inline_val = true;
    }
    auto it = flags_.find(arg);
    if (it == flags_.end()) throw UsageError("unknown argument '" + arg + "'");
    if (!it->second.takes_value) {
      if (inline_val) throw UsageError(arg + " takes no value");
      given_[arg].push_back("");
      continue;
    }
    if (!inline_val) {
      if (i + 1 >= argc) throw UsageError(arg + " needs a value (" + it->second.metavar + ")");
      val = argv[++i];
    }
    if (!it->second.repeatable && given_.count(arg)) throw UsageError(arg + " given twice");
    given_[arg].push_back(val);
  }
}

bool CommandLine::has(const std::string& name) const { return given_.count(name) > 0; }

std::optional<std::string> CommandLine::value(const std::string& name) const {
  auto it = given_.find(name);
  if (it == given_.end()) return std::nullopt;
  return it->second.back();
}

std::vector<std::string> CommandLine::values(const std::string& name) const {
  auto it = given_.find(name);
  return it == given_.end() ? std::vector<std::string>{} : it->second;
}

namespace {
bool toDouble(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && std::isfinite(out);
}
}  // namespace

std::optional<double> CommandLine::number(const std::string& name) const {
  auto v = value(name);
  if (!v) return std::nullopt;
  double d = 0;
  if (!toDouble(*v, d)) throw UsageError(name + " '" + *v + "': expected a number");
  return d;
}

std::optional<long> CommandLine::integer(const std::string& name, long min, long max) const {
  auto v = value(name);
  if (!v) return std::nullopt;
  char* end = nullptr;
  const long n = std::strtol(v->c_str(), &end, 10);
  if (v->empty() || *end != '\0' || n < min || n > max) {
    throw UsageError(name + " '" + *v + "': expected an integer in [" + std::to_string(min) + ", " +
                     std::to_string(max) + "]");
  }
  return n;
}

std::optional<std::vector<double>> CommandLine::numbers(const std::string& name, std::size_t n) const {
  auto v = value(name);
  if (!v) return std::nullopt;
  std::vector<double> out;
  std::stringstream ss(*v);
  std::string item;
  while (std::getline(ss, item, ',')) {
    double d = 0;
    if (!toDouble(item, d)) break;
    out.push_back(d);
  }
  if (out.size() != n || std::count(v->begin(), v->end(), ',') != static_cast<long>(n - 1)) {
    throw UsageError(name + " '" + *v + "': expected " + std::to_string(n) + " comma-separated numbers");
  }
  return out;
}

std::string CommandLine::usage() const {
  std::ostringstream s;
  s << "Usage: " << program_ << " [options]\n" << summary_ << "\n\nOptions:\n";
  for (const auto& name : order_) {
    const Flag& f = flags_.at(name);
    std::string left = name + (f.takes_value ? " " + f.metavar : "");
    s << "  " << left;
    for (std::size_t i = left.size(); i < 28; ++i) s << ' ';
    s << " " << f.help << "\n";
  }
  return s.str();
}

int resolveDomainId(const CommandLine& cl) {
  if (cl.has("--domain")) return static_cast<int>(*cl.integer("--domain", 0, 232));
  if (const char* env = std::getenv("ROS_DOMAIN_ID"); env && *env) {
    char* end = nullptr;
    const long n = std::strtol(env, &end, 10);
    if (*end != '\0' || n < 0 || n > 232) {
      throw UsageError(std::string("ROS_DOMAIN_ID '") + env + "': expected an integer in [0, 232]");
    }
    return static_cast<int>(n);
  }
  return 0;
}

}  // namespace berth::cli
