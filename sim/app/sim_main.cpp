// berth_sim: the simulator component. Wires berth_simlib to DDS: publishes /clock, /scan,
// /odom, /tf, /tf_static and the latched /episode; subscribes /cmd_thrust (and /dock/detection
// to keep lockstep with the perception). Writes the episode's files to --out (episode_files.hpp).
//
// Lockstep (default): sim time advances only when the controller has answered the current
// control step (ThrustCommand.step) and, at scan steps, after the perception answered that scan
// (DockDetection.header.stamp == scan stamp). A missing answer within lockstep.timeout_s of wall
// time is a missed deadline: thrust goes to zero, the miss is counted, the run continues.
// Real time (--realtime): sim time follows the wall clock (x --rate-factor); commands older
// than watchdog_s (0.5 s) of sim time are dropped and thrust goes to zero.
//
// The parts: sim_config (parameters, step schedule, command line), command_inbox (commands and
// detections from the listener threads), sim_topics (the DDS side and the messages),
// episode_files (the files in --out), sim_node (the stepping loop).
#include "berth/core/component.hpp"
#include "sim_config.hpp"
#include "sim_node.hpp"

namespace app = berth::sim_app;

int main(int argc, char** argv) {
  return berth::runComponent(
      argc, argv,
      {app::kNode, "Berth simulator: 3-DOF vessel, 4 thrusters, U-shaped dock, 2D LiDAR, episode judging.", true},
      app::addSimOptions, [](berth::ComponentContext& ctx) {
        auto& cl = ctx.commandLine();
        auto& p = ctx.params();
        app::applySeedOption(cl, p);
        berth::sim::SimulatorConfig sc = berth::sim::simulatorConfigFromParameters(p);
        const app::SimComponentConfig cc = app::componentConfig(p);
        ctx.finishParameters();
        app::SimLaunch launch = app::launchFromCommandLine(cl, sc);
        berth::dds::ShutdownSignal::install();
        app::SimNode node(ctx.domainId(), std::move(sc), cc, std::move(launch));
        return node.run();
      });
}
