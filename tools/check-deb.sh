#!/usr/bin/env bash
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
# Checks the stewartd Debian package (tools/build-deb.sh makes it):
#   1. lintian: no error or warning (accepted tags are overridden in packaging/lintian-overrides with
#      the reason; docs/packaging.md lists them)
#   2. contents: binaries, unit, sysusers entry, configs as conffiles, docs, man pages, maintainer scripts
#   3. installed into a throwaway root with dpkg --root (maintainer scripts run outside it with
#      DPKG_ROOT set): the user and group created by systemd-sysusers --root, every installed unit
#      passes systemd-analyze verify --root with the installed binaries, the installed daemon validates
#      the installed configs, the tools default to the installed rig, the man pages cover the options;
#      then an upgrade keeps a locally edited conffile, a removal keeps the conffiles, a purge removes
#      them and the state directory.
#   tools/check-deb.sh path/to/stewartd_VERSION_ARCH.deb
set -euo pipefail
deb=$(realpath "$1")
work=$(mktemp -d /tmp/stewartd-check-deb.XXXXXX)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "check-deb: FAIL: $*" >&2; failures=$((failures + 1)); }
pass() { echo "check-deb: ok: $*"; }

# ---- 1. lintian ----
# --fail-on warning: any warning or error not overridden fails; info/pedantic tags are printed only.
if lintian --fail-on error,warning --display-level ">=info" --show-overrides "$deb" >"$work/lintian.txt" 2>&1; then
  pass "lintian: no error or warning ($(grep -c '^[EWIP]: ' "$work/lintian.txt" || true) tags at info level or below," \
    "$(grep -c '^O: ' "$work/lintian.txt" || true) overridden)"
else
  fail "lintian"
fi
sed 's/^/  lintian: /' "$work/lintian.txt"

# ---- 2. contents ----
dpkg-deb -c "$deb" | awk '{print $6}' | sed 's|^\./|/|; s|/$||' | sort >"$work/files"
expect_file() { grep -qxF "$1" "$work/files" || fail "the package lacks $1"; }
for f in /usr/sbin/stewartd /usr/bin/stewartctl /usr/bin/stewart-kin /usr/bin/stewart-plan /usr/bin/stewart-drivesim \
  /usr/bin/stewart-udp-send /usr/share/man/man1/stewart-udp-send.1.gz \
  /lib/systemd/system/stewartd.service /usr/lib/sysusers.d/stewartd.conf \
  /etc/stewartd/stewartd-canopen.yaml /etc/stewartd/stewartd-virtual.yaml /etc/stewartd/rigs/paper-rig.yaml \
  /usr/share/doc/stewartd/copyright /usr/share/doc/stewartd/changelog.gz /usr/share/doc/stewartd/README.md \
  /usr/share/doc/stewartd/daemon.md /usr/share/doc/stewartd/packaging.md \
  /usr/share/man/man8/stewartd.8.gz /usr/share/man/man1/stewartctl.1.gz /usr/share/man/man1/stewart-kin.1.gz \
  /usr/share/man/man1/stewart-plan.1.gz /usr/share/man/man1/stewart-drivesim.1.gz; do
  expect_file "$f"
done
if grep -qE '^/usr/(include|lib/cmake)|\.a$' "$work/files"; then fail "the runtime package holds development files"; fi
dpkg-deb -e "$deb" "$work/control"
# Every file under /etc is a conffile, and every conffile is a file of the package.
dpkg-deb -c "$deb" | awk '$1 ~ /^-/ {print $6}' | sed 's|^\./|/|' | grep '^/etc/' | sort >"$work/etc-files" || true
touch "$work/control/conffiles"   # a package without conffiles has no such file
sort "$work/control/conffiles" >"$work/conffiles"
if diff -u "$work/etc-files" "$work/conffiles" >"$work/conffiles.diff"; then
  pass "conffiles: $(wc -l <"$work/conffiles") files under /etc/stewartd"
else
  fail "conffiles differ from the files under /etc:"; cat "$work/conffiles.diff" >&2
fi
for s in postinst prerm postrm; do [ -x "$work/control/$s" ] || fail "maintainer script $s missing"; done
grep -q 'systemd-sysusers' "$work/control/postinst" || fail "postinst does not run systemd-sysusers"
if grep -Eq '^\s*(systemctl|deb-systemd-invoke|deb-systemd-helper)\b[^#]*\b(start|restart|enable|unmask)\b' \
  "$work/control/postinst"; then
  fail "postinst enables or starts the service (it must not on a motion rig)"
fi
pass "contents: $(wc -l <"$work/files") paths"

