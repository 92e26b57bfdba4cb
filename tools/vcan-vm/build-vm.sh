#!/usr/bin/env bash
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# Builds (once) and caches the throwaway CAN VM under <build-dir>/vcan-vm/:
#   vmlinux        Debian 12's own kernel, decompressed ELF (booted through its PVH entry: no BIOS, no
#                  in-guest decompression)
#   base.cpio.gz   busybox-static, /sbin/ip (iproute2), can-utils, the CAN kernel modules and /init,
#                  padded to a 512-byte boundary so that a payload archive can be appended
#   kernel.txt     the kernel package the cache was built from
# Usage: tools/vcan-vm/build-vm.sh --build-dir DIR [--rebuild]
# Needs: apt-get (download only, no root), dpkg-deb, xz, gzip, busybox-static, can-utils, iproute2, binutils.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib.sh"

build_dir="" rebuild=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build_dir=$2; shift 2 ;;
    --rebuild) rebuild=1; shift ;;
    *) echo "build-vm: unknown argument '$1' (usage: build-vm.sh --build-dir DIR [--rebuild])" >&2; exit 2 ;;
  esac
done
[ -n "$build_dir" ] || { echo "build-vm: --build-dir DIR is required" >&2; exit 2; }
mkdir -p "$build_dir/vcan-vm"
vm=$(cd "$build_dir/vcan-vm" && pwd)

die() { echo "build-vm: $*" >&2; exit 1; }
for tool in busybox dpkg-deb xz gzip objcopy apt-get apt-cache ldd; do
  command -v "$tool" >/dev/null || die "'$tool' is missing; run tools/install-deps.sh (busybox-static, binutils, xz-utils, apt)"
done
busybox_bin=$(command -v busybox)
ldd "$busybox_bin" >/dev/null 2>&1 && die "$busybox_bin is dynamically linked; install busybox-static"

# One builder at a time per cache (parallel ctest / CI jobs).
exec 9>"$vm/.lock"
flock 9

if [ "$rebuild" = 1 ]; then rm -f "$vm/vmlinux" "$vm/base.cpio.gz" "$vm/kernel.txt"; fi
if [ -s "$vm/vmlinux" ] && [ -s "$vm/base.cpio.gz" ] && [ -s "$vm/kernel.txt" ] && [ "$here/init.sh" -ot "$vm/base.cpio.gz" ] && [ "$0" -ot "$vm/base.cpio.gz" ]; then
  exit 0
fi

t0=$(date +%s)
# ---- kernel package: the versioned image package linux-image-amd64 depends on ----
pkg=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/ { print $2; exit }')
[ -n "$pkg" ] || die "cannot find the versioned kernel package (apt-cache depends linux-image-amd64 gave nothing); run 'sudo apt-get update'"
dl="$vm/download"
mkdir -p "$dl"
deb=$(ls "$dl"/"${pkg}"_*.deb 2>/dev/null | head -1 || true)
if [ -z "$deb" ]; then
  rm -f "$dl"/*.deb
  echo "build-vm: downloading $pkg (Debian's kernel, about 70 MB)" >&2
  sandbox=()
  [ "$(id -u)" -eq 0 ] && sandbox=(-o APT::Sandbox::User=root)  # _apt cannot write into a root-owned build dir
  (cd "$dl" && apt-get download -q "${sandbox[@]}" "$pkg" >/dev/null) ||
    die "apt-get download $pkg failed (stale package lists? run 'sudo apt-get update')"
  deb=$(ls "$dl"/"${pkg}"_*.deb | head -1)
fi

ex="$vm/extract"
rm -rf "$ex" && mkdir -p "$ex"
dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$ex" --wildcards './boot/vmlinuz-*' \
  './lib/modules/*/kernel/net/can/*' './lib/modules/*/kernel/drivers/net/can/*'
vmlinuz=$(ls "$ex"/boot/vmlinuz-* | head -1)
kver=${vmlinuz##*/vmlinuz-}

