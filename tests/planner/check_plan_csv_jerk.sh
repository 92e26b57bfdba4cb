#!/usr/bin/env bash
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# Judges a stewart-plan run from its CSV alone, as an outside reader would: the third difference of
# every leg's commanded length l1..l6 over the 2 ms period stays within the jerk limit, and so do the
# first and second differences within the velocity and acceleration limits.
#   check_plan_csv_jerk.sh <stewart-plan> <rig file> <targets> <jerk limit> <velocity limit> <acceleration limit>
set -euo pipefail
plan=$1 rig=$2 targets=$3 jerk=$4 vel=$5 acc=$6
csv=$(mktemp /tmp/stewart-plan-jerk.XXXXXX.csv)
trap 'rm -f "$csv"' EXIT
"$plan" -c "$rig" -t "$targets" --jerk "$jerk" -o "$csv" >/dev/null
awk -F, -v J="$jerk" -v V="$vel" -v A="$acc" -v ts=0.002 '
  NR == 1 { for (i = 1; i <= NF; ++i) if ($i ~ /^l[1-6]$/) col[substr($i, 2)] = i; next }
  {
    for (k = 1; k <= 6; ++k) {
      l = $(col[k]) + 0
      if (n >= 1) { v = (l - l1[k]) / ts; if (v < 0) v = -v; if (v > wv) wv = v }
      if (n >= 2) { a = (l - 2 * l1[k] + l2[k]) / (ts * ts); if (a < 0) a = -a; if (a > wa) wa = a }
      if (n >= 3) { j = (l - 3 * l1[k] + 3 * l2[k] - l3[k]) / (ts * ts * ts); if (j < 0) j = -j; if (j > wj) wj = j }
      l3[k] = l2[k]; l2[k] = l1[k]; l1[k] = l
    }
    ++n
  }
  END {
    printf "%d rows: worst |v| %.6f m/s, |a| %.6f m/s^2, |j| %.6f m/s^3 (limits %s, %s, %s)\n", n, wv, wa, wj, V, A, J
    if (n < 100) { print "FAIL: too few rows"; exit 1 }
    if (wv > V * (1 + 1e-6) || wa > A * (1 + 1e-6) || wj > J * (1 + 1e-6)) { print "FAIL: a limit is exceeded"; exit 1 }
  }' "$csv"
