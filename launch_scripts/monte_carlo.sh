#!/usr/bin/env bash
# Monte Carlo campaign: N seeded random starts per region, each a full three-process docking
# run (launch_scripts/run_docking.sh) on its own DDS domain, with a progress bar; then a table per
# region written as DIR/summary.md and DIR/summary.json. Here (--backend local, J in parallel) or
# as one Slurm job array, an episode per array task (--backend slurm; docs/campaigns.md).
#
#   launch_scripts/monte_carlo.sh [--scenario all|front|side|side_south|behind|basin|south_basin] [--runs N] [--jobs J]
#       [--profile berth|paper] [--disturbance NAME] [--world NAME|FILE] [--seed0 S]
#       [--out DIR] [--no-build] [--realism none|moderate|harsh] [--sim-params F] [--mppi-params F]
#       [--backend local|slurm] [--partition P] [--time T] [--max-parallel M] [--cpus-per-task C]
#       [--net-isolation auto|on|off] [--resume] [--sweep COMPONENT:KEY=V1,V2,...]... [--batch N]
#   --jobs J (local backend): lanes at once (default: cores + 1; a lockstep lane's processes take
#   turns); --batch N: up to N episodes back to back in one set of the three processes (each
#   episode's files as a run of its own; 1: a set per episode); default 10 here, 1 on Slurm
#   --sim-params / --mppi-params: extra parameter files for every run (as run_docking.sh), e.g. a
#   vessel of your own and the model berth_identify found for it
#   --realism: the simulator's realism preset (docs/realism.md); moderate defaults the
#   disturbance to current_wind, harsh to waves (as run_docking.sh)
#   --backend slurm: write DIR/slurm/array-*.sh and submit it with sbatch --array (one episode
#   per task, or a batch with --batch N; its three processes together on one node); --partition, --time (Slurm's formats,
#   e.g. 10, 0:30:00, 1-0) and --max-parallel (--array=0-N%M) go to sbatch, --cpus-per-task too
#   (default 1); a task's log is DIR/logs/slurm-JOB_TASK.log. DIR and the build must be on a file
#   system every node sees. Ctrl-C cancels the array. --jobs is the local backend's.
#   --net-isolation: each task's episode in a network namespace of its own (unshare --net), so
#   episodes on other nodes on the same DDS domain cannot discover it; auto (default) warns in
#   the task's log and goes on without where the node refuses, on fails the task, off never
#   --resume: run (or submit) only the episodes of DIR without a result yet (none, or aborted)
#   --sweep COMPONENT:KEY=V1,V2,...: COMPONENT mppi or sim, KEY one of its parameters (checked
#   with the component's --check-config first); repeatable: the campaign runs once per
#   combination (cartesian product) in DIR/<combination>/, DIR/summary.* tabulate them
# Exit status: 0 when every episode left a result (docked or not), 1 when one did not (listed
# with its log), 2 for bad input.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
source "$HERE/common.sh"

# ---- One episode, the same for both backends ------------------------------------------------
# campaign_episode COMBO REGION SEED: run_docking.sh for that episode into
# $out/COMBO/REGION/seedSEED (COMBO is "." or a sweep combination's folder, whose params.env
# holds its --param words), with the campaign's settings ($out/campaign.env). The launcher's
# output goes to stdout; its exit code is written beside the result as exit_code.
combo_path() { if [ "$1" = . ]; then printf '%s' "$out"; else printf '%s' "$out/$1"; fi; }
campaign_episode() {
  local combo=$1 region=$2 seed=$3 rc=0
  local dir; dir=$(combo_path "$combo")/$region/seed$seed
  local sweep_mppi="" sweep_sim=""
  if [ -f "$out/$combo/params.env" ]; then source "$out/$combo/params.env"; fi
  # linger_s=0: nobody waits for the final /episode of a campaign's episode (its files are written
  # before the linger), and the second it keeps the task would be most of Slurm's overhead.
  BERTH_MPPI_PARAMS="mppi.threads=$threads ${BERTH_MPPI_PARAMS:-} $sweep_mppi" BERTH_SIM_PARAMS="linger_s=0 ${BERTH_SIM_PARAMS:-} $sweep_sim" \
  "$HERE/run_docking.sh" --no-build --no-plot --quiet --scenario "$region" --seed "$seed" --profile "$profile" \
    --disturbance "$disturbance" --world "$world" --realism "$realism" --out "$dir" \
    ${sim_params:+--sim-params "$sim_params"} ${mppi_params:+--mppi-params "$mppi_params"} || rc=$?
  mkdir -p "$dir"
  echo "$rc" >"$dir/exit_code"
  return 0
}
# campaign_batch COMBO FILE: the episodes of FILE (REGION SEED DIR per line, all of combination
# COMBO) back to back in one set of the three processes (run_docking.sh --episodes), each into its
# DIR with the files a run of its own gives; the components' logs in FILE's name without .txt.
# An episode left without a result gets the launcher's exit code as exit_code. Mppi threads:
# $threads (a later --param of the user's wins; the commands do not depend on it). Sets batch_rc.
campaign_batch() {
  local combo=$1 file=$2 rc=0 r s d sweep_mppi="" sweep_sim=""
  if [ -f "$out/$combo/params.env" ]; then source "$out/$combo/params.env"; fi
  while read -r r s d; do rm -rf "$d"; done <"$file"  # --resume: no stale files of an earlier try
  BERTH_MPPI_PARAMS="mppi.threads=$threads ${BERTH_MPPI_PARAMS:-} $sweep_mppi" BERTH_SIM_PARAMS="linger_s=0 ${BERTH_SIM_PARAMS:-} $sweep_sim" \
    "$HERE/run_docking.sh" --no-build --no-plot --quiet --episodes "$file" --out "${file%.txt}" --profile "$profile" \
    --disturbance "$disturbance" --world "$world" --realism "$realism" \
    ${sim_params:+--sim-params "$sim_params"} ${mppi_params:+--mppi-params "$mppi_params"} || rc=$?
  while read -r r s d; do
    mkdir -p "$d"
    [ -f "$d/result.json" ] || echo "$rc" >"$d/exit_code"
  done <"$file"
  batch_rc=$rc
  return 0
}

