// Declared, typed, range-checked parameters read from a ROS 2 parameter file
// (`<node_name>: ros__parameters: {...}`, nested maps flatten to dotted keys) and overridden per
// key on the command line (`--param mppi.samples=2048`).
//
// Usage: load the file and the overrides, then let each module declare what it reads —
// `samples_ = p.declareInt("mppi.samples", 2048, 1, 65536, "sampled sequences per cycle");` —
// and finally call finalize(), which rejects any key that nobody declared. Every failure throws
// ParameterError with a message naming the file (or the command line), the key, the value and
// what was expected; component mains turn it into exit code 2. No DDS in here.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace berth::params {

class ParameterError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Parameters {
 public:
  /// `node_name` is the top-level key of the parameter file (e.g. "berth_mppi").
  explicit Parameters(std::string node_name);
  ~Parameters();
  Parameters(Parameters&&) noexcept;
  Parameters& operator=(Parameters&&) noexcept;

  /// Reads a parameter file. Throws on a missing file, malformed YAML, a missing
  /// `<node>/ros__parameters` map (a file for another node is an error too).
  void loadFile(const std::string& path);
  /// Parses one YAML document from a string as if it were a file named `origin`.
  void loadString(const std::string& yaml, const std::string& origin);
  /// `key=value`, value in YAML scalar or flow-list syntax (`a.b=1.5`, `w=[1, 2]`).
  void setOverride(const std::string& assignment);

  double declareDouble(const std::string& key, double def, double min, double max, const std::string& description);
  std::int64_t declareInt(const std::string& key, std::int64_t def, std::int64_t min, std::int64_t max,
                          const std::string& description);
  bool declareBool(const std::string& key, bool def, const std::string& description);
  /// `choices` empty means any string.
  std::string declareString(const std::string& key, const std::string& def, const std::vector<std::string>& choices,
                            const std::string& description);
  /// `size` 0 means any length; every element must lie in [min, max].
  std::vector<double> declareDoubleList(const std::string& key, const std::vector<double>& def, std::size_t size,
                                        double min, double max, const std::string& description);

  /// True when the file or the command line gave a value for `key`.
  bool provided(const std::string& key) const;
  /// Throws ParameterError naming every given key that was never declared.
  void finalize() const;
  /// One line per declared parameter: key, type, default, range, description.
  std::string help() const;
  const std::string& nodeName() const;
  /// The given keys below a prefix (`world.walls.` -> the wall names), for list-like sections.
  std::vector<std::string> providedKeysUnder(const std::string& prefix) const;

 private:
  void loadDocument(const std::string& yaml, const std::string& origin);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace berth::params
