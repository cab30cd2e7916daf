// World files (docs/worlds.md): YAML with the top-level keys description, berths, structures,
// boats and target. Every key is checked: an unknown key, a missing one, a value of the wrong
// kind or out of range is refused with the file, the entry and the key named.
#include "berth/core/parameters.hpp"
#include "berth/sim/world.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

namespace berth::sim {

namespace {

// One map of the file being read, named for errors ("world.yaml: berths[2] (S3)").
class Entry {
 public:
  Entry(const YAML::Node& node, std::string where, std::set<std::string> keys)
      : node_(node), where_(std::move(where)), keys_(std::move(keys)) {
    if (!node_.IsMap()) fail("", "a map of " + list());
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (!keys_.count(k)) fail(k, "one of the keys " + list() + " (unknown key)");
    }
  }

  [[noreturn]] void fail(const std::string& key, const std::string& expected) const {
    throw params::ParameterError(where_ + (key.empty() ? "" : ": " + key) + ": expected " + expected);
  }
  bool has(const std::string& key) const { return bool(node_[key]); }
  const YAML::Node node(const std::string& key) const { return node_[key]; }
  const std::string& where() const { return where_; }

  double number(const std::string& key, double def, double lo, double hi) const {
    if (!has(key)) return def;
    return toNumber(node_[key], key, lo, hi);
  }
  double required(const std::string& key, double lo, double hi) const {
    if (!has(key)) fail(key, "a number in [" + fmt(lo) + ", " + fmt(hi) + "] (missing)");
    return toNumber(node_[key], key, lo, hi);
  }
  std::string text(const std::string& key, const std::string& def) const {
    if (!has(key)) return def;
    if (!node_[key].IsScalar()) fail(key, "a string");
    return node_[key].as<std::string>();
  }
  /// pose: [x m, y m, heading deg] -> radians.
  Pose2 pose() const {
    const YAML::Node n = node_["pose"];
    if (!n || !n.IsSequence() || n.size() != 3) fail("pose", "[x (m), y (m), heading (deg)]");
    double v[3];
    for (int i = 0; i < 3; ++i) v[i] = toNumber(n[i], "pose[" + std::to_string(i) + "]", -1e4, 1e4);
    return {v[0], v[1], wrapAngle(v[2] * std::numbers::pi / 180.0)};
  }

