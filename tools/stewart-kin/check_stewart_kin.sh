#!/usr/bin/env bash
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# ctest stewart_kin_paper_rig: runs stewart-kin on the paper's rig as a user would and checks its output.
#   check_stewart_kin.sh <stewart-kin binary> <rig file>
# The first call builds the workspace map and writes it; the others load it (fast, also under ASan).
set -euo pipefail
kin=$1
rig=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
passed=0
ok() { passed=$((passed + 1)); }
poses=(-p 0,0,1.58,0,0,0 -p 0.3,0,1.6,0,0,0 -p 0,0,1.22,0,0,0 -p 0,0,2.05,0,0,0 -p 0.1,-0.05,1.62,3,-2,4)

# Bad input: named, exit status 2, before any map is built.
set +e
msg=$("$kin" -c "$rig" -p 0,0,1.58,0,0 2>&1); rc=$?
set -e
[ $rc -eq 2 ] && [[ $msg == *"--pose #1: expected 6 numbers x,y,z,roll,pitch,yaw, got 5"* ]] || fail "bad pose: rc $rc, '$msg'"
ok
printf 'rated: nonsense\n' > "$tmp/bad.yaml"
set +e
msg=$("$kin" -c "$tmp/bad.yaml" -p 0,0,1.58,0,0,0 2>&1); rc=$?
set -e
[ $rc -eq 2 ] && [[ $msg == *"bad.yaml:1: rated: unknown key"* ]] || fail "bad config: rc $rc, '$msg'"
ok

# Poses as arguments, CSV out; the map built here and written for the calls below.
"$kin" -c "$rig" --write-map "$tmp/rig.map" "${poses[@]}" > "$tmp/args.csv" 2>/dev/null
/usr/bin/python3 - "$tmp/args.csv" <<'PY' || fail "CSV output"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 5, rows
def check(cond, msg):
    if not cond:
        sys.exit(f"{msg}: {rows}")
n = rows[0]  # neutral pose: all legs 1.762533 m (mid-stroke 1.7625), kappa 2.87, rated
check(all(abs(float(n[f"l{i}"]) - 1.762533) < 2e-6 for i in range(1, 7)), "neutral leg lengths")
check(all(n[f"in{i}"] == "1" for i in range(1, 7)), "neutral within stroke")
check(abs(float(n["kappa"]) - 2.8667) < 1e-3, "neutral kappa")
check(n["level"] == "rated" and float(n["lambda_v"]) == 1.0, "neutral level / lambda_v")
check(n["fk_status"] == "converged" and float(n["fk_error"]) < 1e-9, "neutral FK")
check(rows[1]["level"] == "total_orientation" and float(rows[1]["lambda_v"]) == 1.0, "total-orientation pose")
check(rows[2]["level"] == "reachable" and float(rows[2]["lambda_v"]) == 0.4, "reachable pose")
o = rows[3]  # 2.05 m up: every leg beyond stroke_max 2.1
check(o["level"] == "outside" and all(o[f"in{i}"] == "0" for i in range(1, 7)), "outside pose")
check(all(float(o[f"l{i}"]) > 2.1 for i in range(1, 7)), "outside leg lengths")
t = rows[4]
check(t["fk_status"] == "converged" and float(t["fk_error"]) < 1e-9, "tilted FK")
check(abs(float(t["fk_roll_deg"]) - 3) < 1e-6 and abs(float(t["fk_yaw_deg"]) - 4) < 1e-6, "FK angles in degrees")
PY
ok

# The same poses as CSV on stdin (header, comment, blanks as separators), with the loaded map: same output.
printf 'x,y,z,roll,pitch,yaw\n# comment\n0,0,1.58,0,0,0\n0.3 0 1.6 0 0 0\n0,0,1.22,0,0,0\n0,0,2.05,0,0,0\n0.1,-0.05,1.62,3,-2,4\n' |
  "$kin" -c "$rig" --map "$tmp/rig.map" > "$tmp/stdin.csv"
cmp -s "$tmp/args.csv" "$tmp/stdin.csv" || fail "stdin with the loaded map differs from --pose with the built map"
ok

# JSON lines.
"$kin" -c "$rig" --map "$tmp/rig.map" -f json -p 0,0,1.58,0,0,0 -p 0,0,2.05,0,0,0 > "$tmp/out.json"
/usr/bin/python3 - "$tmp/out.json" <<'PY' || fail "JSON output"
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
assert len(rows) == 2
assert rows[0]["level"] == "rated" and rows[0]["within_stroke"] == [True] * 6, rows[0]
assert abs(rows[0]["lengths"][0] - 1.762533) < 1e-6 and rows[0]["fk"]["status"] == "converged"
assert rows[1]["level"] == "outside" and rows[1]["lambda_v"] == 0.4 and rows[1]["within_stroke"] == [False] * 6
PY
ok

# Map statistics: volumes and the kappa distribution; the paper's kappa0 never engages on this rig.
"$kin" -c "$rig" --map "$tmp/rig.map" --map-stats > "$tmp/stats.txt"
grep -q "^total-orientation " "$tmp/stats.txt" || fail "stats: no total-orientation volume"
grep -q "eq 63 never engages" "$tmp/stats.txt" || fail "stats: kappa0 = 10 should never engage"
grep -q "suggested thresholds" "$tmp/stats.txt" || fail "stats: no suggested thresholds"
ok

# A stale map (other config) is refused.
sed 's/stroke_max: 2.1 /stroke_max: 2.05/' "$rig" > "$tmp/other.yaml"
set +e
msg=$("$kin" -c "$tmp/other.yaml" --map "$tmp/rig.map" -p 0,0,1.58,0,0,0 2>&1); rc=$?
set -e
[ $rc -eq 3 ] && [[ $msg == *"was built for another geometry or workspace config"* ]] || fail "stale map: rc $rc, '$msg'"
ok

# Slice pictures (matplotlib).
"$kin" -c "$rig" --map "$tmp/rig.map" --map-slice "$tmp/slice.png" --slice-csv "$tmp/slice.csv" 2>/dev/null
[ "$(head -c 4 "$tmp/slice.png" | od -An -c | tr -d ' ')" = "211PNG" ] || fail "z slice is not a PNG"
[ "$(grep -c ',3,' "$tmp/slice.csv")" -gt 100 ] || fail "z slice has no rated cells"
ok
"$kin" -c "$rig" --map "$tmp/rig.map" --map-slice "$tmp/slice_y.png" --slice-axis y --slice-at 0 2>/dev/null
[ "$(head -c 4 "$tmp/slice_y.png" | od -An -c | tr -d ' ')" = "211PNG" ] || fail "y slice is not a PNG"
ok

echo "stewart-kin checks: $passed passed, 0 failed"
