#!/usr/bin/env bash
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# Checks the CMake package `stewart` as a user of the core library gets it: installs the component `dev`
# of a configured build tree into a temporary prefix, configures examples/ against that prefix only
# (find_package(stewart) -> stewart::core and its dependencies), builds it, runs plan_move on the
# paper's rig and checks what it prints; a target outside the workspace must be refused.
#   tools/check-cmake-package.sh --build-dir DIR     (a build tree of this source, e.g. build-deb)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
build_dir=
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build_dir=$2; shift 2 ;;
    *) echo "usage: $0 --build-dir DIR" >&2; exit 2 ;;
  esac
done
[ -n "$build_dir" ] || { echo "usage: $0 --build-dir DIR" >&2; exit 2; }
work=$(mktemp -d /tmp/stewart-cmake-package.XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "check-cmake-package: FAIL: $*" >&2; exit 1; }

cmake --build "$build_dir" --target stewart_core >/dev/null
cmake --install "$build_dir" --component dev --prefix "$work/prefix" >"$work/install.txt"
[ -f "$work/prefix/include/stewart/planner/planner.hpp" ] || fail "the headers are not installed"
# lib/ or lib/<multiarch>/ (GNUInstallDirs with the prefix /usr)
for f in libstewart_core.a stewartConfig.cmake stewartConfigVersion.cmake stewartTargets.cmake; do
  [ -n "$(find "$work/prefix" -name "$f")" ] || fail "the installed package lacks $f"
done
# Only the dev component: nothing of the daemon package lands in the prefix.
[ ! -e "$work/prefix/etc" ] && [ ! -e "$work/prefix/sbin" ] || fail "the dev component installs runtime files"

# The examples see the temporary prefix and the system, never the source or build tree.
cmake -S examples -B "$work/examples" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_PREFIX_PATH="$work/prefix" >"$work/configure.txt" 2>&1 || { cat "$work/configure.txt" >&2; fail "configure"; }
grep -rq "$root/include" "$work/examples/build.ninja" && fail "the examples compile against the source tree"
cmake --build "$work/examples" >"$work/build.txt" 2>&1 || { cat "$work/build.txt" >&2; fail "build"; }

out=$("$work/examples/plan_move/plan_move" config/rigs/paper-rig.yaml) || fail "plan_move exited $?: $out"
echo "check-cmake-package: plan_move: $out"
# "reached in T s (N cycles), max leg velocity V %, acceleration A % of the limits, position error E m"
read -r t cycles v a e < <(sed -nE \
  's/^reached in ([0-9.]+) s \(([0-9]+) cycles\), max leg velocity ([0-9.]+) %, acceleration ([0-9.]+) % of the limits, position error ([-+0-9.e]+) m$/\1 \2 \3 \4 \5/p' <<<"$out")
[ -n "${e:-}" ] || fail "unexpected output: $out"
awk -v t="$t" -v v="$v" -v a="$a" -v e="$e" 'BEGIN {
  ok = t > 0.1 && t < 10 && v > 50 && v <= 100.5 && a > 95 && a <= 100.5 && e < 1e-6
  exit ok ? 0 : 1 }' || fail "implausible plan: $out (expected 0.1-10 s, velocity 50-100 % and acceleration" \
  "95-100 % of the limits (as fast as allowed), arrival within 1 um)"
# A target 1 m beside the platform is out of reach (a leg beyond its stroke): refused with the reason, exit 1.
if bad=$("$work/examples/plan_move/plan_move" config/rigs/paper-rig.yaml 1 0 1.6 0 0 0 2>&1); then
  fail "a target outside the workspace was planned: $bad"
fi
grep -q 'move rejected' <<<"$bad" || fail "no reason for the refused target: $bad"
echo "check-cmake-package: find_package(stewart) + stewart::core from $work/prefix: ok"
