#!/usr/bin/env bash
# Berth's main job: one docking episode with the simulator, the perception and the MPPI
# controller running as three separate processes over DDS. Installs what is missing, builds,
# runs, prints the outcome and metrics, writes DIR/{result.json, trajectory.csv, trajectory.png}
# and exits 0 only when the vessel docked.
#
#   launch_scripts/run_docking.sh [--scenario front|side|side_south|behind|basin|south_basin | --start X,Y,PSI_DEG]
#       [--seed N] [--profile berth|paper] [--disturbance none|current|wind|waves|current_wind]
#       [--world NAME|FILE] [--realtime] [--domain N] [--record] [--out DIR] [--no-build]
#       [--no-plot] [--quiet] [--secure] [--check] [--realism none|moderate|harsh] [--foxglove [PORT]]
#       [--sim-params FILE] [--mppi-params FILE] [--episodes FILE] [--any-size] [--berth RULE]
#   --berth RULE: perceive every berth in view and dock into the one RULE picks: nearest_free (the
#   nearest free slip the vessel fits), nearest_alongside (the nearest free gap along a quay) or
#   B<id> (docs/perception.md, "Every berth in view"); the simulator then judges the episode by
#   whichever free berth the vessel ends in (world.target=any_free)
#   --any-size: a slip of unknown size (docs/perception.md, "Size search"): the perception measures
#   it (template.estimate_size) and the controller looks along two side walls (supervisor.explore_axis)
#   --episodes FILE: several lockstep episodes, a line `SCENARIO SEED OUT_DIR` each, run one after
#   the other by the same three processes (the simulator restarts sim time at 0 for each, and the
#   perception and the controller reset on it: each episode's files are those of a fresh run with
#   its seed); --out DIR then holds the components' logs. Campaigns use it (monte_carlo.sh)
#   --sim-params / --mppi-params: a parameter file loaded after the defaults (e.g. a vessel of
#   your own for the simulator, and the model berth_identify found for the controller)
#   --foxglove: also start berth_foxglove, the Foxglove WebSocket bridge, on ws://localhost:PORT
#   (default 8765; docs/foxglove.md); with --realtime the docking plays at wall speed to watch live
#   --realism: the simulator's realism preset (docs/realism.md): model mismatch, navigation and
#   LiDAR errors, actuator faults; moderate defaults the disturbance to current_wind, harsh to waves
#   --secure: DDS-Security (authentication, encryption, access control) with the material of
#   launch_scripts/make_security.sh in $BERTH_SECURITY_DIR (default build/security, made once)
#   --check: hand each component the command line this run would give it with --check-config
#   (every key declared, every value in range), print the verdicts, exit 0 only if all are valid
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
source "$HERE/common.sh"

usage() { sed -n '2,27p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
need() { [ -n "${2:-}" ] || { echo "run_docking.sh: $1 needs a value" >&2; usage; }; }

scenario="" start="" seed=1 profile=berth disturbance="" world=paper realtime=0 domain="" record=0 realism=none
out="" build=1 plot=1 quiet=0 secure=0 check=0 any_size=0 berth_rule="" foxglove="" sim_params="" mppi_params_extra="" episodes="" seed_given=0
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) need --scenario "${2:-}"; scenario=$2; shift 2 ;;
    --start) need --start "${2:-}"; start=$2; shift 2 ;;
    --seed) need --seed "${2:-}"; seed=$2; seed_given=1; shift 2 ;;
    --episodes) need --episodes "${2:-}"; episodes=$2; shift 2 ;;
    --profile) need --profile "${2:-}"; profile=$2; shift 2 ;;
    --disturbance) need --disturbance "${2:-}"; disturbance=$2; shift 2 ;;
    --world) need --world "${2:-}"; world=$2; shift 2 ;;
    --realtime) realtime=1; shift ;;
    --domain) need --domain "${2:-}"; domain=$2; shift 2 ;;
    --record) record=1; shift ;;
    --out) need --out "${2:-}"; out=$2; shift 2 ;;
    --no-build) build=0; shift ;;
    --no-plot) plot=0; shift ;;
    --quiet) quiet=1; shift ;;
    --secure) secure=1; shift ;;
    --check) check=1; shift ;;
    --any-size) any_size=1; shift ;;
    --berth) need --berth "${2:-}"; berth_rule=$2; shift 2 ;;
    --realism) need --realism "${2:-}"; realism=$2; shift 2 ;;
    --sim-params) need --sim-params "${2:-}"; sim_params=$2; shift 2 ;;
    --mppi-params) need --mppi-params "${2:-}"; mppi_params_extra=$2; shift 2 ;;
    --foxglove)  # an optional PORT
      if [[ "${2:-}" =~ ^[0-9]+$ ]]; then foxglove=$2; shift 2; else foxglove=8765; shift; fi ;;
    -h|--help) usage ;;
    *) echo "run_docking.sh: unknown argument '$1'" >&2; usage ;;
  esac
