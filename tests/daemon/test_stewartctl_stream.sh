#!/usr/bin/env bash
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# stewartctl stream against stewartd on the virtual rig. Before `engage` every sample would be refused
# with not_enabled: the first such answer ends the stream, so stewartctl stops sending, says why and
# exits 1, instead of sending every later sample into the same refusal. After `engage` the same file
# streams in full (exit 0): the stop is the daemon's answer, not the file.
#   test_stewartctl_stream.sh <stewartd> <stewartctl> <source dir>
set -euo pipefail
stewartd=$1 stewartctl=$2 source=$3

tmp=$(mktemp -d /tmp/stewart-ctl-stream.XXXXXX)
daemon_pid=
stop_daemon() {
  if [ -n "$daemon_pid" ]; then kill "$daemon_pid" 2>/dev/null || true; wait "$daemon_pid" 2>/dev/null || true; fi
  daemon_pid=
}
trap 'stop_daemon; rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; echo "--- stewartctl:"; cat "$tmp/out" 2>/dev/null || true; echo "--- daemon log:"; tail -20 "$tmp/daemon.log"; exit 1; }

# 2 s of a slow 50 Hz heave in the neutral frame (t surge sway heave roll pitch yaw).
awk 'BEGIN { for (i = 0; i <= 100; ++i) printf "%.3f 0 0 %.5f 0 0 0\n", i * 0.02, 0.01 * sin(i * 0.02 * 3.14159) }' \
  >"$tmp/heave.txt"

# Starts stewartd on the rig file $1 (a name under config/rigs/), parked.
start_daemon() {
  sed -e "s|rig: rigs/paper-rig.yaml|rig: $source/config/rigs/$1|" -e 's/stream_timeout_ms: 100/stream_timeout_ms: 400/' \
    "$source/config/stewartd-virtual.yaml" >"$tmp/stewartd.yaml"
  grep -q "config/rigs/$1" "$tmp/stewartd.yaml" || fail "could not set the rig file in the test config"
  sock=$tmp/stewartd.sock
  "$stewartd" --config "$tmp/stewartd.yaml" --socket "$sock" >"$tmp/daemon.log" 2>&1 &
  daemon_pid=$!
  for _ in $(seq 600); do "$stewartctl" -s "$sock" hello >/dev/null 2>&1 && break; sleep 0.1; done
  "$stewartctl" -s "$sock" hello >/dev/null || fail "stewartd did not come up on $1"
}

start_daemon paper-rig.yaml
set +e
"$stewartctl" -s "$sock" --json stream --follow -f neutral "$tmp/heave.txt" >"$tmp/out" 2>&1
rc=$?
set -e
[ "$rc" -eq 1 ] || fail "stream before engage exited $rc, expected 1"
grep -q '"stopped_by":"not_enabled"' "$tmp/out" || fail "stewartctl did not say that 'not_enabled' ended the stream"
sent=$(sed -n 's/.*"sent":\([0-9]*\).*/\1/p' "$tmp/out")
[ -n "$sent" ] && [ "$sent" -le 3 ] || fail "stewartctl sent $sent samples after the stream was refused (at most 3 expected)"

"$stewartctl" -s "$sock" engage >/dev/null || fail "engage failed"
"$stewartctl" -s "$sock" --json stream --follow -f neutral "$tmp/heave.txt" >"$tmp/out" 2>&1 ||
  fail "the same stream after engage failed"
grep -q '"sent":101' "$tmp/out" || fail "not every sample was sent after engage"
stop_daemon
echo "test_stewartctl_stream: ok"
