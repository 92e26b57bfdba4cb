#!/usr/bin/env bash
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# stewartctl monitor under tmux against stewartd on the virtual rig: capture the pane and check the
# fields it shows (state, fault, six legs with velocity and acceleration use, pose / target / neutral,
# lambda_v, kappa, level, input rate and counts, loop timing), that it refreshes (state and input
# change after engage and a stream), that q and SIGINT quit with the terminal restored (alternate
# screen off, cursor visible), and that an unreachable socket is an error.
#   test_monitor.sh <stewartd> <stewartctl> <source dir>
set -euo pipefail
stewartd=$1 stewartctl=$2 source=$3
command -v tmux >/dev/null || { echo "test_monitor: tmux is missing (tools/install-deps.sh installs it)"; exit 1; }

tmp=$(mktemp -d /tmp/stewart-monitor.XXXXXX)
sock=$tmp/stewartd.sock
server=stewart-monitor-$$        # a private tmux server: nothing of the user's tmux is touched
daemon_pid=
cleanup() {
  tmux -L "$server" kill-server 2>/dev/null || true
  if [ -n "$daemon_pid" ]; then kill "$daemon_pid" 2>/dev/null || true; wait "$daemon_pid" 2>/dev/null || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; echo "--- pane:"; cat "$tmp/pane" 2>/dev/null || true; echo "--- daemon log:"; tail -20 "$tmp/daemon.log"; exit 1; }

# Unreachable socket: exit 2 with a message, before touching the terminal.
set +e
"$stewartctl" -s "$tmp/none.sock" monitor >"$tmp/out" 2>&1
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "monitor on a missing socket exited $rc, expected 2"
grep -q "stewartctl:" "$tmp/out" || fail "no error message for a missing socket"

# The virtual config with a 400 ms stream time-out: on a loaded machine the stream client can stall for
# more than the default 100 ms, and a new path-mode stream cannot start while the old one comes to rest.
sed -e 's/stream_timeout_ms: 100/stream_timeout_ms: 400/' -e "s|rig: rigs/|rig: $source/config/rigs/|" \
  "$source/config/stewartd-virtual.yaml" >"$tmp/stewartd.yaml"
grep -q "stream_timeout_ms: 400" "$tmp/stewartd.yaml" || fail "could not set the stream time-out in the test config"
"$stewartd" --config "$tmp/stewartd.yaml" --socket "$sock" >"$tmp/daemon.log" 2>&1 &
daemon_pid=$!
for _ in $(seq 600); do "$stewartctl" -s "$sock" hello >/dev/null 2>&1 && break; sleep 0.1; done
"$stewartctl" -s "$sock" hello >/dev/null || fail "stewartd did not come up"

capture() { tmux -L "$server" capture-pane -p -t mon >"$tmp/pane"; }
# Waits until the pane matches the extended regex $1 (up to 30 s).
wait_pane() {
  for _ in $(seq 300); do
    capture
    grep -Eq "$1" "$tmp/pane" && return 0
    sleep 0.1
  done
  fail "pane never showed /$1/"
}
start_monitor() {
  # The shell around it ignores SIGINT so that only the monitor sees Ctrl-C (it sets its own handler).
  tmux -L "$server" new-session -d -s mon -x 132 -y 45 \
    "trap '' INT; '$stewartctl' -s '$sock' monitor --interval 0.1; echo monitor-exit=\$?; sleep 60"
  tmux -L "$server" set-option -t mon remain-on-exit on >/dev/null
}
flags() { tmux -L "$server" display-message -p -t mon '#{alternate_on} #{cursor_flag}'; }

start_monitor
wait_pane "^STATE +PARKED"
[ "$(flags)" = "1 0" ] || fail "monitor not on the alternate screen with the cursor hidden: $(flags)"
for field in "^FAULT +none" "^LEGS +stroke 1.425 .. 2.100 m" "^ leg 1 " "^ leg 2 " "^ leg 3 " "^ leg 4 " "^ leg 5 " \
             "^ leg 6 " "v \[[#.!]{10}\] +[0-9]+%  a \[[#.!]{10}\] +[0-9]+%" "^POSE +x [+-]" "^TARGET " \
             "^NEUTRAL +surge [+-]" "lambda_v [0-9.]+ +kappa [0-9.]+ +level [a-z_]+" "^INPUT +stream: rate" \
             "^LOOP +[0-9]+ cycles at [0-9.]+ Hz +overruns [0-9]+ +lateness p50/p99/max [0-9.]+ / [0-9.]+ / [0-9.]+ ms" \
             "compute p50/p99/max"; do
  grep -Eq -- "$field" "$tmp/pane" || fail "field /$field/ missing"
done
[ "$(grep -c '^ leg ' "$tmp/pane")" -eq 6 ] || fail "expected six leg lines"

# It refreshes: engage shows up as ENGAGED at the neutral pose, drives enabled.
"$stewartctl" -s "$sock" engage >/dev/null || fail "engage failed"
wait_pane "^STATE +ENGAGED +power enabled"
wait_pane "^POSE +x [+-]0\.0000  y [+-]0\.0000  z \+1\.5800"
grep -Eq "^ leg 1  enabled" "$tmp/pane" || fail "drive state not shown as enabled"

# A 100 Hz neutral-frame stream: the input rate and sample count move.
awk 'BEGIN { for (k = 0; k <= 300; k++) { t = k * 0.01; printf "%.2f 0 0 %.5f %.5f 0 0\n", t, 0.02 * sin(t * 3), 2 * sin(t * 2) } }' \
  >"$tmp/stream.txt"
"$stewartctl" -s "$sock" stream --frame neutral --deg "$tmp/stream.txt" >"$tmp/stream.out" &
stream_pid=$!
wait_pane "^INPUT +stream: rate [1-9][0-9]*\.[0-9] Hz +samples [1-9][0-9]*"
wait "$stream_pid" || fail "stream failed: $(cat "$tmp/stream.out")"
wait_pane "neutral frame: [1-9][0-9]* targets"

# q quits with status 0 and the terminal restored.
tmux -L "$server" send-keys -t mon q
wait_pane "monitor-exit=0"
[ "$(flags)" = "0 1" ] || fail "terminal not restored after q: alternate/cursor = $(flags)"
! grep -q "^STATE" "$tmp/pane" || fail "monitor screen left behind after q"
tmux -L "$server" kill-session -t mon

# SIGINT (Ctrl-C) quits too, with the terminal restored.
start_monitor
wait_pane "^STATE +ENGAGED"
tmux -L "$server" send-keys -t mon C-c
wait_pane "monitor-exit=130"
[ "$(flags)" = "0 1" ] || fail "terminal not restored after SIGINT: alternate/cursor = $(flags)"

"$stewartctl" -s "$sock" park >/dev/null || fail "park failed"
echo "test_monitor: all checks passed"
