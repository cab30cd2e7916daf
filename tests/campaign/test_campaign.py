#!/usr/bin/python3
"""Campaign tests (label integration): monte_carlo.sh's backends on a real single-node Slurm.

Each test brings up its own Slurm (tests/campaign/slurm_node.sh: munged, slurmctld, slurmd with
a generated slurm.conf, free ports, state in a temporary folder) and stops it at the end, also on
failure. Where Slurm cannot start the test is skipped (exit 77, the reason printed), except in
CI (CI=true), where that is a failure.

  test_campaign.py slurm-equals-local BUILD_DIR   a 6-episode campaign (--scenario all --runs 2)
      as one Slurm job array (a task per episode, and --batch 3: two tasks of three episodes back
      to back) and on the local backend: the same summary.json/summary.md, and per
      episode the same result.json, trajectory.csv, world.json, scan_points.csv bytes and the same
      detections.csv but for its wall-clock column time_ms (timing.json is wall time only)
  test_campaign.py bad-input BUILD_DIR            refusals (unknown backend, unknown partition, bad
      --time, slurm-only flags on local, sbatch missing, sweep typo / component) exit 2 naming the
      flag; tasks killed by scancel (one running, one pending) are listed by seed with their log
      and counted; --resume re-submits only the missing seeds (Slurm), then runs only a missing
      one (local); --resume with other settings is refused
  test_campaign.py sweep BUILD_DIR                --sweep over an mppi and a sim key (2 x 2
      combinations, one front episode each) on Slurm: a folder and summary per combination, the
      sweep's summary tabulates each combination and each value, the values reach the components
  test_campaign.py local-interrupt BUILD_DIR      (no Slurm) SIGTERM to a running local campaign:
      it exits 130 and no process it started (xargs, batches, the components) is left 10 s later
"""
import csv
import io
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MC = os.path.join(ROOT, "launch_scripts", "monte_carlo.sh")
NODE = os.path.join(ROOT, "tests", "campaign", "slurm_node.sh")
SKIP = 77


def fail(msg, log=""):
    if log:
        sys.stderr.write(log[-8000:] + "\n")
    raise SystemExit(f"test_campaign.py: FAILED: {msg}")


def expect(ok, msg, log=""):
    if not ok:
        fail(msg, log)


