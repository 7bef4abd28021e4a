#!/bin/bash
# The settings the daemon depends on, which a hardening score would not defend: real-time scheduling and
# locked memory must stay possible, the board reachable, the notify and watchdog protocol in place.
# usage: check_unit_settings.sh <unit>
set -eu
unit=$1
fail() { echo "check_unit_settings: $*" >&2; exit 1; }

for line in Type=notify NotifyAccess=main Restart=on-failure User=cellguard Group=cellguard \
            SupplementaryGroups=iocard LimitRTPRIO=99 LimitMEMLOCK=infinity RuntimeDirectory=cellguard \
            LogsDirectory=cellguard "DeviceAllow=/dev/comedi0 rw" ProtectSystem=strict NoNewPrivileges=yes \
            "RestrictAddressFamilies=AF_UNIX AF_INET AF_INET6"; do
  grep -qx "$line" "$unit" || fail "missing '$line'"
done
grep -Eqx 'WatchdogSec=[0-9]+s' "$unit" || fail "no WatchdogSec="
# Each of these would break the real-time set-up or hide /dev/comedi0.
for key in RestrictRealtime PrivateDevices PrivateUsers DynamicUser CPUSchedulingPolicy; do
  ! grep -Eq "^$key=" "$unit" || fail "$key= must not be set (see the comments in the unit)"
done
echo "check_unit_settings: $(basename "$unit") keeps real time, the board and the notify protocol"
