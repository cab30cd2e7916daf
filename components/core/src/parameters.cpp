#include "berth/core/parameters.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

namespace berth::params {
namespace {

struct GivenValue {
  YAML::Node node;
  std::string origin;  // file path, or "--param"
};

struct Declared {
  std::string key, type, def, range, description;
};

std::string render(const YAML::Node& n) {
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

[[noreturn]] void fail(const GivenValue& g, const std::string& key, const std::string& expected) {
  throw ParameterError(g.origin + ": parameter '" + key + "' = " + render(g.node) + ": expected " + expected);
}

void flatten(const YAML::Node& n, const std::string& prefix, const std::string& origin,
             std::map<std::string, GivenValue>& out) {
  if (n.IsMap()) {
    for (const auto& kv : n) {
      const std::string k = kv.first.as<std::string>();
      flatten(kv.second, prefix.empty() ? k : prefix + "." + k, origin, out);
    }
    return;
  }
  out[prefix] = GivenValue{n, origin};
}

bool parseDouble(const YAML::Node& n, double& v) {
  if (!n.IsScalar()) return false;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    return false;
  }
  return std::isfinite(v);
}

}  // namespace

struct Parameters::Impl {
  std::string node;
  std::map<std::string, GivenValue> given;
  std::vector<Declared> declared;
  std::set<std::string> declaredKeys;

  const GivenValue* lookup(const std::string& key, Declared d) {
    if (!declaredKeys.insert(key).second) throw ParameterError("parameter '" + key + "' declared twice (a bug)");
    declared.push_back(std::move(d));
    auto it = given.find(key);
    return it == given.end() ? nullptr : &it->second;
  }
};

Parameters::Parameters(std::string node_name) : impl_(std::make_unique<Impl>()) { impl_->node = std::move(node_name); }
Parameters::~Parameters() = default;
Parameters::Parameters(Parameters&&) noexcept = default;
Parameters& Parameters::operator=(Parameters&&) noexcept = default;
const std::string& Parameters::nodeName() const { return impl_->node; }

void Parameters::loadFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ParameterError(path + ": cannot open parameter file");
  std::stringstream ss;
  ss << in.rdbuf();
  loadString(ss.str(), path);
}

void Parameters::loadString(const std::string& yaml, const std::string& origin) {
  // yaml-cpp reports odd documents (a scalar where a map should be, a non-scalar key) with its
  // own exceptions from accessors too: every one of them becomes a ParameterError naming the file.
  try {
    loadDocument(yaml, origin);
  } catch (const YAML::Exception& e) {
    throw ParameterError(origin + ": unexpected YAML structure: " + e.msg + " (expected '" + impl_->node +
                         ": ros__parameters:' followed by a map of parameters)");
  }
}

void Parameters::loadDocument(const std::string& yaml, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw ParameterError(origin + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap() || !root[impl_->node]) {
    throw ParameterError(origin + ": expected a top-level key '" + impl_->node + "' with a 'ros__parameters' map");
  }
  for (const auto& kv : root) {
    if (kv.first.as<std::string>() != impl_->node) {
      throw ParameterError(origin + ": unexpected top-level key '" + kv.first.as<std::string>() + "' (expected only '" +
                           impl_->node + "')");
    }
  }
  const YAML::Node params = root[impl_->node]["ros__parameters"];
  if (!params || !params.IsMap()) {
    throw ParameterError(origin + ": expected '" + impl_->node + ": ros__parameters:' to be a map");
  }
  flatten(params, "", origin, impl_->given);
}

void Parameters::setOverride(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ParameterError("--param '" + assignment + "': expected KEY=VALUE");
  }
  const std::string key = assignment.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw ParameterError("--param " + key + ": malformed value '" + assignment.substr(eq + 1) + "': " + e.msg);
  }
  impl_->given[key] = GivenValue{value, "--param"};
}

double Parameters::declareDouble(const std::string& key, double def, double min, double max,
                                 const std::string& description) {
  const std::string range = "[" + fmt(min) + ", " + fmt(max) + "]";
  const GivenValue* g = impl_->lookup(key, {key, "double", fmt(def), range, description});
  if (!g) return def;
  double v = 0;
  if (!parseDouble(g->node, v) || v < min || v > max) fail(*g, key, "a number in " + range);
  return v;
}

