#!/bin/bash
# Applies the sysusers and tmpfiles snippets to an empty root folder (systemd-sysusers/-tmpfiles --root)
# and checks the user, its groups and the directories with their owner and mode.
# usage: check_snippets.sh <sysusers.conf> <tmpfiles.conf> <work folder>
set -eu
sysusers=$1 tmpfiles=$2 root=$3
fail() { echo "check_snippets: $*" >&2; exit 1; }

rm -rf "$root"
mkdir -p "$root/etc"
env SYSTEMD_LOG_LEVEL=warning systemd-sysusers --root="$root" "$sysusers"
grep -q '^cellguard:x:[0-9]*:[0-9]*:.*:/usr/sbin/nologin$' "$root/etc/passwd" || fail "no user cellguard"
grep -q '^cellguard:x:[0-9]*:' "$root/etc/group" || fail "no group cellguard"
grep -Eq '^iocard:x:[0-9]+:(.*,)?cellguard(,.*)?$' "$root/etc/group" || fail "cellguard is not in iocard"

env SYSTEMD_LOG_LEVEL=warning systemd-tmpfiles --root="$root" --create "$tmpfiles"
uid=$(awk -F: '$1 == "cellguard" { print $3 }' "$root/etc/passwd")
gid=$(awk -F: '$1 == "cellguard" { print $3 }' "$root/etc/group")
for dir in run/cellguard var/log/cellguard; do
  [ -d "$root/$dir" ] || fail "/$dir was not created"
  got=$(stat -c '%a %u %g' "$root/$dir")
  [ "$got" = "750 $uid $gid" ] || fail "/$dir is '$got' (mode uid gid), expected '750 $uid $gid'"
done
echo "check_snippets: user, groups and directories as expected"
