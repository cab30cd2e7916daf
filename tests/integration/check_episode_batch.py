#!/usr/bin/env python3
"""Episodes back to back in the same three processes equal fresh runs (ctest EpisodeBatch.*).

  check_episode_batch.py equal OUT [REALISM]
      run_docking.sh --episodes (one berth_sim, berth_perception and berth_mppi for all of them)
      and, for each episode, a fresh run_docking.sh --scenario S --seed N: every file the
      simulator writes but timing.json (wall time) must be byte for byte the same (and the
      perception's detections.csv but its wall-clock column), and the batch's
      components must have reset for each episode (their logs say so once per new episode).
  check_episode_batch.py bad OUT
      bad episode files and contradicting options: exit 2 and a message naming file, line or flag.

Every component is a real process over real Fast DDS on a private domain (run_docking.sh's lock).
"""
import filecmp
import json
import os
import re
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
RUN = os.path.join(ROOT, "launch_scripts", "run_docking.sh")
SAME_FILES = ("trajectory.csv", "result.json", "world.json", "scan_points.csv")
# A mix of regions, so that each episode starts far from where the last one ended.
EPISODES = {"none": [("front", 1000), ("side", 1001), ("behind", 1002)],
            "harsh": [("side", 1003), ("front", 1004)]}


def fail(msg, log=""):
    print(f"check_episode_batch.py: FAIL: {msg}\n{log[-4000:]}", file=sys.stderr)
    sys.exit(1)


# Episodes cut at 40 s of sim time: long enough for the reset to matter (docked or not), short
# enough for CI; the equality does not depend on it.
ENV = dict(os.environ, BERTH_SIM_PARAMS=(os.environ.get("BERTH_SIM_PARAMS", "") + " episode.max_time=40").strip())


def run(cmd):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=ENV)
    return p.returncode, p.stdout


def equal(out, realism):
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    episodes = EPISODES[realism]
    listing = os.path.join(out, "episodes.txt")
    with open(listing, "w") as f:
        f.write("# scenario seed out_dir\n")
        for region, seed in episodes:
            f.write(f"{region} {seed} {out}/batch/{region}-{seed}\n\n")
    common = ["--no-build", "--no-plot", "--quiet", "--realism", realism]
    code, log = run(["bash", RUN, *common, "--episodes", listing, "--out", os.path.join(out, "batch-logs")])
    print(log)
    if not os.path.isdir(os.path.join(out, "batch")):
        fail(f"the batch wrote no episode folder (exit {code})", log)
    for region, seed in episodes:
        fresh = os.path.join(out, "fresh", f"{region}-{seed}")
        code_f, log_f = run(["bash", RUN, *common, "--scenario", region, "--seed", str(seed), "--out", fresh])
        batch = os.path.join(out, "batch", f"{region}-{seed}")
        for name in SAME_FILES:
            a, b = os.path.join(batch, name), os.path.join(fresh, name)
            if not os.path.isfile(a) or not os.path.isfile(b):
                fail(f"{region} seed {seed}: {name} missing (batch {os.path.isfile(a)}, fresh {os.path.isfile(b)})",
                     log + log_f)
            if not filecmp.cmp(a, b, shallow=False):
                diff = subprocess.run(["diff", a, b], stdout=subprocess.PIPE, text=True).stdout
                fail(f"{region} seed {seed}: {name} of the batch differs from a fresh run's", diff[:3000])
        # The perception's answers too, but for their wall-clock column (time_ms).
        det = [os.path.join(d, "detections.csv") for d in (batch, fresh)]
        rows = [[r.split(",")[:13] + r.split(",")[14:] for r in open(p).read().splitlines()] if os.path.isfile(p)
                else None for p in det]
        if rows[0] is None or rows[0] != rows[1]:
            fail(f"{region} seed {seed}: detections.csv of the batch (but time_ms) differs from a fresh run's"
                 f" (batch has {len(rows[0]) if rows[0] else 'none'} rows, fresh {len(rows[1]) if rows[1] else 'none'})")
        print(f"check_episode_batch.py: {region} seed {seed}: {', '.join(SAME_FILES)}, detections.csv equal "
              f"(fresh run exit {code_f})")
    all_docked = True
    for region, seed in episodes:
        with open(os.path.join(out, "fresh", f"{region}-{seed}", "result.json")) as f:
            all_docked = all_docked and json.load(f)["outcome"] == "docked"
    if (code == 0) != all_docked:
        fail(f"the batch exited {code}, but its episodes' outcomes say {'' if all_docked else 'not '}all docked", log)
    logs = os.path.join(out, "batch-logs")
    n = len(episodes)
    for name, pattern in (("mppi", r"new episode, controller reset"), ("perception", r"new episode, tracker reset")):
        text = open(os.path.join(logs, f"{name}.log")).read()
        got = len(re.findall(pattern, text))
        if got != n - 1:
            fail(f"berth_{name} logged '{pattern}' {got} times for {n} episodes (expected {n - 1})", text)
    sim_log = open(os.path.join(logs, "sim.log")).read()
    if len(re.findall(r"episode \d+/\d+ \(", sim_log)) != n:
        fail(f"berth_sim did not announce each of the {n} episodes", sim_log)
    print(f"check_episode_batch.py: ok, {n} episodes ({realism}) equal fresh runs")


def bad(out):
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    sim = os.path.join(os.environ.get("BERTH_BUILD", os.path.join(ROOT, "build")), "bin", "berth_sim")
    cases = [
        ("front 1000\n", "expected `SCENARIO SEED OUT_DIR` (three words)", ":1:"),
        ("# header\nfront 1000 /tmp/x\nfront x12 /tmp/y\n", "seed 'x12': expected an integer", ":3:"),
        ("nowhere 3 /tmp/z\n", "scenario 'nowhere'", ":1:"),
        ("# nothing\n\n", "no episode", ""),
    ]
    for i, (text, message, where) in enumerate(cases):
        path = os.path.join(out, f"bad{i}.txt")
        with open(path, "w") as f:
            f.write(text)
        code, log = run([sim, "--domain", "0", "--episodes", path])
        if code != 2 or message not in log or (where and f"{path}{where}" not in log):
            fail(f"berth_sim --episodes with {text!r}: expected exit 2 naming {path}{where} and '{message}', "
                 f"got exit {code}", log)
    good = os.path.join(out, "good.txt")
    with open(good, "w") as f:
        f.write("front 1 /tmp/berth-unused\n")
    for extra, message in ((["--seed", "3"], "drop --seed"), (["--realtime"], "drop --realtime"),
                           (["--scenario", "front"], "drop --scenario")):
        code, log = run([sim, "--domain", "0", "--episodes", good, *extra])
        if code != 2 or message not in log:
            fail(f"berth_sim --episodes with {extra}: expected exit 2 and '{message}', got exit {code}", log)
        code, log = run(["bash", RUN, "--no-build", "--episodes", good, *extra])
        if code != 2 or f"--episodes: drop {extra[0]}" not in log:
            fail(f"run_docking.sh --episodes with {extra}: expected exit 2 and 'drop {extra[0]}', got {code}", log)
    code, log = run(["bash", RUN, "--no-build", "--episodes", os.path.join(out, "missing.txt")])
    if code != 2 or "no such file" not in log:
        fail(f"run_docking.sh --episodes with a missing file: expected exit 2, got {code}", log)
    print("check_episode_batch.py: ok, bad episode files and options refused by name")


if __name__ == "__main__":
    if len(sys.argv) < 3 or sys.argv[1] not in ("equal", "bad"):
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    if sys.argv[1] == "equal":
        equal(sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else "none")
    else:
        bad(sys.argv[2])
