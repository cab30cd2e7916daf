#include "berth/sim/scenarios.hpp"

#include "berth/sim/collision.hpp"
#include "berth/core/rng.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>

namespace berth::sim {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& key, const std::string& expected) {
  throw ScenarioError(path + ": '" + key + "': expected " + expected);
}

void readRange(const YAML::Node& n, const std::string& path, const std::string& key, double& lo, double& hi) {
  if (!n) fail(path, key, "a [min, max] pair (missing)");
  if (!n.IsSequence() || n.size() != 2) fail(path, key, "a [min, max] pair");
  try {
    lo = n[0].as<double>();
    hi = n[1].as<double>();
  } catch (const YAML::Exception&) {
    fail(path, key, "two numbers [min, max]");
  }
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi) fail(path, key, "finite numbers with min <= max");
}

Pose2 drawFrom(const ScenarioRegion& r, Rng& rng) {
  Pose2 p;
  p.x = rng.uniform(r.x_min, r.x_max);
  p.y = rng.uniform(r.y_min, r.y_max);
  p.psi = rng.uniform(r.psi_min, r.psi_max);
  return p;
}

}  // namespace

std::vector<ScenarioRegion> loadScenarios(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot open scenario file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(path + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap() || !root["scenarios"]) fail(path, "scenarios", "a top-level map 'scenarios:'");
  for (const auto& kv : root) {
    if (kv.first.as<std::string>() != "scenarios") fail(path, kv.first.as<std::string>(), "only 'scenarios' at the top");
  }
  const YAML::Node list = root["scenarios"];
  if (!list.IsMap() || list.size() == 0) fail(path, "scenarios", "a non-empty map of name -> region");

  std::vector<ScenarioRegion> out;
  for (const auto& kv : list) {
    ScenarioRegion r;
    r.name = kv.first.as<std::string>();
    const std::string k = "scenarios." + r.name;
    const YAML::Node n = kv.second;
    if (!n.IsMap()) fail(path, k, "a map with x, y, psi_deg");
    for (const auto& field : n) {
      const std::string f = field.first.as<std::string>();
      if (f != "x" && f != "y" && f != "psi_deg" && f != "description") {
        fail(path, k + "." + f, "one of x, y, psi_deg, description (unknown key)");
      }
    }
    readRange(n["x"], path, k + ".x", r.x_min, r.x_max);
    readRange(n["y"], path, k + ".y", r.y_min, r.y_max);
    double a = 0.0, b = 0.0;
    readRange(n["psi_deg"], path, k + ".psi_deg", a, b);
    if (a < -360.0 || b > 360.0) fail(path, k + ".psi_deg", "degrees within [-360, 360]");
    r.psi_min = degToRad(a);
    r.psi_max = degToRad(b);
    if (n["description"]) {
      if (!n["description"].IsScalar()) fail(path, k + ".description", "a string");
      r.description = n["description"].as<std::string>();
    }
    out.push_back(std::move(r));
  }
  return out;
}

const ScenarioRegion& findScenario(const std::vector<ScenarioRegion>& regions, const std::string& name) {
  std::string known;
  for (const auto& r : regions) {
    if (r.name == name) return r;
    known += (known.empty() ? "" : ", ") + r.name;
  }
  throw ScenarioError("unknown scenario '" + name + "' (known: " + known + ")");
}

Pose2 drawStart(const ScenarioRegion& region, std::uint64_t seed) {
  Rng rng(seed, rng_stream::kStartPose);
  return drawFrom(region, rng);
}

Pose2 drawStart(const ScenarioRegion& region, std::uint64_t seed, const World& world, const Footprint& hull,
                double min_clearance, int max_attempts) {
  Rng rng(seed, rng_stream::kStartPose);
  for (int i = 0; i < max_attempts; ++i) {
    const Pose2 p = drawFrom(region, rng);
    const ClearanceResult c = hullClearance(hull, p, world);
    if (!c.contact && c.clearance >= min_clearance) return p;
  }
  throw ScenarioError("scenario '" + region.name + "': no start clear of the walls by " +
                      std::to_string(min_clearance) + " m in " + std::to_string(max_attempts) + " draws");
}

}  // namespace berth::sim
