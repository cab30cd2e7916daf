// End-to-end docking: berth_sim, berth_perception and berth_mppi as three processes over Fast
// DDS, one episode per start region, asserting the outcome and the accuracy targets; and the
// determinism of a lockstep run (same seed, same bytes).
#include "docking_harness.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <cstdio>
#include <regex>

using namespace berth::testing;

namespace {
std::string diagnostics(const DockingRun& r) {
  return "result: " + r.result_json + "\n--- sim log (tail) ---\n" +
         r.sim_log.substr(r.sim_log.size() > 3000 ? r.sim_log.size() - 3000 : 0) + "\n--- mppi log (tail) ---\n" +
         r.mppi_log.substr(r.mppi_log.size() > 1500 ? r.mppi_log.size() - 1500 : 0);
}

void expectDockedWithinTargets(const DockingRun& r) {
  ASSERT_EQ(r.sim_exit, 0) << diagnostics(r);
  EXPECT_EQ(r.str("outcome"), "docked") << diagnostics(r);
  EXPECT_LE(r.num("position_error"), 0.05) << diagnostics(r);
  EXPECT_LE(r.num("angle_error_deg"), 1.0) << diagnostics(r);
  EXPECT_LE(r.num("final_speed"), 0.01) << diagnostics(r);
  EXPECT_GT(r.num("min_clearance"), 0.0) << diagnostics(r);
  EXPECT_EQ(r.num("missed_deadlines"), 0.0) << diagnostics(r);
}
}  // namespace

TEST(Docking, FrontScenario) {
  expectDockedWithinTargets(runDocking("docking_front", {{"--scenario", "front", "--seed", "11"}}));
}

TEST(Docking, SideScenario) {
  expectDockedWithinTargets(runDocking("docking_side", {{"--scenario", "side", "--seed", "12"}}));
}

TEST(Docking, BehindScenario) {
  expectDockedWithinTargets(runDocking("docking_behind", {{"--scenario", "behind", "--seed", "13"}}));
}

TEST(Docking, SameSeedGivesIdenticalResultAndTrajectory) {
  const DockingOptions o{{"--scenario", "front", "--seed", "21", "--param", "episode.max_time=30"}};
  const DockingRun a = runDocking("determinism_a", o);
  const DockingRun b = runDocking("determinism_b", o);
  ASSERT_EQ(a.sim_exit, 0) << diagnostics(a);
  ASSERT_EQ(b.sim_exit, 0) << diagnostics(b);
  ASSERT_FALSE(a.trajectory_csv.empty());
  EXPECT_EQ(a.result_json, b.result_json);
  EXPECT_EQ(a.trajectory_csv, b.trajectory_csv);
  // And a different seed gives a different run (the check can fail).
  const DockingRun c = runDocking("determinism_c", {{"--scenario", "front", "--seed", "22", "--param",
                                                     "episode.max_time=30"}});
  EXPECT_NE(a.trajectory_csv, c.trajectory_csv);
}

TEST(MppiProcess, DocksFromFrontWithTrueDockPose) {
  // berth_sim + berth_mppi only; the controller is given the true dock pose (test-only option).
  DockingOptions o{{"--scenario", "front", "--seed", "5"}};
  o.with_perception = false;
  expectDockedWithinTargets(runDocking("mppi_true_dock", o));
}

// Issue #13: docking in an imperfect world. The controller is told what run_docking.sh tells it
// with --realism: config/realism/berth_mppi_<preset>.yaml (the preset's delays, the drives' lag
// and dead-band, state filter, fast observer with feed-forward, the LiDARs' 10 Hz scan period).
namespace {
std::vector<std::string> robustMppiArgs(const std::string& preset) {
  const std::string dir = BERTH_CONFIG_DIR;
  return {"--params-file", dir + "/berth_mppi.yaml", "--params-file", dir + "/realism/berth_mppi_" + preset + ".yaml"};
}
void expectDockedNoContact(const DockingRun& r) {
  ASSERT_EQ(r.sim_exit, 0) << diagnostics(r);
  EXPECT_EQ(r.str("outcome"), "docked") << diagnostics(r);
  EXPECT_LE(r.num("position_error"), 0.10) << diagnostics(r);  // Berth's test, against the truth
  EXPECT_LE(r.num("angle_error_deg"), 2.0) << diagnostics(r);
  EXPECT_GT(r.num("min_clearance"), 0.0) << diagnostics(r);
}
}  // namespace