# ---- The Slurm array task (internal): monte_carlo.sh --task JOBS_FILE -----------------------
# Runs line SLURM_ARRAY_TASK_ID (from 0) of JOBS_FILE (DIR/slurm/array-*.jobs), with the
# campaign's settings from DIR/campaign.env.
if [ "${1:-}" = --task ]; then
  jobs_file=${2:?monte_carlo.sh --task JOBS_FILE}
  idx=${SLURM_ARRAY_TASK_ID:?monte_carlo.sh --task: not inside a Slurm array task (no SLURM_ARRAY_TASK_ID)}
  out=$(dirname "$(dirname "$jobs_file")")
  source "$out/campaign.env"
  # The episode's DDS traffic stays on this node: in a network namespace of its own (loopback
  # only; shared memory and the node's domain lock as before), so an episode on another node
  # with the same domain id cannot discover this one over the cluster's network (multicast).
  if [ "${net_isolation:-off}" != off ] && [ -z "${BERTH_TASK_ISOLATED:-}" ]; then
    u=(unshare --net); [ "$(id -u)" -eq 0 ] || u+=(--map-root-user)
    if command -v unshare >/dev/null && command -v ip >/dev/null && "${u[@]}" ip link set lo up 2>/dev/null; then
      BERTH_TASK_ISOLATED=1 exec "${u[@]}" bash -c 'ip link set lo up && exec "$@"' _ bash "$0" --task "$jobs_file"
    elif [ "$net_isolation" = on ]; then
      echo "monte_carlo.sh --task: --net-isolation on: cannot make a network namespace here ($(id -un): unshare --net${u[2]:+ --map-root-user}, ip)" >&2
      exit 1
    fi
    berth_log "warning: no network namespace of its own (unshare --net refused): other nodes' episodes on the same DDS domain could see this one's traffic"
  fi
  # A line is an episode (COMBO REGION SEED) or, with --batch N > 1, a batch (COMBO FILE).
  threads=${SLURM_CPUS_PER_TASK:-${cpus:-1}}
  read -r combo region seed < <(sed -n "$((idx + 1))p" "$jobs_file")
  [ -n "${region:-}" ] || { echo "monte_carlo.sh --task: $jobs_file has no line $((idx + 1))" >&2; exit 1; }
  where="slurm task ${SLURM_ARRAY_JOB_ID:-?}_$idx on $(hostname -s)${BERTH_TASK_ISOLATED:+ (own network namespace)}"
  if [ -z "${seed:-}" ]; then
    file=$region
    berth_log "$where: ${combo#.} batch $(basename "$file"): $(awk '{printf "%s%s %s", (NR > 1 ? ", " : ""), $1, $2}' "$file")"
    campaign_batch "$combo" "$file"
    missing=0
    while read -r r s d; do [ -f "$d/result.json" ] || missing=$((missing + 1)); done <"$file"
    berth_log "slurm task ${SLURM_ARRAY_JOB_ID:-?}_$idx: run_docking.sh --episodes exited $batch_rc; $missing episode(s) without a result"
    [ "$missing" -eq 0 ] || exit 1
    exit 0
  fi
  berth_log "$where: ${combo#.} $region seed $seed"
  dir=$(combo_path "$combo")/$region/seed$seed
  campaign_episode "$combo" "$region" "$seed"
  berth_log "slurm task ${SLURM_ARRAY_JOB_ID:-?}_$idx: run_docking.sh exited $(cat "$dir/exit_code")"
  [ -f "$dir/result.json" ] || exit 1  # a task without a result fails in the scheduler's eyes too
  exit 0