class Slurm:
    """A private one-node Slurm in TMP/slurm for the duration of a with-block."""

    def __init__(self, tmp):
        self.dir = os.path.join(tmp, "slurm")

    def __enter__(self):
        p = subprocess.run(["bash", NODE, "start", self.dir], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        if p.returncode == 3:
            sys.stderr.write(p.stderr)
            if os.environ.get("CI") == "true":
                fail("Slurm cannot start, and CI must be able to start it (see above)")
            print(f"test_campaign.py: SKIPPED: Slurm cannot start on this machine: {p.stderr.strip().splitlines()[0]}")
            raise SystemExit(SKIP)
        expect(p.returncode == 0, f"slurm_node.sh start exited {p.returncode}", p.stderr)
        self.conf = os.path.join(self.dir, "slurm.conf")
        print(f"test_campaign.py: Slurm up: {self.conf}", flush=True)
        return self

    def env(self, **extra):
        e = {k: v for k, v in os.environ.items() if k not in ("CI", "BERTH_MPPI_PARAMS", "BERTH_SIM_PARAMS")}
        e["SLURM_CONF"] = self.conf
        e.update(extra)
        return e

    def __exit__(self, *exc):
        subprocess.run(["bash", NODE, "stop", self.dir])
        return False


def monte_carlo(env, *args, check_rc=None, timeout=600):
    cmd = [MC, "--no-build", *args]
    t0 = time.monotonic()
    p = subprocess.run(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=timeout)
    dt = time.monotonic() - t0
    print(f"test_campaign.py: {' '.join(args)}: exit {p.returncode}, {dt:.1f} s", flush=True)
    if check_rc is not None:
        expect(p.returncode == check_rc, f"monte_carlo.sh {' '.join(args)}: expected exit {check_rc}, got {p.returncode}",
               p.stdout)
    return p, dt


def refused(env, args, *needles):
    """monte_carlo.sh ARGS must exit 2 and say each needle."""
    p, _ = monte_carlo(env, *args)
    expect(p.returncode == 2, f"{' '.join(args)}: expected exit 2, got {p.returncode}", p.stdout)
    for n in needles:
        expect(n in p.stdout, f"{' '.join(args)}: the error does not say '{n}'", p.stdout)
    print(f"test_campaign.py: refused as expected: {p.stdout.strip().splitlines()[0]}", flush=True)


def load(path):
    with open(path) as f:
        return json.load(f)


def episodes(campaign_dir):
    return sorted(os.path.relpath(os.path.dirname(p), campaign_dir)
                  for p in _walk(campaign_dir) if os.path.basename(p) == "result.json")


def _walk(d):
    for base, _, files in os.walk(d):
        for f in files:
            yield os.path.join(base, f)


def without_time_ms(path):
    rows = list(csv.reader(io.StringIO(open(path).read())))
    i = rows[0].index("time_ms")
    return [r[:i] + r[i + 1:] for r in rows]


def slurm_equals_local(tmp, env_base):
    with Slurm(tmp) as slurm:
        env = slurm.env(**env_base)
        s_dir, l_dir = os.path.join(tmp, "slurm-campaign"), os.path.join(tmp, "local-campaign")
        common = ["--scenario", "all", "--runs", "2", "--seed0", "2000"]
        p, t_slurm = monte_carlo(env, *common, "--backend", "slurm", "--max-parallel", "2", "--out", s_dir, check_rc=0)
        expect("submitted job array" in p.stdout, "no 'submitted job array' line", p.stdout)
        expect(re.search(r"100% 6/6 runs", p.stdout), "the progress did not reach 6/6", p.stdout)
        jobs = open(os.path.join(s_dir, "slurm", "jobs.txt")).read().split()
        expect(len(jobs) == 1, f"expected one job array, got {jobs}")
        logs = sorted(f for f in os.listdir(os.path.join(s_dir, "logs")) if f.startswith(f"slurm-{jobs[0]}_"))
        expect(len(logs) == 6, f"expected 6 task logs of array {jobs[0]}, got {logs}")
        isolated = 0
        for f in logs:
            text = open(os.path.join(s_dir, "logs", f)).read()
            expect("slurm task" in text and "run_docking.sh exited" in text, f"{f} does not show the task ran", text)
            isolated += "(own network namespace)" in text
        print(f"test_campaign.py: {isolated} of 6 tasks ran in a network namespace of their own", flush=True)
        # --batch 3 on Slurm: two tasks (one per slot), each running its episodes back to back.
        b_dir = os.path.join(tmp, "slurm-batch-campaign")
        p, t_batch = monte_carlo(env, *common, "--backend", "slurm", "--batch", "3", "--max-parallel", "2",
                                 "--out", b_dir, check_rc=0)
        expect("(2 tasks, up to 3 episodes each, at most 2 at once" in p.stdout,
               "--batch 3 --max-parallel 2 did not submit 2 batch tasks", p.stdout)
        expect(re.search(r"100% 6/6 runs", p.stdout), "the batched progress did not reach 6/6", p.stdout)
        bjob = open(os.path.join(b_dir, "slurm", "jobs.txt")).read().split()[0]
        blogs = sorted(f for f in os.listdir(os.path.join(b_dir, "logs")) if f.startswith(f"slurm-{bjob}_"))
        expect(len(blogs) == 2, f"expected 2 batch task logs, got {blogs}")
        for f in blogs:
            text = open(os.path.join(b_dir, "logs", f)).read()
            expect("batch" in text and "0 episode(s) without a result" in text, f"{f} does not show the batch ran", text)
        tasks = [l.split("\t") for l in open(os.path.join(b_dir, "tasks.tsv")).read().splitlines()]
        expect(len(tasks) == 6 and {t[2] for t in tasks} == {os.path.join(b_dir, "logs", f) for f in blogs},
               f"tasks.tsv must name each episode's batch task log: {tasks}")
        p, t_local = monte_carlo(env, *common, "--jobs", "2", "--out", l_dir, check_rc=0)

    l_eps = episodes(l_dir)
    l_sum = load(os.path.join(l_dir, "summary.json"))
    for name, d in (("Slurm", s_dir), ("Slurm --batch 3", b_dir)):
        s_eps = episodes(d)
        expect(len(s_eps) == 6 and s_eps == l_eps, f"episodes differ: {name} {s_eps}, local {l_eps}")
        for ep in s_eps:
            for f in ("result.json", "trajectory.csv", "world.json", "scan_points.csv"):
                a, b = open(os.path.join(d, ep, f), "rb").read(), open(os.path.join(l_dir, ep, f), "rb").read()
                expect(a == b, f"{ep}/{f} differs between the {name} and the local backend")
            expect(without_time_ms(os.path.join(d, ep, "detections.csv")) ==
                   without_time_ms(os.path.join(l_dir, ep, "detections.csv")),
                   f"{ep}/detections.csv differs ({name}; beyond its wall-clock time_ms column)")
        s_sum = load(os.path.join(d, "summary.json"))
        expect(s_sum == l_sum, f"summary.json differs ({name}):\n" + json.dumps(s_sum)[:1500] + "\n" + json.dumps(l_sum)[:1500])
        expect(open(os.path.join(d, "summary.md")).read() == open(os.path.join(l_dir, "summary.md")).read(),
               f"summary.md differs ({name})")
    s_sum = load(os.path.join(s_dir, "summary.json"))
    expect(sorted(s_sum["regions"]) == ["behind", "front", "side"] and
           all(r["runs"] == 2 and r["failed_to_run"] == 0 for r in s_sum["regions"].values()),
           f"expected 2 runs with a result per region: {json.dumps(s_sum['regions'])[:800]}")
    print(f"test_campaign.py: 6 episodes, Slurm {t_slurm:.1f} s (--batch 3: {t_batch:.1f} s) vs local {t_local:.1f} s: "
          "identical results and summaries")


def path_without(tmp, *tools):
    """A PATH folder with every program of PATH except TOOLS (symlinks)."""
    d = os.path.join(tmp, "path-without-" + "-".join(tools))
    os.makedirs(d, exist_ok=True)
    for folder in os.environ.get("PATH", "/usr/bin:/bin").split(":") + ["/usr/sbin", "/sbin"]:
        if not os.path.isdir(folder):
            continue
        for name in os.listdir(folder):
            src, dst = os.path.join(folder, name), os.path.join(d, name)
            if name in tools or os.path.lexists(dst) or not os.access(src, os.X_OK):
                continue
            os.symlink(src, dst)
    return d


def squeue(env):
    p = subprocess.run(["squeue", "-h", "-r", "-o", "%i %T"], env=env, stdout=subprocess.PIPE, text=True)
    return [l.split() for l in p.stdout.splitlines() if l.strip()]


def bad_input(tmp, env_base):
    env0 = {k: v for k, v in os.environ.items() if k not in ("CI", "BERTH_MPPI_PARAMS", "BERTH_SIM_PARAMS")}
    env0.update(env_base)
    out = os.path.join(tmp, "refused")
    refused(env0, ["--backend", "pbs", "--out", out], "--backend 'pbs'", "expected local or slurm")
    refused(env0, ["--partition", "batch", "--out", out], "--partition", "only with --backend slurm")
    refused(env0, ["--backend", "slurm", "--jobs", "2", "--out", out], "--jobs", "--max-parallel")
    no_sbatch = dict(env0, PATH=path_without(tmp, "sbatch"))
    refused(no_sbatch, ["--backend", "slurm", "--out", out], "'sbatch' not found", "slurm-client")
    refused(env0, ["--sweep", "mppi:critics.velocity.max_sped=0.3,0.4", "--out", out],
            "critics.velocity.max_sped", "berth_mppi refuses")
    refused(env0, ["--sweep", "perception:dbscan.eps=0.3", "--out", out], "component 'perception'", "expected mppi or sim")
    refused(env0, ["--sweep", "sim:vessel.m11=12,,13", "--out", out], "--sweep", "comma-separated")
    refused(env0, ["--sweep", "sim:vessel.m11=-5", "--out", out], "vessel.m11", "berth_sim refuses")
    expect(not os.path.exists(os.path.join(out, "jobs.txt")), "a refused command still wrote a campaign")

    with Slurm(tmp) as slurm:
        env = slurm.env(**env_base)
        refused(env, ["--backend", "slurm", "--partition", "nosuch", "--out", out], "--partition 'nosuch'",
                "unknown partition", "known: berth")
        refused(env, ["--backend", "slurm", "--time", "5min", "--out", out], "--time '5min'", "Slurm time limit")
        refused(env, ["--backend", "slurm", "--max-parallel", "0", "--out", out], "--max-parallel '0'")
        refused(env, ["--backend", "slurm", "--net-isolation", "maybe", "--out", out], "--net-isolation 'maybe'",
                "expected auto, on or off")

        # Tasks killed by the scheduler: 3 episodes one at a time; while the first runs, it and the
        # still pending third are cancelled. Both are listed (seed, reason, log) and counted.
        c_dir = os.path.join(tmp, "killed")
        args = [MC, "--no-build", "--scenario", "front", "--runs", "3", "--seed0", "3000", "--backend", "slurm",
                "--max-parallel", "1", "--partition", "berth", "--time", "10", "--out", c_dir]
        proc = subprocess.Popen(args, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        cancelled, deadline = [], time.monotonic() + 120
        while not cancelled and time.monotonic() < deadline and proc.poll() is None:
            q = squeue(env)
            running = [i for i, st in q if st == "RUNNING" and i.endswith("_0")]
            if running:
                job = running[0].split("_")[0]
                # let the episode's processes come up, then kill the task and the pending last one
                time.sleep(0.5)
                subprocess.run(["scancel", f"{job}_0", f"{job}_2"], env=env, check=True)
                cancelled = [f"{job}_0", f"{job}_2"]
            time.sleep(0.1)
        log, _ = proc.communicate(timeout=300)
        expect(bool(cancelled), "never saw the first task running to cancel it", log)
        expect(proc.returncode == 1, f"a campaign with killed tasks must exit 1, got {proc.returncode}", log)
        job = cancelled[0].split("_")[0]
        s = load(os.path.join(c_dir, "summary.json"))["regions"]["front"]
        expect(s["runs"] == 3 and s["failed_to_run"] == 2,
               f"expected 3 runs, 2 without a result, got runs {s['runs']}, failed_to_run {s['failed_to_run']}", log)
        nr = {m["seed"]: m for m in s["not_run"]}
        expect(sorted(nr) == [3000, 3002], f"expected seeds 3000 and 3002 listed as not run, got {sorted(nr)}", log)
        expect("killed by the scheduler (CANCELLED AT" in nr[3000]["reason"], f"seed 3000: reason {nr[3000]['reason']}", log)
        expect(nr[3000]["log"] == os.path.join(c_dir, "logs", f"slurm-{job}_0.log") and os.path.isfile(nr[3000]["log"]),
               f"seed 3000: log {nr[3000]['log']}", log)
        expect(nr[3002]["reason"] == "never ran (no log)", f"seed 3002: reason {nr[3002]['reason']}", log)
        for seed in (3000, 3002):
            expect(re.search(rf"no result: front seed {seed}: .*; log: \S*slurm-{job}_{seed - 3000}\.log", log),
                   f"seed {seed} not listed with its log on stderr", log)
        md = open(os.path.join(c_dir, "summary.md")).read()
        expect("front seed 3000: killed by the scheduler" in md and "front seed 3002: never ran" in md,
               "summary.md does not list the killed tasks", md)
        print("test_campaign.py: killed tasks listed by seed with their logs, counted in the summary", flush=True)

        # --resume (Slurm): only the two missing seeds are submitted; the finished one is untouched.
        kept = os.path.join(c_dir, "front", "seed3001", "result.json")
        kept_mtime = os.stat(kept).st_mtime_ns
        p, _ = monte_carlo(env, *args[2:], "--resume", check_rc=0)
        expect("--resume: 2 of 3 without a result" in p.stdout and "(2 tasks" in p.stdout,
               "--resume did not submit exactly the 2 missing seeds", p.stdout)
        jobs = open(os.path.join(c_dir, "slurm", "jobs.txt")).read().split()
        expect(len(jobs) == 2, f"expected a second job array, got {jobs}", p.stdout)
        script = [f for f in os.listdir(os.path.join(c_dir, "slurm")) if f.endswith(".jobs")]
        resubmitted = sorted(open(os.path.join(c_dir, "slurm", sorted(script)[-1])).read().split("\n"))
        expect([l for l in resubmitted if l] == [". front 3000", ". front 3002"], f"resubmitted {resubmitted}")
        expect(os.stat(kept).st_mtime_ns == kept_mtime, "--resume reran seed 3001, which had a result")
        s = load(os.path.join(c_dir, "summary.json"))["regions"]["front"]
        expect(s["runs"] == 3 and s["failed_to_run"] == 0 and not s["not_run"], f"after --resume: {s}", p.stdout)
        tasks = [l.split("\t") for l in open(os.path.join(c_dir, "tasks.tsv")).read().splitlines()]
        expect([t[2].endswith(f"slurm-{j}_{i}.log") for t, j, i in
                zip(tasks, [jobs[1], jobs[0], jobs[1]], [0, 1, 1])] == [True] * 3, f"tasks.tsv logs: {tasks}")
        print("test_campaign.py: --resume (slurm) submitted only the missing seeds", flush=True)

    # --resume (local) on the same folder: one result removed, only that seed runs again.
    os.remove(os.path.join(c_dir, "front", "seed3002", "result.json"))
    p, _ = monte_carlo(env0, "--scenario", "front", "--runs", "3", "--seed0", "3000", "--jobs", "1", "--out", c_dir,
                       "--resume", check_rc=0)
    expect("--resume: 1 of 3 without a result" in p.stdout and "1/1 runs" in p.stdout,
           "the local --resume did not run exactly the missing seed", p.stdout)
    expect(os.stat(kept).st_mtime_ns == kept_mtime, "the local --resume reran seed 3001")
    expect(os.path.isfile(os.path.join(c_dir, "front", "seed3002", "result.json")), "seed 3002 has no result again")
    refused(env0, ["--scenario", "front", "--runs", "3", "--seed0", "3000", "--profile", "paper", "--out", c_dir,
                   "--resume"], "--resume", "other settings")
    print("test_campaign.py: --resume (local) ran only the missing seed; other settings are refused")

    # A task stopped by its time limit (which takes a minute at least to see live): Slurm's own
    # line in its log gives the reason; an aborted result counts as no result.
    fake = os.path.join(tmp, "timed-out")
    os.makedirs(os.path.join(fake, "front", "seed7"))
    os.makedirs(os.path.join(fake, "front", "seed8"))
    with open(os.path.join(fake, "slurm-5_0.log"), "w") as f:
        f.write("[berth] slurm task 5_0 on vm: front seed 7\n"
                "slurmstepd: error: *** JOB 6 ON vm CANCELLED AT 2026-01-01T00:01:00 DUE TO TIME LIMIT ***\n")
    with open(os.path.join(fake, "front", "seed8", "result.json"), "w") as f:
        f.write('{"outcome":"aborted","abort_reason":"peers missing at start-up","sim_time":0.0}\n')
    with open(os.path.join(fake, "tasks.tsv"), "w") as f:
        f.write(f"front\t7\t{fake}/slurm-5_0.log\nfront\t8\t{fake}/slurm-5_1.log\nfront\t9\t{fake}/slurm-5_2.log\n")
    p = subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "launch_scripts", "summarize_campaign.py"), fake,
                        "--tasks", os.path.join(fake, "tasks.tsv")], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True)
    expect(p.returncode == 0, f"summarize_campaign.py exited {p.returncode}", p.stdout)
    s = load(os.path.join(fake, "summary.json"))["regions"]["front"]
    reasons = {m["seed"]: m["reason"] for m in s["not_run"]}
    expect(s["runs"] == 3 and s["failed_to_run"] == 3 and s["success_rate"] == 0, f"summary {s}")
    expect(reasons[7].startswith("timed out: the scheduler's time limit (CANCELLED AT 2026-01-01T00:01:00 DUE TO TIME LIMIT)"),
           f"seed 7: {reasons[7]}")
    expect(reasons[8] == "the simulator aborted (peers missing at start-up)", f"seed 8: {reasons[8]}")
    expect(reasons[9] == "never ran (no log)", f"seed 9: {reasons[9]}")
    print("test_campaign.py: time limit, aborted and never-ran episodes are listed with their reasons")


