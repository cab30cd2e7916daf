#!/usr/bin/python3
"""Summarise a Monte Carlo campaign folder (DIR/<region>/seed<N>/result.json) into
DIR/summary.md and DIR/summary.json, one table row per region; or a sweep's folders into the
sweep's own summary.

Usage: summarize_campaign.py DIR [--profile P] [--disturbance D] [--realism R] [--tasks FILE] [--quiet]
       summarize_campaign.py DIR --sweep SWEEP_TSV [--profile P] [--disturbance D] [--realism R]

--tasks FILE: the campaign's episodes, a line `REGION<TAB>SEED<TAB>LOG` each (monte_carlo.sh
writes DIR/tasks.tsv): every one of them is counted, and one that left no result.json is counted
as failed_to_run and listed with the reason found (its exit code, the scheduler's cancel or time
limit message in its log, or no log at all) and its log path. An episode whose result says
`aborted` (stopped by a signal, or its peers never came up) has no outcome of its seed either: it
is counted and listed the same way (and monte_carlo.sh --resume runs it again). Without it the seed folders found
are the campaign (a task that never made its folder cannot be seen).
--sweep SWEEP_TSV: a line `COMBO_DIR<TAB>COMPONENT:KEY=VALUE[<TAB>...]` per combination (each
COMBO_DIR under DIR holds that combination's campaign and tasks.tsv): DIR/summary.md and
DIR/summary.json tabulate success and errors per combination and per value of each key.
"""
import argparse
import glob
import json
import math
import os
import re
import sys


def pct(values, q):
    v = sorted(x for x in values if x is not None and not (isinstance(x, float) and math.isnan(x)))
    if not v:
        return None
    k = min(len(v) - 1, max(0, int(math.ceil(q * len(v))) - 1))
    return v[k]


def fmt(x, nd=3):
    if x is None:
        return "–"
    if isinstance(x, bool):
        return "yes" if x else "no"
    return f"{x:.{nd}f}"


def read_tasks(path):
    """[(region, seed, log)] in file order, the last line of a (region, seed) winning."""
    tasks = {}
    for n, line in enumerate(open(path), 1):
        line = line.rstrip("\n")
        if not line:
            continue
        parts = line.split("\t")
        if len(parts) != 3 or not parts[1].isdigit():
            raise SystemExit(f"summarize_campaign.py: {path}:{n}: expected REGION<TAB>SEED<TAB>LOG, got '{line}'")
        tasks[(parts[0], parts[1])] = parts[2]
    return [(r, s, log) for (r, s), log in tasks.items()]


def why_no_result(seed_dir, log, aborted=None):
    """The reason an episode left no result.json (or an aborted one), from what it did leave."""
    rc_file = os.path.join(seed_dir, "exit_code")
    scheduler = None
    if log and os.path.isfile(log):
        with open(log, errors="replace") as f:
            for line in f:
                # slurmstepd: error: *** JOB 12 ON node CANCELLED AT 2026-... DUE TO TIME LIMIT ***
                m = re.search(r"\*\*\* (?:JOB|STEP) \S+ ON \S+ (CANCELLED AT \S+(?: DUE TO [A-Z ]+?)?(?: BY \S+)?) \*\*\*", line)
                if m:
                    scheduler = m.group(1)
    if scheduler and "TIME LIMIT" in scheduler:
        return f"timed out: the scheduler's time limit ({scheduler})"
    if scheduler:
        return f"killed by the scheduler ({scheduler})"
    if aborted:
        return f"the simulator {aborted}"
    if os.path.isfile(rc_file):
        rc = open(rc_file).read().strip()
        return f"run_docking.sh exited {rc} without a result"
    if log and os.path.isfile(log):
        return "ended without a result or an exit code (killed?)"
    return "never ran (no log)"


def collect(d, tasks_file=None):
    """{region: (results, missing)}: results are result.json dicts with 'seed'; missing are
    {region, seed, reason, log} of episodes that left no readable result."""
    out = {}
    if tasks_file:
        expected = read_tasks(tasks_file)
    else:
        expected = []
        for region in sorted(x for x in os.listdir(d) if os.path.isdir(os.path.join(d, x))):
            for seed_dir in sorted(glob.glob(os.path.join(d, region, "seed*"))):
                if os.path.basename(seed_dir)[4:].isdigit():
                    expected.append((region, os.path.basename(seed_dir)[4:], ""))
    for region, seed, log in sorted(expected, key=lambda t: (t[0], int(t[1]))):
        results, missing = out.setdefault(region, ([], []))
        seed_dir = os.path.join(d, region, f"seed{seed}")
        p = os.path.join(seed_dir, "result.json")
        reason = None
        if os.path.exists(p):
            try:
                r = json.load(open(p))
                r["seed"] = seed
                if r.get("outcome") not in ("aborted", "running"):
                    results.append(r)
                    continue
                # Stopped from outside (a signal: the scheduler's cancel or time limit, Ctrl-C) or
                # never started (peers missing): no outcome of the seed, an episode that did not run.
                # "running" (an episode cut off before it could end) counts the same way.
                state = "aborted" if r.get("outcome") == "aborted" else "left the episode running"
                reason = why_no_result(seed_dir, log, f"{state} ({r.get('abort_reason', '?')})")
            except json.JSONDecodeError as e:
                print(f"summarize_campaign.py: {p}: {e}", file=sys.stderr)
                reason = f"result.json unreadable ({e})"
        missing.append({"region": region, "seed": int(seed), "reason": reason or why_no_result(seed_dir, log),
                        "log": log or None})
    return out


