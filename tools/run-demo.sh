#!/usr/bin/env bash
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# The README's main command: builds stewartd and stewartctl, starts the daemon on the virtual rig (the
# paper's platform, six simulated CiA 402 drives behind the CANopen master), drives a demo through
# stewartctl (enable, three moves, a 6 s pose stream, home), ends with 4 s of motion-software input over
# UDP (stewart-udp-send: 16-bit axis string at 200 Hz with jitter, loss and reordering), records the run,
# writes a PNG plot, prints a summary and shuts the daemon down with SIGTERM (stop on the path, disable,
# exit 0). Then the same moves on the jerk-limited virtual rig (config/rigs/paper-rig-jerk.yaml,
# limits.jerk 5 m/s^3): a second daemon, the same moves and the same 6 s path-mode pose stream
# (jerk-limited too), its own recording and plot with the jerk panel against the limit, SIGTERM.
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
cmake --build "$build" -j "$(nproc)" --target stewartd stewartctl stewart-udp-send >/dev/null

socket=$out/stewartd.sock
log=$out/stewartd.log
ctl() { "$build/tools/stewartctl/stewartctl" --socket "$socket" "$@"; }

# The virtual config with its UDP input switched on, on a free loopback port.
config=$out/stewartd-demo.yaml
/usr/bin/python3 - "$root" "$config" <<'PY'
import socket, sys
root, path = sys.argv[1], sys.argv[2]
text = open(f"{root}/config/stewartd-virtual.yaml").read()
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.bind(("127.0.0.1", 0))
port = s.getsockname()[1]
s.close()
text = text.replace("rig: rigs/", f"rig: {root}/config/rigs/", 1)
text = text.replace("    enabled: false ", "    enabled: true  ", 1).replace("    port: 4123", f"    port: {port}", 1)
open(path, "w").write(text)
PY

# start_daemon CONFIG: stewartd on $socket (stderr to $log) in the background, until it answers hello.
start_daemon() {
  echo "==== starting stewartd ($1, log: $log)"
  "$build/src/daemon/stewartd" --config "$1" --socket "$socket" >"$log" 2>&1 &
  daemon=$!
  trap cleanup EXIT
  for _ in $(seq 1 600); do
    ctl hello >/dev/null 2>&1 && break
    kill -0 "$daemon" 2>/dev/null || { cat "$log"; echo "stewartd exited during start-up" >&2; exit 1; }
    sleep 0.1
  done
  ctl hello
}
cleanup() { if kill -0 "$daemon" 2>/dev/null; then kill -KILL "$daemon"; fi; }
# stop_daemon: SIGTERM (stop on the path, disable, exit 0); fails unless it exits 0.
stop_daemon() {
  echo "==== SIGTERM"
  kill -TERM "$daemon"
  rc=0
  wait "$daemon" || rc=$?
  trap - EXIT
  tail -n 3 "$log"
  [ "$rc" -eq 0 ] || { echo "stewartd exited with $rc" >&2; exit 1; }
}
# The three moves and home (the retarget blends on both rigs: a cubic on the second-order one, a
# quintic from the current acceleration on the jerk-limited one).
demo_moves() {
  echo "-- move: surge 8 cm, heave +5 cm, yaw 4 deg in 2 s"
  ctl move 0.08 0 1.63 0 0 4 --deg --duration 2 --wait
  echo "-- move: sway -6 cm, heave -8 cm, roll 3 deg, as fast as the limits allow"
  ctl move 0 -0.06 1.50 3 0 0 --deg --wait
  echo "-- move: retarget while moving"
  ctl move 0.05 0.05 1.60 0 -3 0 --deg --duration 3 >/dev/null
  sleep 0.8
  ctl move -0.04 0.02 1.58 0 2 -2 --deg --wait
  ctl home --wait
}

start_daemon "$config"

echo "==== demo"
ctl enable
ctl record start "$out/run.csv"
demo_moves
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
echo "-- UDP: 4 s of surge, heave, roll and pitch as motion software sends it (axis string, 200 Hz,"
echo "   2 ms jitter, 1 % loss, 1 % reordering), then silence: the platform comes to rest at neutral"
/usr/bin/python3 - "$out/udp.csv" <<'PY'
import math, sys
with open(sys.argv[1], "w") as f:
    f.write("# t surge sway heave roll pitch yaw (m, deg; offsets from neutral)\n")
    for k in range(801):
        t = k * 0.005
        ramp = min(1.0, t / 1.0) * min(1.0, (4.0 - t) / 1.0)
        ramp = ramp * ramp * (3 - 2 * ramp)
        w = 2 * math.pi * 0.6 * t
        f.write(f"{t:.3f} {0.04 * ramp * math.sin(w):.6f} 0 {0.02 * ramp * math.sin(2 * w):.6f} "
                f"{2.5 * ramp * math.cos(w):.4f} {1.5 * ramp * math.sin(w):.4f} 0\n")
PY
"$build/tools/stewart-udp-send/stewart-udp-send" -c "$config" --csv "$out/udp.csv" --axes --deg --rate 200 \
  --jitter-ms 2 --loss 0.01 --reorder 0.01
sleep 0.6
ctl home --wait
ctl record stop
echo "==== status"
ctl status

stop_daemon

echo "==== summary"
/usr/bin/python3 tools/daemon/plot_run.py "$out/run.csv" "$out/run.png"
grep -h "loop:" "$log" | tail -n 1 | sed 's/^.*loop: /loop            /'
echo "daemon exit     $rc (clean shutdown)"

echo
echo "==== the jerk-limited virtual rig: limits.jerk 5 m/s^3"
jerk_config=$out/stewartd-demo-jerk.yaml
sed -e "s|^rig: rigs/paper-rig.yaml|rig: $root/config/rigs/paper-rig-jerk.yaml|" \
  config/stewartd-virtual.yaml >"$jerk_config"
"$build/src/daemon/stewartd" --config "$jerk_config" --check-config 2>/dev/null | grep -E "^(leg limits|streams) "
log=$out/stewartd-jerk.log
start_daemon "$jerk_config"
ctl enable
ctl record start "$out/run-jerk.csv"
demo_moves
echo "-- stream: the same 6 s of heave and roll at 100 Hz, jerk-limited (a path-mode stream)"
ctl stream "$out/stream.csv" --deg
sleep 0.5
ctl home --wait
ctl record stop
stop_daemon

echo "==== summary (jerk-limited)"
/usr/bin/python3 tools/daemon/plot_run.py "$out/run-jerk.csv" "$out/run-jerk.png" --jerk-limit 5
echo "daemon exit     $rc (clean shutdown)"