# ---- vmlinuz -> vmlinux: the ELF is the xz stream starting at the first xz magic FD 37 7A 58 5A 00 ----
offset=$(LC_ALL=C grep -obUaP '\xFD7zXZ\x00' "$vmlinuz" | head -1 | cut -d: -f1)
[ -n "$offset" ] || die "no xz stream in $vmlinuz (kernel not xz-compressed?)"
# The pipeline ends with SIGPIPE on tail once xz stops after the first stream: expected.
set +o pipefail
tail -c +$((offset + 1)) "$vmlinuz" | xz -dc --single-stream > "$vm/vmlinux.tmp" 2>/dev/null
set -o pipefail
head -c 4 "$vm/vmlinux.tmp" | grep -q $'\x7fELF' || die "decompressed kernel is not an ELF image"

# ---- base initramfs ----
root="$vm/rootfs"
rm -rf "$root" && mkdir -p "$root"/{bin,sbin,usr/bin,usr/sbin,lib/modules,proc,sys,dev,tmp,run,etc,root,payload}
cp "$busybox_bin" "$root/bin/busybox"
for applet in $("$root/bin/busybox" --list); do
  [ -e "$root/bin/$applet" ] || ln -s busybox "$root/bin/$applet"
done

# Copies an executable and the libraries ldd lists, at the same absolute paths.
copy_with_libs() {
  local src=$1 dst=$2
  mkdir -p "$(dirname "$root$dst")"
  cp -L "$src" "$root$dst"
  copy_libs "$root" "$src"
}
copy_with_libs "$(readlink -f "$(command -v ip)")" /sbin/ip  # called as /sbin/ip: a bare 'ip' is busybox's
for tool in $(dpkg -L can-utils | grep -E '^/usr/bin/'); do
  copy_with_libs "$tool" "/usr/bin/${tool##*/}"
done

# CAN modules in dependency order (from each module's .modinfo depends=).
mods="$root/lib/modules"
find "$ex/lib/modules" -name '*.ko' -exec cp {} "$mods/" \;
for f in "$mods"/*.ko.xz; do [ -e "$f" ] && xz -d "$f"; done
modinfo_depends() {
  objcopy -O binary --only-section=.modinfo "$1" /dev/stdout 2>/dev/null | tr '\0' '\n' | sed -n 's/^depends=//p' | tr ',' ' '
}
order=()
visit() {  # depth-first: dependencies first
  local name=$1 dep
  for done_name in "${order[@]:-}"; do [ "$done_name" = "$name" ] && return 0; done
  [ -e "$mods/$name.ko" ] || die "module $name.ko missing from $pkg"
  for dep in $(modinfo_depends "$mods/$name.ko"); do visit "${dep//_/-}"; done
  order+=("$name")
}
for m in can-dev vcan vxcan can can-raw can-bcm can-gw; do
  [ -e "$mods/$m.ko" ] && visit "$m"
done
printf '%s\n' "${order[@]}" > "$root/lib/modules/order"
cp "$here/init.sh" "$root/init"
chmod +x "$root/init"
echo "$kver" > "$root/etc/kernel-version"

(cd "$root" && find . | LC_ALL=C sort | "$root/bin/busybox" cpio -o -H newc 2>/dev/null) | gzip -6 > "$vm/base.cpio.gz.tmp"
# Pad to 512 bytes: a payload archive appended after an unpadded gzip member makes the kernel report
# "invalid magic at start of compressed archive" and boot without the payload.
truncate -s %512 "$vm/base.cpio.gz.tmp"
mv "$vm/vmlinux.tmp" "$vm/vmlinux"
mv "$vm/base.cpio.gz.tmp" "$vm/base.cpio.gz"
echo "$pkg $(basename "$deb") kernel $kver" > "$vm/kernel.txt"
rm -rf "$ex" "$root"
echo "build-vm: built $vm (kernel $kver, modules: ${order[*]}) in $(( $(date +%s) - t0 )) s" >&2