# ---- 3. throwaway root ----
root=$work/root
mkdir -p "$root/var/lib/dpkg/info" "$root/var/lib/dpkg/updates"
touch "$root/var/lib/dpkg/status"
# The root has no systemd or libraries of its own: dependencies are not installed (--force-depends);
# the scripts run with the host's tools and DPKG_ROOT=$root (--force-script-chrootless).
dpkg_root() { dpkg --root="$root" --force-script-chrootless --force-depends --log=/dev/null "$@"; }
dpkg_root -i "$deb" >"$work/dpkg-install.txt" 2>&1 || { cat "$work/dpkg-install.txt" >&2; fail "dpkg --root -i"; }
status=$(dpkg-query --admindir="$root/var/lib/dpkg" -W -f='${Status}' stewartd 2>/dev/null || true)
[ "$status" = "install ok installed" ] && pass "installed into $root" || fail "package status '$status'"

# The changelog's latest entry is this version (packaging/changelog follows the project version).
top=$(zcat "$root/usr/share/doc/stewartd/changelog.gz" | head -1)
[[ $top == "stewartd ($(dpkg-deb -f "$deb" Version)) "* ]] && pass "changelog: $top" ||
  fail "the latest changelog entry '$top' is not version $(dpkg-deb -f "$deb" Version)"

# The user and group from the sysusers entry (applied by postinst).
if grep -q '^stewartd:x:[0-9]*:[0-9]*:stewartd motion controller:/var/lib/stewartd:/usr/sbin/nologin$' \
  "$root/etc/passwd" 2>/dev/null; then
  uid=$(awk -F: '$1 == "stewartd" {print $3}' "$root/etc/passwd")
  [ "$uid" -lt 1000 ] && pass "system user stewartd (uid $uid, no login)" || fail "stewartd uid $uid is not a system uid"
else
  fail "no stewartd system user in the root's /etc/passwd:"; cat "$root/etc/passwd" >&2 || true
fi
grep -q '^stewartd:x:' "$root/etc/group" 2>/dev/null && pass "group stewartd" || fail "no stewartd group"
# The entry is also accepted on its own (a fresh root, the file as installed).
mkdir -p "$work/sysusers-root/etc"
# (A line it cannot parse is reported as file:line: and makes the exit status non-zero.)
if systemd-sysusers --root="$work/sysusers-root" "$root/usr/lib/sysusers.d/stewartd.conf" >"$work/sysusers.txt" 2>&1 &&
  ! grep -q 'stewartd.conf:[0-9]*:' "$work/sysusers.txt" && grep -q "Creating user 'stewartd'" "$work/sysusers.txt"; then
  pass "systemd-sysusers applies stewartd.conf to a fresh root without a complaint"
else
  fail "systemd-sysusers: $(cat "$work/sysusers.txt")"
fi

# Units: the rest of the OS's units come from the host, the package's from the root.
cp -rn /lib/systemd/system/. "$root/lib/systemd/system/"
units=$(grep -E '^/lib/systemd/system/[^/]+\.(service|socket|timer)$' "$work/files" || true)
for unit in $units; do
  for exe in $(sed -nE 's/^Exec[A-Za-z]*=[-@:+!]*(\/[^ ]+).*/\1/p' "$root$unit" | sort -u); do
    [ -x "$root$exe" ] && grep -qxF "$exe" "$work/files" || fail "$unit runs $exe, which the package does not install"
  done
  if systemd-analyze verify --man=no --root="$root" "$unit" >"$work/verify.txt" 2>&1; then
    pass "systemd-analyze verify $unit"
  else
    fail "systemd-analyze verify $unit:"; cat "$work/verify.txt" >&2
  fi
  # Documentation=: man pages and file:// paths the package installs (verify --man=no: the host has none).
  for doc in $(sed -n 's/^Documentation=//p' "$root$unit"); do
    case "$doc" in
      man:*) path=$(sed -E 's|^man:([^()]+)\(([0-9a-z]+)\)$|/usr/share/man/man\2/\1.\2.gz|' <<<"$doc") ;;
      file://*) path=${doc#file://} ;;
      *) continue ;;
    esac
    [ -f "$root$path" ] || fail "$unit: Documentation=$doc is not installed ($path)"
  done
done
[ -n "$units" ] || fail "no systemd unit installed"

# The installed daemon accepts the installed configs (rig path relative to the config file).
for config in stewartd-canopen.yaml stewartd-virtual.yaml; do
  if "$root/usr/sbin/stewartd" --config "$root/etc/stewartd/$config" --check-config >"$work/check.txt" 2>&1 &&
    grep -q 'configuration OK' "$work/check.txt"; then
    pass "stewartd --check-config /etc/stewartd/$config"
  else
    fail "stewartd --check-config $config:"; cat "$work/check.txt" >&2
  fi
done
grep -q 'ExecStart=/usr/sbin/stewartd --config /etc/stewartd/stewartd-canopen.yaml' \
  "$root/lib/systemd/system/stewartd.service" || fail "the unit does not start the installed canopen config"
