#!/usr/bin/env bash
# A long run, watched: coopmanip run on the default scenario (friction grasp, an hour of sim time at 5x real
# time) with its live page served and a client connecting and dropping it every 2 s, publishing to a Redis
# server that is restarted ten times; then the weld grasp headless, on its own. Each run must end cleanly (exit
# 0, no safety event), with one log row per cycle, resident memory flat after the first minute, and the tracking
# and tension figures of its last stretch equal to its first stretch's within noise. Figures:
# docs/reliability.md.
#
#   scripts/soak.sh [--short] [--duration S] [BUILD_DIR]     (default: build)
#     --short: 200 s (friction, paced) and 60 s (weld, headless) of sim time, 3 Redis restarts; --duration: sim
#     time of each run.
#
# Needs redis-server and python3 (both installed by scripts/setup.sh). Leaves its runs in $SOAK_DIR
# (default: a fresh temporary folder, removed at the end unless SOAK_KEEP=1).
set -euo pipefail
cd "$(dirname "$0")/.."
short=0 duration_set=""
while [[ "${1:-}" == --* ]]; do
  case "$1" in
    --short) short=1; shift ;;
    --duration) duration_set="$2"; shift 2 ;;
    *) echo "soak: unknown option $1 (expected --short, --duration S)" >&2; exit 2 ;;
  esac
done
build="${1:-build}"
bin="$build/bin/coopmanip"
[[ -x "$bin" ]] || { echo "soak: no $bin (build first: scripts/setup.sh)" >&2; exit 2; }

# The paced run goes at 5x real time (the page's normal use is real time), so that its hour of sim time takes
# 12 minutes of wall, every one of them with the page client and the Redis restarts going on.
# --short: the same runs, 200 s of the friction grasp paced and 60 s of the weld grasp headless.
# The page keeps 120 s of sim time of history: memory is flat once that is full (24 s of wall at 5x).
if (( short )); then
  paced=(friction 200 30) headless=(weld 60 10) restarts=3 churn_s=30
else
  paced=(friction 3600 600) headless=(weld 3600 600) restarts=10 churn_s=660
fi
settle=$(( short ? 30 : 60 ))
if [[ -n "$duration_set" ]]; then
  paced[1]=$duration_set headless[1]=$duration_set
  paced[2]=$(python3 -c "print(min(${paced[2]}, max(($duration_set - 2) / 3, 1)))") headless[2]=${paced[2]}
fi
dir="${SOAK_DIR:-$(mktemp -d /tmp/coopmanip_soak.XXXXXX)}"
mkdir -p "$dir"
cleanup() {
  [[ -n "${redis_pid:-}" ]] && kill "$redis_pid" 2>/dev/null || true
  [[ -n "${client_pid:-}" ]] && kill "$client_pid" 2>/dev/null || true
  [[ -n "${run_pid:-}" ]] && kill "$run_pid" 2>/dev/null || true
  if [[ "${SOAK_KEEP:-0}" != 1 && -z "${SOAK_DIR:-}" ]]; then rm -rf "$dir"; fi
}
trap cleanup EXIT

free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }

start_redis() {
  redis-server --port "$redis_port" --bind 127.0.0.1 --save '' --appendonly no >"$dir/redis.log" 2>&1 &
  redis_pid=$!
  for _ in $(seq 50); do redis-cli -p "$redis_port" ping >/dev/null 2>&1 && return; sleep 0.1; done
  echo "soak: redis-server did not start" >&2; exit 1
}

# Samples the run's resident memory (kB) every second until it ends: "wall_s rss_kB" lines.
watch_rss() {
  local pid=$1 out=$2 t0
  t0=$(date +%s.%N)
  while kill -0 "$pid" 2>/dev/null; do
    rss=$(awk '/^VmRSS/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
    [[ -n "$rss" ]] && echo "$(python3 -c "print(round($(date +%s.%N) - $t0, 1))") $rss" >>"$out"
    sleep 1
  done
}

# One run: $1 name, then the run's own arguments. Sets run_pid while it runs; fails on a bad end.
soak_run() {
  local name=$1 duration=$2 window=$3; shift 3
  local out="$dir/$name"
  rm -rf "$out"
  : >"$dir/$name.rss"  # a SOAK_DIR used before keeps its files: this run's samples only
  "$bin" run --duration "$duration" --out "$out" "$@" >"$dir/$name.out" 2>"$dir/$name.err" &
  run_pid=$!
  watch_rss "$run_pid" "$dir/$name.rss" &
  local watch_pid=$!
  if [[ "$name" == paced ]]; then
    churn
    # A run with its page keeps the page up when it is done, until Ctrl-C.
    while kill -0 "$run_pid" 2>/dev/null && ! grep -q '^finished;' "$dir/$name.out"; do sleep 1; done
    kill -INT "$run_pid" 2>/dev/null || true
  fi
  local rc=0
  wait "$run_pid" || rc=$?
  wait "$watch_pid" || true
  run_pid=
  if (( rc != 0 )); then
    echo "soak: $name run ended with exit status $rc: $(grep -m1 'safety:' "$dir/$name.out" || tail -1 "$dir/$name.err")"
    failed=1
  fi
  check "$name" "$duration" "$window"
}

# While the paced run goes: a page client that connects, reads a frame and drops the connection every 2 s,
# and the Redis server killed and started again, evenly over churn_s seconds of wall time.
churn() {
  local url=""
  for _ in $(seq 100); do
    url=$(sed -n 's/^Serving on \(http[^ ]*\)$/\1/p' "$dir/paced.out" | head -1)
    [[ -n "$url" ]] && break
    sleep 0.1
  done
  [[ -n "$url" ]] || { echo "soak: the run did not serve its page" >&2; exit 1; }
  : >"$dir/churn.log"
  python3 scripts/soak_page_client.py "$url" "$churn_s" >"$dir/page_client.log" 2>&1 &
  client_pid=$!
  local every=$(( churn_s / (restarts + 1) ))
  for k in $(seq "$restarts"); do
    sleep "$every"
    kill -0 "$run_pid" 2>/dev/null || break
    kill "$redis_pid"; wait "$redis_pid" 2>/dev/null || true
    sleep 1
    start_redis
    echo "redis restarted ($k)" >>"$dir/churn.log"
  done
  wait "$client_pid" || { echo "soak: the page client failed:" >&2; tail -3 "$dir/page_client.log" >&2; exit 1; }
  client_pid=
}

# The run's figures: rows, events, memory, first and last stretch.
# A failed check is reported and the soak goes on to its other run; the soak fails at the end.
failed=0
check() {
  local name=$1 duration=$2 window=$3 out="$dir/$1"
  python3 scripts/soak_check.py "$out" "$dir/$name.rss" --duration "$duration" --window "$window" \
    --settle "$settle" --name "$name" 2>&1 | tee -a "$dir/figures.txt" || failed=1
}

redis_port=$(free_port)
start_redis
echo "soak: ${paced[1]} s of sim time paced (${paced[0]}), ${headless[1]} s headless (${headless[0]}); runs in $dir"
soak_run paced "${paced[1]}" "${paced[2]}" --slowdown 0.2 --port 0 --redis "127.0.0.1:$redis_port" \
  --set "grasp.type=${paced[0]}"
grep -c . "$dir/churn.log" | sed "s/^/soak: redis restarts during the paced run: /"
tail -1 "$dir/page_client.log" | sed 's/^/soak: /'
soak_run headless "${headless[1]}" "${headless[2]}" --headless --set "grasp.type=${headless[0]}"
if (( failed )); then echo "soak: FAILED (figures above; runs in $dir)"; exit 1; fi
echo "soak: passed"
