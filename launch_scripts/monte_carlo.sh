#!/usr/bin/env bash
# Monte Carlo campaign: N seeded random starts per region, each a full three-process docking
# run (launch_scripts/run_docking.sh) on its own DDS domain, J in parallel, with a progress bar;
# then a table per region written as DIR/summary.md and DIR/summary.json.
#
#   launch_scripts/monte_carlo.sh [--scenario all|front|side|side_south|behind] [--runs N] [--jobs J]
#       [--profile berth|paper] [--disturbance NAME] [--world paper|clutter] [--seed0 S]
#       [--out DIR] [--no-build] [--realism none|moderate|harsh] [--sim-params F] [--mppi-params F]
#   --sim-params / --mppi-params: extra parameter files for every run (as run_docking.sh), e.g. a
#   vessel of your own and the model berth_identify found for it
#   --realism: the simulator's realism preset (docs/realism.md); moderate defaults the
#   disturbance to current_wind, harsh to waves (as run_docking.sh)
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
source "$HERE/common.sh"

usage() { sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
need() { [ -n "${2:-}" ] || { echo "monte_carlo.sh: $1 needs a value" >&2; usage; }; }
scenario=all runs=10 jobs=$BERTH_JOBS profile=berth disturbance="" world=paper seed0=1000 out="" build=1 realism=none sim_params="" mppi_params=""
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) need --scenario "${2:-}"; scenario=$2; shift 2 ;;
    --runs) need --runs "${2:-}"; runs=$2; shift 2 ;;
    --jobs) need --jobs "${2:-}"; jobs=$2; shift 2 ;;
    --profile) need --profile "${2:-}"; profile=$2; shift 2 ;;
    --disturbance) need --disturbance "${2:-}"; disturbance=$2; shift 2 ;;
    --world) need --world "${2:-}"; world=$2; shift 2 ;;
    --seed0) need --seed0 "${2:-}"; seed0=$2; shift 2 ;;
    --out) need --out "${2:-}"; out=$2; shift 2 ;;
    --no-build) build=0; shift ;;
    --realism) need --realism "${2:-}"; realism=$2; shift 2 ;;
    --sim-params) need --sim-params "${2:-}"; sim_params=$(realpath -e "$2") ||
      { echo "monte_carlo.sh: --sim-params '$2': no such file" >&2; exit 2; }; shift 2 ;;
    --mppi-params) need --mppi-params "${2:-}"; mppi_params=$(realpath -e "$2") ||
      { echo "monte_carlo.sh: --mppi-params '$2': no such file" >&2; exit 2; }; shift 2 ;;
    -h|--help) usage ;;
    *) echo "monte_carlo.sh: unknown argument '$1'" >&2; usage ;;
  esac
done
[[ "$runs" =~ ^[1-9][0-9]*$ ]] || { echo "monte_carlo.sh: --runs '$runs': expected a positive integer" >&2; exit 2; }
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || { echo "monte_carlo.sh: --jobs '$jobs': expected a positive integer" >&2; exit 2; }
[[ "$seed0" =~ ^[0-9]+$ ]] || { echo "monte_carlo.sh: --seed0 '$seed0': expected a non-negative integer" >&2; exit 2; }
case "$realism" in none|moderate|harsh) ;;
  *) echo "monte_carlo.sh: --realism '$realism': expected none, moderate or harsh" >&2; exit 2 ;; esac
if [ -z "$disturbance" ]; then
  case "$realism" in none) disturbance=none ;; moderate) disturbance=current_wind ;; harsh) disturbance=waves ;; esac
fi
case "$scenario" in
  all) regions=(front side behind) ;;
  front|side|side_south|behind) regions=("$scenario") ;;
  *) echo "monte_carlo.sh: --scenario '$scenario': expected all, front, side, side_south or behind" >&2; exit 2 ;;
esac
realism_tag=""; [ "$realism" = none ] || realism_tag="-$realism"
out=${out:-$BERTH_ROOT/runs/campaign-$profile-$disturbance$realism_tag}
if [ "$build" -eq 1 ]; then berth_install_deps; berth_build >/dev/null; fi
mkdir -p "$out"

# The job list: region seed. Each job is one run_docking.sh on a free domain of its own.
joblist=$out/jobs.txt
: >"$joblist"
for r in "${regions[@]}"; do
  for i in $(seq 0 $((runs - 1))); do echo "$r $((seed0 + i))" >>"$joblist"; done
done
total=$(wc -l <"$joblist")
berth_log "campaign: ${regions[*]} x $runs runs, profile $profile, disturbance $disturbance, realism $realism, $jobs in parallel -> $out"

run_one() {
  local region=$1 seed=$2
  local dir=$out/$region/seed$seed
  "$HERE/run_docking.sh" --no-build --no-plot --quiet --scenario "$region" --seed "$seed" --profile "$profile" \
    --disturbance "$disturbance" --world "$world" --realism "$realism" --out "$dir" \
    ${sim_params:+--sim-params "$sim_params"} ${mppi_params:+--mppi-params "$mppi_params"} >/dev/null 2>&1 || true
  echo "$region $seed" >>"$out/done.txt"
}
export -f run_one
export HERE out profile disturbance world realism sim_params mppi_params
: >"$out/done.txt"
start=$(date +%s)
xargs -P "$jobs" -L 1 bash -c 'run_one "$0" "$1"' <"$joblist" &
xpid=$!
trap 'kill $xpid 2>/dev/null; pkill -P $xpid 2>/dev/null; exit 130' INT TERM
last=-1
while kill -0 "$xpid" 2>/dev/null; do
  done_n=$(wc -l <"$out/done.txt")
  pct=$((100 * done_n / total)); bar=$(printf '%*s' $((pct / 2)) '' | tr ' ' '#')
  el=$(( $(date +%s) - start ))
  eta=""
  [ "$done_n" -gt 0 ] && eta=", ~$(( el * (total - done_n) / done_n ))s left"
  if [ -t 2 ]; then
    printf '\r[berth] [%-50s] %3d%% %d/%d runs, %ds%s   ' "$bar" "$pct" "$done_n" "$total" "$el" "$eta" >&2
  elif [ "$done_n" -ne "$last" ]; then
    printf '[berth] %3d%% %d/%d runs, %ds%s\n' "$pct" "$done_n" "$total" "$el" "$eta" >&2   # not a terminal: a line per run
  fi
  last=$done_n
  sleep 1
done
wait "$xpid" || true
printf '\r[berth] [%-50s] 100%% %d/%d runs, %ds\n' "$(printf '%*s' 50 '' | tr ' ' '#')" "$total" "$total" \
  $(( $(date +%s) - start )) >&2

"$BERTH_PYTHON" "$HERE/summarize_campaign.py" "$out" --profile "$profile" --disturbance "$disturbance" --realism "$realism"
