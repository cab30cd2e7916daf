#!/usr/bin/env bash
# System identification on the simulator, end to end: berth_sim (with any vessel.* values) is
# driven by berth_excite through a seeded, bounded excitation (multi-level PRBS on surge, sway
# and yaw, in open water away from the dock), berth_record records it (MCAP), berth_identify fits
# the model, and a plot shows measured against predicted velocities. Installs what is missing
# and builds first. Writes DIR/{bag/, identified_sim.yaml, identified_mppi.yaml, report.txt,
# identification.json, prediction.csv, identification.png}; exits 0 when the fit succeeded.
#
#   launch_scripts/identify_vessel.sh [--sim-params FILE] [--seed N] [--duration S] [--noise]
#       [--axes surge,sway,yaw] [--out DIR] [--domain N] [--no-build] [--no-plot] [--quiet]
#   --sim-params: a berth_sim parameter file with the vessel to identify (loaded after
#   config/berth_sim.yaml; default: Berth's own vessel); the report compares the fit with it
#   --noise: odometry noise as a GNSS/INS gives it (sigma 2 cm, 0.3 deg, 2 cm/s, 0.3 deg/s)
#   --duration: seconds of excitation (default 120)
#   --axes: the axes excited (default all three; berth_identify needs all three and says so)
# On a real boat the same manoeuvre is berth_excite on open water (docs/identification.md).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
source "$HERE/common.sh"

usage() { sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
need() { [ -n "${2:-}" ] || { echo "identify_vessel.sh: $1 needs a value" >&2; usage; }; }

sim_params="" seed=1 duration=120 noise=0 axes=surge,sway,yaw out="" domain="" build=1 plot=1 quiet=0
while [ $# -gt 0 ]; do
  case "$1" in
    --sim-params) need --sim-params "${2:-}"; sim_params=$2; shift 2 ;;
    --seed) need --seed "${2:-}"; seed=$2; shift 2 ;;
    --duration) need --duration "${2:-}"; duration=$2; shift 2 ;;
    --noise) noise=1; shift ;;
    --axes) need --axes "${2:-}"; axes=$2; shift 2 ;;
    --out) need --out "${2:-}"; out=$2; shift 2 ;;
    --domain) need --domain "${2:-}"; domain=$2; shift 2 ;;
    --no-build) build=0; shift ;;
    --no-plot) plot=0; shift ;;
    --quiet) quiet=1; shift ;;
    -h|--help) usage ;;
    *) echo "identify_vessel.sh: unknown option '$1'" >&2; usage ;;
  esac
done
[[ "$seed" =~ ^[0-9]+$ ]] || { echo "identify_vessel.sh: --seed '$seed': expected a non-negative integer" >&2; exit 2; }
[[ "$duration" =~ ^[0-9]+$ && "$duration" -ge 10 && "$duration" -le 3600 ]] ||
  { echo "identify_vessel.sh: --duration '$duration': expected whole seconds in [10, 3600]" >&2; exit 2; }
if [ -n "$sim_params" ] && [ ! -f "$sim_params" ]; then
  echo "identify_vessel.sh: --sim-params '$sim_params': no such file" >&2; exit 2
fi
if [ -n "$domain" ] && ! [[ "$domain" =~ ^[0-9]+$ && "$domain" -le 232 ]]; then
  echo "identify_vessel.sh: --domain '$domain': expected an integer in [0, 232]" >&2; exit 2
fi
axis_params=()
IFS=, read -ra axis_list <<<"$axes"
for a in "${axis_list[@]}"; do
  case "$a" in surge|sway|yaw) ;; *) echo "identify_vessel.sh: --axes '$axes': expected a list of surge, sway, yaw" >&2; exit 2 ;; esac
done
for a in surge sway yaw; do
  on=false; [[ ",$axes," == *",$a,"* ]] && on=true
  axis_params+=(--param "excite.$a=$on")
done
out=${out:-$BERTH_ROOT/runs/identify-seed$seed}
[ -n "$sim_params" ] && sim_params=$(cd "$(dirname "$sim_params")" && pwd)/$(basename "$sim_params")

