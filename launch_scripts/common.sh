# Sourced by the launch scripts: installs what is missing from Debian's archive, then builds.
# Works as root or with sudo on a fresh Debian 12.
set -euo pipefail

BERTH_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BERTH_BUILD=${BERTH_BUILD:-$BERTH_ROOT/build}
BERTH_JOBS=${BERTH_JOBS:-$(nproc 2>/dev/null || echo 2)}

BERTH_PACKAGES=(
  build-essential cmake make g++ pkg-config git ca-certificates
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools default-jre-headless
  libeigen3-dev libpcl-dev libceres-dev libyaml-cpp-dev
  libgtest-dev libgmock-dev libbenchmark-dev libsqlite3-dev libzstd-dev libboost-dev cyclonedds-dev cyclonedds-tools
  python3 python3-matplotlib python3-numpy
  clang libclang-rt-14-dev llvm openssl iproute2
  slurmctld slurmd slurm-client munge
)

berth_log() { echo "[berth] $*" >&2; }

# The world file for --world NAME|FILE (docs/worlds.md): NAME is config/worlds/NAME.yaml. Prints
# its absolute path; returns 1 (and prints nothing) when there is no such file.
berth_world_file() {
  local w=$1 f
  if [[ "$w" =~ ^[A-Za-z0-9_-]+$ ]]; then f="${BERTH_CONFIG_DIR:-$BERTH_ROOT/config}/worlds/$w.yaml"; else f=$w; fi
  [ -f "$f" ] || return 1
  echo "$(cd "$(dirname "$f")" && pwd)/$(basename "$f")"
}
# The worlds shipped in config/worlds, for error messages: "paper, clutter, marina".
berth_world_names() { (cd "$BERTH_ROOT/config/worlds" && ls -- *.yaml | sed 's/\.yaml$//' | paste -sd, - | sed 's/,/, /g'); }

berth_sudo() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; elif command -v sudo >/dev/null; then sudo "$@"; else
    berth_log "need root or sudo to run: $*"; exit 1; fi
}