TEST(Docking, ModerateRealismFront) {
  DockingOptions o{{"--scenario", "front", "--seed", "1", "--param", "realism.preset=moderate", "--param",
                    "disturbance.preset=current_wind"},
                   robustMppiArgs("moderate")};
  expectDockedNoContact(runDocking("docking_moderate_front", o));
}

// Harsh (waves, +-35 % mismatch, 0.2 s delays, a sparse 1-degree LiDAR with spray) with the
// starboard surge thruster failing stuck mid-approach, from behind: the controller is told the
// fault on /thruster_status and re-allocates to the other three.
TEST(Docking, HarshRealismBehindWithAThrusterFailure) {
  DockingOptions o{{"--scenario", "behind", "--seed", "4", "--param", "realism.preset=harsh", "--param",
                    "disturbance.preset=waves", "--param", "realism.thrusters.failure.probability=1", "--param",
                    "realism.thrusters.failure.thruster=0", "--param", "realism.thrusters.failure.mode=stuck"},
                   robustMppiArgs("harsh")};
  o.mppi_args.insert(o.mppi_args.end(), {"--param", "waves.enabled=true"});  // as run_docking.sh in waves
  const DockingRun r = runDocking("docking_harsh_behind_failure", o);
  expectDockedNoContact(r);
  EXPECT_NE(r.sim_log.find("thruster 0 failed at t = "), std::string::npos) << diagnostics(r);  // it happened
}

// Issue #14, worlds as files: the marina of config/worlds/marina.yaml, docking from the basin into
// S1 (the file's target: 4 m x 3.5 m, the template's size), with slip S2 on shared piers beside it
// and the rest of the row, two occupied slips, quays and moored boats around.
TEST(Docking, MarinaSlipS1FromTheBasin) {
  const DockingRun r =
      runDocking("docking_marina_s1", {{"--start", "11,5,0", "--param", "world.file=marina", "--seed", "3"}});
  expectDockedWithinTargets(r);
  // Docked where S1 is (18.05, 6.25), not in the paper's slip at (10, -5): the world was loaded.
  const std::string last = r.trajectory_csv.substr(r.trajectory_csv.rfind('\n', r.trajectory_csv.size() - 2) + 1);
  double t = 0, x = 0, y = 0;
  ASSERT_EQ(std::sscanf(last.c_str(), "%lf,%lf,%lf", &t, &x, &y), 3) << last;
  EXPECT_NEAR(x, 18.05, 0.05) << last;
  EXPECT_NEAR(y, 6.25, 0.05) << last;
}

// Issue #14, every berth in view (berths.survey): the perception finds the marina's slips, their
// sizes and occupancy, and docks into the nearest free one that fits; the simulator judges the
// episode by whichever free slip the vessel ends in (world.target=any_free, result.json "berth").
namespace {
DockingOptions nearestFree(const std::string& start) {
  DockingOptions o{{"--start", start, "--param", "world.file=marina", "--param", "world.target=any_free", "--seed", "3"}};
  o.perception_args = {"--param", "berths.survey=true", "--param", "berths.target=nearest_free"};
  return o;
}
}  // namespace

// The survey measures a slip's length to about 0.1 m (docs/perception.md, "Every berth in view"),
// so the docked pose is held to 8 cm here, not the 5 cm of the one-template detector.
void expectDockedInAFreeSlip(const DockingRun& r, const std::vector<std::string>& berths) {
  ASSERT_EQ(r.sim_exit, 0) << diagnostics(r);
  EXPECT_EQ(r.str("outcome"), "docked") << diagnostics(r);
  EXPECT_LE(r.num("position_error"), 0.08) << diagnostics(r);
  EXPECT_LE(r.num("angle_error_deg"), 1.0) << diagnostics(r);
  EXPECT_GT(r.num("min_clearance"), 0.0) << diagnostics(r);
  EXPECT_NE(std::find(berths.begin(), berths.end(), r.str("berth")), berths.end()) << r.str("berth");
  EXPECT_NE(r.perception_log.find("the nearest free berth that fits"), std::string::npos) << r.perception_log;
}

TEST(Docking, MarinaNearestFreeSlipFromTheBasin) {
  // In front of S1 and S2 (both free, 3.5 and 3.0 m wide): whichever the perception confirms first.
  expectDockedInAFreeSlip(runDocking("docking_marina_nearest_free", nearestFree("11,5,0")), {"S1", "S2"});
}

TEST(Docking, MarinaNearestFreePassesTheOccupiedSlipsInFront) {
  // In front of S3 and S4, both occupied by moored boats: the nearest free one is S5.
  expectDockedInAFreeSlip(runDocking("docking_marina_occupied_in_front", nearestFree("8,-3,0")), {"S5"});
}

