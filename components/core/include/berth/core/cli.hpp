// Command-line parsing shared by every Berth executable. Flags are registered with a help line;
// an unknown flag, a missing value or a malformed number throws UsageError (mains exit 2).
// The flags every component takes — --params-file, --param KEY=VALUE (repeatable), --domain N,
// --help — are added by addComponentFlags().
#pragma once

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace berth::cli {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class CommandLine {
 public:
  CommandLine(std::string program, std::string summary);

  /// A flag that takes a value; `repeatable` collects every occurrence.
  void addOption(const std::string& name, const std::string& metavar, const std::string& help,
                 bool repeatable = false);
  /// A flag without a value.
  void addSwitch(const std::string& name, const std::string& help);
  /// --params-file, --param, --domain, --help, --check-config. `default_params` is shown in the
  /// usage text.
  void addComponentFlags(const std::string& default_params);

  void parse(int argc, char** argv);

  bool has(const std::string& name) const;
  std::optional<std::string> value(const std::string& name) const;
  std::vector<std::string> values(const std::string& name) const;
  /// The value as a number; throws UsageError naming the flag when it is not one.
  std::optional<double> number(const std::string& name) const;
  std::optional<long> integer(const std::string& name, long min, long max) const;
  /// "x,y,psi"-style list of exactly `n` numbers.
  std::optional<std::vector<double>> numbers(const std::string& name, std::size_t n) const;

  std::string usage() const;
  const std::string& program() const { return program_; }

 private:
  struct Flag {
    std::string metavar, help;
    bool takes_value = false, repeatable = false;
  };
  std::string program_, summary_;
  std::vector<std::string> order_;
  std::map<std::string, Flag> flags_;
  std::map<std::string, std::vector<std::string>> given_;
};

/// The DDS domain: --domain when given, else ROS_DOMAIN_ID, else 0. Throws UsageError when
/// either is not an integer in [0, 232].
int resolveDomainId(const CommandLine& cl);

}  // namespace berth::cli