done
[[ "$seed" =~ ^[0-9]+$ ]] || { echo "run_docking.sh: --seed '$seed': expected a non-negative integer" >&2; exit 2; }
case "$profile" in berth|paper) ;; *) echo "run_docking.sh: --profile '$profile': expected berth or paper" >&2; exit 2 ;; esac
if [ -n "$berth_rule" ] && ! [[ "$berth_rule" =~ ^(nearest_free|nearest_alongside|B[1-9][0-9]*)$ ]]; then
  echo "run_docking.sh: --berth '$berth_rule': expected nearest_free, nearest_alongside or a berth id B<n>" >&2; exit 2
fi
case "$realism" in none|moderate|harsh) ;;
  *) echo "run_docking.sh: --realism '$realism': expected none, moderate or harsh" >&2; exit 2 ;; esac
if [ -z "$disturbance" ]; then  # the issue's targets: moderate with current + wind, harsh with waves
  case "$realism" in none) disturbance=none ;; moderate) disturbance=current_wind ;; harsh) disturbance=waves ;; esac
fi
case "$disturbance" in none|current|wind|waves|current_wind) ;;
  *) echo "run_docking.sh: --disturbance '$disturbance': expected none, current, wind, waves or current_wind" >&2; exit 2 ;; esac
world_file=$(berth_world_file "$world") || {
  echo "run_docking.sh: --world '$world': no such world (expected one of $(berth_world_names), or a world file's path)" >&2; exit 2; }
if [ -n "$start" ] && [ -n "$scenario" ]; then echo "run_docking.sh: give --scenario or --start, not both" >&2; exit 2; fi
if [ -n "$start" ] && ! [[ "$start" =~ ^-?[0-9.]+,-?[0-9.]+,-?[0-9.]+$ ]]; then
  echo "run_docking.sh: --start '$start': expected X,Y,PSI_DEG (three numbers)" >&2; exit 2
fi
if [ -n "$episodes" ]; then
  [ -f "$episodes" ] || { echo "run_docking.sh: --episodes '$episodes': no such file" >&2; exit 2; }
  episodes=$(realpath "$episodes")
  for given in "scenario:$scenario" "start:$start" "seed:$seed_given" "realtime:$realtime" "record:$record"; do
    case "$given" in *:|*:0) ;; *) echo "run_docking.sh: --episodes: drop --${given%%:*} (each episode's" \
      "scenario and seed are in the file; the batch runs lockstep, unrecorded)" >&2; exit 2 ;; esac
  done
fi
[ -n "$start" ] || [ -n "$scenario" ] || [ -n "$episodes" ] || scenario=front
if [ -n "$scenario" ] && ! grep -qE "^  $scenario:" "$BERTH_ROOT/config/scenarios.yaml"; then
  known=$(grep -oE '^  [a-z_]+:' "$BERTH_ROOT/config/scenarios.yaml" | tr -d ' :' | paste -sd, -)
  echo "run_docking.sh: --scenario '$scenario': unknown (known: $known)" >&2; usage
fi
if [ -n "$foxglove" ] && ! [[ "$foxglove" -ge 1 && "$foxglove" -le 65535 ]]; then
  echo "run_docking.sh: --foxglove '$foxglove': expected a TCP port in [1, 65535]" >&2; exit 2
fi
if [ -n "$domain" ] && ! [[ "$domain" =~ ^[0-9]+$ && "$domain" -le 232 ]]; then
  echo "run_docking.sh: --domain '$domain': expected an integer in [0, 232]" >&2; exit 2
fi
for f in "$sim_params" "$mppi_params_extra"; do
  if [ -n "$f" ] && [ ! -f "$f" ]; then echo "run_docking.sh: parameter file '$f': no such file" >&2; exit 2; fi
done
if [ -n "$episodes" ]; then
  out=${out:-$BERTH_ROOT/runs/batch-$(basename "$episodes" .txt)}
else
  out=${out:-$BERTH_ROOT/runs/${scenario:-start}-$profile-seed$seed}
fi

if [ "$build" -eq 1 ]; then
  berth_install_deps
  berth_build >/dev/null
fi
BIN=$BERTH_BUILD/bin
for b in berth_sim berth_perception berth_mppi ${foxglove:+berth_foxglove}; do
  [ -x "$BIN/$b" ] || { echo "run_docking.sh: $BIN/$b missing: build first (drop --no-build)" >&2; exit 1; }
done

if [ "$secure" -eq 1 ]; then
  export BERTH_SECURITY_DIR=${BERTH_SECURITY_DIR:-$BERTH_BUILD/security}
  bash "$HERE/make_security.sh" "$BERTH_SECURITY_DIR"
  berth_log "DDS-Security on: identities, governance and permissions from $BERTH_SECURITY_DIR"
