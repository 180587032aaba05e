#!/usr/bin/env bash
# Writes the Cyclone DDS configuration of one participant of a fleet PKI (deploy/security/make-pki.sh)
# on standard output:
#   make-config.sh PARTICIPANT_DIR local                         one machine, loopback
#   make-config.sh PARTICIPANT_DIR peers INTERFACE PEER_ADDR...  hosts without multicast (unicast peers);
#                                                                INTERFACE is a name or the host's IPv4
#                                                                address on it (containers)
# The DDS Security plugins are taken from $AMA_DDS_SECURITY_PLUGINS, else from the directory of
# Debian's libddsc0debian (/usr/lib/<multiarch>/libddsc0debian). With $AMA_SECURITY_DIR_AS set, the
# configuration names the participant's files under that directory instead (where a container or
# another host will see PARTICIPANT_DIR, e.g. AMA_SECURITY_DIR_AS=/etc/ama/security).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ $# -ge 2 ] || { echo "usage: $0 PARTICIPANT_DIR local | PARTICIPANT_DIR peers INTERFACE PEER_ADDRESS..." >&2; exit 2; }
[ -d "$1" ] || { echo "make-config.sh: no participant directory $1 (make it with deploy/security/make-pki.sh)" >&2; exit 1; }
dir="$(cd "$1" && pwd)"; mode="$2"; shift 2
for f in identity_ca.pem cert.pem key.pem permissions_ca.pem governance.p7s permissions.p7s; do
  [ -f "$dir/$f" ] || { echo "make-config.sh: $dir/$f missing (make it with deploy/security/make-pki.sh)" >&2; exit 1; }
done
plugins="${AMA_DDS_SECURITY_PLUGINS:-}"
if [ -z "$plugins" ]; then
  lib="$(dpkg -L libddsc0debian 2>/dev/null | grep '/libdds_security_auth.so$' | head -n 1 || true)"
  if [ -n "$lib" ]; then plugins="$(dirname "$lib")"
  else plugins="/usr/lib/$(gcc -dumpmachine 2>/dev/null || echo "$(uname -m)-linux-gnu")/libddsc0debian"; fi
fi
[ -f "$plugins/libdds_security_auth.so" ] || echo "make-config.sh: warning: no DDS Security plugins in $plugins" >&2
name="$(basename "$dir")"
dir="${AMA_SECURITY_DIR_AS:-$dir}"
security="$(cat "$here/security.xml.in")"
security="${security//@PLUGINS@/$plugins}"; security="${security//@DIR@/$dir}"; security="${security//@NAME@/$name}"
case "$mode" in
  local) template="$(cat "$here/secure-local.xml.in")" ;;
  peers)
    [ $# -ge 2 ] || { echo "usage: $0 PARTICIPANT_DIR peers INTERFACE PEER_ADDRESS..." >&2; exit 2; }
    template="$(cat "$here/secure-peers.xml.in")"
    if [[ "$1" =~ ^[0-9]+\.[0-9]+\.[0-9]+\.[0-9]+$ ]]; then   # the host's address on that interface
      template="${template//name=\"@INTERFACE@\"/address=\"$1\"}"
    else
      template="${template//@INTERFACE@/$1}"
    fi
    shift
    peers=""
    for p in "$@"; do peers+="        <Peer address=\"$p\"/>"$'\n'; done
    template="${template//@PEERS@/${peers%$'\n'}}"
    ;;
  *) echo "make-config.sh: mode must be local or peers" >&2; exit 2 ;;
esac
template="${template//@NAME@/$name}"
printf '%s\n' "${template//@SECURITY@/$security}"
