#!/usr/bin/python3
"""Plot one Berth docking run like the paper's figures 3-6.

Usage: plot_run.py RUN_DIR [--out FILE.png] [--title TEXT]

Reads RUN_DIR/{trajectory.csv, world.json, result.json, scan_points.csv, detections.csv}
(the last two optional) and writes RUN_DIR/trajectory.png: the dock walls, the detected walls
and entry point, the path with hull outlines at intervals, LiDAR points of a few scans, start
and end; and panels of speed, heading error, clearance and thrusts over time.
Uses Debian's matplotlib (/usr/bin/python3).
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.gridspec import GridSpec  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402


def fail(msg):
    print(f"plot_run.py: {msg}", file=sys.stderr)
    sys.exit(2)


def read_csv(path, required=True):
    if not os.path.exists(path):
        if required:
            fail(f"{path}: missing (expected the CSV a run writes)")
        return []
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    out = []
    for i, r in enumerate(rows):
        try:
            out.append({k: float(v) if v not in ("", "nan", "inf", "-inf") else float(v or "nan")
                        for k, v in r.items() if k is not None})
        except ValueError as e:
            fail(f"{path}: line {i + 2}: {e}")
    return out


def draw_berths(ax, world):
    """Moored boats (tan) and, where the world has more than one berth, each berth's outline:
    green when free, red when occupied, the one the episode judges drawn bold and named."""
    for i, b in enumerate(world.get("boats", [])):
        ax.add_patch(Polygon(rect(b["x"], b["y"], b["yaw"], b["length"], b["beam"]), closed=True, color="tan",
                             ec="saddlebrown", label="moored boats" if i == 0 else None))
    berths = world.get("berths", [])
    if len(berths) < 2:
        return
    shown = set()
    for b in berths:
        kind = "occupied" if b["occupied"] else "free"
        colour = "tab:red" if b["occupied"] else "tab:green"
        if b["type"] == "slip":
            pts = rect(b["x"], b["y"], b["theta"], b["length"], b["width"] - 0.3)
        else:  # alongside: the vessel's place, 1.5 m x 1.0 m
            pts = rect(b["x"], b["y"], b["theta"], 1.5, 1.0)
        label = None if kind in shown else "%s berth" % kind
        shown.add(kind)
        ax.add_patch(Polygon(pts, closed=True, fill=False, ec=colour, ls="--", lw=2.2 if b["target"] else 1.0,
                             label=label))
        ax.annotate(b["id"] + (" (target)" if b["target"] else ""), (b["x"], b["y"]), fontsize=7, ha="center",
                    va="center", color=colour)


def rect(cx, cy, yaw, length, width):
    c, s = math.cos(yaw), math.sin(yaw)
    pts = []
    for dx, dy in ((length / 2, width / 2), (length / 2, -width / 2), (-length / 2, -width / 2),
                   (-length / 2, width / 2)):
        pts.append((cx + c * dx - s * dy, cy + s * dx + c * dy))
    return pts


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("--out")
    ap.add_argument("--title", default="")
    a = ap.parse_args()
    d = a.run_dir
    traj = read_csv(os.path.join(d, "trajectory.csv"))
    if not traj:
        fail(f"{d}/trajectory.csv: no rows")
    wpath = os.path.join(d, "world.json")
    if not os.path.exists(wpath):
        fail(f"{wpath}: missing")
    world = json.load(open(wpath))
    result = json.load(open(os.path.join(d, "result.json"))) if os.path.exists(os.path.join(d, "result.json")) else {}
    scans = read_csv(os.path.join(d, "scan_points.csv"), required=False)
    dets = read_csv(os.path.join(d, "detections.csv"), required=False)

    fig = plt.figure(figsize=(14, 9), dpi=110)
    gs = GridSpec(4, 2, width_ratios=[1.6, 1], figure=fig, hspace=0.45, wspace=0.22)
    ax = fig.add_subplot(gs[:, 0])

    # LiDAR points of a few scans, coloured by time.
    if scans:
        times = sorted({r["time"] for r in scans})
        cmap = plt.get_cmap("viridis")
        for k, t in enumerate(times):
            pts = [r for r in scans if r["time"] == t]
            ax.scatter([p["x"] for p in pts], [p["y"] for p in pts], s=1.5, color=cmap(k / max(1, len(times) - 1)),
                       alpha=0.5, label="LiDAR points (t = %.0f s)" % t if k in (0, len(times) - 1) else None)
    for i, w in enumerate(world["walls"]):
        ax.add_patch(Polygon(rect(w["x"], w["y"], w["yaw"], w["length"], w["thickness"]), closed=True,
                             color="0.25", label="walls (truth)" if i == 0 else None))
    # world.target=any_free: the episode judged the free slip the vessel ended in (result.json "berth").
    judged = next((b for b in world.get("berths", []) if b["id"] == result.get("berth")), None)
    if judged:
        for b in world["berths"]:
            b["target"] = b is judged
        ax.plot(judged["x"], judged["y"], "k+", ms=12, mew=2, label="berth centre (truth)")
    else:
        for dk in world["docks"]:
            ax.plot(dk["x"], dk["y"], "k+", ms=12, mew=2, label="dock centre (truth)")
    draw_berths(ax, world)

    # Detected walls and entry point: the last detection that measured the dock.
    measured = [r for r in dets if r.get("measured", 0) > 0.5]
    if measured:
        last = measured[-1]
        for k in range(3):
            if f"wall{k}_x0" in last and not math.isnan(last[f"wall{k}_x0"]):
                ax.plot([last[f"wall{k}_x0"], last[f"wall{k}_x1"]], [last[f"wall{k}_y0"], last[f"wall{k}_y1"]], "-",
                        color="tab:orange", lw=2.5, alpha=0.9, label="detected walls" if k == 0 else None)
        ax.plot(last["entry_x"], last["entry_y"], "D", color="tab:orange", ms=7, label="detected entry point")
        ax.plot([r["center_x"] for r in measured], [r["center_y"] for r in measured], ".", color="tab:red", ms=2,
                alpha=0.4, label="detected centre (per scan)")

    xs = [r["x"] for r in traj]
    ys = [r["y"] for r in traj]
    ax.plot(xs, ys, "-", color="tab:blue", lw=1.6, label="path")
    fp = world.get("footprint", {"length": 1.5, "beam": 1.0})
    step = max(1, len(traj) // 14)
    for i in range(0, len(traj), step):
        r = traj[i]
        ax.add_patch(Polygon(rect(r["x"], r["y"], r["psi"], fp["length"], fp["beam"]), closed=True, fill=False,
                             ec="tab:blue", lw=0.8, alpha=0.6))
    ax.add_patch(Polygon(rect(xs[-1], ys[-1], traj[-1]["psi"], fp["length"], fp["beam"]), closed=True, fill=False,
                         ec="tab:green", lw=2))
    ax.plot(xs[0], ys[0], "o", color="tab:blue", ms=9, label="start")
    ax.plot(xs[-1], ys[-1], "*", color="tab:green", ms=14, label="end")
    ax.set_aspect("equal")
    pad = 2.5
    allx = xs + [w["x"] for w in world["walls"]]
    ally = ys + [w["y"] for w in world["walls"]]
    ax.set_xlim(min(allx) - pad, max(allx) + pad)
    ax.set_ylim(min(ally) - pad, max(ally) + pad)
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8, framealpha=0.85)
    outcome = result.get("outcome", "?")
    title = a.title or "Berth docking run"
    ax.set_title(f"{title}: {outcome}, position error {result.get('position_error', float('nan')):.3f} m, "
                 f"heading error {result.get('angle_error_deg', float('nan')):.2f} deg", fontsize=10)

    t = [r["time"] for r in traj]
    dock = world["docks"][0]
    ax1 = fig.add_subplot(gs[0, 1])
    ax1.plot(t, [math.hypot(r["u"], r["v"]) for r in traj], color="tab:blue")
    ax1.set_ylabel("speed (m/s)")
    ax1.grid(alpha=0.3)
    ax2 = fig.add_subplot(gs[1, 1], sharex=ax1)
    ax2.plot(t, [math.degrees(wrap(r["psi"] - dock["theta"])) for r in traj], color="tab:purple")
    ax2.set_ylabel("heading err (deg)")
    ax2.grid(alpha=0.3)
    ax3 = fig.add_subplot(gs[2, 1], sharex=ax1)
    ax3.plot(t, [r["clearance"] for r in traj], color="tab:brown")
    ax3.axhline(0.25, color="red", ls="--", lw=0.8, label="critical")
    ax3.axhline(0.5, color="orange", ls="--", lw=0.8, label="warning")
    ax3.set_ylabel("clearance (m)")
    ax3.set_ylim(0, min(5.0, max(r["clearance"] for r in traj) * 1.1 + 0.1))
    ax3.legend(fontsize=7, loc="upper right")
    ax3.grid(alpha=0.3)
    ax4 = fig.add_subplot(gs[3, 1], sharex=ax1)
    for k, name in enumerate(["surge stbd", "surge port", "sway bow", "sway stern"]):
        ax4.plot(t, [r[f"act{k}"] for r in traj], lw=0.9, label=name)
    ax4.set_ylabel("thrust (N)")
    ax4.set_xlabel("sim time (s)")
    ax4.legend(fontsize=7, ncol=2, loc="upper right")
    ax4.grid(alpha=0.3)

    out = a.out or os.path.join(d, "trajectory.png")
    fig.savefig(out, bbox_inches="tight")
    print(out)


if __name__ == "__main__":
    main()
