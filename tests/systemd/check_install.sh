#!/bin/bash
# cmake --install into a DESTDIR folder; checks that every expected file is there with its mode, that the
# installed unit names the installed executables and configuration, and that the installed configuration
# loads from its new place (its relative paths still resolve).
# usage: check_install.sh <cmake> <build dir> <DESTDIR> <bindir> <confdir> <unitdir> <sysusersdir>
#                         <tmpfilesdir> <udevrulesdir> <docdir> <with daemon: 0|1>
set -eu
cmake=$1 build=$2 dest=$3 bindir=$4 confdir=$5 unitdir=$6 sysusersdir=$7 tmpfilesdir=$8 udevdir=$9
docdir=${10} with_daemon=${11}
fail() { echo "check_install: $*" >&2; exit 1; }

rm -rf "$dest"
DESTDIR="$dest" "$cmake" --install "$build" >/dev/null

expect() {  # <mode> <absolute path>
  [ -f "$dest$2" ] || fail "$2 is not installed"
  local mode
  mode=$(stat -c '%a' "$dest$2")
  [ "$mode" = "$1" ] || fail "$2 has mode $mode, expected $1"
}
expect 755 "$bindir/cellguard"
if [ "$with_daemon" = 1 ]; then
  expect 755 "$bindir/cellguardd"
else
  [ ! -e "$dest$bindir/cellguardd" ] || fail "cellguardd is installed although the target does not exist"
fi
for f in cellguard.yaml cell-pc.yaml robots/irb140.urdf spots/irb140-20.yaml spots/irb140-22.yaml calibration/nominal.yaml \
         calibration/spot-07.yaml calibration/spot-07-pairs.csv scenarios/pick-and-place.yaml; do
  expect 644 "$confdir/$f"
done
expect 644 "$unitdir/cellguard.service"
expect 644 "$sysusersdir/cellguard.conf"
expect 644 "$tmpfilesdir/cellguard.conf"
expect 644 "$udevdir/91-cellguard-comedi.rules"
expect 644 "$docdir/README.md"
expect 644 "$docdir/README.systemd.md"

unit="$dest$unitdir/cellguard.service"
grep -qx "ExecStart=$bindir/cellguardd --config $confdir/cellguard.yaml" "$unit" || fail "unit: wrong ExecStart"
grep -qx "ExecReload=$bindir/cellguard reload" "$unit" || fail "unit: wrong ExecReload"
! grep -n '@[A-Z_]*@' "$unit" || fail "unit: unconfigured @VARIABLES@ left"

# Both shipped configurations load from the installed layout.
for config in cellguard.yaml cell-pc.yaml; do
  "$dest$bindir/cellguard" kinematics --config "$dest$confdir/$config" --q 0,0,0,0,0,0 >/dev/null ||
    fail "the installed $config does not load"
done
echo "check_install: $(cd "$dest" && find . -type f | wc -l) files installed as expected"