 private:
  static std::string fmt(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  }
  double toNumber(const YAML::Node& n, const std::string& key, double lo, double hi) const {
    double v = 0.0;
    bool ok = n.IsScalar();
    if (ok) {
      try {
        v = n.as<double>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok || !std::isfinite(v) || v < lo || v > hi) {
      fail(key, "a number in [" + fmt(lo) + ", " + fmt(hi) + "], got '" + (n.IsScalar() ? n.Scalar() : "a list") + "'");
    }
    return v;
  }
  std::string list() const {
    std::string s;
    for (const auto& k : keys_) s += (s.empty() ? "" : ", ") + k;
    return s;
  }

  YAML::Node node_;
  std::string where_;
  std::set<std::string> keys_;
};

std::string named(const std::string& origin, const char* list, std::size_t i, const YAML::Node& n) {
  std::string s = origin + ": " + list + "[" + std::to_string(i) + "]";
  if (n.IsMap() && n["id"] && n["id"].IsScalar()) s += " (" + n["id"].as<std::string>() + ")";
  return s;
}

std::array<bool, 3> ownWalls(const Entry& e) {
  if (!e.has("walls")) return {true, true, true};
  const YAML::Node n = e.node("walls");
  if (!n.IsSequence()) e.fail("walls", "a list of left, right, back");
  std::array<bool, 3> out{false, false, false};
  for (const auto& w : n) {
    const std::string s = w.IsScalar() ? w.as<std::string>() : "";
    if (s == "left") out[0] = true;
    else if (s == "right") out[1] = true;
    else if (s == "back") out[2] = true;
    else e.fail("walls", "a list of left, right, back (got '" + s + "')");
  }
  return out;
}

Berth readBerth(const Entry& e) {
  Berth b;
  b.id = e.text("id", "");
  if (b.id.empty()) e.fail("id", "a non-empty name");
  const std::string type = e.text("type", "slip");
  if (type != "slip" && type != "alongside") e.fail("type", "slip or alongside, got '" + type + "'");
  b.type = type == "slip" ? BerthType::kSlip : BerthType::kAlongside;
  const DockSpec d0;
  b.dock.pose = e.pose();
  if (b.type == BerthType::kSlip) {
    b.dock.side_length = e.required("length", 0.1, 100.0);
    b.dock.half_width = 0.5 * e.required("width", 0.2, 100.0);
    b.dock.back_offset = e.number("back_offset", 0.5 * b.dock.side_length, 0.0, 100.0);
    b.dock.thickness = e.number("thickness", d0.thickness, 0.01, 10.0);
    b.own_walls = ownWalls(e);
  } else {
    for (const char* k : {"length", "width", "back_offset", "thickness", "walls"}) {
      if (e.has(k)) e.fail(k, "no such key for an alongside berth (its quay is a structure)");
    }
    b.own_walls = {false, false, false};
  }
  b.dock.entry_distance = e.number("entry_distance", d0.entry_distance, 0.0, 100.0);
  return b;
}

Wall readRectangle(const Entry& e, const char* across) {
  const Pose2 p = e.pose();
  return Wall{p.x, p.y, p.psi, e.required("length", 0.01, 1000.0), e.required(across, 0.01, 100.0)};
}

YAML::Node sequence(const YAML::Node& root, const char* key, const std::string& origin, bool required) {
  const YAML::Node n = root[key];
  if (!n) {
    if (required) throw params::ParameterError(origin + ": " + key + ": expected a list with at least one entry (missing)");
    return YAML::Node(YAML::NodeType::Sequence);
  }
  if (!n.IsSequence() || (required && n.size() == 0)) {
    throw params::ParameterError(origin + ": " + key + ": expected a list" + (required ? " with at least one entry" : ""));
  }
  return n;
}

void readBoats(const YAML::Node& root, const std::string& origin, World& w) {
  const YAML::Node boats = sequence(root, "boats", origin, false);
  for (std::size_t i = 0; i < boats.size(); ++i) {
    const Entry e(boats[i], named(origin, "boats", i, boats[i]), {"id", "pose", "length", "beam", "berth"});
    MooredBoat m;
    m.id = e.text("id", "boat" + std::to_string(i));
    m.hull = readRectangle(e, "beam");
    m.berth = e.text("berth", "");
    if (!m.berth.empty()) {
      bool found = false;
      for (Berth& b : w.berths) {
        if (b.id == m.berth) b.occupied = found = true;
      }
      if (!found) e.fail("berth", "the id of a berth in this file, got '" + m.berth + "'");
    }
    w.boats.push_back(m);
  }
}

}  // namespace

World parseWorld(const std::string& yaml, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw params::ParameterError(origin + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  const Entry top(root, origin, {"description", "berths", "structures", "boats", "target"});
  World w;
  const YAML::Node berths = sequence(root, "berths", origin, true);
  std::set<std::string> ids;
  for (std::size_t i = 0; i < berths.size(); ++i) {
    const Entry e(berths[i], named(origin, "berths", i, berths[i]),
                  {"id", "type", "pose", "length", "width", "back_offset", "thickness", "entry_distance", "walls"});
    w.berths.push_back(readBerth(e));
    if (!ids.insert(w.berths.back().id).second) e.fail("id", "a name no other berth has");
  }
  const YAML::Node structures = sequence(root, "structures", origin, false);
  for (std::size_t i = 0; i < structures.size(); ++i) {
    const Entry e(structures[i], named(origin, "structures", i, structures[i]), {"id", "pose", "length", "thickness"});
    w.structures.push_back(readRectangle(e, "thickness"));
  }
  readBoats(root, origin, w);
  const std::string target = top.text("target", w.berths.front().id);
  w.target = w.berths.size();
  for (std::size_t i = 0; i < w.berths.size(); ++i) {
    if (w.berths[i].id == target) w.target = i;
  }
  if (w.target == w.berths.size()) top.fail("target", "the id of a berth in this file, got '" + target + "'");
  w.rebuildWalls();
  return w;
}

World loadWorldFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw params::ParameterError(path + ": cannot open world file (expected a world NAME from config/worlds, e.g. paper, "
                                 "clutter, marina, or the path of a YAML world file)");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parseWorld(ss.str(), path);
}

}  // namespace berth::sim
