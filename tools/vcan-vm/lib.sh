# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# Shared by build-vm.sh and vm-run.sh (sourced).

# copy_libs ROOT FILE: copies the shared libraries `ldd FILE` lists (and the dynamic loader) into ROOT
# at their absolute paths, dereferencing symlinks (/lib64 -> /lib/x86_64-linux-gnu on merged-/usr hosts).
copy_libs() {
  local root=$1 file=$2 lib
  ldd "$file" 2>/dev/null | awk '/=> \// { print $3 } /^\t\/[^ ]+ \(/ { print $1 }' | while read -r lib; do
    [ -e "$root$lib" ] || { mkdir -p "$(dirname "$root$lib")"; cp -L "$lib" "$root$lib"; }
  done
}