if [ "$build" -eq 1 ]; then
  berth_install_deps
  berth_build >/dev/null
fi
BIN=$BERTH_BUILD/bin
for b in berth_sim berth_excite berth_record berth_identify; do
  [ -x "$BIN/$b" ] || { echo "identify_vessel.sh: $BIN/$b missing: build first (drop --no-build)" >&2; exit 1; }
done

if [ -z "$domain" ]; then  # a private DDS domain, held by a lock file (as run_docking.sh)
  berth_lock_domain identify_vessel.sh
  domain=$BERTH_DOMAIN
fi

# The simulator: the vessel to identify, open water 40 m from the dock, no perception in the
# lockstep, the recorder as an extra reader, the episode as long as the excitation.
sim_files=(--params-file "$BERTH_ROOT/config/berth_sim.yaml")
[ -n "$sim_params" ] && sim_files+=(--params-file "$sim_params")
sim_cmd=("$BIN/berth_sim" --domain "$domain" --seed "$seed" --out "$out/sim" "${sim_files[@]}" --start "-30,25,0"
         --param lockstep.require_perception=false --param lockstep.extra_readers=1
         --param "episode.max_time=$((duration + 1))" --param linger_s=0.2)
if [ "$noise" -eq 1 ]; then
  sim_cmd+=(--param odometry.position_sigma=0.02 --param odometry.heading_sigma=0.005236
            --param odometry.velocity_sigma=0.02 --param odometry.yaw_rate_sigma=0.005236)
fi
excite_cmd=("$BIN/berth_excite" --domain "$domain" --param "excite.seed=$seed" --param "excite.duration_s=$duration"
            "${axis_params[@]}" --wait-readers 2)
identify_cmd=("$BIN/berth_identify" --bag "$out/bag" --out "$out")
if [ -n "$sim_params" ]; then
  # The thruster geometry is the user's input: here the simulated vessel's own thrusters.*.
  excite_cmd+=(--thrusters-from "$sim_params")
  identify_cmd+=(--thrusters-from "$sim_params" --truth "$sim_params")
fi

rm -rf "$out"
mkdir -p "$out"
berth_trap_cleanup  # common.sh: every started process is stopped on exit

berth_log "identification: domain $domain, seed $seed, ${duration} s excitation${sim_params:+, vessel from $sim_params}$([ "$noise" -eq 1 ] && echo ', odometry noise') -> $out"
berth_launch record "$BIN/berth_record" --domain "$domain" --out "$out/bag"
for _ in $(seq 1 100); do grep -q "ready" "$out/record.log" 2>/dev/null && break; sleep 0.1; done
berth_launch excite "${excite_cmd[@]}"
start_s=$(date +%s)
set +e
"${sim_cmd[@]}" >"$out/sim.log" 2>&1
sim_rc=$?
set -e
berth_log "simulated ${duration} s in $(( $(date +%s) - start_s )) s wall (simulator exit $sim_rc)"
sleep 0.5  # the recorder writes the last samples
berth_cleanup
[ -f "$out/bag/metadata.yaml" ] || { echo "identify_vessel.sh: no bag was written; see $out/record.log" >&2; exit 1; }
grep -q '"outcome": *"collision"' "$out/sim/result.json" 2>/dev/null &&
  berth_log "warning: the vessel collided during the excitation (see $out/sim/result.json)"

set +e
"${identify_cmd[@]}"
rc=$?
set -e
[ "$rc" -eq 0 ] || { echo "identify_vessel.sh: berth_identify failed (exit $rc)" >&2; exit "$rc"; }
if [ "$plot" -eq 1 ]; then
  "$BERTH_PYTHON" "$HERE/plot_identification.py" "$out" >/dev/null ||
    berth_log "plot failed (see above); results are in $out"
  echo "  plot                 $out/identification.png"
fi
echo "  parameter files      $out/identified_sim.yaml (berth_sim), $out/identified_mppi.yaml (berth_mppi)"
