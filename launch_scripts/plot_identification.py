#!/usr/bin/env python3
"""Measured against predicted body velocities of an identification (berth_identify's
prediction.csv: 5 s free-run predictions restarted from the measurement every 5 s; the held-out
part shaded). Writes DIR/identification.png.

  plot_identification.py DIR
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    d = sys.argv[1]
    path = os.path.join(d, "prediction.csv")
    try:
        rows = list(csv.DictReader(open(path)))
    except OSError as e:
        print(f"plot_identification.py: {path}: {e.strerror}", file=sys.stderr)
        return 1
    if not rows:
        print(f"plot_identification.py: {path}: no rows", file=sys.stderr)
        return 1
    t = [float(r["t"]) for r in rows]
    held = [r["held_out"] == "1" for r in rows]
    fig, axes = plt.subplots(3, 1, figsize=(11, 8), sharex=True)
    for ax, key, label in zip(axes, "uvr", ["surge u (m/s)", "sway v (m/s)", "yaw rate r (rad/s)"]):
        ax.plot(t, [float(r[key]) for r in rows], color="0.3", lw=1.0, label="measured")
        ax.plot(t, [float(r[key + "_pred"]) for r in rows], color="tab:red", lw=1.0, label="model, 5 s free run")
        if any(held):
            t0 = t[held.index(True)]
            ax.axvspan(t0, t[-1], color="tab:blue", alpha=0.08, label="held out")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time (s)")
    title = "berth_identify: measured vs predicted velocities"
    fig.suptitle(title)
    fig.tight_layout()
    out = os.path.join(d, "identification.png")
    fig.savefig(out, dpi=110)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
