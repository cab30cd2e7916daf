#!/usr/bin/python3
"""Summarise a Monte Carlo campaign folder (DIR/<region>/seed<N>/result.json) into
DIR/summary.md and DIR/summary.json, one table row per region.

Usage: summarize_campaign.py DIR [--profile P] [--disturbance D] [--realism R]
"""
import argparse
import glob
import json
import math
import os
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


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--profile", default="?")
    ap.add_argument("--disturbance", default="?")
    ap.add_argument("--realism", default="none")
    a = ap.parse_args()
    regions = sorted(d for d in os.listdir(a.dir) if os.path.isdir(os.path.join(a.dir, d)))
    summary = {"profile": a.profile, "disturbance": a.disturbance, "realism": a.realism, "regions": {}}
    for region in regions:
        results, failed_to_run = [], 0
        for seed_dir in sorted(glob.glob(os.path.join(a.dir, region, "seed*"))):
            p = os.path.join(seed_dir, "result.json")
            if not os.path.exists(p):
                failed_to_run += 1
                continue
            try:
                r = json.load(open(p))
            except json.JSONDecodeError as e:
                print(f"summarize_campaign.py: {p}: {e}", file=sys.stderr)
                failed_to_run += 1
                continue
            r["seed"] = os.path.basename(seed_dir)[4:]
            results.append(r)
        n = len(results) + failed_to_run
        if n == 0:
            continue
        docked = [r for r in results if r.get("outcome") == "docked"]
        s = {
            "runs": n,
            "success_rate": len(docked) / n,
            "seed_success_rate": sum(1 for r in results if r.get("seed_success")) / n,
            "collisions": sum(1 for r in results if r.get("outcome") == "collision"),
            "timeouts": sum(1 for r in results if r.get("outcome") == "timeout"),
            "failed_to_run": failed_to_run,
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
        }
        summary["regions"][region] = s
    json.dump(summary, open(os.path.join(a.dir, "summary.json"), "w"), indent=2)
    cols = [("runs", "runs", 0), ("success_rate", "success (Berth)", 2), ("seed_success_rate", "success (paper test)", 2),
            ("position_error_median", "pos err median (m)", 3), ("position_error_p95", "pos err p95 (m)", 3),
            ("angle_error_deg_median", "heading err median (°)", 2), ("angle_error_deg_p95", "heading err p95 (°)", 2),
            ("final_speed_median", "final speed median (m/s)", 4), ("min_clearance_min", "min clearance (m)", 3),
            ("time_to_dock_median", "time to dock median (s)", 1), ("path_efficiency_median", "path eff. median", 2),
            ("mean_jerk_median", "mean jerk median", 3), ("collisions", "collisions", 0),
            ("missed_deadlines", "missed deadlines", 0)]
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
    md = "\n".join(lines) + "\n"
    open(os.path.join(a.dir, "summary.md"), "w").write(md)
    print(md)


if __name__ == "__main__":
    main()