def region_stats(results, missing):
    n = len(results) + len(missing)
    docked = [r for r in results if r.get("outcome") == "docked"]
    return {
        "runs": n,
        "success_rate": len(docked) / n,
        "seed_success_rate": sum(1 for r in results if r.get("seed_success")) / n,
        "collisions": sum(1 for r in results if r.get("outcome") == "collision"),
        "timeouts": sum(1 for r in results if r.get("outcome") == "timeout"),
        "failed_to_run": len(missing),
        "position_error_median": pct([r.get("position_error") for r in results], 0.5),
        "position_error_p95": pct([r.get("position_error") for r in results], 0.95),
        "angle_error_deg_median": pct([r.get("angle_error_deg") for r in results], 0.5),
        "angle_error_deg_p95": pct([r.get("angle_error_deg") for r in results], 0.95),
        "final_speed_median": pct([r.get("final_speed") for r in results], 0.5),
        "min_clearance_min": pct([r.get("min_clearance") for r in results], 0.0),
        "min_clearance_median": pct([r.get("min_clearance") for r in results], 0.5),
        "time_to_dock_median": pct([r.get("total_time") for r in docked], 0.5),
        "path_efficiency_median": pct([r.get("path_efficiency") for r in results], 0.5),
        "mean_jerk_median": pct([r.get("mean_jerk") for r in results], 0.5),
        "missed_deadlines": sum(int(r.get("missed_deadlines") or 0) for r in results),
        "failures": [f"{r['seed']}:{r.get('outcome')}" for r in results if r.get("outcome") != "docked"],
        "not_run": missing,
    }


def not_run_lines(missing):
    return [f"- {m['region']} seed {m['seed']}: {m['reason']}; log: {m['log'] or '(none)'}" for m in missing]


def campaign(a):
    collected = collect(a.dir, a.tasks)
    summary = {"profile": a.profile, "disturbance": a.disturbance, "realism": a.realism, "regions": {}}
    for region, (results, missing) in collected.items():
        if results or missing:
            summary["regions"][region] = region_stats(results, missing)
    json.dump(summary, open(os.path.join(a.dir, "summary.json"), "w"), indent=2)
    cols = [("runs", "runs", 0), ("success_rate", "success (Berth)", 2), ("seed_success_rate", "success (paper test)", 2),
            ("position_error_median", "pos err median (m)", 3), ("position_error_p95", "pos err p95 (m)", 3),
            ("angle_error_deg_median", "heading err median (°)", 2), ("angle_error_deg_p95", "heading err p95 (°)", 2),
            ("final_speed_median", "final speed median (m/s)", 4), ("min_clearance_min", "min clearance (m)", 3),
            ("time_to_dock_median", "time to dock median (s)", 1), ("path_efficiency_median", "path eff. median", 2),
            ("mean_jerk_median", "mean jerk median", 3), ("collisions", "collisions", 0),
            ("missed_deadlines", "missed deadlines", 0), ("failed_to_run", "no result", 0)]
    lines = [f"# Campaign: profile `{a.profile}`, disturbance `{a.disturbance}`, realism `{a.realism}`", "",
             "| region | " + " | ".join(c[1] for c in cols) + " |",
             "|---|" + "---|" * len(cols)]
    for region, s in summary["regions"].items():
        cells = []
        for key, _, nd in cols:
            v = s[key]
            cells.append(str(v) if nd == 0 else (fmt(100 * v, 0) + " %" if "rate" in key else fmt(v, nd)))
        lines.append(f"| {region} | " + " | ".join(cells) + " |")
    for region, s in summary["regions"].items():
        if s["failures"]:
            lines.append(f"\nFailures in {region}: " + ", ".join(s["failures"]))
    missing = [m for s in summary["regions"].values() for m in s["not_run"]]
    if missing:
        lines += ["", f"Episodes that wrote no result ({len(missing)}, counted as failures above):", ""]
        lines += not_run_lines(missing)
    md = "\n".join(lines) + "\n"
    open(os.path.join(a.dir, "summary.md"), "w").write(md)
    if not a.quiet:
        print(md)


