#!/usr/bin/env python3
"""Every command the README shows is run by a test here, and its outcome is checked.

The README's commands are the lines of its ```bash blocks (a trailing `# comment` is dropped).
Each must match exactly one entry of EXAMPLES: a pattern, how the test runs it and what the run
must give. A README command that no entry covers fails `check`, so an example cannot be added to
the README without a test, and an example whose outcome changes (a docking run that no longer
docks) fails its `run`.

  readme_commands.py names                 the entries, one a line (tests/docs/CMakeLists.txt)
  readme_commands.py check README.md       every README command is covered by one entry
  readme_commands.py run NAME README.md OUT   run that entry's README command(s), check the outcome
  readme_commands.py self-test             the checker refuses an uncovered and an ambiguous command
  readme_commands.py launcher BIN_DIR      every option set of run_docking.sh gives each component a
                                           command line it accepts (--check), and a component refuses
                                           a key it does not declare

How a command is run: as the README shows it, from the source root, with `--no-build` appended
to the launch scripts (the test runs inside ctest, after the build: two builds of one tree at once
would clash; the install-and-build path of the scripts is what `.ci/run` itself runs) and
`--out OUT/<entry>-<i>` (or that folder as the one argument) so parallel tests keep their files
apart; a --secure run gets a BERTH_SECURITY_DIR of its own.
"""
import json
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def docked(run_dir, rc, log):
    """A docking run that must dock: exit 0 and result.json says docked."""
    result = load_result(run_dir, log)
    expect(rc == 0 and result.get("outcome") == "docked",
           f"expected a docked run (exit 0), got exit {rc}, outcome {result.get('outcome')}", log)


def load_result(run_dir, log):
    path = os.path.join(run_dir, "result.json")
    expect(os.path.isfile(path), f"{path} missing", log)
    with open(path) as f:
        return json.load(f)


def expect(ok, message, log=""):
    if not ok:
        sys.stderr.write(log[-6000:] + "\n")
        raise SystemExit("readme_commands.py: FAILED: " + message)


def check_plot(run_dir, rc, log):
    docked(run_dir, rc, log)
    png = os.path.join(run_dir, "trajectory.png")
    expect(os.path.isfile(png) and os.path.getsize(png) > 10000, f"{png} missing or empty", log)


def check_paper(run_dir, rc, log):
    # The README: the paper's profile reaches the berth from the front but never stops, so the
    # run ends as a timeout (exit 1), never as a collision.
    result = load_result(run_dir, log)
    expect(rc == 1 and result.get("outcome") == "timeout" and result.get("position_error", 9) < 1.0,
           f"expected the paper profile to reach the berth and time out (exit 1), got exit {rc}, "
           f"outcome {result.get('outcome')}, position error {result.get('position_error')}", log)


def check_realtime(run_dir, rc, log):
    docked(run_dir, rc, log)
    expect("real time" in open(os.path.join(run_dir, "mppi.log")).read(),
           "the controller did not run in real time (no 'real time' in mppi.log)", log)


def check_record(run_dir, rc, log):
    docked(run_dir, rc, log)
    meta = os.path.join(run_dir, "bag", "metadata.yaml")
    expect(os.path.isfile(meta), f"{meta} missing", log)
    text = open(meta).read()
    for topic in ("/scan", "/odom", "/cmd_thrust", "/dock/detection"):
        expect(f"name: {topic}\n" in text, f"the bag has no {topic}", log + text)
    # MCAP is berth_record's default storage, as ROS 2 Jazzy's.
    expect("storage_identifier: mcap\n" in text and os.path.isfile(os.path.join(run_dir, "bag", "bag_0.mcap")),
           "the bag is not MCAP (storage_identifier mcap, bag/bag_0.mcap)", log + text)
    # The simulator waits for the recorder at the lockstep start (lockstep.extra_readers=1): every
    # scan the perception answered (one detections.csv row each) is in the bag.
    m = re.search(r"name: /scan\n(?:\s+\w+: .*\n)*?\s+message_count: (\d+)", text)
    answered = len(open(os.path.join(run_dir, "detections.csv")).read().splitlines()) - 1
    expect(m is not None and int(m.group(1)) == answered,
           f"the bag holds {m.group(1) if m else 'no'} /scan messages, the perception answered {answered}", log + text)


