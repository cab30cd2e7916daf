// libFuzzer target: the parameter loader. The input is a parameter file (YAML text); its first
// line is also tried as a command-line override. Then the generic declares of every type and
// the perception's real declarations (detectorConfigFromParameters) run on it, and finalize().
// Contract: only ParameterError may come out (no crash, no other exception, no UB).
#include "berth/core/parameters.hpp"
#include "berth/perception/detector.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  using berth::params::ParameterError;
  using berth::params::Parameters;
  {
    Parameters p("berth_fuzz");
    try {
      p.loadString(text, "fuzz.yaml");
      const auto nl = text.find('\n');
      try {
        p.setOverride(text.substr(0, nl));
      } catch (const ParameterError&) {
      }
      (void)p.declareInt("mppi.samples", 2048, 1, 65536, "int");
      (void)p.declareDouble("w", 1.5, -10, 10, "double");
      (void)p.declareBool("flag", true, "bool");
      (void)p.declareString("profile", "berth", {"berth", "paper"}, "choice");
      (void)p.declareString("name", "x", {}, "any string");
      (void)p.declareDoubleList("list", {1, 2, 3}, 3, -5, 5, "fixed list");
      (void)p.declareDoubleList("any_list", {}, 0, -1e9, 1e9, "any list");
      (void)p.provided("a.b");
      (void)p.providedKeysUnder("world.walls.");
      (void)p.help();
      p.finalize();
    } catch (const ParameterError&) {
    }
  }
  {
    Parameters p("berth_perception");
    try {
      p.loadString(text, "fuzz.yaml");
      (void)berth::perception::detectorConfigFromParameters(p);
      p.finalize();
    } catch (const ParameterError&) {
    }
  }
  return 0;
}