def sweep(tmp, env_base):
    with Slurm(tmp) as slurm:
        env = slurm.env(**env_base)
        d = os.path.join(tmp, "sweep")
        p, _ = monte_carlo(env, "--scenario", "front", "--runs", "1", "--seed0", "4000", "--backend", "slurm",
                           "--max-parallel", "2", "--sweep", "mppi:critics.velocity.max_speed=0.3,0.4",
                           "--sweep", "sim:vessel.m11=12,14", "--out", d, check_rc=0)
    combos = [l.split("\t") for l in open(os.path.join(d, "sweep.tsv")).read().splitlines()]
    expect(len(combos) == 4, f"expected 4 combinations, got {combos}", p.stdout)
    want = {("mppi:critics.velocity.max_speed=" + a, "sim:vessel.m11=" + b) for a in ("0.3", "0.4") for b in ("12", "14")}
    expect({tuple(c[1:]) for c in combos} == want, f"combinations {combos}")
    s = load(os.path.join(d, "summary.json"))
    expect(s["keys"] == ["mppi:critics.velocity.max_speed", "sim:vessel.m11"], f"keys {s['keys']}")
    expect(len(s["combinations"]) == 4 and all(c["regions"]["front"]["runs"] == 1 and
                                               c["regions"]["front"]["failed_to_run"] == 0 for c in s["combinations"]),
           f"combinations: {json.dumps(s['combinations'])[:1500]}")
    for k, vals in (("mppi:critics.velocity.max_speed", ["0.3", "0.4"]), ("sim:vessel.m11", ["12", "14"])):
        expect(sorted(s["per_value"][k]) == vals and all(v["runs"] == 2 for v in s["per_value"][k].values()),
               f"per_value[{k}] = {s['per_value'].get(k)}")
    md = open(os.path.join(d, "summary.md")).read()
    expect("## Per value of `sim:vessel.m11`" in md and md.count("| front |") == 4, "summary.md lacks the tables", md)
    # Each combination ran with its values: its own folder, summary and a trajectory of its own.
    trajs = set()
    for c in combos:
        cd = os.path.join(d, c[0])
        expect(os.path.isfile(os.path.join(cd, "summary.json")), f"{c[0]} has no summary.json")
        trajs.add(open(os.path.join(cd, "front", "seed4000", "trajectory.csv")).read())
        params = open(os.path.join(cd, "params.env")).read()
        expect(c[1].split(":", 1)[1] in params and c[2].split(":", 1)[1] in params, f"{c[0]}/params.env: {params}")
    expect(len(trajs) == 4, f"the 4 combinations gave {len(trajs)} distinct trajectories: a value did not reach its component")
    print("test_campaign.py: 4 combinations, each with its own trajectory; sweep summary per combination and value")