TEST(Docking, MarinaOccupiedSlipAskedForIsRefused) {
  // Ids go by the order berths are first seen: deterministic in lockstep, but any change to the
  // survey may renumber them. So a first run from (8, -3), seed 3, finds the id of an occupied slip
  // (S3 or S4, both in view from the first scan, so numbered before the two runs' paths part) in
  // the perception's log ("B<n> confirmed: slip ... occupied"). Asked for that one, the perception
  // refuses it as soon as it is confirmed, says why (log, /dock/detections, /diagnostics), and keeps the
  // nearest free slip, S5.
  const DockingRun first = runDocking("docking_marina_occupied_find_id", nearestFree("8,-3,0"));
  std::smatch m;
  const std::regex occupied(R"(INFO: (B[0-9]+) confirmed: slip [^\n]*occupied)");
  ASSERT_TRUE(std::regex_search(first.perception_log, m, occupied)) << first.perception_log;
  const std::string id = m[1];
  DockingOptions o = nearestFree("8,-3,0");
  o.perception_args = {"--param", "berths.survey=true", "--param", "berths.target=" + id};
  const DockingRun r = runDocking("docking_marina_occupied_asked", o);
  expectDockedInAFreeSlip(r, {"S5"});
  // "B<n> is occupied: keeping B<k>" when it is refused after another was chosen, "B<n> is
  // occupied: B<k>, the nearest free berth that fits" when it is already known at the first choice.
  const std::string refused = id + " is occupied: ";
  EXPECT_NE(r.perception_log.find(refused), std::string::npos) << r.perception_log;
  // The simulator keeps the choices and the reasons in result.json ("targets", also on /episode).
  EXPECT_NE(r.result_json.find("\"reason\":\"" + refused), std::string::npos) << r.result_json;
  EXPECT_NE(r.sim_log.find("(" + refused), std::string::npos) << r.sim_log;
}

TEST(Docking, MarinaAlongsideBetweenTheMooredBoats) {
  // Alongside (berths.target=nearest_alongside): the 5 m gap between two moored boats along the
  // south quay, approached sideways; judged against A1, 1 m off the quay face, heading east.
  DockingOptions o = nearestFree("9,-14,0");
  o.perception_args = {"--param", "berths.survey=true", "--param", "berths.target=nearest_alongside"};
  const DockingRun r = runDocking("docking_marina_alongside", o);
  ASSERT_EQ(r.sim_exit, 0) << diagnostics(r);
  EXPECT_EQ(r.str("outcome"), "docked") << diagnostics(r);
  EXPECT_EQ(r.str("berth"), "A1") << diagnostics(r);
  EXPECT_LE(r.num("position_error"), 0.05) << diagnostics(r);
  EXPECT_LE(r.num("angle_error_deg"), 1.0) << diagnostics(r);
  EXPECT_GT(r.num("min_clearance"), 0.0) << diagnostics(r);
  EXPECT_NE(r.perception_log.find("the nearest free alongside berth that fits"), std::string::npos) << r.perception_log;
}

// Issue #14, berths of any size (run_docking.sh --any-size): slips of 3 m x 2.4 m and 6 m x 4 m
// (the template is 4 m x 3.5 m), found and measured by the size search (template.estimate_size),
// looked into along their axis when only the side walls show (supervisor.explore_axis). Without
// the search the vessel does not dock there (SizeSearch.WithoutTheSearchAnotherSizeIsMissedOrMisplaced);
// without explore_axis, the 6 m slip from the side times out (docs/perception.md, "Size search").
namespace {
DockingOptions slipOfSize(const std::string& scenario, const std::string& seed, double length, double width) {
  const auto kv = [](const char* key, double v) { return std::string(key) + "=" + std::to_string(v); };
  DockingOptions o{{"--scenario", scenario, "--seed", seed, "--param", kv("world.dock.half_width", 0.5 * width),
                    "--param", kv("world.dock.side_length", length), "--param", kv("world.dock.back_offset", 0.5 * length),
                    "--param", kv("world.dock.entry_distance", 0.5 * length)}};
  o.perception_args = {"--param", "template.estimate_size=true"};
  o.mppi_args = {"--param", "supervisor.explore_axis=true"};
  return o;
}
}  // namespace

TEST(Docking, AnySizeSmallSlipFront) {
  expectDockedWithinTargets(runDocking("docking_size_small_front", slipOfSize("front", "2", 3.0, 2.4)));
}

TEST(Docking, AnySizeLongSlipSide) {
  expectDockedWithinTargets(runDocking("docking_size_long_side", slipOfSize("side", "1", 6.0, 4.0)));
}
