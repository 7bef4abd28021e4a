#!/bin/bash
# systemd-analyze verify on a test copy of cellguard.service whose executables are the build tree's.
# verify needs every ExecStart=/ExecReload= binary to exist; the copy points at <bindir>, which this script
# fills with links to the build's cellguard and cellguardd (a placeholder until the daemon is built).
# verify fails (exit code) on missing executables or unloadable dependencies, but only warns about unknown
# keys or values it cannot parse: any line naming the unit counts as a failure too.
# usage: verify_unit.sh <systemd-analyze> <unit> <bindir> <cellguard> <cellguardd>
set -u
analyze=$1 unit=$2 bindir=$3 cellguard=$4 cellguardd=$5

mkdir -p "$bindir"
ln -sf "$cellguard" "$bindir/cellguard"
ln -sf "$cellguardd" "$bindir/cellguardd"

# A fixed log level, the system's unit path (dependencies such as sysinit.target come from the systemd
# package), and no manual page look-ups (a container has no man pages).
out=$(env -u SYSTEMD_UNIT_PATH SYSTEMD_LOG_LEVEL=warning "$analyze" verify --man=no "$unit" 2>&1)
rc=$?
[ -n "$out" ] && printf '%s\n' "$out"
if [ $rc -ne 0 ]; then
  echo "verify_unit: systemd-analyze verify failed with exit code $rc" >&2
  exit 1
fi
if printf '%s\n' "$out" | grep -q "$(basename "$unit")"; then
  echo "verify_unit: systemd-analyze reports problems in $(basename "$unit")" >&2
  exit 1
fi
echo "verify_unit: $(basename "$unit") verified"
