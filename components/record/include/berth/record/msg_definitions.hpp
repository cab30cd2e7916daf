// The .msg definitions of the types Berth records (idl/<pkg>/msg/<Name>.msg, beside the .idl they
// must agree with: ctest Ros2Msgs.*), built into berth_bag, and rosbag2's "complete message
// definition" in ros2msg encoding that MCAP schemas carry.
#pragma once

#include <set>
#include <string>

namespace berth::record {

/// The .msg text of `type` (pkg/msg/Name) as in its file; nullptr if Berth has none.
const std::string* msgText(const std::string& type);

/// The message types a .msg text uses, as pkg/msg/Name (a bare Name is in `package`), sorted.
std::set<std::string> msgDependencies(const std::string& text, const std::string& package);

/// `type`'s text, then for each dependency (depth first, each once, sorted per level) a line of
/// 80 '=', a line "MSG: pkg/Name" (no "/msg/": as rosbag2 writes it, and as Foxglove's parser
/// matches it against field types) and its text. Throws BagError if
/// `type` or a dependency has no .msg text.
std::string ros2msgDefinition(const std::string& type);

}  // namespace berth::record
