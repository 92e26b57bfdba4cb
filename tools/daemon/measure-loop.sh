#!/usr/bin/env bash
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# Measures stewartd on the virtual rig at 500 Hz: CPU use, RSS, loop lateness p50/p99/max and overruns,
# while the platform moves back and forth; then runs cyclictest (rt-tests) with the same 2 ms period
# and scheduling for comparison. Prints a Markdown table (docs/daemon.md quotes it).
#   tools/daemon/measure-loop.sh [--build-dir build] [--seconds 30] [--modes "other fifo"]
# Mode "other" is the virtual config as shipped (SCHED_OTHER); "fifo" sets SCHED_FIFO 80 + mlockall
# (needs root or LimitRTPRIO / RLIMIT_MEMLOCK; the daemon warns and falls back otherwise).
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
build=$root/build
seconds=30
modes="other fifo"
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build=$(cd "$2" && pwd); shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --modes) modes=$2; shift 2 ;;
    *) echo "usage: $0 [--build-dir DIR] [--seconds N] [--modes \"other fifo\"]" >&2; exit 2 ;;
  esac
done
stewartd=$build/src/daemon/stewartd
stewartctl=$build/tools/stewartctl/stewartctl
[ -x "$stewartd" ] && [ -x "$stewartctl" ] || { echo "build stewartd and stewartctl in $build first" >&2; exit 2; }
command -v cyclictest >/dev/null || { echo "cyclictest missing: apt-get install rt-tests" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
tick=$(getconf CLK_TCK)
results=()

cpu_ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }

for mode in $modes; do
  config=$work/stewartd-$mode.yaml
  prio=0; lock=false
  [ "$mode" = fifo ] && { prio=80; lock=true; }
  sed -e "s|^rig: rigs/paper-rig.yaml|rig: $root/config/rigs/paper-rig.yaml|" \
      -e "s|fifo_priority: 0 .*|fifo_priority: $prio|" -e "s|lock_memory: false|lock_memory: $lock|" \
      config/stewartd-virtual.yaml >"$config"
  socket=$work/$mode.sock
  "$stewartd" --config "$config" --socket "$socket" >"$work/$mode.log" 2>&1 &
  pid=$!
  for _ in $(seq 1 600); do "$stewartctl" -s "$socket" hello >/dev/null 2>&1 && break; sleep 0.1; done
  "$stewartctl" -s "$socket" enable >/dev/null
  # Keep the planner busy: moves back and forth for the whole window.
  ( while kill -0 "$pid" 2>/dev/null; do
      "$stewartctl" -s "$socket" move 0.06 0.04 1.62 2 -2 3 --deg --duration 1.5 --wait >/dev/null 2>&1 || break
      "$stewartctl" -s "$socket" move -0.06 -0.04 1.54 -2 2 -3 --deg --duration 1.5 --wait >/dev/null 2>&1 || break
    done ) &
  mover=$!
  sleep 2
  t0=$(cpu_ticks "$pid"); s0=$(date +%s.%N)
  sleep "$seconds"
  t1=$(cpu_ticks "$pid"); s1=$(date +%s.%N)
  rss=$(awk '/VmRSS/ {print $2}' "/proc/$pid/status")
  hwm=$(awk '/VmHWM/ {print $2}' "/proc/$pid/status")
  status=$("$stewartctl" -s "$socket" --json status)
  kill -TERM "$pid"; wait "$pid" || true
  kill "$mover" 2>/dev/null || true; wait "$mover" 2>/dev/null || true
  results+=("$(/usr/bin/python3 - "$mode" "$t0" "$t1" "$s0" "$s1" "$tick" "$rss" "$hwm" "$status" <<'PY'
import json, sys
mode, t0, t1, s0, s1, tick, rss, hwm, status = sys.argv[1:]
st = json.loads(status)["status"]
loop = st["loop"]
cpu = (float(t1) - float(t0)) / float(tick) / (float(s1) - float(s0)) * 100
rt = "SCHED_FIFO 80 + mlockall" if st["realtime"]["sched_fifo"] else "SCHED_OTHER"
l = loop["lateness_ms"]; c = loop["compute_ms"]
print(f"| stewartd ({rt}) | {cpu:.1f} % | {int(rss)/1024:.1f} MiB (peak {int(hwm)/1024:.1f}) | "
      f"{l['p50']*1000:.0f} / {l['p99']*1000:.0f} / {l['max']*1000:.0f} us | {loop['overruns']} of {loop['cycles']} | "
      f"{c['p50']*1000:.0f} / {c['p99']*1000:.0f} / {c['max']*1000:.0f} us |")
PY
)")
  # cyclictest with the same period and scheduling, for the same time (--laptop: leaves
  # /dev/cpu_dma_latency alone, as stewartd does).
  loops=$((seconds * 500))
  args=(-t1 -i 2000 -l "$loops" -q -h 20000 --laptop)
  [ "$mode" = fifo ] && args+=(-p 80 -m)
  cyclictest "${args[@]}" >"$work/cyclictest-$mode.txt" 2>&1 || true
  results+=("$(/usr/bin/python3 - "$mode" "$work/cyclictest-$mode.txt" <<'PY'
import sys
mode, path = sys.argv[1:]
hist, mx, overflows = {}, 0, 0
for line in open(path):
    if line.startswith("# Max Latencies"):
        mx = int(line.split(":")[1].split()[0])
    elif line.startswith("# Histogram Overflows"):
        overflows = int(line.split(":")[1].split()[0])
    elif line[:1].isdigit():
        us, n = line.split()[:2]
        hist[int(us)] = int(n)
total = sum(hist.values()) + overflows
def q(p):
    need, seen = p * total, 0
    for us in sorted(hist):
        seen += hist[us]
        if seen >= need:
            return us
    return mx
rt = "SCHED_FIFO 80 + mlockall" if mode == "fifo" else "SCHED_OTHER"
print(f"| cyclictest -i 2000 ({rt}) | | | {q(0.5)} / {q(0.99)} / {mx} us | {overflows} over 20 ms | |")
PY
)")
done

echo
echo "Measured $(date -u +%Y-%m-%d) on $(nproc) CPUs ($(uname -r)), ${seconds} s per run, platform moving:"
echo
echo "| what | CPU | RSS | lateness p50 / p99 / max | overruns | compute p50 / p99 / max |"
echo "|---|---|---|---|---|---|"
printf '%s\n' "${results[@]}"
