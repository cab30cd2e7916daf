#!/usr/bin/env python3
"""The identification loop on the simulator, as a user runs it (ctest IdentifyLoop.*): every
step is a real process over real Fast DDS, started by the launch scripts.

  check_identify_loop.py loop OUT     identify_vessel.sh (user vessel, odometry noise) -> every
                                      parameter within 10 % of the truth -> run_docking.sh with
                                      the identified model for the controller docks
  check_identify_loop.py bad OUT      too short, an axis not excited, a missing topic, bad
                                      command lines: exit 2 and a message naming what is missing
"""
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SCRIPTS = os.path.join(ROOT, "launch_scripts")
VESSEL = os.path.join(HERE, "user_vessel.yaml")
BIN = os.path.join(os.environ.get("BERTH_BUILD", os.path.join(ROOT, "build")), "bin")
NAMES = ["m11", "m22", "m33", "d11", "d22", "d33", "d11q", "d22q", "d33q"]


def fail(msg, log=""):
    print(f"check_identify_loop.py: FAIL: {msg}\n{log[-4000:]}", file=sys.stderr)
    sys.exit(1)


def run(cmd, **kw):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)
    return p.returncode, p.stdout


def truth():
    """The true vessel of user_vessel.yaml (flat `key: number` lines; every thruster the same lag)."""
    text = open(VESSEL).read()
    t = {k: float(re.search(rf"^\s+{k}: ([0-9.]+)", text, re.M).group(1)) for k in NAMES}
    t["time_constant"] = float(re.search(r"time_constant: ([0-9.]+)", text).group(1))
    return t


def loop(out):
    code, log = run(["bash", os.path.join(SCRIPTS, "identify_vessel.sh"), "--no-build", "--quiet", "--noise",
                     "--sim-params", VESSEL, "--seed", "3", "--out", os.path.join(out, "id")])
    if code != 0:
        fail(f"identify_vessel.sh exited {code}", log)
    print(log)
    rep = json.load(open(os.path.join(out, "id", "identification.json")))
    for k, want in truth().items():
        got = rep["parameters"][k]
        err = abs(got - want) / want
        print(f"check_identify_loop.py: {k:14s} {got:10.5g} truth {want:8.5g} error {100 * err:5.1f} %")
        if err > 0.10:
            fail(f"{k} = {got}: more than 10 % from the truth {want}")
    if rep["solve_seconds"] > 5.0:
        print(f"check_identify_loop.py: note: the identification took {rep['solve_seconds']} s (target 5 s)")
    for f in ("identified_sim.yaml", "identified_mppi.yaml", "report.txt", "prediction.csv", "identification.png"):
        if not os.path.isfile(os.path.join(out, "id", f)):
            fail(f"identify_vessel.sh wrote no {f}")
    # The identified model drives the controller; the simulator keeps the true vessel.
    dock = os.path.join(out, "dock")
    code, log = run(["bash", os.path.join(SCRIPTS, "run_docking.sh"), "--no-build", "--no-plot", "--quiet",
                     "--scenario", "front", "--sim-params", VESSEL,
                     "--mppi-params", os.path.join(out, "id", "identified_mppi.yaml"), "--out", dock])
    result = json.load(open(os.path.join(dock, "result.json"))) if os.path.isfile(os.path.join(dock, "result.json")) else {}
    if code != 0 or result.get("outcome") != "docked":
        fail(f"docking with the identified model: exit {code}, outcome {result.get('outcome')}", log)
    print(f"check_identify_loop.py: docked with the identified model in {result['sim_time']:.1f} s, "
          f"position error {result['position_error']:.3f} m")


def expect_exit2(what, cmd, needle):
    code, log = run(cmd)
    if code != 2 or needle not in log:
        fail(f"{what}: expected exit 2 and '{needle}', got exit {code}", log)
    line = next((ln for ln in log.splitlines() if needle in ln), "")
    print(f"check_identify_loop.py: {what}: exit 2: {line.strip()}")


def bad(out):
    script = os.path.join(SCRIPTS, "identify_vessel.sh")
    expect_exit2("a 10 s recording", ["bash", script, "--no-build", "--quiet", "--no-plot", "--duration", "10",
                                      "--out", os.path.join(out, "short")], "at least 30 s are needed")
    expect_exit2("no sway in the excitation",
                 ["bash", script, "--no-build", "--quiet", "--no-plot", "--duration", "40", "--axes", "surge,yaw",
                  "--out", os.path.join(out, "nosway")], "no excitation in sway")
    bag = os.path.join(out, "nosway", "bag")
    identify = os.path.join(BIN, "berth_identify")
    expect_exit2("a bag without the command topic",
                 [identify, "--bag", bag, "--out", os.path.join(out, "x"), "--cmd-topic", "/thrust"],
                 "no topic /thrust (berth_msgs/msg/ThrustCommand)")
    expect_exit2("a topic of the wrong type",
                 [identify, "--bag", bag, "--out", os.path.join(out, "x"), "--odom-topic", "/scan"],
                 "topic /scan is sensor_msgs/msg/LaserScan, expected nav_msgs/msg/Odometry")
    expect_exit2("no --bag", [identify, "--out", os.path.join(out, "x")], "--bag DIR is required")
    expect_exit2("a bad key", [identify, "--bag", bag, "--out", os.path.join(out, "x"), "--param",
                               "identify.window_s=0"], "identify.window_s")
    expect_exit2("a bad axis", ["bash", script, "--no-build", "--axes", "heave"], "expected a list of surge, sway, yaw")
    if os.path.exists(os.path.join(out, "x", "identified_sim.yaml")):
        fail("a refused identification wrote a parameter file")


def main(argv):
    if len(argv) != 3 or argv[1] not in ("loop", "bad"):
        print(__doc__, file=sys.stderr)
        return 2
    os.makedirs(argv[2], exist_ok=True)
    (loop if argv[1] == "loop" else bad)(argv[2])
    print(f"check_identify_loop.py: {argv[1]}: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
