#!/usr/bin/env bash
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# Runs the paper's experiments and plots them:
#   tools/experiments/run_experiments.sh [BUILD_DIR] [OUT_DIR]
# BUILD_DIR (default: build) is configured if needed and stewart-experiments is built in it; OUT_DIR
# (default: BUILD_DIR/experiments) receives the CSVs, single_axis.md, platform.md and the PNGs.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$root/build}"
out="${2:-$build/experiments}"
[ -f "$build/build.ninja" ] || [ -f "$build/Makefile" ] || cmake -S "$root" -B "$build" -G Ninja >/dev/null
cmake --build "$build" --target stewart-experiments -j 2
mkdir -p "$out"
"$build/tools/experiments/stewart-experiments" single-axis "$out"
"$build/tools/experiments/stewart-experiments" platform "$root/config/rigs/paper-rig.yaml" "$out"
/usr/bin/python3 "$root/tools/experiments/plot_experiments.py" "$out"
echo; cat "$out/single_axis.md"
