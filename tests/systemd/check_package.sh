#!/bin/bash
# Builds the Debian package with cpack into a temporary folder and checks its control data (name,
# maintainer, dependencies found by dpkg-shlibdeps, maintainer scripts, conffiles) and its contents
# (executables, unit, snippets, udev rule, configuration) with their modes.
# usage: check_package.sh <cpack> <CPackConfig.cmake> <work folder> <bindir> <confdir> <unitdir>
#                         <sysusersdir> <tmpfilesdir> <udevrulesdir> <with daemon: 0|1>
set -eu
cpack=$1 cpack_config=$2 work=$3 bindir=$4 confdir=$5 unitdir=$6 sysusersdir=$7 tmpfilesdir=$8 udevdir=$9
with_daemon=${10}
fail() { echo "check_package: $*" >&2; exit 1; }

rm -rf "$work"
mkdir -p "$work"
start=$(date +%s.%N)
"$cpack" --config "$cpack_config" -G DEB -B "$work" >"$work/cpack.log" 2>&1 || { cat "$work/cpack.log"; fail "cpack failed"; }
end=$(date +%s.%N)
deb=$(find "$work" -maxdepth 1 -name 'cellguard_*.deb' | head -n 1)
[ -n "$deb" ] || { cat "$work/cpack.log"; fail "no cellguard_*.deb in $work"; }
echo "check_package: built $(basename "$deb") ($(stat -c %s "$deb") bytes) in $(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }') s"

dpkg-deb --field "$deb"
field() { dpkg-deb --field "$deb" "$1"; }
[ "$(field Package)" = cellguard ] || fail "Package is not cellguard"
[ -n "$(field Maintainer)" ] || fail "no Maintainer"
[ -n "$(field Description)" ] || fail "no Description"
depends=$(field Depends)
libs="libc6 libstdc++6 libyaml-cpp"
[ "$with_daemon" = 1 ] && libs="$libs libcomedi0"  # the daemon opens the DAQ board through comedilib
for lib in $libs; do
  printf '%s' "$depends" | grep -q "$lib" || fail "Depends lacks $lib (dpkg-shlibdeps): $depends"
done

control=$(dpkg-deb --ctrl-tarfile "$deb" | tar -tvf -)
for script in postinst prerm postrm; do
  printf '%s\n' "$control" | grep -Eq "^-rwxr-xr-x .* \./$script$" || fail "$script missing or not 0755"
  dpkg-deb --ctrl-tarfile "$deb" | tar -xOf - "./$script" | sh -n || fail "$script is not valid sh"
done
conffiles=$(dpkg-deb --ctrl-tarfile "$deb" | tar -xOf - ./conffiles)
for f in cellguard.yaml cell-pc.yaml spots/irb140-20.yaml spots/irb140-22.yaml; do
  printf '%s\n' "$conffiles" | grep -qx "$confdir/$f" || fail "$confdir/$f is not a conffile"
done

contents=$(dpkg-deb --contents "$deb")
expect() {  # <permissions as tar lists them> <absolute path>
  printf '%s\n' "$contents" | grep -Eq "^$1 root/root +[0-9]+ [-0-9]+ [:0-9]+ \.$2$" ||
    fail "$2 missing or without $1 root/root"
}
expect -rwxr-xr-x "$bindir/cellguard"
[ "$with_daemon" = 1 ] && expect -rwxr-xr-x "$bindir/cellguardd"
expect -rw-r--r-- "$unitdir/cellguard.service"
expect -rw-r--r-- "$sysusersdir/cellguard.conf"
expect -rw-r--r-- "$tmpfilesdir/cellguard.conf"
expect -rw-r--r-- "$udevdir/91-cellguard-comedi.rules"
for f in cellguard.yaml cell-pc.yaml robots/irb140.urdf spots/irb140-20.yaml spots/irb140-22.yaml calibration/spot-07.yaml; do
  expect -rw-r--r-- "$confdir/$f"
done
echo "check_package: control data and contents as expected"