std::int64_t Parameters::declareInt(const std::string& key, std::int64_t def, std::int64_t min, std::int64_t max,
                                    const std::string& description) {
  const std::string range = "[" + std::to_string(min) + ", " + std::to_string(max) + "]";
  const GivenValue* g = impl_->lookup(key, {key, "int", std::to_string(def), range, description});
  if (!g) return def;
  std::int64_t v = 0;
  bool ok = g->node.IsScalar();
  if (ok) {
    try {
      v = g->node.as<std::int64_t>();
    } catch (const YAML::Exception&) {
      ok = false;
    }
  }
  if (!ok || v < min || v > max) fail(*g, key, "an integer in " + range);
  return v;
}

bool Parameters::declareBool(const std::string& key, bool def, const std::string& description) {
  const GivenValue* g = impl_->lookup(key, {key, "bool", def ? "true" : "false", "true|false", description});
  if (!g) return def;
  bool v = false;
  bool ok = g->node.IsScalar();
  if (ok) {
    try {
      v = g->node.as<bool>();
    } catch (const YAML::Exception&) {
      ok = false;
    }
  }
  if (!ok) fail(*g, key, "true or false");
  return v;
}

std::string Parameters::declareString(const std::string& key, const std::string& def,
                                      const std::vector<std::string>& choices, const std::string& description) {
  std::string range = "any";
  if (!choices.empty()) {
    range.clear();
    for (const auto& c : choices) range += (range.empty() ? "" : "|") + c;
  }
  const GivenValue* g = impl_->lookup(key, {key, "string", "'" + def + "'", range, description});
  if (!g) return def;
  if (!g->node.IsScalar()) fail(*g, key, "a string (" + range + ")");
  const std::string v = g->node.as<std::string>();
  if (!choices.empty() && std::find(choices.begin(), choices.end(), v) == choices.end()) {
    fail(*g, key, "one of " + range);
  }
  return v;
}

std::vector<double> Parameters::declareDoubleList(const std::string& key, const std::vector<double>& def,
                                                  std::size_t size, double min, double max,
                                                  const std::string& description) {
  std::string d = "[";
  for (std::size_t i = 0; i < def.size(); ++i) d += (i ? ", " : "") + fmt(def[i]);
  d += "]";
  const std::string range = (size ? std::to_string(size) + " numbers" : std::string("numbers")) + " in [" + fmt(min) +
                            ", " + fmt(max) + "]";
  const GivenValue* g = impl_->lookup(key, {key, "double[]", d, range, description});
  if (!g) return def;
  if (!g->node.IsSequence() || (size && g->node.size() != size)) fail(*g, key, "a list of " + range);
  std::vector<double> out;
  for (const auto& e : g->node) {
    double v = 0;
    if (!parseDouble(e, v) || v < min || v > max) fail(*g, key, "a list of " + range);
    out.push_back(v);
  }
  return out;
}

bool Parameters::provided(const std::string& key) const { return impl_->given.count(key) > 0; }

std::vector<std::string> Parameters::providedKeysUnder(const std::string& prefix) const {
  std::vector<std::string> out;
  for (const auto& [k, v] : impl_->given) {
    if (k.rfind(prefix, 0) == 0) out.push_back(k);
  }
  return out;
}

void Parameters::finalize() const {
  std::string unknown;
  const GivenValue* first = nullptr;
  for (const auto& [k, v] : impl_->given) {
    if (!impl_->declaredKeys.count(k)) {
      unknown += (unknown.empty() ? "" : ", ") + k;
      if (!first) first = &v;
    }
  }
  if (first) {
    throw ParameterError(first->origin + ": unknown parameter(s) for node '" + impl_->node + "': " + unknown +
                         " (run with --help for the declared parameters)");
  }
}

std::string Parameters::help() const {
  std::ostringstream s;
  s << "Parameters of " << impl_->node << " (file layout: " << impl_->node << ": ros__parameters: {...}):\n";
  for (const auto& d : impl_->declared) {
    s << "  " << d.key << " (" << d.type << ", default " << d.def << ", " << d.range << ")\n      " << d.description
      << "\n";
  }
  return s.str();
}

}  // namespace berth::params
