#!/usr/bin/python3
"""Write docs/results.md from campaign folders made by monte_carlo.sh.

Usage: results_page.py OUT.md CAMPAIGN_DIR [CAMPAIGN_DIR ...]
       results_page.py --update-realism OUT.md CAMPAIGN_DIR [CAMPAIGN_DIR ...]

Each CAMPAIGN_DIR holds summary.json (profile, disturbance, realism, per-region statistics). The
page puts the campaigns without realism side by side with the results the paper's public code
recorded, and those with a realism preset (monte_carlo.sh --realism) in the "Imperfect world"
section, next to a campaign of the same profile without realism if one is given, with the
controller's cycle times read from the campaign's berth_mppi logs. --update-realism rewrites only
that section of an existing page (between its <!-- realism:begin --> and <!-- realism:end -->
lines), keeping the rest.
"""
import glob
import json
import os
import re
import statistics
import sys

REALISM_BEGIN, REALISM_END = "<!-- realism:begin -->", "<!-- realism:end -->"

PAPER = [  # seed-facts: results the paper's public code recorded (its own success test)
    ("Scenario 1 (front)", "front", 0.122, 12.7, 0.084, "yes"),
    ("Scenario 2 (side)", "side", 0.169, 13.3, 0.166, "no (speed)"),
    ("Scenario 3 (behind)", "behind", 0.152, 10.3, 0.184, "no (speed)"),
    ("Scenario 3, failed run", "behind", 3.82, 167.7, 0.154, "no"),
]


ANALYSIS = """## Why `paper` is worse, and where

The `paper` profile is the paper's controller as its public code reads it (Table I weights,
K = 500, T = 30, λ = 0.1, σ² = 6, no thrust-rate limit), running on Berth's perception, plant
and episode rules. It fails in three distinct ways:

- **Front: it reaches the berth but never stops.** The speed term w·(‖v‖ − 0.3)² rewards moving
  at 0.3 m/s even at the berth, and the noisy weighted mean of 500 samples jitters the command
  by several newtons every cycle (see the thrust panel of `img/paper-front.png`). The vessel
  hovers within ~0.1 m of the centre at 0.1–0.2 m/s — the residual velocities the paper itself
  reports (0.084–0.184 m/s) — so it never holds Berth's 0.02 m/s tolerance for 10 s, and only
  sometimes ends inside the paper's own 0.1 m/s test.
- **Side: it never finds the dock.** From beside the dock only the near side wall is visible;
  one straight wall does not say which end is open, and Berth's perception (rightly) does not
  guess. The paper's pipeline takes every non-noise point as the dock and would produce a
  confident wrong estimate here; the `paper` controller, which has no explore behaviour and
  ignores estimates older than 1 s, searches by turning on the spot forever. Berth's `berth`
  profile drives to a vantage point beyond the seen wall's end (docs/controller.md).
- **Behind: it drives into the back wall's shadow and loses the dock.** The paper's entrance
  and goal terms pull in straight lines (through the dock); Berth's `berth` profile plans the
  path length *around* the dock to the entry, and keeps the tracked estimate while the dock is
  hidden.

With the disturbance preset (`current_wind`: 0.1 m/s current plus 1 N wind with 0.5 N gusts) the
`berth` profile's disturbance observer supplies the integral action MPPI lacks; without it the
vessel hovered 0.1–0.3 m off the berth (measured during development).

## Plots

One run per scenario, `launch_scripts/run_docking.sh --scenario S --seed 1` (profile `berth`)
and the `paper` profile from the front:

![front](img/front.png)
![side](img/side.png)
![behind](img/behind.png)
![paper profile, front](img/paper-front.png)
"""


def f(x, nd=3):
    return "–" if x is None else f"{x:.{nd}f}"


def cycle_times(d):
    """(median of the processes' median cycle time, median and max of their p99) in ms, or None."""
    med, p99 = [], []
    for log in glob.glob(os.path.join(d, "batches", "*", "*", "mppi.log")) + glob.glob(os.path.join(d, "*", "*", "mppi.log")):
        for line in open(log, errors="replace"):
            m = re.search(r"final: cycle time median ([0-9.]+) ms, p99 ([0-9.]+) ms", line)
            if m:
                med.append(float(m.group(1)))
                p99.append(float(m.group(2)))
    if not med:
        return None
    return statistics.median(med), statistics.median(p99), max(p99)