berth_install_deps() {
  local missing=()
  for p in "${BERTH_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  # Node.js for the tests only (tests/ros2/mcap_check.mjs reads the recorded MCAP files with
  # Foxglove's npm reader). Only when there is no node at all: Debian's nodejs + npm conflict
  # with the nodesource packaging, whose nodejs ships npm itself.
  command -v node >/dev/null || missing+=(nodejs npm)
  if [ ${#missing[@]} -eq 0 ]; then return 0; fi
  if ! command -v apt-get >/dev/null; then
    berth_log "missing packages (${missing[*]}) and no apt-get: install them by hand"; exit 1
  fi
  berth_log "installing ${#missing[@]} missing Debian packages: ${missing[*]}"
  berth_sudo env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  berth_sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

berth_build() {
  local extra=("$@")
  berth_log "building in $BERTH_BUILD (-j$BERTH_JOBS)"
  cmake -S "$BERTH_ROOT" -B "$BERTH_BUILD" -DCMAKE_BUILD_TYPE=Release "${extra[@]}" >/dev/null
  cmake --build "$BERTH_BUILD" -j "$BERTH_JOBS"
}

# A private DDS domain for a launch script's run: prints the first free one of 1..99 and keeps it
# held by a lock file on file descriptor BERTH_DOMAIN_FD for as long as the script runs (call it
# as `berth_lock_domain NAME` in the script's shell, not in a $(...) subshell: the lock must stay).
berth_lock_domain() {
  # The free domain released longest ago (a lock file's mtime: its last lease or release), so a
  # domain a run has just left, with whatever of it may still be on the wire, is not the next
  # run's. berth_cleanup touches it again on the way out.
  local d
  BERTH_DOMAIN="" BERTH_DOMAIN_LOCK=""
  local order
  order=$( { seq 1 99 | sed 's/^/0 /'
             # (no lock file yet on a fresh machine: stat fails, which pipefail must not take for an error)
             { stat -c '%.9Y %n' /tmp/berth-run-domain-*.lock 2>/dev/null || true; } |
               sed -n 's|^\([0-9.]*\) /tmp/berth-run-domain-\([0-9]*\)\.lock$|\1 \2|p'; } |
           sort -k2,2n -k1,1gr | sort -s -u -k2,2n | sort -k1,1g -k2,2n | cut -d' ' -f2)
  for d in $order; do
    [ "$d" -ge 1 ] && [ "$d" -le 99 ] || continue
    exec {BERTH_DOMAIN_FD}>>"/tmp/berth-run-domain-$d.lock"
    if flock -n "$BERTH_DOMAIN_FD"; then
      BERTH_DOMAIN=$d BERTH_DOMAIN_LOCK=/tmp/berth-run-domain-$d.lock
      touch "$BERTH_DOMAIN_LOCK" 2>/dev/null || true
      return 0
    fi
    exec {BERTH_DOMAIN_FD}>&-
  done
  echo "$1: no free DDS domain in 1..99" >&2
  exit 1
}

# The processes a launch script started (append each pid to BERTH_PIDS); berth_stop_all stops
# them: SIGTERM, up to 3 s for them to exit (looked at every 20 ms: a component's DDS teardown
# takes 0.1-0.2 s, and each episode of a campaign run one by one waits for it), then SIGKILL,
# and reaps them.
BERTH_PIDS=()
berth_stop_all() {
  local p alive
  for p in "${BERTH_PIDS[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for _ in $(seq 1 150); do
    alive=0
    for p in "${BERTH_PIDS[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ "$alive" -eq 0 ] && break
    sleep 0.02
  done
  for p in "${BERTH_PIDS[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  BERTH_PIDS=()
}

# berth_kill_tree PID: SIGTERM to PID and every descendant at once (listed first, so a parent
# such as xargs cannot start a new child from one it lost), then up to 3 s for them to exit and
# SIGKILL for what is left. `kill PID` alone leaves the grandchildren running.
berth_tree_of() {
  local c
  echo "$1"
  for c in $(pgrep -P "$1" 2>/dev/null); do berth_tree_of "$c"; done
}
berth_kill_tree() {
  local pids p alive
  pids=$(berth_tree_of "$1")
  # shellcheck disable=SC2086
  kill -TERM $pids 2>/dev/null || true
  for _ in $(seq 1 30); do
    alive=0
    for p in $pids; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ "$alive" -eq 0 ] && return 0
    sleep 0.1
  done
  # shellcheck disable=SC2086
  kill -KILL $pids 2>/dev/null || true
}

# The launch scripts' process handling, set up once the output folder exists: on exit, interrupt
# or termination every started process is stopped; berth_launch NAME CMD... starts one in the
# background with its log kept whole in $out/NAME.log (and, unless $quiet is 1, prefixed with
# [NAME] on the terminal). Uses the caller's $out and $quiet.
berth_cleanup() {
  trap - EXIT INT TERM
  berth_stop_all
  [ -z "${BERTH_DOMAIN_LOCK:-}" ] || touch "$BERTH_DOMAIN_LOCK" 2>/dev/null || true  # released now
}
berth_trap_cleanup() {
  trap berth_cleanup EXIT
  trap 'echo "[berth] interrupted" >&2; exit 130' INT TERM
}
berth_launch() {
  local name=$1; shift
  if [ "${quiet:-0}" -eq 1 ]; then
    "$@" >"$out/$name.log" 2>&1 &
  else
    "$@" > >(tee "$out/$name.log" | sed -u "s/^/[$name] /") 2>&1 &
  fi
  BERTH_PIDS+=($!)
}

# Debian's matplotlib lives under /usr/bin/python3, not a python3 earlier on PATH.
BERTH_PYTHON=/usr/bin/python3