fi

# A private DDS domain: the one given, else the first free one of 1..99 (held by a lock file).
if [ -z "$domain" ]; then
  berth_lock_domain run_docking.sh
  domain=$BERTH_DOMAIN
fi

mppi_params=$BERTH_ROOT/config/berth_mppi.yaml
[ "$profile" = paper ] && mppi_params=$BERTH_ROOT/config/berth_mppi_paper.yaml
# Each component's command line. Real time: the simulator free-runs (--realtime) and the
# controller stops waiting for each scan's detection (sync.lockstep, a key only it declares).
sim_cmd=("$BIN/berth_sim" --domain "$domain" --param "disturbance.preset=$disturbance" --param "world.file=$world_file")
if [ -n "$episodes" ]; then sim_cmd+=(--episodes "$episodes")
else
  sim_cmd+=(--seed "$seed" --out "$out")
  if [ -n "$start" ]; then sim_cmd+=(--start "$start"); else sim_cmd+=(--scenario "$scenario"); fi
fi
[ -n "$sim_params" ] && sim_cmd+=(--params-file "$BERTH_ROOT/config/berth_sim.yaml" --params-file "$sim_params")
# detections.csv: the episode's; with --episodes the batch's, every episode's in turn (its time
# goes back to 0 where the next one starts)
perception_cmd=("$BIN/berth_perception" --domain "$domain" --out "$out")
mppi_cmd=("$BIN/berth_mppi" --domain "$domain" --params-file "$mppi_params")
[ -n "$mppi_params_extra" ] && mppi_cmd+=(--params-file "$mppi_params_extra")
record_cmd=("$BIN/berth_record" --domain "$domain" --out "$out/bag")
foxglove_cmd=("$BIN/berth_foxglove" --domain "$domain" --port "${foxglove:-8765}")
if [ "$realtime" -eq 1 ]; then sim_cmd+=(--realtime); mppi_cmd+=(--param sync.lockstep=false); fi
# The recorder joins the lockstep start: the simulator waits until it reads /scan and /odom too.
if [ "$record" -eq 1 ] && [ "$realtime" -eq 0 ]; then sim_cmd+=(--param lockstep.extra_readers=1); fi
# Realism: the preset goes to the simulator only; perception and the controller are not told the
# sensor's model or its errors (perception takes each LaserScan's geometry from the message).
if [ "$realism" != none ]; then sim_cmd+=(--param "realism.preset=$realism"); fi
# With realism the controller is told what a team knows of its own boat (docs/controller.md,
# "Robustness"): config/realism/berth_mppi_<preset>.yaml, the preset's delays, the drives' lag and
# dead-band (measured on the bench), its state filter and the faster disturbance observer with
# feed-forward, and the 10 Hz scan period of the presets' LiDARs (in lockstep the controller
# waits for the detection of every scan, or a cycle between two waited-for scans would take
# whichever detection came first and the run would not be reproducible). The user's
# --mppi-params file still overrides it.
if [ "$realism" != none ]; then
  mppi_cmd=("${mppi_cmd[@]:0:5}" --params-file "$BERTH_ROOT/config/realism/berth_mppi_$realism.yaml" "${mppi_cmd[@]:5}")
fi
# In waves the controller is told so (a skipper knows the sea state): its wave predictor forecasts
# the oscillating force and feeds it forward (docs/controller.md, "Waves").
if [ "$disturbance" = waves ]; then mppi_cmd+=(--param waves.enabled=true); fi
# Extra controller keys from the environment (e.g. BERTH_MPPI_PARAMS="latency.odometry_delay=0.1"),
# for experiments and campaigns: each word becomes a --param of berth_mppi.
for kv in ${BERTH_MPPI_PARAMS:-}; do mppi_cmd+=(--param "$kv"); done
for kv in ${BERTH_SIM_PARAMS:-}; do sim_cmd+=(--param "$kv"); done  # likewise for berth_sim
for kv in ${BERTH_PERCEPTION_PARAMS:-}; do perception_cmd+=(--param "$kv"); done  # and for berth_perception
if [ -n "$berth_rule" ]; then
  perception_cmd+=(--param berths.survey=true --param "berths.target=$berth_rule")
  sim_cmd+=(--param world.target=any_free)
fi
if [ "$any_size" -eq 1 ]; then
  perception_cmd+=(--param template.estimate_size=true)
  mppi_cmd+=(--param supervisor.explore_axis=true)
fi

