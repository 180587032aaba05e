#!/usr/bin/env bash
# Checks deploy/systemd/ama-onboard@.service with systemd-analyze: `verify` must print nothing (any
# warning fails), and the offline `security` review must rate the unit's exposure at most 2.0
# ("OK"). The unit is checked inside a scratch root holding it, the system's units and a stand-in
# for /usr/local/bin/ama-onboard. Skipped, with the reason, when systemd-analyze is not installed.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
command -v systemd-analyze >/dev/null || { echo "SKIPPED: systemd-analyze is not installed (Debian package systemd)"; exit 77; }
units=/usr/lib/systemd/system; [ -d "$units" ] || units=/lib/systemd/system
[ -f "$units/sysinit.target" ] || { echo "SKIPPED: no systemd units in $units to verify against"; exit 77; }
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/usr/local/bin" "$tmp/etc/systemd/system" "$tmp/usr/lib/systemd"
cp -r "$units" "$tmp/usr/lib/systemd/system"
cp /bin/true "$tmp/usr/local/bin/ama-onboard"
cp "$here/ama-onboard@.service" "$tmp/etc/systemd/system/"
out="$(systemd-analyze verify --root="$tmp" ama-onboard@uav1.service 2>&1)" || { echo "$out"; echo "FAIL: verify"; exit 1; }
[ -z "$out" ] || { echo "$out"; echo "FAIL: systemd-analyze verify warns"; exit 1; }
echo "systemd-analyze verify ama-onboard@uav1.service: no warnings"
sec="$(systemd-analyze security --offline=yes --root="$tmp" ama-onboard@uav1.service 2>&1 | tail -n 1)"
echo "$sec"
level="$(sed -n 's/.*exposure level for [^:]*: \([0-9.]*\).*/\1/p' <<<"$sec")"
[ -n "$level" ] || { echo "FAIL: no exposure level in: $sec"; exit 1; }
awk -v l="$level" 'BEGIN { exit !(l <= 2.0) }' || { echo "FAIL: exposure $level above 2.0"; exit 1; }
grep -q '^ProtectSystem=strict$' "$here/ama-onboard@.service" || { echo "FAIL: ProtectSystem=strict missing"; exit 1; }
grep -q '^User=ama$' "$here/ama-onboard@.service" || { echo "FAIL: the unit does not run as its own user"; exit 1; }
echo "systemd unit: 2 passed, 0 failed"
