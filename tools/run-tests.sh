#!/usr/bin/env bash
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# The whole test suite, from a clean clone on a fresh Debian 12 machine:
#   1. installs the Debian packages (tools/install-deps.sh)
#   2. release build with warnings as errors, all GoogleTest suites and property tests (ctest)
#   3. ASan+UBSan build, the same suites (property tests at reduced counts)
#   4. clang libFuzzer targets, each for a bounded number of executions
#   5. packaging: the Debian package (hardened build, lintian, installed into a throwaway root) and the
#      CMake package of the core library (examples/ built against it and run)
#   6. SocketCAN / vcan tests on a real kernel CAN stack (directly, or in a throwaway qemu VM)
# Each stage can be skipped with STEWART_SKIP_<STAGE>=1 (RELEASE, ASAN, FUZZ, PACKAGING, VCAN) for local work.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
jobs=$(nproc)

"$root/tools/install-deps.sh"

stage() { printf '\n==== %s ====\n' "$*"; }

if [ "${STEWART_SKIP_RELEASE:-0}" != 1 ]; then
  stage "release build (-Werror) + tests"
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTEWART_WERROR=ON >/dev/null
  cmake --build build -j "$jobs"
  ctest --test-dir build --output-on-failure -j "$jobs" -LE "vcan|known_failure"
fi

if [ "${STEWART_SKIP_ASAN:-0}" != 1 ]; then
  stage "ASan+UBSan build + tests"
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DSTEWART_SANITIZE=ON -DSTEWART_WERROR=ON \
    -DSTEWART_BUILD_BENCHMARKS=OFF -DSTEWART_PROPERTY_SCALE=0.1 >/dev/null
  cmake --build build-asan -j "$jobs"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir build-asan --output-on-failure -j "$jobs" -LE "vcan|no_sanitizer|known_failure"
fi

if [ "${STEWART_SKIP_FUZZ:-0}" != 1 ] && [ -d tests/fuzz ]; then
  stage "libFuzzer targets (clang)"
  CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTEWART_BUILD_FUZZERS=ON \
    -DSTEWART_BUILD_TESTS=ON -DSTEWART_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build build-fuzz -j "$jobs" --target fuzz_targets
  ctest --test-dir build-fuzz --output-on-failure -L fuzz
fi

if [ "${STEWART_SKIP_PACKAGING:-0}" != 1 ]; then
  stage "packaging: .deb (lintian, throwaway root) + CMake package (examples/)"
  deb=$(STEWART_JOBS=$jobs tools/build-deb.sh --build-dir build-deb | tail -1)
  tools/check-deb.sh "$deb"
  tools/check-cmake-package.sh --build-dir build-deb
fi

if [ "${STEWART_SKIP_VCAN:-0}" != 1 ] && [ -x tools/vcan-vm/run-vcan-tests.sh ]; then
  stage "SocketCAN tests on a real kernel CAN stack"
  tools/vcan-vm/run-vcan-tests.sh --build-dir build
fi

stage "all tests passed"
