#!/usr/bin/env bash
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# Runs the project's SocketCAN tests (ctest label "vcan") on a real Linux CAN stack:
#   - directly on the host when vcan0 exists or can be created here (needs CAN in the kernel and root),
#   - otherwise inside the throwaway qemu VM of vm-run.sh (Debian's kernel + CAN modules, cached under
#     <build-dir>/vcan-vm/).
# It says which way it ran, and fails (non-zero) when there are no vcan tests, when neither way is
# possible, or when a test fails: it never skips silently.
#
#   tools/vcan-vm/run-vcan-tests.sh --build-dir DIR [--mode auto|host|vm] [--file PATH]... [--timeout S]
#                                   [--tests REGEX] [--repeat N] [--load N] [-- EXTRA_TEST_ARGS...]
#
#   --mode       auto (default; env STEWART_VCAN_MODE), host (fail if the host cannot), vm (always the VM)
#   --file PATH  extra data for the tests inside the VM (tests/data is always included when it exists)
#   --timeout S  limit for the whole VM run (default 170 s; raise it with --repeat)
#   --tests RE   only the vcan tests whose ctest name matches RE (ctest -R)
#   --repeat N   run each test N times in the one boot (flake hunting; every run is reported)
#   --load N     N busy loops compete for the CPUs while the tests run (provokes scheduling stalls)
#   EXTRA        appended to every test command, e.g. -- --gtest_filter='SocketCanVcan.*'
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src_root=$(cd "$here/../.." && pwd)

build_dir="" mode=${STEWART_VCAN_MODE:-auto} vm_timeout=170 tests_regex="" repeat=1 load=0
files=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build_dir=$2; shift 2 ;;
    --mode) mode=$2; shift 2 ;;
    --file) files+=("$2"); shift 2 ;;
    --timeout) vm_timeout=$2; shift 2 ;;
    --tests) tests_regex=$2; shift 2 ;;
    --repeat) repeat=$2; shift 2 ;;
    --load) load=$2; shift 2 ;;
    --) shift; break ;;
    -h|--help) sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "run-vcan-tests: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -n "$build_dir" ] || { echo "run-vcan-tests: --build-dir DIR is required" >&2; exit 2; }
case "$mode" in auto|host|vm) ;; *) echo "run-vcan-tests: --mode must be auto, host or vm, not '$mode'" >&2; exit 2 ;; esac
case "$repeat" in ''|*[!0-9]*|0) echo "run-vcan-tests: --repeat must be a positive integer, not '$repeat'" >&2; exit 2 ;; esac
case "$load" in ''|*[!0-9]*) echo "run-vcan-tests: --load must be a number of busy loops (0 or more), not '$load'" >&2; exit 2 ;; esac
if [ ! -f "$build_dir/CTestTestfile.cmake" ]; then
  echo "run-vcan-tests: '$build_dir' is not a configured and built CMake build directory (cmake -S . -B $build_dir && cmake --build $build_dir)" >&2
  exit 1
fi
build_dir=$(cd "$build_dir" && pwd)

work=$(mktemp -d "${TMPDIR:-/tmp}/stewart-vcan.XXXXXX")
trap 'rm -rf "$work"' EXIT

# ---- the tests: every ctest entry labelled vcan ----
ctest --test-dir "$build_dir" -L vcan ${tests_regex:+-R "$tests_regex"} --show-only=json-v1 > "$work/tests.json" ||
  { echo "run-vcan-tests: ctest could not list the tests of $build_dir (configured?)" >&2; exit 1; }
STEWART_VCAN_REPEAT=$repeat STEWART_VCAN_LOAD=$load /usr/bin/python3 "$here/list-tests.py" "$@" < "$work/tests.json" > "$work/run-tests.sh" 3> "$work/exes.txt" 4> "$work/required.txt"
count=$(grep -c '^run_test ' "$work/run-tests.sh" || true)
if [ "$count" = 0 ]; then
  echo "run-vcan-tests: no tests labelled 'vcan'${tests_regex:+ matching '$tests_regex'} in $build_dir (built with STEWART_BUILD_TESTS=ON?)" >&2
  exit 1
fi
while read -r exe; do
  [ -x "$exe" ] || { echo "run-vcan-tests: test executable $exe is missing: build $build_dir first" >&2; exit 1; }