fi

usage() { sed -n '2,32p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
need() { [ -n "${2:-}" ] || { echo "monte_carlo.sh: $1 needs a value" >&2; usage; }; }
bad() { echo "monte_carlo.sh: $*" >&2; exit 2; }
scenario=all runs=10 jobs=$((BERTH_JOBS + 1)) jobs_given=0 batch="" profile=berth disturbance="" world=paper seed0=1000 out="" build=1
realism=none sim_params="" mppi_params="" backend=local partition="" time_limit="" max_parallel="" cpus="" net_isolation=""
resume=0 sweeps=()
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) need --scenario "${2:-}"; scenario=$2; shift 2 ;;
    --runs) need --runs "${2:-}"; runs=$2; shift 2 ;;
    --jobs) need --jobs "${2:-}"; jobs=$2; jobs_given=1; shift 2 ;;
    --batch) need --batch "${2:-}"; batch=$2; shift 2 ;;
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
    --backend) need --backend "${2:-}"; backend=$2; shift 2 ;;
    --partition) need --partition "${2:-}"; partition=$2; shift 2 ;;
    --time) need --time "${2:-}"; time_limit=$2; shift 2 ;;
    --max-parallel) need --max-parallel "${2:-}"; max_parallel=$2; shift 2 ;;
    --cpus-per-task) need --cpus-per-task "${2:-}"; cpus=$2; shift 2 ;;
    --net-isolation) need --net-isolation "${2:-}"; net_isolation=$2; shift 2 ;;
    --resume) resume=1; shift ;;
    --sweep) need --sweep "${2:-}"; sweeps+=("$2"); shift 2 ;;
    -h|--help) usage ;;
    *) echo "monte_carlo.sh: unknown argument '$1'" >&2; usage ;;
  esac
done
[[ "$runs" =~ ^[1-9][0-9]*$ ]] || bad "--runs '$runs': expected a positive integer"
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || bad "--jobs '$jobs': expected a positive integer"
# --batch: 10 episodes per set of processes here; on Slurm an episode per array task by default.
if [ -z "$batch" ]; then batch=10; [ "$backend" != slurm ] || batch=1; fi
[[ "$batch" =~ ^[1-9][0-9]*$ ]] || bad "--batch '$batch': expected a positive integer (episodes per set of processes)"
[[ "$seed0" =~ ^[0-9]+$ ]] || bad "--seed0 '$seed0': expected a non-negative integer"
case "$profile" in berth|paper) ;; *) bad "--profile '$profile': expected berth or paper" ;; esac
case "$realism" in none|moderate|harsh) ;; *) bad "--realism '$realism': expected none, moderate or harsh" ;; esac
if [ -z "$disturbance" ]; then
  case "$realism" in none) disturbance=none ;; moderate) disturbance=current_wind ;; harsh) disturbance=waves ;; esac
fi
case "$disturbance" in none|current|wind|waves|current_wind) ;;
  *) bad "--disturbance '$disturbance': expected none, current, wind, waves or current_wind" ;; esac
world_file=$(berth_world_file "$world") || bad "--world '$world': no such world (expected one of $(berth_world_names), or a world file's path)"
[ "$world" = "$(basename "$world" .yaml)" ] || world=$world_file  # a path: absolute, for the batches and Slurm
case "$scenario" in
  all) regions=(front side behind) ;;
  front|side|side_south|behind|basin|south_basin) regions=("$scenario") ;;
  *) bad "--scenario '$scenario': expected all, front, side, side_south, behind, basin or south_basin" ;;
