#!/bin/sh
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# /init of the throwaway CAN VM (busybox sh). Brings up a real kernel CAN stack (vcan0 up, vcan1
# present but down, for "interface down" tests), runs the payload's /payload/run.sh and prints
#   STEWART-VM-EXIT <status>
# on the serial console, then powers off. A missing payload is an explicit failure, not a pass.
export PATH=/bin:/sbin:/usr/bin:/usr/sbin HOME=/root TERM=vt100
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev 2>/dev/null
mkdir -p /dev/pts /dev/shm && mount -t devpts devpts /dev/pts && mount -t tmpfs tmpfs /dev/shm
chmod 1777 /tmp  # the initramfs root is already RAM-backed; a tmpfs here would hide payload files under /tmp
mount -t tmpfs tmpfs /run
/sbin/ip link set lo up

fail() { echo "STEWART-VM-ERROR $*"; echo "STEWART-VM-EXIT 125"; sync; poweroff -f; }

for m in $(cat /lib/modules/order); do
  insmod "/lib/modules/$m.ko" || fail "insmod $m failed"
done
/sbin/ip link add dev vcan0 type vcan || fail "cannot create vcan0"
/sbin/ip link set up vcan0 || fail "cannot bring vcan0 up"
/sbin/ip link add dev vcan1 type vcan || fail "cannot create vcan1"
echo "STEWART-VM-READY kernel $(uname -r), vcan0 up, uptime $(cut -d' ' -f1 /proc/uptime) s"

[ -x /payload/run.sh ] || fail "payload missing: /payload/run.sh not found (appended archive not unpacked?)"
cd /payload
if grep -q 'stewart.interactive' /proc/cmdline; then
  echo "STEWART-VM: interactive shell on vcan0 (exit or Ctrl-D powers off; Ctrl-A X kills qemu)"
  /payload/run.sh
  status=$?
  echo "STEWART-VM: command exited with $status; shell follows"
  setsid cttyhack sh -l
else
  /payload/run.sh
  status=$?
fi
echo "STEWART-VM-EXIT $status"
sync
poweroff -f