if [ "$check" -eq 1 ]; then
  bad=0
  for name in sim perception mppi ${foxglove:+foxglove}; do  # berth_record reads no parameter file
    declare -n cmd="${name}_cmd"
    if "${cmd[@]}" --check-config; then :; else bad=1; echo "run_docking.sh: $name refuses its command line: ${cmd[*]}" >&2; fi
  done
  exit "$bad"
fi

if [ -n "$episodes" ]; then mkdir -p "$out"; else rm -rf "$out"; mkdir -p "$out"; fi

# Each component's log: prefixed on the terminal, and kept whole in DIR/<name>.log (common.sh).
berth_trap_cleanup

if [ -n "$episodes" ]; then
  berth_log "domain $domain, profile $profile, $(grep -cvE '^\s*(#|$)' "$episodes") episodes of $episodes, disturbance $disturbance, world $world, realism $realism; logs -> $out"
else
  berth_log "domain $domain, profile $profile, ${scenario:+scenario $scenario}${start:+start $start}, seed $seed, disturbance $disturbance, world $world, realism $realism -> $out"
fi
berth_launch perception "${perception_cmd[@]}"
berth_launch mppi "${mppi_cmd[@]}"
if [ "$record" -eq 1 ]; then berth_launch record "${record_cmd[@]}"; fi
if [ -n "$foxglove" ]; then
  berth_launch foxglove "${foxglove_cmd[@]}"
  for _ in $(seq 1 50); do grep -q "ready: ws://" "$out/foxglove.log" 2>/dev/null && break; sleep 0.1; done
  grep -q "ready: ws://" "$out/foxglove.log" || { echo "run_docking.sh: berth_foxglove did not start; see $out/foxglove.log" >&2; exit 1; }
  berth_log "Foxglove: open connection -> Foxglove WebSocket -> ws://localhost:$foxglove (layout: config/foxglove_layout.json)"
fi
"${sim_cmd[@]}" > >(tee "$out/sim.log" | { if [ "$quiet" -eq 1 ]; then cat >/dev/null; else sed -u "s/^/[sim] /"; fi; }) 2>&1 &
sim_pid=$!
BERTH_PIDS+=($sim_pid)
set +e
wait "$sim_pid"
sim_rc=$?
set -e
berth_cleanup

if [ -n "$episodes" ]; then
  # Each episode's part of the batch's detections.csv beside its other files (the time goes back
  # where the next episode starts); then a line per episode; exit 0 only when every one docked.
  "$BERTH_PYTHON" - "$episodes" "$out/detections.csv" <<'PY'
import json, os, sys
episodes = [w for w in (line.split("#")[0].split() for line in open(sys.argv[1])) if w]
if os.path.isfile(sys.argv[2]):
    lines = open(sys.argv[2]).read().splitlines()
    parts, last = [], None
    for row in lines[1:]:
        t = float(row.split(",", 1)[0])
        if last is None or t < last:
            parts.append([])
        parts[-1].append(row)
        last = t
    for w, rows in zip(episodes, parts):
        if os.path.isdir(w[2]):
            with open(os.path.join(w[2], "detections.csv"), "w") as f:
                f.write("\n".join([lines[0]] + rows) + "\n")
bad = 0
for w in episodes:
    p = os.path.join(w[2], "result.json")
    r = json.load(open(p)) if os.path.isfile(p) else {"outcome": "no result"}
    bad += r["outcome"] != "docked"
    print(f"  {w[0]:12s} seed {w[1]:>8s}  {r['outcome']:10s} {r.get('position_error', float('nan')):.4f} m  -> {w[2]}")
sys.exit(1 if bad else 0)
PY
  exit $?
fi
if [ ! -f "$out/result.json" ]; then
  echo "run_docking.sh: the simulator wrote no result (exit code $sim_rc); see $out/sim.log" >&2
  exit 1
fi
if [ "$plot" -eq 1 ]; then
  "$BERTH_PYTHON" "$HERE/plot_run.py" "$out" --title "${scenario:-start $start} ($profile)" >/dev/null ||
    berth_log "plot failed (see above); results are in $out"
fi
"$BERTH_PYTHON" - "$out/result.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
keys = ["outcome", "sim_time", "total_time", "position_error", "angle_error_deg", "final_speed", "final_yaw_rate",
        "min_clearance", "time_in_warning", "path_length", "path_efficiency", "mean_jerk", "lateral_deviation",
        "velocity_stability", "control_effort", "thrust_smoothness", "seed_success", "missed_deadlines"]
print("\n  Berth docking result")
for k in keys:
    v = r.get(k)
    print(f"  {k:20s} {v:.4f}" if isinstance(v, float) else f"  {k:20s} {v}")
PY
echo "  files                $out/{result.json,trajectory.csv,trajectory.png}"
outcome=$("$BERTH_PYTHON" -c 'import json,sys; print(json.load(open(sys.argv[1]))["outcome"])' "$out/result.json")
[ "$outcome" = docked ]