done < "$work/exes.txt"
# Files the tests need besides their executable (ctest REQUIRED_FILES: stewartd, stewart-drivesim, configs).
while read -r req; do
  [ -e "$req" ] || { echo "run-vcan-tests: $req (REQUIRED_FILES of a vcan test) is missing: build $build_dir first" >&2; exit 1; }
done < "$work/required.txt"
chmod +x "$work/run-tests.sh"

# ---- can the host do it? ----
as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; elif command -v sudo >/dev/null; then sudo -n "$@"; else return 1; fi; }
af_can_ok() { /usr/bin/python3 -c 'import socket; socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW).close()' 2>/dev/null; }
host_reason=""
host_ready() {
  if ! af_can_ok; then
    as_root modprobe -q can-raw 2>/dev/null || true
    as_root modprobe -q vcan 2>/dev/null || true
    af_can_ok || { host_reason="kernel $(uname -r) has no CAN (AF_CAN sockets unsupported)"; return 1; }
  fi
  if [ ! -d /sys/class/net/vcan0 ]; then
    as_root ip link add dev vcan0 type vcan 2>/dev/null ||
      { host_reason="cannot create vcan0 (no vcan module, or not root)"; return 1; }
  fi
  if ! ip link show vcan0 | grep -q '[<,]UP[,>]'; then
    as_root ip link set up vcan0 2>/dev/null || { host_reason="vcan0 is down and cannot be brought up"; return 1; }
  fi
  # vcan1 is kept down for the "interface down" tests (they skip when it is missing).
  [ -d /sys/class/net/vcan1 ] || as_root ip link add dev vcan1 type vcan 2>/dev/null || true
  return 0
}

if [ "$mode" != vm ] && host_ready; then
  echo "run-vcan-tests: running $count vcan test(s) DIRECTLY ON THE HOST (kernel $(uname -r), vcan0 up)"
  set +e
  sh "$work/run-tests.sh"
  status=$?
  set -e
  [ $status -eq 0 ] && echo "run-vcan-tests: all $count vcan test(s) passed on the host" ||
    echo "run-vcan-tests: $status vcan test(s) FAILED on the host" >&2
  exit $status
fi
if [ "$mode" = host ]; then
  echo "run-vcan-tests: --mode host, but the host cannot run them: $host_reason" >&2
  exit 1
fi

echo "run-vcan-tests: host has no usable vcan0 ($host_reason); running $count vcan test(s) IN THE QEMU VM"
command -v qemu-system-x86_64 >/dev/null ||
  { echo "run-vcan-tests: neither way works: no vcan0 here and qemu-system-x86_64 is missing (tools/install-deps.sh)" >&2; exit 1; }
vm_args=(--build-dir "$build_dir" --timeout "$vm_timeout" --file "$work/run-tests.sh")
while read -r exe; do vm_args+=(--file "$exe"); done < "$work/exes.txt"
while read -r req; do vm_args+=(--file "$req"); done < "$work/required.txt"
[ -d "$src_root/tests/data" ] && vm_args+=(--file "$src_root/tests/data")
for f in "${files[@]:-}"; do [ -n "$f" ] && vm_args+=(--file "$f"); done
# Sanitizer and gtest settings of the caller apply inside the VM too.
for v in ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS GTEST_COLOR GTEST_BRIEF; do
  [ -n "${!v:-}" ] && vm_args+=(--env "$v=${!v}")
done
set +e
"$here/vm-run.sh" "${vm_args[@]}" --log "$work/console.log" -- sh "$work/run-tests.sh"
status=$?
set -e
summary=$(grep -a '^STEWART-TEST SUMMARY' "$work/console.log" | tail -1 || true)
if [ $status -eq 0 ] && [ -n "$summary" ]; then
  echo "run-vcan-tests: all $count vcan test(s) passed in the VM ($summary)"
  exit 0
fi
if [ -z "$summary" ]; then
  echo "run-vcan-tests: the VM run did not complete (vm-run exit $status): see the console output above" >&2
  [ $status -eq 0 ] && status=1
else
  echo "run-vcan-tests: vcan tests FAILED in the VM ($summary)" >&2
fi
exit $status
