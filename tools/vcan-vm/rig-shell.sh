#!/usr/bin/env bash
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# A shell in the throwaway CAN VM with the project's programs on vcan0: the daemon (stewartd), every
# tool built under <build-dir>/tools (the simulated drives among them) and the repository's config/.
# For a newcomer: one command gives a real kernel CAN bus with candump / cansend next to the daemon.
#
#   tools/vcan-vm/rig-shell.sh --build-dir build                     # interactive shell, vcan0 up
#   tools/vcan-vm/rig-shell.sh --build-dir build --start 'CMD'       # CMD runs first (e.g. drives + daemon
#                                                                    # in the background), then the shell
#   tools/vcan-vm/rig-shell.sh --build-dir build --script FILE       # scripted session: FILE runs under sh,
#                                                                    # its exit status is ours (no shell)
#   tools/vcan-vm/rig-shell.sh --build-dir build --rig               # a rig on vcan0: stewart-drivesim and
#       stewartd (canopen backend, tests/vcan/stewartd-vcan.yaml) started in the background, then the shell;
#       stewartctl works as is; faults: echo 'fault 2 2310' > /tmp/drivesim.in; logs /tmp/stewartd.log,
#       /tmp/drivesim.log
# Extra --file PATH arguments are passed on to vm-run.sh. Ctrl-A X leaves qemu at any time.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src_root=$(cd "$here/../.." && pwd)

build_dir="" start="" script="" rig=0
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build_dir=$2; shift 2 ;;
    --start) start=$2; shift 2 ;;
    --script) script=$(realpath "$2"); shift 2 ;;
    --rig) rig=1; shift ;;
    --file) extra+=(--file "$2"); shift 2 ;;
    -h|--help) sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "rig-shell: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -n "$build_dir" ] || { echo "rig-shell: --build-dir DIR is required" >&2; exit 2; }
build_dir=$(cd "$build_dir" && pwd)

files=() path_dirs=()
add_exe() { files+=(--file "$1"); path_dirs+=("$(dirname "$1")"); echo "rig-shell: including $1" >&2; }
[ -x "$build_dir/src/daemon/stewartd" ] && add_exe "$build_dir/src/daemon/stewartd"
if [ -d "$build_dir/tools" ]; then
  while IFS= read -r exe; do add_exe "$exe"; done < <(find "$build_dir/tools" -path '*/CMakeFiles' -prune -o \
    -path "$build_dir/vcan-vm" -prune -o -type f -perm -u+x -print | sort)
fi
[ ${#path_dirs[@]} -gt 0 ] || echo "rig-shell: no daemon or tools built in $build_dir yet: only can-utils in the VM" >&2
[ -d "$src_root/config" ] && files+=(--file "$src_root/config")
files+=(--file "$src_root/tests/vcan/stewartd-vcan.yaml")
if [ "$rig" = 1 ]; then
  [ -x "$build_dir/src/daemon/stewartd" ] && [ -x "$build_dir/tools/stewart-drivesim/stewart-drivesim" ] &&
    [ -x "$build_dir/tools/stewartctl/stewartctl" ] ||
    { echo "rig-shell: --rig needs stewartd, stewart-drivesim and stewartctl built in $build_dir (cmake --build $build_dir --target stewartd stewart-drivesim stewartctl)" >&2; exit 1; }
  # drivesim reads its commands from a FIFO kept open by a sleeper, so that `echo CMD > /tmp/drivesim.in` works.
  rig_config=tests/vcan/stewartd-vcan.yaml
  start="mkfifo /tmp/drivesim.in && (sleep 2147483647 > /tmp/drivesim.in &) && \
(stewart-drivesim -c $rig_config -q < /tmp/drivesim.in > /tmp/drivesim.log 2>&1 &) && \
(stewartd -c $rig_config --socket /tmp/stewartd.sock > /tmp/stewartd.log 2>&1 &) && \
echo 'rig-shell: stewart-drivesim and stewartd (canopen backend on vcan0) run in the background; the daemon' && \
echo '  builds its workspace map and boots the drives first (tens of seconds under emulation): tail -f /tmp/stewartd.log' && \
echo '  then: stewartctl status | stewartctl enable | stewartctl move 0.03 0 1.58 0 0 0 --wait | stewartctl stop' && \
echo '  a fault in drive 2: echo fault 2 2310 > /tmp/drivesim.in; stewartctl status; stewartctl reset' && \
echo '  the bus: candump vcan0 | head; leave: poweroff -f (or Ctrl-A X)'${start:+; $start}"
fi
vm_path=/bin:/sbin:/usr/bin:/usr/sbin
for d in $(printf '%s\n' "${path_dirs[@]:-}" | sort -u); do vm_path=$d:$vm_path; done

if [ -n "$script" ]; then
  exec "$here/vm-run.sh" --build-dir "$build_dir" "${files[@]}" "${extra[@]}" --file "$script" \
    --env "PATH=$vm_path" --cwd "$src_root" -- sh "$script"
fi
exec "$here/vm-run.sh" --build-dir "$build_dir" "${files[@]}" "${extra[@]}" --interactive \
  --env "PATH=$vm_path" --cwd "$src_root" -- sh -c "${start:-echo 'vcan0 is up; try: candump vcan0 &  cansend vcan0 123#11'}"