esac
case "$backend" in
  local)
    for opt in "--partition:$partition" "--time:$time_limit" "--max-parallel:$max_parallel" "--cpus-per-task:$cpus" \
               "--net-isolation:$net_isolation"; do
      [ -z "${opt#*:}" ] || bad "${opt%%:*}: only with --backend slurm"
    done ;;
  slurm)
    [ "$jobs_given" -eq 0 ] || bad "--jobs: the local backend's; with --backend slurm use --max-parallel M"
    [ -z "$max_parallel" ] || [[ "$max_parallel" =~ ^[1-9][0-9]*$ ]] ||
      bad "--max-parallel '$max_parallel': expected a positive integer (array tasks at once)"
    cpus=${cpus:-1}
    net_isolation=${net_isolation:-auto}
    case "$net_isolation" in auto|on|off) ;; *) bad "--net-isolation '$net_isolation': expected auto, on or off" ;; esac
    [[ "$cpus" =~ ^[1-9][0-9]*$ ]] || bad "--cpus-per-task '$cpus': expected a positive integer"
    # Slurm's time formats: MIN, MIN:SEC, H:MIN:SEC, D-H, D-H:MIN, D-H:MIN:SEC, or unlimited.
    [ -z "$time_limit" ] || [[ "$time_limit" =~ ^([0-9]+(:[0-9]+){0,2}|[0-9]+-[0-9]+(:[0-9]+){0,2}|infinite|unlimited|UNLIMITED)$ ]] ||
      bad "--time '$time_limit': expected a Slurm time limit (MIN, MIN:SEC, H:MIN:SEC, D-H, D-H:MIN or D-H:MIN:SEC)"
    for tool in sbatch squeue scancel sinfo; do
      command -v "$tool" >/dev/null ||
        bad "--backend slurm: '$tool' not found on PATH (install Debian's slurm-client, or run on the cluster's login node; docs/campaigns.md)"
    done
    parts=$(sinfo -h -o %R 2>&1) || { echo "monte_carlo.sh: --backend slurm: cannot reach the Slurm controller (sinfo: $parts)" >&2; exit 1; }
    if [ -n "$partition" ] && ! grep -qxF -- "$partition" <<<"$parts"; then
      bad "--partition '$partition': unknown partition (known: $(paste -sd, - <<<"$parts"))"
    fi ;;
  *) bad "--backend '$backend': expected local or slurm" ;;
esac

# The sweep: each --sweep COMPONENT:KEY=V1,V2,... (values are single words, no commas), the
# combinations their cartesian product, each "COMPONENT:KEY=VALUE COMPONENT:KEY=VALUE ...".
sweep_keys=() combos=("")
for s in "${sweeps[@]}"; do
  [[ "$s" =~ ^([a-z]+):([A-Za-z0-9_.]+)=(.+)$ ]] ||
    bad "--sweep '$s': expected COMPONENT:KEY=V1,V2,... (e.g. mppi:critics.velocity.max_speed=0.3,0.4)"
  comp=${BASH_REMATCH[1]} key=${BASH_REMATCH[2]} vals=${BASH_REMATCH[3]}
  case "$comp" in mppi|sim) ;;
    *) bad "--sweep '$s': component '$comp': expected mppi or sim (the components run_docking.sh passes --param words to)" ;; esac
  [[ "$vals" =~ ^[^,[:space:]]+(,[^,[:space:]]+)*$ ]] ||
    bad "--sweep '$s': expected a comma-separated list of values without spaces or empty entries"
  for k in "${sweep_keys[@]}"; do [ "$k" != "$comp:$key" ] || bad "--sweep: '$comp:$key' given twice"; done
  sweep_keys+=("$comp:$key")
  IFS=, read -r -a values <<<"$vals"
  next=()
  for c in "${combos[@]}"; do for v in "${values[@]}"; do next+=("${c:+$c }$comp:$key=$v"); done; done
  combos=("${next[@]}")