def sweep(a):
    combos = []
    for n, line in enumerate(open(a.sweep), 1):
        parts = line.rstrip("\n").split("\t")
        if not line.strip():
            continue
        if len(parts) < 2 or not all(re.fullmatch(r"[a-z]+:[^=\s]+=\S+", p) for p in parts[1:]):
            raise SystemExit(f"summarize_campaign.py: {a.sweep}:{n}: expected COMBO_DIR<TAB>COMPONENT:KEY=VALUE..., got '{line.strip()}'")
        combos.append((parts[0], [tuple(p.split("=", 1)) for p in parts[1:]]))
    keys = [k for k, _ in combos[0][1]] if combos else []
    rows, per_value, all_missing = [], {k: {} for k in keys}, []
    for combo_dir, params in combos:
        d = os.path.join(a.dir, combo_dir)
        tasks = os.path.join(d, "tasks.tsv")
        collected = collect(d, tasks if os.path.isfile(tasks) else None)
        results = [r for res, _ in collected.values() for r in res]
        missing = [dict(m, combination=combo_dir) for _, mis in collected.values() for m in mis]
        all_missing += missing
        row = {"dir": combo_dir, "params": dict(params),
               "regions": {reg: region_stats(res, mis) for reg, (res, mis) in collected.items() if res or mis}}
        if results or missing:
            row["all"] = region_stats(results, missing)
        rows.append(row)
        for k, v in params:
            acc = per_value[k].setdefault(v, ([], []))
            acc[0].extend(results)
            acc[1].extend(missing)
    slim = ("failures", "not_run")
    summary = {"profile": a.profile, "disturbance": a.disturbance, "realism": a.realism, "keys": keys,
               "combinations": rows,
               "per_value": {k: {v: {x: y for x, y in region_stats(res, mis).items() if x not in slim}
                                 for v, (res, mis) in vals.items() if res or mis}
                             for k, vals in per_value.items()},
               "failed_to_run": len(all_missing), "not_run": all_missing}
    json.dump(summary, open(os.path.join(a.dir, "summary.json"), "w"), indent=2)

    def cells(s):
        return [str(s["runs"]), fmt(100 * s["success_rate"], 0) + " %", fmt(s["position_error_median"], 3),
                fmt(s["position_error_p95"], 3), fmt(s["angle_error_deg_median"], 2), fmt(s["final_speed_median"], 4),
                fmt(s["min_clearance_min"], 3), fmt(s["time_to_dock_median"], 1), str(s["collisions"]),
                str(s["timeouts"]), str(s["failed_to_run"])]
    head = ["runs", "success (Berth)", "pos err median (m)", "pos err p95 (m)", "heading err median (°)",
            "final speed median (m/s)", "min clearance (m)", "time to dock median (s)", "collisions", "timeouts",
            "no result"]
    lines = [f"# Sweep: profile `{a.profile}`, disturbance `{a.disturbance}`, realism `{a.realism}`", "",
             f"{len(rows)} combinations of " + ", ".join(f"`{k}`" for k in keys) + "; each combination's own "
             "summary.md is in its folder.", "", "## Per combination", "",
             "| " + " | ".join(f"`{k}`" for k in keys) + " | region | " + " | ".join(head) + " |",
             "|" + "---|" * (len(keys) + 1 + len(head))]
    for row in rows:
        vals = [row["params"][k] for k in keys]
        for reg, s in row["regions"].items():
            lines.append("| " + " | ".join(vals + [reg] + cells(s)) + " |")
        if len(row["regions"]) > 1:
            lines.append("| " + " | ".join(vals + ["**all**"] + cells(row["all"])) + " |")
    for k in keys:
        lines += ["", f"## Per value of `{k}` (all regions" + (", all values of the other keys)" if len(keys) > 1 else ")"),
                  "", f"| `{k}` | " + " | ".join(head) + " |", "|---|" + "---|" * len(head)]
        for v, s in summary["per_value"][k].items():
            lines.append(f"| {v} | " + " | ".join(cells(dict(s, failures=[], not_run=[]))) + " |")
    if all_missing:
        lines += ["", f"Episodes that wrote no result ({len(all_missing)}, counted as failures above):", ""]
        lines += [f"- {m['combination']}: " + l[2:] for m, l in zip(all_missing, not_run_lines(all_missing))]
    md = "\n".join(lines) + "\n"
    open(os.path.join(a.dir, "summary.md"), "w").write(md)
    if not a.quiet:
        print(md)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--profile", default="?")
    ap.add_argument("--disturbance", default="?")
    ap.add_argument("--realism", default="none")
    ap.add_argument("--tasks", help="the campaign's episodes: REGION<TAB>SEED<TAB>LOG per line")
    ap.add_argument("--sweep", help="the sweep's combinations: COMBO_DIR<TAB>COMPONENT:KEY=VALUE... per line")
    ap.add_argument("--quiet", action="store_true", help="write the files, print nothing")
    a = ap.parse_args()
    if a.sweep:
        sweep(a)
    else:
        campaign(a)


if __name__ == "__main__":
    main()
