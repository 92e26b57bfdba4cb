#!/usr/bin/env bash
# The README's main command: builds stewartd and stewartctl, starts the daemon on the virtual rig (the
# paper's platform, six simulated CiA 402 drives behind the CANopen master), drives a demo through
# stewartctl (enable, three moves, a 6 s pose stream, home), records the run, writes a PNG plot,
# prints a summary and shuts the daemon down with SIGTERM (stop on the path, disable, exit 0).
#   tools/run-demo.sh            outputs in build/demo/ (STEWART_BUILD_DIR, STEWART_DEMO_DIR override)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
tools/install-deps.sh

build=${STEWART_BUILD_DIR:-$root/build}
out=${STEWART_DEMO_DIR:-$build/demo}
mkdir -p "$out"
out=$(cd "$out" && pwd)
echo "==== building stewartd and stewartctl ($build)"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j "$(nproc)" --target stewartd stewartctl >/dev/null

socket=$out/stewartd.sock
log=$out/stewartd.log
ctl() { "$build/tools/stewartctl/stewartctl" --socket "$socket" "$@"; }

echo "==== starting stewartd on the virtual rig (log: $log)"
"$build/src/daemon/stewartd" --config config/stewartd-virtual.yaml --socket "$socket" >"$log" 2>&1 &
daemon=$!
cleanup() { if kill -0 "$daemon" 2>/dev/null; then kill -KILL "$daemon"; fi; }
trap cleanup EXIT
for _ in $(seq 1 600); do
  ctl hello >/dev/null 2>&1 && break
  kill -0 "$daemon" 2>/dev/null || { cat "$log"; echo "stewartd exited during start-up" >&2; exit 1; }
  sleep 0.1
done
ctl hello

echo "==== demo"
ctl enable
ctl record start "$out/run.csv"
echo "-- move: surge 8 cm, heave +5 cm, yaw 4 deg in 2 s"
ctl move 0.08 0 1.63 0 0 4 --deg --duration 2 --wait
echo "-- move: sway -6 cm, heave -8 cm, roll 3 deg, as fast as the limits allow"
ctl move 0 -0.06 1.50 3 0 0 --deg --wait
echo "-- move: retarget while moving (the second move blends from the first)"
ctl move 0.05 0.05 1.60 0 -3 0 --deg --duration 3 >/dev/null
sleep 0.8
ctl move -0.04 0.02 1.58 0 2 -2 --deg --wait
ctl home --wait
echo "-- stream: 6 s of heave and roll at 100 Hz from the neutral pose, sent at its own pace"
/usr/bin/python3 - "$out/stream.csv" <<'PY'
import math, sys
with open(sys.argv[1], "w") as f:
    f.write("# t x y z roll pitch yaw (m, deg)\n")
    for k in range(601):
        t = k * 0.01
        ramp = min(1.0, t / 1.5) * min(1.0, (6.0 - t) / 1.5)   # start and end at rest at neutral
        ramp = ramp * ramp * (3 - 2 * ramp)
        z = 1.58 + 0.03 * ramp * math.sin(2 * math.pi * 0.5 * t)
        roll = 2.0 * ramp * math.sin(2 * math.pi * 0.4 * t)
        f.write(f"{t:.3f} 0 0 {z:.6f} {roll:.5f} 0 0\n")
PY
ctl stream "$out/stream.csv" --deg
sleep 0.5
ctl home --wait
ctl record stop
echo "==== status"
ctl status

echo "==== SIGTERM"
kill -TERM "$daemon"
rc=0
wait "$daemon" || rc=$?
trap - EXIT
tail -n 3 "$log"
[ "$rc" -eq 0 ] || { echo "stewartd exited with $rc" >&2; exit 1; }

echo "==== summary"
/usr/bin/python3 tools/daemon/plot_run.py "$out/run.csv" "$out/run.png"
grep -h "loop:" "$log" | tail -n 1 | sed 's/^.*loop: /loop            /'
echo "daemon exit     $rc (clean shutdown)"