done
sweeping=0; [ ${#sweeps[@]} -eq 0 ] || sweeping=1
combo_dir() {  # a combination's folder name: mppi.KEY=VALUE+sim.KEY=VALUE, unsafe characters as _
  local c=$1 name=""
  for a in $c; do name+="${name:+__}${a/:/.}"; done
  printf '%s' "${name//[^A-Za-z0-9._=+-]/_}"
}

realism_tag=""; [ "$realism" = none ] || realism_tag="-$realism"
out=${out:-$BERTH_ROOT/runs/campaign-$profile-$disturbance$realism_tag}
if [ "$build" -eq 1 ]; then berth_install_deps; berth_build >/dev/null; fi
for b in berth_sim berth_perception berth_mppi; do
  [ -x "$BERTH_BUILD/bin/$b" ] || { echo "monte_carlo.sh: $BERTH_BUILD/bin/$b missing: build first (drop --no-build)" >&2; exit 1; }
done

# Every sweep value is checked by the component it is for, with the campaign's other options,
# before anything runs: a typo in a key or a value out of range is refused by name.
if [ "$sweeping" -eq 1 ]; then
  for s in "${sweeps[@]}"; do
    comp=${s%%:*} kv=${s#*:}; key=${kv%%=*}
    IFS=, read -r -a values <<<"${kv#*=}"
    for v in "${values[@]}"; do
      var=BERTH_MPPI_PARAMS; [ "$comp" = sim ] && var=BERTH_SIM_PARAMS
      rc=0
      log=$(env "$var=${!var:-} $key=$v" "$HERE/run_docking.sh" --no-build --check --scenario "${regions[0]}" \
        --profile "$profile" --disturbance "$disturbance" --world "$world" --realism "$realism" \
        ${sim_params:+--sim-params "$sim_params"} ${mppi_params:+--mppi-params "$mppi_params"} 2>&1) || rc=$?
      if [ "$rc" -ne 0 ]; then
        echo "$log" | grep -v "configuration ok" >&2
        bad "--sweep '$s': berth_$comp refuses $key=$v (its --check-config above)"
      fi
    done
  done
fi

# The campaign folder: its settings (what a --resume must match, and what a Slurm task reads),
# the sweep's combinations, and the job list: COMBO REGION SEED per line.
mkdir -p "$out" "$out/logs"
out=$(cd "$out" && pwd)
settings="profile=$profile disturbance=$disturbance world=$world realism=$realism sim_params=$sim_params"
settings+=" mppi_params=$mppi_params env_mppi=${BERTH_MPPI_PARAMS:-} env_sim=${BERTH_SIM_PARAMS:-} sweep=${sweeps[*]}"
if [ "$resume" -eq 1 ] && [ -f "$out/campaign.txt" ] && [ "$(cat "$out/campaign.txt")" != "$settings" ]; then
  bad "--resume: $out was made with other settings than this command's (its campaign.txt: '$(cat "$out/campaign.txt")'; now: '$settings')"
fi
echo "$settings" >"$out/campaign.txt"
{ declare -p profile disturbance world realism sim_params mppi_params net_isolation cpus
  echo "export BERTH_BUILD=$(printf %q "$BERTH_BUILD")"
  echo "export BERTH_MPPI_PARAMS=$(printf %q "${BERTH_MPPI_PARAMS:-}") BERTH_SIM_PARAMS=$(printf %q "${BERTH_SIM_PARAMS:-}")"
} >"$out/campaign.env"

all_jobs=$out/jobs.txt
: >"$all_jobs"
: >"$out/sweep.tsv"
combo_list=()
for c in "${combos[@]}"; do
  cdir=.
  if [ "$sweeping" -eq 1 ]; then
    cdir=$(combo_dir "$c")
    for other in "${combo_list[@]}"; do [ "$other" != "$cdir" ] || bad "--sweep: two combinations share the folder name '$cdir'"; done
    mkdir -p "$out/$cdir"
    sm="" ss=""
    for a in $c; do case "$a" in mppi:*) sm+="${sm:+ }${a#mppi:}" ;; sim:*) ss+="${ss:+ }${a#sim:}" ;; esac; done
    { echo "sweep_mppi=$(printf %q "$sm")"; echo "sweep_sim=$(printf %q "$ss")"; } >"$out/$cdir/params.env"
    printf '%s\t%s\n' "$cdir" "${c// /$'\t'}" >>"$out/sweep.tsv"
  fi
  combo_list+=("$cdir")
  for r in "${regions[@]}"; do
    for i in $(seq 0 $((runs - 1))); do echo "$cdir $r $((seed0 + i))" >>"$all_jobs"; done
  done
done
[ "$sweeping" -eq 1 ] || rm -f "$out/sweep.tsv"
joblist=$out/jobs-todo.txt
# An episode is done when it left a result with an outcome of its seed ("aborted": stopped by a
# signal or its peers never came up, as summarize_campaign.py counts it: no result).
episode_done() {
  local f=$out/$1/$2/seed$3/result.json
  [ -f "$f" ] && ! grep -Eq '"outcome": *"(aborted|running)"' "$f"
}
if [ "$resume" -eq 1 ]; then
  : >"$joblist"
  while read -r c r s; do episode_done "$c" "$r" "$s" || echo "$c $r $s" >>"$joblist"; done <"$all_jobs"
else
  cp "$all_jobs" "$joblist"
fi
total=$(wc -l <"$all_jobs")
todo=$(wc -l <"$joblist")

# tasks.tsv per combination: REGION SEED LOG for every episode of the campaign (summarize_campaign.py
# --tasks counts each one, and lists one that left no result with that log). set_task_logs
# JOBLIST LOG_PATTERN (the job's line index as %i) updates the rows of those jobs.
declare -A task_log=()
for c in "${combo_list[@]}"; do
  if [ "$resume" -eq 1 ] && [ -f "$out/$c/tasks.tsv" ]; then
    while IFS=$'\t' read -r r s l; do task_log["$c $r $s"]=$l; done <"$out/$c/tasks.tsv"
  fi
done
set_task_logs() {
  local list=$1 pattern=$2 i=0 c r s
  while read -r c r s; do task_log["$c $r $s"]=${pattern//%i/$i}; i=$((i + 1)); done <"$list"
  for c in "${combo_list[@]}"; do : >"$out/$c/tasks.tsv"; done
  while read -r c r s; do printf '%s\t%s\t%s\n' "$r" "$s" "${task_log["$c $r $s"]:-}" >>"$out/$c/tasks.tsv"; done <"$all_jobs"
}

what="${regions[*]} x $runs runs"
[ "$sweeping" -eq 0 ] || what+=" x ${#combos[@]} combinations of ${sweep_keys[*]}"
[ "$resume" -eq 0 ] || what+=" (--resume: $todo of $total without a result)"
berth_log "campaign: $what, profile $profile, disturbance $disturbance, realism $realism, backend $backend -> $out"

# ---- Progress: the same bar for both backends -----------------------------------------------
# progress TOTAL POLL: POLL (a function) sets p_done (episodes finished) and p_note, and
# returns non-zero once everything has ended.
progress() {
  local n=$1 poll=$2 start=$SECONDS last=-1 running=1 pct bar el eta
  p_done=0 p_note=""
  while [ "$running" -eq 1 ]; do
    "$poll" || running=0
    pct=$((100 * p_done / n)); bar=$(printf '%*s' $((pct / 2)) '' | tr ' ' '#')
    el=$((SECONDS - start)) eta=""
    [ "$p_done" -gt 0 ] && [ "$running" -eq 1 ] && eta=", ~$((el * (n - p_done) / p_done))s left"
    if [ -t 2 ]; then
      printf '\r[berth] [%-50s] %3d%% %d/%d runs, %ds%s%s   ' "$bar" "$pct" "$p_done" "$n" "$el" "$eta" "$p_note" >&2
    elif [ "$p_done" -ne "$last" ]; then
      printf '[berth] %3d%% %d/%d runs, %ds%s%s\n' "$pct" "$p_done" "$n" "$el" "$eta" "$p_note" >&2  # not a terminal: a line per run
    fi
    last=$p_done
    [ "$running" -eq 0 ] || sleep 1
  done
  [ -t 2 ] && echo >&2
  return 0
}

# ---- The local backend ----------------------------------------------------------------------
# deal_batches JOBLIST, then local_backend DONE_FILE: every job of JOBLIST (COMBO REGION SEED
# per line) on this machine in $jobs lanes. A lane runs batches: one run_docking.sh --episodes
# (one berth_sim, berth_perception and berth_mppi on a DDS domain free on this machine,
# berth_lock_domain) for up to $batch episodes of one combination back to back, each into
# $out/COMBO/REGION/seedSEED with the files a run of its own gives (EpisodeBatch.* check it byte
# for byte): start-up and discovery are paid once per batch, not per episode. A batch's
# components log into $batch_dir/NNNN/ and its launcher into NNNN.log. local_backend appends
# "COMBO REGION SEED" to DONE_FILE as each episode's result appears (one left without a result:
# when its batch ends, with the batch's exit code beside it). --batch 1: a set per episode.
deal_batches() {
  local list=$1
  batch_dir=$out/batches/run-$(date +%Y%m%d-%H%M%S)-$$
  mkdir -p "$batch_dir"
  # Each combination's jobs round robin into max(min(jobs, n), ceil(n / batch)) batches, so every
  # lane has work and the long episodes (behind) spread over the lanes.
  awk -v jobs="$jobs" -v size="$batch" -v dir="$batch_dir" -v out="$out" '
    { c = $1; if (!(c in n)) order[++nc] = c; line[c, n[c]++] = $2 " " $3 }
    END {
      k = 0
      for (o = 1; o <= nc; o++) {
        c = order[o]; m = n[c]; nb = int((m + size - 1) / size)
        if (nb < jobs) nb = (m < jobs ? m : jobs)
        base = (c == "." ? out : out "/" c)
        for (i = 0; i < m; i++) {
          split(line[c, i], w, " "); f = sprintf("%s/%04d.txt", dir, k + i % nb)
          print w[1], w[2], base "/" w[1] "/seed" w[2] >> f; close(f)
        }
        for (b = 0; b < nb; b++) printf "%s %s/%04d.txt\n", c, dir, k + b >> (dir "/index")
        k += nb
      }
    }' "$list"
}
# Runs in the foreground (run_local starts it in the background and shows the progress).
local_backend() {
  local donefile=$1
  local_batch() {
    local combo=$1 file=$2 r s d pid
    declare -A seen=()
    while read -r r s d; do rm -rf "$d"; done <"$file"  # before the polling below: no stale result counts
    campaign_batch "$combo" "$file" >"${file%.txt}.log" 2>&1 &
    pid=$!
    trap 'kill -TERM $pid 2>/dev/null; wait $pid; exit 143' TERM INT
    while kill -0 "$pid" 2>/dev/null; do
      while read -r r s d; do
        if [ -z "${seen[$d]:-}" ] && [ -f "$d/result.json" ]; then seen[$d]=1; echo "$combo $r $s" >>"$donefile"; fi
      done <"$file"
      sleep 0.5
    done
    wait "$pid" || true
    while read -r r s d; do
      [ -n "${seen[$d]:-}" ] || echo "$combo $r $s" >>"$donefile"
    done <"$file"
  }
  export -f local_batch campaign_batch
  # threads=1: the lanes fill the cores, a second rollout thread per controller would only contend.
  export HERE out donefile profile disturbance world realism sim_params mppi_params threads=1
  xargs -P "$jobs" -L 1 bash -c 'local_batch "$0" "$1"' <"$batch_dir/index"
}

run_local() {
  local c f r s d
  deal_batches "$joblist"
  # An episode's log: its batch's simulator log (its episode lines carry REGION seed SEED).
  while read -r c f; do
    while read -r r s d; do task_log["$c $r $s"]=${f%.txt}/sim.log; done <"$f"
  done <"$batch_dir/index"
  set_task_logs /dev/null ""
  : >"$out/done.txt"
  local_backend "$out/done.txt" &
  lpid=$!
  trap 'echo "[berth] interrupted: stopping the local episodes" >&2; berth_kill_tree $lpid; exit 130' INT TERM
  poll_local() { p_done=$(wc -l <"$out/done.txt"); kill -0 "$lpid" 2>/dev/null; }
  progress "$todo" poll_local
  wait "$lpid" || true
  trap - INT TERM
}

# ---- The Slurm backend ----------------------------------------------------------------------
# run_slurm: one job array of the jobs in $joblist (task i = line i+1), written as
# DIR/slurm/array-STAMP.sh (+ .jobs) and submitted with sbatch; the progress from squeue (tasks
# still pending or running); returns when none is left. Ctrl-C cancels the array.
run_slurm() {
  local stamp script jobs_file err jobid spec max_array ntasks c f r s d i batch_note=""
  [ "$batch" -eq 1 ] || batch_note=", up to $batch episodes each"
  stamp=$(date +%Y%m%d-%H%M%S)-$$
  mkdir -p "$out/slurm"
  jobs_file=$out/slurm/array-$stamp.jobs
  script=$out/slurm/array-$stamp.sh
  if [ "$batch" -gt 1 ]; then
    # --batch N: a task per batch (COMBO FILE per line), dealt as the local backend's lanes with
    # --max-parallel M as the lanes (M batches at least, so every slot has work).
    jobs=${max_parallel:-1}
    deal_batches "$joblist"
    cp "$batch_dir/index" "$jobs_file"
    while read -r c f; do while read -r r s d; do rm -rf "$d"; done <"$f"; done <"$jobs_file"  # no stale results
  else
    cp "$joblist" "$jobs_file"
  fi
  ntasks=$(wc -l <"$jobs_file")
  max_array=$(scontrol show config 2>/dev/null | sed -n 's/^MaxArraySize *= *\([0-9]*\).*/\1/p')
  if [ -n "$max_array" ] && [ "$ntasks" -gt "$max_array" ]; then
    echo "monte_carlo.sh: $ntasks array tasks exceed the cluster's MaxArraySize ($max_array): fewer --runs or sweep values per campaign, or a larger --batch" >&2
    exit 2
  fi
  spec="0-$((ntasks - 1))${max_parallel:+%$max_parallel}"
  cat >"$script" <<EOF
#!/usr/bin/env bash
# Berth campaign $out: one docking episode (or, with --batch N, a batch of up to N episodes
# back to back) per array task (task i runs line i+1 of $(basename "$jobs_file")), its three
# processes together in this one task on one node, on a DDS domain free on that node. Written and submitted by monte_carlo.sh --backend slurm, as:
#   sbatch --array=$spec --nodes=1 --ntasks=1 --cpus-per-task=$cpus${partition:+ --partition=$partition}${time_limit:+ --time=$time_limit} ...
exec bash $(printf %q "$HERE/monte_carlo.sh") --task $(printf %q "$jobs_file")
EOF
  local args=(--parsable --job-name=berth-campaign --array="$spec" --nodes=1 --ntasks=1 --cpus-per-task="$cpus"
              --output="$out/logs/slurm-%A_%a.log" --chdir="$out" --export=ALL)
  [ -z "$partition" ] || args+=(--partition="$partition")
  [ -z "$time_limit" ] || args+=(--time="$time_limit")
  err=$out/slurm/array-$stamp.sbatch.err
  if ! jobid=$(sbatch "${args[@]}" "$script" 2>"$err"); then
    echo "monte_carlo.sh: sbatch refused the job array: $(cat "$err")" >&2
    grep -qi "partition" "$err" && exit 2
    exit 1
  fi
  jobid=${jobid%%;*}
  [[ "$jobid" =~ ^[0-9]+$ ]] || { echo "monte_carlo.sh: sbatch gave no job id ('$jobid')" >&2; exit 1; }
  echo "$jobid" >>"$out/slurm/jobs.txt"
  berth_log "submitted job array $jobid ($ntasks tasks${batch_note}${max_parallel:+, at most $max_parallel at once}${partition:+, partition $partition}${time_limit:+, time $time_limit}): $script; logs $out/logs/slurm-${jobid}_*.log"
  if [ "$batch" -gt 1 ]; then
    i=0
    while read -r c f; do
      while read -r r s d; do task_log["$c $r $s"]=$out/logs/slurm-${jobid}_$i.log; done <"$f"
      i=$((i + 1))
    done <"$jobs_file"
    set_task_logs /dev/null ""
  else
    set_task_logs "$joblist" "$out/logs/slurm-${jobid}_%i.log"
  fi
  ep_dirs=()
  if [ "$batch" -gt 1 ]; then while read -r c f; do while read -r r s d; do ep_dirs+=("$d"); done <"$f"; done <"$jobs_file"; fi
  trap 'echo "[berth] interrupted: cancelling job array $jobid" >&2; scancel "$jobid" 2>/dev/null; exit 130' INT TERM
  squeue_failures=0
  poll_slurm() {
    local q rc=0 pend run
    q=$(squeue -h -r -j "$jobid" -o %T 2>&1) || rc=$?
    if [ "$rc" -ne 0 ]; then
      if grep -qi "invalid job id" <<<"$q"; then p_done=$todo; p_note=""; return 1; fi   # gone from the queue
      squeue_failures=$((squeue_failures + 1))
      if [ "$squeue_failures" -ge 120 ]; then
        echo "monte_carlo.sh: squeue failed for 2 minutes ($q); job array $jobid may still run: come back with --resume" >&2
        exit 1
      fi
      return 0
    fi
    squeue_failures=0
    q=$(grep -v '^$' <<<"$q" || true)
    local left; left=$(grep -c . <<<"$q" || true)
    pend=$(grep -c '^PENDING' <<<"$q" || true)
    run=$((left - pend))
    if [ "$batch" -gt 1 ]; then
      p_done=0
      for d in "${ep_dirs[@]}"; do [ ! -f "$d/result.json" ] || p_done=$((p_done + 1)); done
      [ "$left" -gt 0 ] || p_done=$todo
    else
      p_done=$((todo - left))
    fi
    p_note=" ($run running, $pend pending)"
    [ "$left" -gt 0 ]
  }
  progress "$todo" poll_slurm
  trap - INT TERM
}

if [ "$todo" -eq 0 ]; then
  berth_log "nothing to run: every episode of $out has a result"
  set_task_logs /dev/null ""
elif [ "$backend" = local ]; then
  run_local
else
  run_slurm
fi

# ---- The summaries --------------------------------------------------------------------------
for c in "${combo_list[@]}"; do
  q=(); [ "$sweeping" -eq 0 ] || q=(--quiet)
  "$BERTH_PYTHON" "$HERE/summarize_campaign.py" "$out/$c" --tasks "$out/$c/tasks.tsv" --profile "$profile" \
    --disturbance "$disturbance" --realism "$realism" "${q[@]}"
done
if [ "$sweeping" -eq 1 ]; then
  "$BERTH_PYTHON" "$HERE/summarize_campaign.py" "$out" --sweep "$out/sweep.tsv" --profile "$profile" \
    --disturbance "$disturbance" --realism "$realism"
fi
missing=$("$BERTH_PYTHON" - "$out" "${combo_list[@]}" <<'PY'
import json, os, sys
n = 0
for c in sys.argv[2:]:
    s = json.load(open(os.path.join(sys.argv[1], c, "summary.json")))
    for region in s["regions"].values():
        for m in region["not_run"]:
            n += 1
            print(f"monte_carlo.sh: no result: {os.path.normpath(os.path.join(c, m['region']))} seed {m['seed']}: "
                  f"{m['reason']}; log: {m['log']}", file=sys.stderr)
print(n)
PY
)
if [ "$missing" -gt 0 ]; then
  echo "monte_carlo.sh: $missing of $total episodes left no result (counted as failures in the summary); rerun them with --resume" >&2
  exit 1
fi