# The rig tools default to the installed rig and plot script, not to a build tree.
"$root/usr/bin/stewart-kin" --help >"$work/kin-help.txt" 2>&1 || true
grep -q '/etc/stewartd/rigs/paper-rig.yaml' "$work/kin-help.txt" &&
  grep -q '/usr/share/stewartd/plot_workspace.py' "$work/kin-help.txt" &&
  [ -x "$root/usr/share/stewartd/plot_workspace.py" ] && pass "stewart-kin defaults to the installed rig" ||
  fail "stewart-kin's defaults do not point to the installed rig and plot script: $(grep -E 'config|plot' "$work/kin-help.txt")"
if grep -rq "$(dirname "$(dirname "$(realpath "$0")")")" "$root/usr/bin" "$root/usr/sbin" 2>/dev/null; then
  fail "an installed binary names the source tree"
fi

# The man pages name every option and command of the installed programs.
if "$(dirname "$0")/check-man-pages.sh" "$root/usr/sbin/stewartd" "$root/usr/share/man/man8/stewartd.8.gz" \
  "$root/usr/bin/stewartctl" "$root/usr/share/man/man1/stewartctl.1.gz" >"$work/man.txt" 2>&1; then
  pass "$(cat "$work/man.txt")"
else
  fail "man pages:"; cat "$work/man.txt" >&2
fi

# Upgrade to a newer version (this package repacked as VERSION+check1, both configs changed in it) after
# a local edit of one config: with --force-confold (a non-interactive upgrade) the edited file stays and
# the package's new one lands beside it as .dpkg-dist; the unedited one is replaced; postinst says that a
# running daemon keeps the old version.
echo "# edited on the rig" >>"$root/etc/stewartd/stewartd-canopen.yaml"
version=$(dpkg-deb -f "$deb" Version)
dpkg-deb -R "$deb" "$work/next"
sed -i "s/^Version: .*/Version: $version+check1/" "$work/next/DEBIAN/control"
for config in stewartd-canopen.yaml stewartd-virtual.yaml; do
  echo "# changed in $version+check1" >>"$work/next/etc/stewartd/$config"
done
(cd "$work/next" && find . -type f ! -path './DEBIAN/*' -printf '%P\0' | xargs -0 md5sum >DEBIAN/md5sums)
dpkg-deb --root-owner-group -b "$work/next" "$work/next.deb" >/dev/null
dpkg_root --force-confold -i "$work/next.deb" >"$work/dpkg-upgrade.txt" 2>&1 ||
  { cat "$work/dpkg-upgrade.txt" >&2; fail "upgrade to $version+check1"; }
if grep -q '^# edited on the rig$' "$root/etc/stewartd/stewartd-canopen.yaml" &&
  grep -q "^# changed in $version+check1\$" "$root/etc/stewartd/stewartd-canopen.yaml.dpkg-dist" &&
  grep -q "^# changed in $version+check1\$" "$root/etc/stewartd/stewartd-virtual.yaml"; then
  pass "upgrade: the edited conffile kept (new one as .dpkg-dist), the unedited one updated"
else
  fail "upgrade conffile handling: $(ls "$root/etc/stewartd")"
fi
grep -q "upgraded from $version; a running stewartd keeps the old version" "$work/dpkg-upgrade.txt" ||
  fail "postinst did not say that a running daemon keeps the old version"
grep -q '^stewartd:' "$root/etc/passwd" && [ "$(grep -c '^stewartd:' "$root/etc/passwd")" = 1 ] ||
  fail "the upgrade lost or duplicated the user"

# Removal keeps the conffiles and the user; purge removes conffiles and the state directory.
mkdir -p "$root/var/lib/stewartd" && touch "$root/var/lib/stewartd/run.csv"
dpkg_root -r stewartd >"$work/dpkg-remove.txt" 2>&1 || { cat "$work/dpkg-remove.txt" >&2; fail "dpkg -r"; }
[ ! -e "$root/usr/sbin/stewartd" ] && [ -f "$root/etc/stewartd/stewartd-canopen.yaml" ] &&
  pass "remove: program gone, conffiles kept" || fail "remove did not keep the conffiles (or left the program)"
dpkg_root -P stewartd >"$work/dpkg-purge.txt" 2>&1 || { cat "$work/dpkg-purge.txt" >&2; fail "dpkg -P"; }
[ ! -e "$root/etc/stewartd/stewartd-canopen.yaml" ] && [ ! -e "$root/var/lib/stewartd" ] &&
  grep -q '^stewartd:' "$root/etc/passwd" && pass "purge: conffiles and state gone, system user kept" ||
  fail "purge left conffiles or /var/lib/stewartd, or removed the user"

if [ "$failures" -ne 0 ]; then
  echo "check-deb: $failures check(s) failed for $(basename "$deb")" >&2
  exit 1
fi
echo "check-deb: all checks passed for $(basename "$deb")"
