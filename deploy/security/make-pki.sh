#!/usr/bin/env bash
# The public key infrastructure of one AMA fleet, made with the openssl CLI (docs/security.md):
#   OUT/ca/identity_ca.{pem,key}      identity CA: signs every participant's certificate
#   OUT/ca/permissions_ca.{pem,key}   permissions CA: signs the governance and permissions documents
#   OUT/governance.{xml,p7s}          discovery and liveliness protected, payloads encrypted, access
#                                     control on every AMA topic, no unauthenticated participants
#   OUT/NAME/                         one directory per participant, all it needs and nothing more:
#     identity_ca.pem permissions_ca.pem governance.p7s   (copies)
#     cert.pem key.pem                ECDSA P-256 identity, subject CN=NAME,O=AMA,OU=ROLE
#     permissions.{xml,p7s}           what NAME may publish and subscribe to (below)
#     cyclonedds.xml                  Cyclone DDS configuration for one machine (loopback); for two
#                                     hosts: deploy/security/make-config.sh OUT/NAME peers IFACE ADDR...
#   ground stations also  package_key.pem (Ed25519, signs packages and commands; keep it there) and
#                         package_key.pem.pub
#   vehicles also         trusted/GROUND.pem: the package keys of every ground station in OUT_DIR
#                         (ama-onboard --trust-key OUT/uav1/trusted/ground1.pem)
# Roles and permissions (per-vehicle partitions "vehicle.<id>", see common/include/ama/wire/topics.hpp):
#   ground    publishes controller, update, module and command in vehicle.*; reads every AMA topic
#             there (what other stations sent included)
#   observer  reads every AMA topic in vehicle.*; publishes nothing
#   vehicle   publishes its own status, ack, event and telemetry in vehicle.<id> and reads its
#             controller, update, module and command there; the vehicle link topics (ama_vehicle_*)
#             of its own bus (ama-onboard --vehicle-link dds and ama-sim serve) in any partition
# usage: make-pki.sh OUT_DIR [--ground NAME]... [--observer NAME]... [--vehicle ID]... [--days N]
#                    [--ca-name TEXT] [--domains MIN-MAX]
#   default: --ground ground1 --observer observer1 --vehicle uav1, 3650 days, domains 0-230 (the most DDS Security documents allow).
#   An existing OUT_DIR/ca is reused (add participants to a fleet by running again with new names).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
usage() { sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'; }
[ $# -ge 1 ] || { usage >&2; exit 2; }
case "$1" in -h|--help) usage; exit 0 ;; esac
out="$1"; shift
grounds=(); observers=(); vehicles=(); days=3650; ca_name="AMA"; dmin=0; dmax=230
while [ $# -gt 0 ]; do
  case "$1" in
    --ground) grounds+=("$2"); shift 2 ;;
    --observer) observers+=("$2"); shift 2 ;;
    --vehicle) vehicles+=("$2"); shift 2 ;;
    --days) days="$2"; shift 2 ;;
    --ca-name) ca_name="$2"; shift 2 ;;
    --domains) dmin="${2%-*}"; dmax="${2#*-}"; shift 2 ;;
    *) echo "make-pki.sh: unknown option $1" >&2; usage >&2; exit 2 ;;
  esac
