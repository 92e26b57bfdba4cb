#!/usr/bin/env bash
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# The hand-written man pages must name every option and subcommand the programs accept: compares
# `stewartd --help` and `stewartctl [SUBCOMMAND] --help` with stewartd(8) and stewartctl(1).
#   tools/check-man-pages.sh STEWARTD STEWARTD_PAGE STEWARTCTL STEWARTCTL_PAGE   (pages: roff, or .gz)
set -euo pipefail
[ $# -eq 4 ] || { echo "usage: $0 STEWARTD STEWARTD_PAGE STEWARTCTL STEWARTCTL_PAGE" >&2; exit 2; }
stewartd=$1 daemon_page_file=$2 stewartctl=$3 ctl_page_file=$4
missing=0

page_text() {  # the roff source without escapes: \- -> -, font changes dropped
  [ -f "$1" ] || { echo "check-man-pages: no man page $1" >&2; exit 1; }
  if [[ $1 == *.gz ]]; then zcat "$1"; else cat "$1"; fi | sed -E 's/\\-/-/g; s/\\f[BIRP]//g'
}
long_options() { grep -oE -- '(^|[ ,])--[a-z][a-z-]*' | sed -E 's/^[ ,]//' | sort -u; }
subcommands() { sed -n '/^Subcommands:/,/^$/p' | sed -nE 's/^  ([a-z][a-z-]*).*/\1/p'; }
expect() {  # expect PAGE_TEXT WORD WHAT
  if ! grep -qE -- "(^|[^a-z-])$2([^a-z-]|$)" <<<"$1"; then
    echo "check-man-pages: $3 '$2' is not documented" >&2
    missing=$((missing + 1))
  fi
}

daemon_page=$(page_text "$daemon_page_file")
for opt in $("$stewartd" --help | long_options); do expect "$daemon_page" "$opt" "stewartd(8): option"; done

ctl_page=$(page_text "$ctl_page_file")
ctl_help=$("$stewartctl" --help)
for opt in $(long_options <<<"$ctl_help"); do expect "$ctl_page" "$opt" "stewartctl(1): option"; done
subs=$(subcommands <<<"$ctl_help")
[ -n "$subs" ] || { echo "check-man-pages: no subcommands found in stewartctl --help" >&2; exit 1; }
for sub in $subs; do
  expect "$ctl_page" "$sub" "stewartctl(1): command"
  for opt in $("$stewartctl" "$sub" --help | long_options); do expect "$ctl_page" "$opt" "stewartctl(1): $sub option"; done
done

if [ "$missing" -ne 0 ]; then
  echo "check-man-pages: $missing option(s) or command(s) missing from the man pages" >&2
  exit 1
fi
echo "check-man-pages: stewartd(8) and stewartctl(1) name every option and command ($(wc -w <<<"$subs") commands)"