def check_detect_bag(run_dir, rc, log):
    """berth_detect --bag on a --record run's bag: one JSON line per recorded /scan, all in the
    world frame (the bag's /odom), the dock found in most of them."""
    expect(rc == 0, f"the recorded run or berth_detect exited {rc}", log)
    text = open(os.path.join(run_dir, "run", "bag", "metadata.yaml")).read()
    m = re.search(r"name: /scan\n(?:\s+\w+: .*\n)*?\s+message_count: (\d+)", text)
    expect(m is not None, "metadata.yaml has no /scan message count", text)
    lines = [json.loads(l) for l in log.splitlines() if l.startswith('{"source"')]
    expect(len(lines) == int(m.group(1)), f"{len(lines)} JSON lines for {m.group(1)} recorded scans", log)
    expect(all(l["frame"] == "world" for l in lines), "a scan not in the world frame", log)
    detected = sum(l["detected"] for l in lines)
    expect(detected >= 0.8 * len(lines), f"the dock found in only {detected} of {len(lines)} scans", log)
    expect(f"{len(lines)} scans, {detected} detected" in log, "no summary line on stderr", log)


def check_secure(run_dir, rc, log):
    docked(run_dir, rc, log)
    expect("DDS-Security on" in log, "the run did not say DDS-Security was on", log)


def check_config(run_dir, rc, log, components=3):
    expect(rc == 0 and log.count("configuration ok") == components,
           f"expected {components} 'configuration ok' and exit 0, got exit {rc}", log)


def check_campaign(run_dir, rc, log):
    expect(rc == 0, f"monte_carlo.sh exited {rc}", log)
    summary = os.path.join(run_dir, "summary.json")
    expect(os.path.isfile(summary), f"{summary} missing", log)
    with open(summary) as f:
        regions = json.load(f).get("regions", {})
    expect(bool(regions) and all(r["success_rate"] == 1.0 and r["failed_to_run"] == 0 for r in regions.values()),
           f"expected every run of the campaign to dock, summary: {json.dumps(regions)[:800]}", log)


def check_security_material(run_dir, rc, log):
    expect(rc == 0, f"make_security.sh exited {rc}", log)
    for f in ("ca.cert.pem", "governance.p7s", "berth_mppi/permissions.p7s"):
        expect(os.path.isfile(os.path.join(run_dir, f)), f"make_security.sh made no {f}", log)


def check_exit0(run_dir, rc, log):
    expect(rc == 0, f"exited {rc}", log)


def docking_run(cmd, run_dir):
    return f"{cmd} --no-build --out {run_dir}"


def no_build(cmd, run_dir):
    return f"{cmd} --no-build"


def into_run_dir(cmd, run_dir):  # the script's one folder argument (the last word) -> run_dir
    return cmd.rsplit(" ", 1)[0] + " " + run_dir


def as_shown(cmd, run_dir):
    return cmd


def after_recorded_run(cmd, run_dir):
    """The README's --record run first (into run_dir/run, instead of the default runs/...), then
    the command on its bag, with the built tools of $BERTH_BUILD (default build/)."""
    bin_dir = os.path.join(os.environ.get("BERTH_BUILD", os.path.join(ROOT, "build")), "bin")
    cmd = cmd.replace("build/bin/", bin_dir + "/", 1).replace("runs/front-berth-seed1", os.path.join(run_dir, "run"))
    return f"launch_scripts/run_docking.sh --record --no-build --no-plot --quiet --out {run_dir}/run && {cmd}"