def local_interrupt(tmp, env_base):
    """SIGTERM to a running local campaign stops every process it started (xargs would otherwise
    go on starting batches), within a few seconds; no Slurm needed."""
    env = {k: v for k, v in os.environ.items() if k not in ("CI", "BERTH_MPPI_PARAMS", "BERTH_SIM_PARAMS")}
    env.update(env_base)
    out = os.path.join(tmp, "interrupted")
    p = subprocess.Popen([MC, "--no-build", "--scenario", "front", "--runs", "12", "--batch", "2", "--seed0", "5000",
                          "--out", out], cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)

    def ours():
        q = subprocess.run(["pgrep", "-f", "--", out], stdout=subprocess.PIPE, text=True)
        return [int(x) for x in q.stdout.split()]

    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not any("berth_sim" in open(f"/proc/{x}/cmdline").read()
                                                  for x in ours() if os.path.exists(f"/proc/{x}/cmdline")):
        time.sleep(0.2)
    expect(len(ours()) > 0, "the campaign's episodes never started")
    p.send_signal(signal.SIGTERM)
    log, _ = p.communicate(timeout=30)
    expect(p.returncode == 130, f"an interrupted campaign must exit 130, got {p.returncode}", log)
    t0 = time.monotonic()
    while ours() and time.monotonic() - t0 < 10:
        time.sleep(0.2)
    left = ours()
    if left:
        cmds = "\n".join(open(f"/proc/{x}/cmdline").read().replace("\0", " ") for x in left if os.path.exists(f"/proc/{x}/cmdline"))
        subprocess.run(["pkill", "-KILL", "-f", "--", out])
        fail(f"{len(left)} process(es) of the interrupted campaign still run 10 s after it exited", cmds + "\n" + log)
    print("test_campaign.py: SIGTERM stopped the campaign and every process it started", flush=True)


def main(argv):
    if len(argv) != 3 or argv[1] not in ("slurm-equals-local", "bad-input", "sweep", "local-interrupt"):
        print(__doc__, file=sys.stderr)
        return 2
    env_base = {"BERTH_BUILD": os.path.abspath(argv[2])}
    tmp = tempfile.mkdtemp(prefix=f"berth-campaign-{argv[1]}-")
    ok = False
    try:
        {"slurm-equals-local": slurm_equals_local, "bad-input": bad_input, "sweep": sweep,
         "local-interrupt": local_interrupt}[argv[1]](tmp, env_base)
        ok = True
    except SystemExit as e:
        ok = e.code == SKIP
        raise
    finally:
        if ok:
            shutil.rmtree(tmp, ignore_errors=True)
        else:
            print(f"test_campaign.py: files kept in {tmp}", file=sys.stderr)
    print("test_campaign.py: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
