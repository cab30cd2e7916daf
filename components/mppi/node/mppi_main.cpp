// berth_mppi: the controller component. Wires berth_mppi_lib to DDS: subscribes /odom and
// /dock/detection; publishes /cmd_thrust (the 4 thrusts and the control step they answer),
// /mppi/path (the optimal rollout) and /mppi/rollouts (sampled rollouts coloured by cost).
//
// A control cycle runs for the first odometry sample at or after each tick of the control grid
// (t = step * period, berth/core/control_grid.hpp: on the tick from berth_sim, just after it
// from a GNSS/INS publishing at its own rate and phase). In
// lockstep (sync.lockstep, default) a cycle at a scan time first waits for the detection of that
// scan, so the command never depends on which message arrived first: same seed, same bytes.
// The controller's own rollout model of the actual thrusts (lag) is advanced from its commands.
// /thruster_status (the drives' fault reports) tells the controller which thruster is stuck and
// at what thrust; a report is used from the first cycle `faults.report_delay` after its stamp, so
// in lockstep the cycle that first sees a fault does not depend on DDS arrival order.
// /estop (std_msgs/Bool, latched) stops it at once: while engaged every control step is answered
// with zero thrust (estop_gate.hpp).
//
// The parts: mppi_node (the topics and the control loop), mppi_messages (the messages read into
// the controller's types and made of its results), estop_gate (the emergency stop).
#include "berth/core/component.hpp"
#include "berth/core/vessel_config.hpp"
#include "mppi_node.hpp"

#include <optional>

namespace bd = berth::dds;
namespace bm = berth::mppi;
using berth::Pose2;
using berth::mppi_node::kNode;
using berth::mppi_node::MppiNode;
using berth::mppi_node::NodeConfig;
using berth::mppi_node::nodeConfig;

int main(int argc, char** argv) {
  return berth::runComponent(
      argc, argv,
      {kNode, "Berth MPPI docking controller: sampled rollouts of the vessel model, multi-objective cost.", true},
      [](berth::cli::CommandLine& cl) {
        cl.addOption("--true-dock", "X,Y,THETA_DEG",
                     "TEST ONLY: use this dock pose instead of /dock/detection (no perception needed)");
      },
      [](berth::ComponentContext& ctx) {
        auto& p = ctx.params();
        bm::ControllerConfig cc = bm::controllerConfigFromParameters(p);
        berth::VesselModelConfig defaults;
        defaults.thrusters = berth::ThrusterLayout::vesselDefault();
        const berth::VesselModelConfig model = berth::vesselModelConfigFromParameters(p, "model.", defaults);
        const NodeConfig nc = nodeConfig(p);
        ctx.finishParameters();
        std::optional<Pose2> true_dock;
        if (auto d = ctx.commandLine().numbers("--true-dock", 3)) true_dock = Pose2{(*d)[0], (*d)[1], berth::degToRad((*d)[2])};
        bd::ShutdownSignal::install();
        MppiNode node(ctx.domainId(), cc, model, nc, true_dock);
        return node.run();
      });
}