done
if [ ${#grounds[@]} -eq 0 ] && [ ${#observers[@]} -eq 0 ] && [ ${#vehicles[@]} -eq 0 ]; then
  grounds=(ground1); observers=(observer1); vehicles=(uav1)
fi
for n in "${grounds[@]}" "${observers[@]}" "${vehicles[@]}"; do
  [[ "$n" =~ ^[A-Za-z0-9_-]{1,64}$ ]] || { echo "make-pki.sh: name '$n': use 1 to 64 of A-Z a-z 0-9 _ -" >&2; exit 2; }
done
command -v openssl >/dev/null || { echo "make-pki.sh: needs the openssl command (apt-get install openssl)" >&2; exit 1; }

mkdir -p "$out/ca"
out="$(cd "$out" && pwd)"
ca="$out/ca"
umask 077
log() { echo "make-pki: $*" >&2; }

ec_key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null; }
self_signed() {  # KEY CERT SUBJECT
  openssl req -x509 -new -key "$1" -out "$2" -days "$days" -subj "$3" -sha256 \
    -addext basicConstraints=critical,CA:TRUE -addext keyUsage=critical,keyCertSign,cRLSign,digitalSignature
}
if [ ! -f "$ca/identity_ca.pem" ]; then
  log "identity CA and permissions CA ($ca_name)"
  ec_key "$ca/identity_ca.key"; self_signed "$ca/identity_ca.key" "$ca/identity_ca.pem" "/CN=$ca_name Identity CA/O=$ca_name"
  ec_key "$ca/permissions_ca.key"; self_signed "$ca/permissions_ca.key" "$ca/permissions_ca.pem" "/CN=$ca_name Permissions CA/O=$ca_name"
fi
smime_sign() { openssl smime -sign -in "$1" -text -out "$2" -signer "$ca/permissions_ca.pem" -inkey "$ca/permissions_ca.key"; }

domains="<domains><id_range><min>$dmin</min><max>$dmax</max></id_range></domains>"
cat > "$out/governance.xml" <<GOV
<?xml version="1.0" encoding="utf-8"?>
<!-- AMA fleet governance: only authenticated participants join; discovery and liveliness are
     encrypted; every AMA topic has read and write access control and encrypted payloads with
     signed metadata. Signed by the permissions CA (governance.p7s). -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      $domains
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>SIGN</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
GOV
smime_sign "$out/governance.xml" "$out/governance.p7s"

not_before="$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)"
not_after="$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)"
topics() { local t; for t in "$@"; do printf '<topic>%s</topic>' "$t"; done; }
rule() {  # publish|subscribe PARTITION TOPIC...
  local kind="$1" part="$2"; shift 2
  printf '      <%s><topics>%s</topics><partitions><partition>%s</partition></partitions></%s>\n' \
    "$kind" "$(topics "$@")" "$part" "$kind"
}
to_vehicle=(ama_controller ama_update ama_module ama_command)
from_vehicle=(ama_package_ack ama_command_ack ama_status ama_event ama_telemetry)
vehicle_link=(ama_vehicle_command ama_vehicle_heartbeat ama_vehicle_state ama_vehicle_notification ama_vehicle_camera)

participant() {  # NAME ROLE RULES...
  local name="$1" role="$2" rules="$3" dir="$out/$1"
  log "$role $name"
  mkdir -p "$dir"
  cp "$ca/identity_ca.pem" "$ca/permissions_ca.pem" "$out/governance.p7s" "$dir/"
  ec_key "$dir/key.pem"
  openssl req -new -key "$dir/key.pem" -out "$dir/cert.csr" -subj "/CN=$name/O=$ca_name/OU=$role" -sha256
  openssl x509 -req -in "$dir/cert.csr" -CA "$ca/identity_ca.pem" -CAkey "$ca/identity_ca.key" -CAcreateserial \
    -out "$dir/cert.pem" -days "$days" -sha256 2>/dev/null
  rm -f "$dir/cert.csr"
  cat > "$dir/permissions.xml" <<PERM
<?xml version="1.0" encoding="utf-8"?>
<!-- Permissions of $role $name (signed by the permissions CA: permissions.p7s). -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$role-$name">
      <subject_name>CN=$name,O=$ca_name,OU=$role</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
      <allow_rule>
      $domains
$rules      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
PERM
  smime_sign "$dir/permissions.xml" "$dir/permissions.p7s"
  "$here/make-config.sh" "$dir" local > "$dir/cyclonedds.xml"
}

for g in "${grounds[@]}"; do
  participant "$g" ground "$(rule publish 'vehicle.*' "${to_vehicle[@]}"; rule subscribe 'vehicle.*' "${to_vehicle[@]}" "${from_vehicle[@]}")"
  if [ ! -f "$out/$g/package_key.pem" ]; then
    openssl genpkey -algorithm ed25519 -out "$out/$g/package_key.pem"
    openssl pkey -in "$out/$g/package_key.pem" -pubout -out "$out/$g/package_key.pem.pub"
  fi
done
for o in "${observers[@]}"; do
  participant "$o" observer "$(rule subscribe 'vehicle.*' "${to_vehicle[@]}" "${from_vehicle[@]}")"
done
for v in "${vehicles[@]}"; do
  participant "$v" vehicle "$(rule publish "vehicle.$v" "${from_vehicle[@]}"; rule subscribe "vehicle.$v" "${to_vehicle[@]}"
    rule publish '*' "${vehicle_link[@]}"; rule subscribe '*' "${vehicle_link[@]}")"
  mkdir -p "$out/$v/trusted"
  for g in "$out"/*/package_key.pem.pub; do
    [ -f "$g" ] || continue
    cp "$g" "$out/$v/trusted/$(basename "$(dirname "$g")").pem"
  done
done
chmod 755 "$out" "$out"/*/ 2>/dev/null || true
chmod 700 "$ca"
log "done: $out (CA keys in $ca: keep them offline)"
