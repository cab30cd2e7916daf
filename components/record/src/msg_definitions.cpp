#include "berth/record/msg_definitions.hpp"

#include "berth/record/bag.hpp"

#include <functional>
#include <map>
#include <sstream>

namespace berth::record {

namespace {

const std::map<std::string, std::string>& msgTable() {
  static const std::map<std::string, std::string> table = {
#include "berth_msg_table.inc"
  };
  return table;
}

bool isMsgPrimitive(const std::string& t) {
  static const std::set<std::string> primitives = {
      "bool",  "byte",   "char",  "float32", "float64", "int8",   "uint8",  "int16",
      "uint16", "int32", "uint32", "int64",  "uint64", "string", "wstring"};
  return primitives.count(t) > 0;
}

}  // namespace

const std::string* msgText(const std::string& type) {
  const auto it = msgTable().find(type);
  return it == msgTable().end() ? nullptr : &it->second;
}

std::set<std::string> msgDependencies(const std::string& text, const std::string& package) {
  std::set<std::string> deps;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    line = line.substr(0, line.find('#'));
    std::istringstream fields(line);
    std::string type, name;
    if (!(fields >> type >> name)) continue;
    if (line.find('=', line.find(type) + type.size()) != std::string::npos) continue;  // NAME=VALUE: a constant
    type = type.substr(0, type.find('['));  // arrays: T[], T[N], T[<=N]
    type = type.substr(0, type.find("<="));  // bounded strings
    if (isMsgPrimitive(type)) continue;
    const auto slash = type.find('/');
    if (slash == std::string::npos) {
      deps.insert(package + "/msg/" + type);
    } else {
      deps.insert(type.find("/msg/") != std::string::npos ? type
                                                          : type.substr(0, slash) + "/msg/" + type.substr(slash + 1));
    }
  }
  return deps;
}

std::string ros2msgDefinition(const std::string& type) {
  auto textOf = [](const std::string& t) -> const std::string& {
    const std::string* text = msgText(t);
    if (!text) throw BagError("no .msg definition for " + t + " (add idl/" + t + ".msg)");
    return *text;
  };
  auto packageOf = [](const std::string& t) { return t.substr(0, t.find('/')); };
  std::string out = textOf(type);
  std::set<std::string> done = {type};
  std::function<void(const std::string&)> append = [&](const std::string& t) {
    for (const auto& dep : msgDependencies(textOf(t), packageOf(t))) {
      if (!done.insert(dep).second) continue;
      // The name as the .msg files spell field types (std_msgs/Header), which is what rosbag2's
      // LocalMessageDefinitionSource writes and what Foxglove's ros2msg parser looks types up by.
      const auto msg = dep.find("/msg/");
      out += "\n" + std::string(80, '=') + "\nMSG: " + dep.substr(0, msg) + "/" + dep.substr(msg + 5) + "\n" +
             textOf(dep);
      append(dep);
    }
  };
  append(type);
  return out;
}

}  // namespace berth::record