# name, pattern (the whole command), check, how the test runs it. Entries without a check are
# the commands `.ci/run` itself runs (the test suite): not run again from inside ctest.
EXAMPLES = [
    ("run_default", r"launch_scripts/run_docking\.sh", check_plot, docking_run),
    ("run_behind", r"launch_scripts/run_docking\.sh --scenario behind --seed 7", docked, docking_run),
    ("run_paper", r"launch_scripts/run_docking\.sh --start 4,-6,20 --profile paper", check_paper, docking_run),
    ("run_marina", r"launch_scripts/run_docking\.sh --world marina --start 11,5,0", docked, docking_run),
    ("run_marina_free", r"launch_scripts/run_docking\.sh --world marina --scenario basin --berth nearest_free", docked,
     docking_run),
    ("run_realtime", r"launch_scripts/run_docking\.sh --scenario \w+( --disturbance \w+)? --realtime", check_realtime, docking_run),
    ("run_record", r"launch_scripts/run_docking\.sh --record", check_record, docking_run),
    ("detect_bag", r"build/bin/berth_detect --bag runs/front-berth-seed1/bag", check_detect_bag, after_recorded_run),
    ("run_secure", r"launch_scripts/run_docking\.sh --secure", check_secure, docking_run),
    ("run_udp", r"BERTH_DDS_TRANSPORT=udp launch_scripts/run_docking\.sh", docked, docking_run),
    ("run_check", r"launch_scripts/run_docking\.sh --check .*", check_config, no_build),
    ("monte_carlo", r"launch_scripts/monte_carlo\.sh --scenario front --runs \d --jobs 2", check_campaign, docking_run),
    ("make_security", r"launch_scripts/make_security\.sh \S+", check_security_material, into_run_dir),
    ("tests_unit", r"launch_scripts/run_tests\.sh -L unit", check_exit0, as_shown),
    ("tests_all", r"launch_scripts/run_tests\.sh", None, None),
    ("tests_ci", r"CI=true launch_scripts/run_tests\.sh", None, None),
]


def readme_commands(readme):
    cmds, inside = [], False
    for line in open(readme):
        s = line.rstrip("\n")
        if s.startswith("```"):
            inside = s.strip() == "```bash" if not inside else False
            continue
        if inside:
            cmd = re.sub(r"\s+#.*$", "", s).strip()
            if cmd and not cmd.startswith("#"):
                cmds.append(cmd)
    return cmds


def matches(cmd):
    return [e for e in EXAMPLES if re.fullmatch(e[1], cmd)]


def uncovered(cmds):
    problems = []
    for c in cmds:
        m = matches(c)
        if len(m) != 1:
            problems.append(f"'{c}': matched by {len(m)} entries ({', '.join(e[0] for e in m) or 'none'}); "
                            "each README command needs exactly one entry in tests/docs/readme_commands.py")
    return problems