def realism_section(camps):
    """The "Imperfect world" section: realism campaigns by preset and region, the baseline first."""
    real = [c for c in camps if c.get("realism", "none") != "none"]
    base = [c for c in camps if c.get("realism", "none") == "none" and c["disturbance"] == "none"]
    L = [REALISM_BEGIN, "## Imperfect world (realism presets)", "",
         "`monte_carlo.sh --realism moderate|harsh` ([realism](realism.md): plant mismatch, slower and",
         "dead-banded drives with gain errors, delayed noisy biased odometry with multipath jumps, other",
         "LiDARs with dropouts, spray and a mount error, command latency; harsh: one thruster failing with",
         "probability 0.2 per run). The controller is told what a team measures on its own boat",
         "(`config/realism/berth_mppi_<preset>.yaml`: the delays, the drives' lag and dead-band) and",
         "nothing of the per-episode errors; errors against the truth. `none` is the idealised world.", "",
         "| preset (disturbance) | region | runs | success (Berth) | collisions | timeouts | pos err median (m) | pos err p95 (m) | heading median (°) | final speed median (m/s) | time to dock median (s) | did not dock (seed:outcome) |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in base[:1] + real:
        preset = c.get("realism", "none")
        for region in ("front", "side", "behind"):
            s = c["regions"].get(region)
            if not s:
                continue
            fails = ", ".join(s["failures"][:6]) + (" …" if len(s["failures"]) > 6 else "")
            L.append(f"| {preset} ({c['disturbance']}) | {region} | {s['runs']} | {100 * s['success_rate']:.0f} % | "
                     f"{s['collisions']} | {s['timeouts']} | {f(s['position_error_median'])} | {f(s['position_error_p95'])} | "
                     f"{f(s['angle_error_deg_median'], 2)} | {f(s['final_speed_median'], 4)} | "
                     f"{f(s['time_to_dock_median'], 1)} | {fails or '–'} |")
    cyc = [(c.get("realism", "none"), c["_cycles"]) for c in base[:1] + real if c.get("_cycles")]
    if cyc:
        L += ["", "The controller's compute time per cycle (`berth_mppi`'s own log, each process's median and",
              "p99 over its episodes; three episode lanes on the 2 cores):", "",
              "| preset | cycle median (ms) | p99, median over processes (ms) | p99, worst process (ms) |", "|---|---|---|---|"]
        for preset, (m, p, worst) in cyc:
            L.append(f"| {preset} | {m:.2f} | {p:.2f} | {worst:.2f} |")
    L += ["", "Why each run that did not dock failed, and what each measure of the controller and the",
          "perception changed: [controller](controller.md#campaigns-of-50-runs-per-region),",
          "[perception](perception.md#navigation-noise-in-the-trackers-gate).", "", REALISM_END]
    return L


def load(dirs):
    camps = []
    for d in dirs:
        p = os.path.join(d, "summary.json")
        if not os.path.exists(p):
            print(f"results_page.py: {p}: missing (run monte_carlo.sh first)", file=sys.stderr)
            sys.exit(2)
        c = json.load(open(p))
        c["_cycles"] = cycle_times(d)
        camps.append(c)
    return camps


def update_realism(out, dirs):
    text = open(out).read().splitlines() if os.path.exists(out) else []
    if REALISM_BEGIN not in text or REALISM_END not in text:
        print(f"results_page.py: {out}: no {REALISM_BEGIN} ... {REALISM_END} section to update", file=sys.stderr)
        sys.exit(2)
    a, b = text.index(REALISM_BEGIN), text.index(REALISM_END)
    text[a:b + 1] = realism_section(load(dirs))
    open(out, "w").write("\n".join(text) + "\n")
    print(out)


def main():
    if len(sys.argv) >= 4 and sys.argv[1] == "--update-realism":
        update_realism(sys.argv[2], sys.argv[3:])
        return
    if len(sys.argv) < 3 or sys.argv[1].startswith("-"):
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    out = sys.argv[1]
    everything = load(sys.argv[2:])
    camps = [c for c in everything if c.get("realism", "none") == "none"]
    L = ["# Results", "",
         "Monte Carlo campaigns of full three-process docking runs (berth_sim + berth_perception +",
         "berth_mppi over Fast DDS, lockstep, LiDAR σ = 0.1 m, default world), made with",
         "`launch_scripts/monte_carlo.sh --scenario all --runs N --profile P --disturbance D` and this page",
         "with `launch_scripts/results_page.py`. Starts are seeded random draws in the regions of",
         "`config/scenarios.yaml` (front x∈[4,8] y∈[−7,−3] ψ∈[−45°,45°]; side x∈[8,12] y∈[−2,1]",
         "ψ∈[−90°,0°]; behind x∈[14,17] y∈[−8,−2] ψ any). **Success (Berth)** is Berth's episode",
         "test: position ≤ 0.10 m, heading ≤ 2°, speed ≤ 0.02 m/s, yaw rate ≤ 0.02 rad/s, held",
         "continuously for 10 s, no contact, within 180 s. **Success (paper test)** is the paper",
         "code's test on the final state (0.3 m, 15°, 0.1 m/s, 0.1 rad/s). Errors are final values.", ""]
    L += ["## Side by side with the paper", "",
          "| scenario | paper code: pos err (m) | heading (°) | final speed (m/s) | success | "
          + " | ".join(f"Berth `{c['profile']}`/{c['disturbance']}: success (Berth / paper test), pos err, heading, speed"
                       for c in camps) + " |",
          "|---|---|---|---|---|" + "---|" * len(camps)]
    for name, region, pe, he, sp, ok in PAPER:
        cells = []
        for c in camps:
            s = c["regions"].get(region)
            if not s:
                cells.append("–")
                continue
            cells.append(f"{100 * s['success_rate']:.0f} % / {100 * s['seed_success_rate']:.0f} %, "
                         f"{f(s['position_error_median'])} m, {f(s['angle_error_deg_median'], 2)}°, "
                         f"{f(s['final_speed_median'], 4)} m/s")
        L.append(f"| {name} | {pe} | {he} | {sp} | {ok} | " + " | ".join(cells) + " |")
    L += ["", "(Berth columns: medians over the region's runs; the paper's rows are single runs.)", ""]
    cols = [("runs", "runs", None), ("success_rate", "success (Berth)", "pct"),
            ("seed_success_rate", "success (paper test)", "pct"), ("collisions", "collisions", None),
            ("position_error_median", "pos err median (m)", 3), ("position_error_p95", "pos err p95 (m)", 3),
            ("angle_error_deg_median", "heading median (°)", 2), ("angle_error_deg_p95", "heading p95 (°)", 2),
            ("final_speed_median", "final speed median (m/s)", 4), ("min_clearance_min", "min clearance (m)", 3),
            ("time_to_dock_median", "time to dock median (s)", 1), ("path_efficiency_median", "path efficiency", 2),
            ("mean_jerk_median", "mean jerk", 3), ("missed_deadlines", "missed deadlines", None)]
    for c in camps:
        L += [f"## Profile `{c['profile']}`, disturbance `{c['disturbance']}`", "",
              "| region | " + " | ".join(x[1] for x in cols) + " |", "|---|" + "---|" * len(cols)]
        for region, s in c["regions"].items():
            cells = []
            for key, _, nd in cols:
                v = s[key]
                cells.append(str(v) if nd is None else (f"{100 * v:.0f} %" if nd == "pct" else f(v, nd)))
            L.append(f"| {region} | " + " | ".join(cells) + " |")
        fails = [f"{r}: {', '.join(s['failures'][:8])}{' …' if len(s['failures']) > 8 else ''}"
                 for r, s in c["regions"].items() if s["failures"]]
        if fails:
            L += ["", "Runs that did not dock (seed:outcome): " + "; ".join(fails)]
        L.append("")
    if any(c.get("realism", "none") != "none" for c in everything):
        L += realism_section(everything) + [""]
    L += ANALYSIS.splitlines()
    open(out, "w").write("\n".join(L) + "\n")
    print(out)


if __name__ == "__main__":
    main()
