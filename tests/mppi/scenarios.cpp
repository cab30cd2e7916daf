// mppi_scenarios: closed-loop docking runs (front, side, behind) for tuning; not a test.
//   mppi_scenarios [--profile berth|paper] [--seconds S] [--param k=v ...]
#include "closed_loop.hpp"

#include <cstdio>

using namespace berth;
using namespace berth::mppi;

int main(int argc, char** argv) {
  std::string profile = "berth";
  double seconds = 120;
  std::vector<std::string> overrides;
  std::string only;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--profile") profile = argv[i + 1];
    else if (a == "--seconds") seconds = std::stod(argv[i + 1]);
    else if (a == "--param") overrides.push_back(argv[i + 1]);
    else if (a == "--only") only = argv[i + 1];
  }
  const auto cfg = loop::loadConfig(defaultConfigFile(profile == "paper" ? Profile::kPaper : Profile::kBerth), overrides);
  struct Sc { const char* name; VesselState s; };
  const Sc scs[] = {
      {"front", {5.0, -6.0, 0.3, 0, 0, 0}},       {"front2", {4.0, -3.0, -0.7, 0, 0, 0}},
      {"front3", {6.0, -7.0, 0.7, 0, 0, 0}},      {"side_north", {10.0, -0.5, -1.2, 0, 0, 0}},
      {"side_south", {10.0, -9.5, 1.2, 0, 0, 0}}, {"behind", {15.0, -5.0, M_PI, 0, 0, 0}},
      {"behind2", {14.5, -3.5, 2.5, 0, 0, 0}},
  };
  for (const auto& sc : scs) {
    if (!only.empty() && only != sc.name) continue;
    const auto r = loop::runClosedLoop(cfg, sc.s, loop::defaultDock(), seconds);
    std::printf("{\"scenario\": \"%s\", \"contact\": %s, \"pos_err\": %.4f, \"head_err_deg\": %.3f, \"speed\": %.4f, "
                "\"hold_max_pos\": %.4f, \"hold_max_head_deg\": %.3f, \"hold_max_speed\": %.4f, \"time_to_dock\": %.1f, "
                "\"max_ms\": %.2f}\n",
                sc.name, r.contact ? "true" : "false", r.pos_err, r.head_err_deg, r.speed, r.max_pos_err_hold,
                r.max_head_err_hold_deg, r.max_speed_hold, r.time_to_dock, r.max_compute_ms);
    std::fflush(stdout);
  }
}