def run(name, readme, out):
    entry = next((e for e in EXAMPLES if e[0] == name), None)
    expect(entry is not None and entry[2] is not None, f"no runnable entry '{name}'")
    cmds = [c for c in readme_commands(readme) if re.fullmatch(entry[1], c)]
    expect(bool(cmds), f"the README shows no command for entry '{name}' ({entry[1]}): drop the entry or the test")
    for i, cmd in enumerate(cmds):
        run_dir = os.path.join(out, f"{name}-{i}")
        subprocess.run(["rm", "-rf", run_dir], check=True)
        os.makedirs(out, exist_ok=True)
        argv = entry[3](cmd, run_dir)
        # As a user types it: not inside CI (CI=true would make run_tests.sh run every CI stage
        # again), and without a security folder unless the command asks for --secure.
        env = {k: v for k, v in os.environ.items() if k not in ("CI", "BERTH_SECURITY_DIR")}
        if "--secure" in cmd:
            env["BERTH_SECURITY_DIR"] = os.path.join(out, f"{name}-{i}-security")
        print(f"readme_commands.py: {name}: {argv}", flush=True)
        p = subprocess.run(["bash", "-c", argv], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
        entry[2](run_dir, p.returncode, p.stdout)
        print(f"readme_commands.py: {name}: ok", flush=True)


def self_test():
    expect(uncovered(["launch_scripts/run_docking.sh"]) == [], "the default command should be covered")
    expect(len(uncovered(["launch_scripts/run_docking.sh --scenario nowhere"])) == 1,
           "an uncovered command was not reported")
    expect(len(uncovered(["rm -rf /"])) == 1, "a foreign command was not reported")
    expect(len(uncovered(["launch_scripts/run_tests.sh -L unit"])) == 0, "run_tests.sh -L unit should be covered")
    print("readme_commands.py: self-test ok")


# Every option of run_docking.sh that changes a component's command line, alone and combined.
LAUNCHER_OPTION_SETS = [
    [], ["--realtime"], ["--profile", "paper"], ["--profile", "paper", "--realtime"], ["--record"],
    ["--disturbance", "waves", "--world", "clutter"], ["--start", "4,-6,20", "--seed", "9"],
    ["--scenario", "behind", "--realtime", "--disturbance", "current_wind"],
    ["--realism", "moderate"], ["--realism", "harsh", "--scenario", "behind", "--realtime"],
    ["--foxglove"], ["--foxglove", "9001", "--realtime"], ["--realtime", "--foxglove", "--record"],
    ["--any-size", "--world", "marina"], ["--any-size", "--realism", "moderate"],
    ["--berth", "nearest_free", "--world", "marina", "--scenario", "basin"], ["--berth", "B2", "--world", "marina", "--realtime"],
    ["--berth", "nearest_alongside", "--world", "marina", "--scenario", "south_basin"],
    # a vessel of one's own and the model berth_identify writes for it (tests/identify/)
    ["--sim-params", os.path.join(ROOT, "tests", "identify", "user_vessel.yaml"),
     "--mppi-params", os.path.join(ROOT, "tests", "identify", "identified_mppi_example.yaml")],
]


def launcher(bin_dir):
    script = os.path.join(ROOT, "launch_scripts", "run_docking.sh")
    env = {k: v for k, v in os.environ.items() if k not in ("CI", "BERTH_SECURITY_DIR")}
    for opts in LAUNCHER_OPTION_SETS:
        p = subprocess.run([script, "--no-build", "--check"] + opts, env=env, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
        check_config("", p.returncode, p.stdout, 4 if "--foxglove" in opts else 3)
        print(f"readme_commands.py: run_docking.sh {' '.join(opts) or '(defaults)'}: all components accept it")
    # The check itself must be able to fail: the key the real-time launcher used to hand every
    # component, which berth_perception does not declare.
    p = subprocess.run([os.path.join(bin_dir, "berth_perception"), "--param", "sync.lockstep=false", "--check-config"],
                       env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    expect(p.returncode == 2 and "unknown parameter(s)" in p.stdout and "sync.lockstep" in p.stdout,
           f"berth_perception accepted an undeclared key (exit {p.returncode})", p.stdout)
    print("readme_commands.py: an undeclared key is refused by name (exit 2)")


def main(argv):
    if len(argv) >= 2 and argv[1] == "names":
        print("\n".join(e[0] for e in EXAMPLES if e[2] is not None))
    elif len(argv) == 3 and argv[1] == "check":
        cmds = readme_commands(argv[2])
        problems = uncovered(cmds)
        for p in problems:
            print("readme_commands.py: " + p, file=sys.stderr)
        expect(not problems, f"{len(problems)} README command(s) not covered by a test")
        print(f"readme_commands.py: all {len(cmds)} README commands are covered")
    elif len(argv) == 5 and argv[1] == "run":
        run(argv[2], argv[3], argv[4])
    elif len(argv) == 2 and argv[1] == "self-test":
        self_test()
    elif len(argv) == 3 and argv[1] == "launcher":
        launcher(argv[2])
    else:
        print(__doc__, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
