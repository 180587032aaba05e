#!/usr/bin/env bash
# Writes a Cyclone DDS config for unicast discovery: make-peers-config.sh INTERFACE PEER_ADDR... > cyclonedds.xml
# INTERFACE is an interface name (eth0, wlan0) or the host's own IPv4 address on that interface
# (useful in containers, where interface names depend on the order networks were attached).
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 INTERFACE PEER_ADDRESS..." >&2; exit 2; }
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
iface="$1"; shift
peers=""
for p in "$@"; do peers+="        <Peer address=\"$p\"/>"$'\n'; done
peers="${peers%$'\n'}"
template="$(cat "$here/unicast-peers.xml.in")"
if [[ "$iface" =~ ^[0-9]+\.[0-9]+\.[0-9]+\.[0-9]+$ ]]; then
  template="${template//name=\"@INTERFACE@\"/address=\"$iface\"}"
else
  template="${template//@INTERFACE@/$iface}"
fi
printf '%s\n' "${template//@PEERS@/$peers}"
