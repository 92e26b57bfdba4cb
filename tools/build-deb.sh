#!/usr/bin/env bash
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# Builds the stewartd Debian package from this tree: a release build with Debian's hardening flags
# (dpkg-buildflags, hardening=+all), installed under /usr, packed by CPack's DEB generator.
#   tools/build-deb.sh [--build-dir DIR]      (default build-deb; the .deb lands in DIR/)
# Prints the path of the .deb on its last line. docs/packaging.md says what the package holds.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=build-deb
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build_dir=$2; shift 2 ;;
    *) echo "usage: $0 [--build-dir DIR]" >&2; exit 2 ;;
  esac
done

# The flags Debian builds its own packages with (stack protector, fortify, format security, relro,
# bindnow; PIE is GCC's default); lintian checks the binaries for them.
eval "$(DEB_BUILD_MAINT_OPTIONS=hardening=+all dpkg-buildflags --export=sh)"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# Tests and benchmarks are not part of the package; warnings are errors in the CI release build, not here
# (the hardening flags add their own).
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_INSTALL_PREFIX=/usr \
  -DSTEWART_INSTALLED_TOOL_DEFAULTS=ON -DSTEWART_BUILD_MAN_PAGES=ON -DCMAKE_STRIP="$PWD/packaging/deb/strip" \
  -DSTEWART_BUILD_TESTS=OFF -DSTEWART_BUILD_BENCHMARKS=OFF \
  -DCMAKE_CXX_FLAGS="$CPPFLAGS $CXXFLAGS" -DCMAKE_EXE_LINKER_FLAGS="$LDFLAGS" "${launcher[@]}" >/dev/null
cmake --build "$build_dir" -j "${STEWART_JOBS:-$(nproc)}" >&2
(cd "$build_dir" && cpack -G DEB >&2)
ls -t "$build_dir"/stewartd_*.deb | head -1
