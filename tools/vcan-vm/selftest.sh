#!/usr/bin/env bash
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# Checks the VM harness itself: exit statuses come through, payload files arrive intact, a missing
# payload and a hung command fail loudly instead of looking like a pass, and the CAN stack is real
# (candump sees a frame cansend wrote). About 30 s (five boots).
#   tools/vcan-vm/selftest.sh --build-dir DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
[ "${1:-}" = --build-dir ] && [ -n "${2:-}" ] || { echo "usage: selftest.sh --build-dir DIR" >&2; exit 2; }
build_dir=$2
run() { "$here/vm-run.sh" --build-dir "$build_dir" "$@" >"$log" 2>&1; }
log=$(mktemp)
data=$(mktemp -d)
trap 'rm -rf "$log" "$data"' EXIT
failures=0
check() {  # check NAME EXPECTED_STATUS ACTUAL_STATUS [grep pattern that must be in the console]
  local ok=1
  [ "$2" = "$3" ] || ok=0
  if [ $# -ge 4 ] && ! grep -q -- "$4" "$log"; then ok=0; fi
  if [ $ok = 1 ]; then echo "selftest: ok   $1 (status $3)"; else
    echo "selftest: FAIL $1: expected status $2, got $3${4:+, console should contain '$4'}"; tail -20 "$log"; failures=$((failures+1)); fi
}

set +e
run -- sh -c 'exit 3'; check "exit status passes through" 3 $?
head -c 100000 /dev/urandom > "$data/blob"
sum=$(sha256sum "$data/blob" | cut -d' ' -f1)
run --file "$data/blob" -- sh -c "echo sum=\$(sha256sum $data/blob | cut -d' ' -f1)"; check "payload file arrives intact" 0 $? "sum=$sum"
run --omit-payload -- true; check "missing payload is a failure" 125 $? "payload missing"
run --timeout 20 -- sleep 600; check "hung command times out" 124 $?
run -- sh -c 'candump -n 1 vcan0 > /tmp/c.txt & sleep 0.5; cansend vcan0 181#DEADBEEF; wait; cat /tmp/c.txt'
check "real CAN stack: cansend -> candump on vcan0" 0 $? "181   \[4\]  DE AD BE EF"
set -e
[ $failures = 0 ] && echo "selftest: all checks passed" || { echo "selftest: $failures check(s) failed"; exit 1; }
