#!/usr/bin/env bash
# A ground station and N vehicles in podman containers, as on separate hosts (docs/deploy.md).
#
#   fleet.sh up [--vehicles N] [--mission FILE] [--rate X] [--sim-apart] [--insecure]
#       ground container on network FLEET-ground, vehicles on network FLEET-air, which the ground
#       joins with its second interface; Cyclone DDS with unicast peers only (no multicast) and the
#       discovery timing of cyclonedds-tuning.xml; state directories on volumes (FLEET-ground,
#       FLEET-uavK). The mission (default deploy/missions/s1_patrol.json) is discretised on the
#       ground; vehicles take off from its start cell. Builds the images first when they are missing.
#       DDS Security is on: the fleet's PKI (deploy/security/make-pki.sh, participants "ground" and
#       the vehicle ids; made once, reused) is on the host, each container gets only its own
#       participant directory (read-only at /etc/ama/security); the ground signs packages and
#       commands with its package key, the vehicles trust that key.
#       --insecure: DDS Security off (anyone on the vehicles' network joins the domain, reads and
#       publishes; a warning says so); packages and commands stay signed.
#       --sim-apart: each vehicle's multirotor runs in its own ama-sim container (FLEET-uavK-sim,
#       ama-sim serve) and the onboard flies it over the DDS vehicle link (real time).
#   fleet.sh deploy [ID...]        synthesise and deploy the mission's controller (default: every vehicle)
#   fleet.sh update [ID...]        the mission's update, in flight
#   fleet.sh watch [ID] [--duration S]   status and events of one vehicle (default: the first)
#   fleet.sh status                containers, and each vehicle's status as the ground sees it
#   fleet.sh ground ARGS...        run `ama-ground ARGS` in the ground container (its DDS config)
#   fleet.sh stop ID|ground        SIGTERM (the onboard writes flight.json), container removed, volume kept
#   fleet.sh kill ID|ground        SIGKILL (podman kill), container removed, volume kept
#   fleet.sh start ID|ground       the container again, on the same volume
#   fleet.sh record ID [OUT]       copy the vehicle's latest flight record (flight.json -> flight-N.json, written at stop)
#   fleet.sh loss PERCENT          drop PERCENT % of the UDP packets both ways on the ground's link to
#                                  the vehicles (nftables in the ground's network namespace; 0 clears)
#   fleet.sh link ID down|up       cut / heal a vehicle's link (its interface, in its namespace)
#   fleet.sh logs ID|ground        the container's output
#   fleet.sh down [--volumes]      remove containers and networks (and the volumes with --volumes)
#
# env: AMA_FLEET (name, default "ama"), AMA_IMAGE_TAG (default "latest"), AMA_DDS_DOMAIN (default 5),
#      AMA_FLEET_DIR (generated configuration, default build/fleet/NAME in the checkout),
#      AMA_FLEET_DDS_CONFIG (a Cyclone DDS file merged after the others in every container, e.g. the
#      DDS Security settings), AMA_FLEET_DDS_FILES (a directory mounted read-only at /etc/ama/dds in
#      every container, e.g. certificates and governance documents the config file names),
#      AMA_FLEET_TIMEOUT (ack timeout of deploy / update in seconds, default 60),
#      AMA_FLEET_PKI (the fleet's PKI on the host, default AMA_FLEET_DIR with "-pki" appended: kept by
#      `down`, removed by `down --volumes` unless given here)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
fleet="${AMA_FLEET:-ama}"
dir="${AMA_FLEET_DIR:-$root/build/fleet/$fleet}"
ack_timeout="${AMA_FLEET_TIMEOUT:-60}"
pki="${AMA_FLEET_PKI:-$dir-pki}"
# The user the AMA processes run as in the images (Containerfile.runtime): owner of the security copies.
ama_uid=900

die() { echo "fleet: $*" >&2; exit 1; }
say() { echo "fleet[$fleet]: $*"; }
[ "$(id -u)" -eq 0 ] || die "podman is used as root here; run as root"
command -v podman >/dev/null || die "podman is not installed (deploy/containers/build-images.sh installs it)"

load_env() {
  [ -f "$dir/fleet.env" ] || die "fleet '$fleet' is not up ($dir/fleet.env missing; fleet.sh up)"
  # shellcheck source=/dev/null
  . "$dir/fleet.env"
}
pid_of() { podman inspect -f '{{.State.Pid}}' "$fleet-$1" 2>/dev/null | grep -v '^0$' || die "$fleet-$1 is not running"; }
in_ns() { local pid; pid="$(pid_of "$1")"; shift; nsenter -t "$pid" -n "$@"; }
vehicle_index() {
  local i=1 v
  for v in $VEHICLES; do [ "$v" = "$1" ] && { echo "$i"; return; }; i=$((i + 1)); done
  die "no vehicle '$1' in fleet '$fleet' (vehicles: $VEHICLES)"
}
ip_of() {  # ip_of ground|ID : address on the air network
  if [ "$1" = ground ]; then echo "$NET_PREFIX.10"; else echo "$NET_PREFIX.$((10 + $(vehicle_index "$1")))"; fi
}
dds_uri() {
  local uri="file:///etc/ama/cyclonedds/$1.xml,file:///etc/ama/cyclonedds/tuning.xml"
  [ -z "${DDS_EXTRA:-}" ] || uri+=",file:///etc/ama/cyclonedds/extra.xml"
  echo "$uri"
}
dds_mounts() {  # dds_mounts ground|ID: the DDS configuration, and that participant's security files only
  echo "-v" "$dir/dds:/etc/ama/cyclonedds:ro" "-v" "$dir/security/$1:/etc/ama/security:ro"
  [ -z "${DDS_FILES:-}" ] || echo "-v" "$DDS_FILES:/etc/ama/dds:ro"
}
common_run() {  # options every container gets
  echo --detach --env "AMA_DDS_DOMAIN=$DOMAIN" --label "ama.fleet=$fleet" --log-driver k8s-file
}

run_ground() {
  # shellcheck disable=SC2046
  podman run $(common_run) --name "$fleet-ground" --hostname ground \
    --network "$fleet-ground" --network "$fleet-air:ip=$(ip_of ground)" \
    --volume "$fleet-ground:/var/lib/ama" $(dds_mounts ground) \
    --env "CYCLONEDDS_URI=$(dds_uri ground)" --env AMA_CACHE=/var/lib/ama/ground/cache \
    --env AMA_SIGNING_KEY=/etc/ama/security/package_key.pem \
    --entrypoint /bin/sh "localhost/ama-ground:$TAG" \
    -c 'mkdir -p /var/lib/ama/ground/cache; trap "exit 0" TERM INT; while :; do sleep 3600 & wait $!; done' >/dev/null
}
run_vehicle() {
  local v="$1"
  local link=(--sim --rate "$RATE" --home "$HOME_XY" --no-camera --seed "$(vehicle_index "$v")")
  [ "$SIM_APART" != 1 ] || link=(--vehicle-link dds --vehicle-domain "$((DOMAIN + 100))")
  # shellcheck disable=SC2046
  podman run $(common_run) --name "$fleet-$v" --hostname "$v" --network "$fleet-air:ip=$(ip_of "$v")" \
    --volume "$fleet-$v:/var/lib/ama" $(dds_mounts "$v") --env "CYCLONEDDS_URI=$(dds_uri "$v")" \
    "localhost/ama-onboard:$TAG" --vehicle "$v" --state-dir "/var/lib/ama/$v" --domain "$DOMAIN" \
    --trust-key /etc/ama/security/trusted/ground.pem "${link[@]}" >/dev/null
  if [ "$SIM_APART" = 1 ]; then
    # The simulator beside the onboard, in its network namespace (the vehicle link stays on board),
    # paced at the fleet's rate, with the launch point in the world file.
    podman rm -f "$fleet-$v-sim" >/dev/null 2>&1 || true
    # shellcheck disable=SC2046
    podman run $(common_run) --name "$fleet-$v-sim" --network "container:$fleet-$v" \
      --env "CYCLONEDDS_URI=$(dds_uri "$v")" $(dds_mounts "$v") -v "$dir/world.json:/etc/ama/world.json:ro" \
      "localhost/ama-sim:$TAG" serve --vehicle "$v" --domain "$((DOMAIN + 100))" --rate "$RATE" \
      --seed "$(vehicle_index "$v")" --world /etc/ama/world.json --quiet >/dev/null
  fi
}
wait_log() {  # wait_log NAME SECONDS TEXT
  local deadline=$((SECONDS + $2))
  until podman logs "$fleet-$1" 2>&1 | grep -c -- "$3" >/dev/null; do
    [ "$SECONDS" -lt "$deadline" ] || { podman logs "$fleet-$1" 2>&1 | tail -n 20 >&2; die "$fleet-$1: no '$3' within $2 s"; }
    sleep 0.2
  done
}
ground() { podman exec "$fleet-ground" ama-ground "$@"; }
# Prints each line of standard input with the seconds since $1 (bash's $EPOCHREALTIME) in front.
stamp() { local t0="$1" line; while IFS= read -r line; do printf '%8.3f %s\n' "$(bc_sub "$EPOCHREALTIME" "$t0")" "$line"; done; }
bc_sub() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", a - b }'; }
sees_vehicle() { ground watch --vehicle "$1" --duration "${2:-4}" --quiet-position 2>&1 | grep -c "status " >/dev/null; }

# The fleet's PKI on the host (made once, then reused: make-pki.sh keeps the CA and package keys and
# adds the participants named), and a copy of each participant's directory for its container only,
# owned by the containers' user. With --insecure the package keys are still used (signed packages).
make_security() {
  local args=(--ground ground) v
  for v in $VEHICLES; do args+=(--vehicle "$v"); done
  "$root/deploy/security/make-pki.sh" "$pki" "${args[@]}" 2> "$dir/pki.log" || die "make-pki.sh failed: $(cat "$dir/pki.log")"
  rm -rf "$dir/security"
  mkdir -p "$dir/security"
  for v in ground $VEHICLES; do
    cp -r "$pki/$v" "$dir/security/$v"
    rm -f "$dir/security/$v/cyclonedds.xml"   # the loopback configuration; the containers get theirs below
  done
  chown -R "$ama_uid:$ama_uid" "$dir/security"
  chmod -R u=rX,go= "$dir/security"
  if [ "$SECURE" = 1 ]; then
    say "DDS Security on (PKI $pki; participants ground $VEHICLES)"
  else
    echo "fleet[$fleet]: WARNING: DDS Security is OFF (--insecure): anyone on the vehicles' network can join DDS domain $DOMAIN, read every status and telemetry and publish; packages and commands are still signed" >&2
  fi
}
# peers_config NAME ADDRESS PEER...: NAME's Cyclone DDS file, with DDS Security unless --insecure.
peers_config() {
  local name="$1"; shift
  if [ "$SECURE" = 1 ]; then
    AMA_SECURITY_DIR_AS=/etc/ama/security "$root/deploy/security/make-config.sh" "$dir/security/$name" peers "$@"
  else
    "$root/deploy/cyclonedds/make-peers-config.sh" "$@"
  fi
}

cmd_up() {
  local n=2 mission="$root/deploy/missions/s1_patrol.json" rate=10 sim_apart=0 secure=1
  while [ $# -gt 0 ]; do
    case "$1" in
      --vehicles) n="$2"; shift 2 ;;
      --mission) mission="$2"; shift 2 ;;
      --rate) rate="$2"; shift 2 ;;
      --sim-apart) sim_apart=1; shift ;;
      --insecure) secure=0; shift ;;
      *) die "up: unknown argument '$1'" ;;
    esac
  done
  [[ "$n" =~ ^[1-9][0-9]?$ ]] || die "--vehicles takes 1 to 99"
  [ -f "$mission" ] || die "no mission file $mission"
  [ ! -f "$dir/fleet.env" ] || die "fleet '$fleet' is up already (fleet.sh down first)"
  local t0=$EPOCHREALTIME tag="${AMA_IMAGE_TAG:-latest}" app
  for app in ground onboard sim; do
    podman image exists "localhost/ama-$app:$tag" || {
      say "image ama-$app:$tag missing: building the images"
      "$here/build-images.sh" --tag "$tag"
      break
    }
  done
  mkdir -p "$dir/dds"
  podman network exists "$fleet-ground" || podman network create "$fleet-ground" >/dev/null
  podman network exists "$fleet-air" || podman network create --internal "$fleet-air" >/dev/null
  local subnet
  subnet="$(podman network inspect -f '{{range .Subnets}}{{.Subnet}} {{end}}' "$fleet-air" | awk '{print $1}')"
  [[ "$subnet" =~ ^([0-9]+\.[0-9]+\.[0-9]+)\.0/24$ ]] || die "network $fleet-air has subnet '$subnet' (expected a /24)"
  local vehicles="" i
  for i in $(seq 1 "$n"); do vehicles+="${vehicles:+ }uav$i"; done
  cat > "$dir/fleet.env" <<EOF
VEHICLES="$vehicles"
NET_PREFIX="${BASH_REMATCH[1]}"
TAG="$tag"
DOMAIN="${AMA_DDS_DOMAIN:-5}"
RATE="$rate"
SIM_APART="$sim_apart"
SECURE="$secure"
MISSION_NAME="$(basename "$mission" .json)"
DDS_EXTRA="${AMA_FLEET_DDS_CONFIG:-}"
DDS_FILES="${AMA_FLEET_DDS_FILES:-}"
HOME_XY=""
EOF
  load_env
  make_security
  # Cyclone DDS: every container lists the ground and itself as unicast peers, the ground lists all.
  local peers=("$(ip_of ground)") v
  for v in $VEHICLES; do peers+=("$(ip_of "$v")"); done
  peers_config ground "$(ip_of ground)" "${peers[@]}" > "$dir/dds/ground.xml"
  for v in $VEHICLES; do
    peers_config "$v" "$(ip_of "$v")" "$(ip_of ground)" "$(ip_of "$v")" > "$dir/dds/$v.xml"
  done
  cp "$here/cyclonedds-tuning.xml" "$dir/dds/tuning.xml"
  [ -z "$DDS_EXTRA" ] || cp "$DDS_EXTRA" "$dir/dds/extra.xml"
  chmod -R a+rX "$dir/dds"

  podman volume exists "$fleet-ground" || podman volume create "$fleet-ground" >/dev/null
  for v in $VEHICLES; do podman volume exists "$fleet-$v" || podman volume create "$fleet-$v" >/dev/null; done
  say "ground on $fleet-ground + $fleet-air ($(ip_of ground)), vehicles: $VEHICLES"
  run_ground
  # The mission, discretised on the ground into its volume: model, modules, controller names.
  podman cp "$mission" "$fleet-ground:/tmp/mission.json"
  podman exec "$fleet-ground" sh -c "rm -rf /var/lib/ama/ground/mission && mkdir -p /var/lib/ama/ground/mission &&
    cp /tmp/mission.json /var/lib/ama/ground/mission/mission.json &&
    ama-ground discretize /var/lib/ama/ground/mission/mission.json -o /var/lib/ama/ground/mission" \
    > "$dir/discretize.txt" || die "the mission does not discretise: $(cat "$dir/discretize.txt")"
  local names old upd start home
  names="$(sed -n 's/.*(controller \([^,)]*\), update \([^)]*\)).*/\1 \2/p' "$dir/discretize.txt")"
  old="${names% *}"; upd="${names#* }"
  [ -n "$old" ] || die "discretize printed no controller name: $(cat "$dir/discretize.txt")"
  podman exec "$fleet-ground" cat /var/lib/ama/ground/mission/model.lts > "$dir/model.lts"
  podman exec "$fleet-ground" cat /var/lib/ama/ground/mission/modules.json > "$dir/modules.json"
  start="$(grep -o 'takeoff_done -> AT[0-9]*' "$dir/model.lts" | head -n 1 | grep -o '[0-9]*$' || true)"
  [ -n "$start" ] || die "the mission model has no takeoff (fleet missions take off from their start cell)"
  home="$(tr -d ' \n' < "$dir/modules.json" | awk -v cell="$start" '{
      match($0, /"cell_size":[0-9.]+/); size = substr($0, RSTART + 12, RLENGTH - 12)
      match($0, /"columns":[0-9]+/); cols = substr($0, RSTART + 10, RLENGTH - 10)
      match($0, /"origin":\[[-0-9.]+,[-0-9.]+\]/); o = substr($0, RSTART + 10, RLENGTH - 11); split(o, xy, ",")
      printf "%g,%g", xy[1] + (cell % cols + 0.5) * size, xy[2] + (int(cell / cols) + 0.5) * size }')"
  cat >> "$dir/fleet.env" <<EOF
HOME_XY="$home"
OLD_CONTROLLER="$old"
UPDATE_CONTROLLER="$upd"
EOF
  load_env
  sed "s/\"home\": *\[[^]]*\]/\"home\": [$HOME_XY, 0]/" "$root/sim/worlds/default.json" > "$dir/world.json"
  chmod a+r "$dir/world.json"
  for v in $VEHICLES; do run_vehicle "$v"; done
  for v in $VEHICLES; do wait_log "$v" 60 "on DDS domain"; done
  for v in $VEHICLES; do
    local deadline=$((SECONDS + 60))
    until sees_vehicle "$v"; do [ "$SECONDS" -lt "$deadline" ] || die "the ground does not see $v"; done
  done
  say "up in $(bc_sub "$EPOCHREALTIME" "$t0") s: mission $MISSION_NAME ($OLD_CONTROLLER, update $UPDATE_CONTROLLER), launch point $HOME_XY, $RATE x real time, DDS Security $([ "$SECURE" = 1 ] && echo on || echo 'OFF (--insecure)')"
}

# deploy / update: the vehicles in parallel; each line stamped with the seconds since the command began.
send() {
  local what="$1" name; shift
  [ "$what" = deploy ] && name="$OLD_CONTROLLER" || name="$UPDATE_CONTROLLER"
  [ -n "$name" ] || die "the mission has no update"
  local targets=("$@") v rc=0 pids=()
  [ ${#targets[@]} -gt 0 ] || read -r -a targets <<<"$VEHICLES"
  for v in "${targets[@]}"; do
    vehicle_index "$v" >/dev/null
    (
      t0=$EPOCHREALTIME
      set +e
      ground "$what" /var/lib/ama/ground/mission/model.lts --controller "$name" --vehicle "$v" \
        --modules /var/lib/ama/ground/mission/modules.json --timeout "$ack_timeout" 2>&1 | stamp "$t0" | sed "s/^/$v /"
      rc=${PIPESTATUS[0]}
      echo "$v $(bc_sub "$EPOCHREALTIME" "$t0") exit $rc"
      exit "$rc"
    ) &
    pids+=($!)
  done
  for p in "${pids[@]}"; do wait "$p" || rc=1; done
  return $rc
}

cmd_watch() {
  local v="" duration=""
  while [ $# -gt 0 ]; do
    case "$1" in
      --duration) duration="$2"; shift 2 ;;
      *) v="$1"; shift ;;
    esac
  done
  [ -n "$v" ] || v="${VEHICLES%% *}"
  ground watch --vehicle "$v" ${duration:+--duration "$duration"} --position-period 5
}

cmd_status() {
  podman ps -a --filter "label=ama.fleet=$fleet" --format '{{.Names}} {{.Status}}'
  local v
  for v in $VEHICLES; do
    echo "$v: $(ground watch --vehicle "$v" --duration 3 --quiet-position 2>&1 | grep 'status ' | tail -n 1 || echo 'not heard')"
  done
}

cmd_stop_kill() {
  local how="$1" t="$2"
  [ "$t" = ground ] || vehicle_index "$t" >/dev/null
  if [ "$how" = kill ]; then
    podman kill "$fleet-$t" >/dev/null
  else
    podman stop -t 30 "$fleet-$t" >/dev/null
  fi
  [ "$t" = ground ] || [ "$SIM_APART" != 1 ] || podman rm -f "$fleet-$t-sim" >/dev/null 2>&1 || true
  podman rm -f "$fleet-$t" >/dev/null
  say "$fleet-$t $([ "$how" = kill ] && echo killed || echo stopped) (volume $fleet-$t kept)"
}

cmd_start() {
  local t="$1"
  if [ "$t" = ground ]; then
    run_ground
  else
    vehicle_index "$t" >/dev/null
    run_vehicle "$t"
    wait_log "$t" 60 "on DDS domain"
  fi
  say "$fleet-$t started on volume $fleet-$t"
}

cmd_record() {
  local v="$1" out="${2:-$1-flight.json}" mp
  vehicle_index "$v" >/dev/null
  mp="$(podman volume inspect -f '{{.Mountpoint}}' "$fleet-$v")"
  [ -f "$mp/$v/flight.json" ] || die "$v has no flight record yet (written when the onboard stops: fleet.sh stop $v)"
  cp "$mp/$v/flight.json" "$out"
  echo "$out"
}

cmd_loss() {
  local pct="$1"
  [[ "$pct" =~ ^[0-9]+$ ]] && [ "$pct" -le 100 ] || die "loss takes a percentage 0..100"
  in_ns ground nft delete table inet ama_loss 2>/dev/null || true
  [ "$pct" -gt 0 ] || { say "no packet loss on the ground's link"; return; }
  in_ns ground nft -f - <<EOF
table inet ama_loss {
  chain incoming {
    type filter hook input priority 0; policy accept;
    ip saddr $NET_PREFIX.0/24 meta l4proto udp numgen random mod 100 < $pct drop
  }
  chain outgoing {
    type filter hook output priority 0; policy accept;
    ip daddr $NET_PREFIX.0/24 meta l4proto udp numgen random mod 100 < $pct drop
  }
}
EOF
  say "$pct % of the UDP packets dropped each way on the ground's link ($NET_PREFIX.0/24)"
}

cmd_link() {
  local v="$1" state="$2" ifc
  vehicle_index "$v" >/dev/null
  [ "$state" = down ] || [ "$state" = up ] || die "link takes down or up"
  ifc="$(in_ns "$v" ip -o -4 addr show | awk -v a="$(ip_of "$v")/" 'index($4, a) == 1 {print $2}')"
  [ -n "$ifc" ] || die "no interface with $(ip_of "$v") in $fleet-$v"
  in_ns "$v" ip link set dev "$ifc" "$state"
  say "$v: link $ifc $state"
}

cmd_down() {
  local volumes=0
  [ "${1:-}" != --volumes ] || volumes=1
  local c
  # Simulators first: they live in their vehicle's network namespace.
  for c in $(podman ps -a --filter "label=ama.fleet=$fleet" --format '{{.Names}}' | sort -r); do
    podman rm -f -t 5 "$c" >/dev/null
  done
  podman network rm -f "$fleet-air" >/dev/null 2>&1 || true
  podman network rm -f "$fleet-ground" >/dev/null 2>&1 || true
  if [ "$volumes" -eq 1 ]; then
    local vol
    for vol in $(podman volume ls -q | grep -E "^$fleet-(ground|uav[0-9]+)$" || true); do podman volume rm -f "$vol" >/dev/null; done
  fi
  rm -rf "$dir"
  [ "$volumes" -eq 0 ] || [ -n "${AMA_FLEET_PKI:-}" ] || rm -rf "$pki"
  say "down$([ "$volumes" -eq 1 ] && echo ', volumes removed' || echo ', volumes kept')"
}

[ $# -ge 1 ] || { sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 2; }
cmd="$1"; shift
case "$cmd" in
  -h|--help|help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//' ;;
  up) cmd_up "$@" ;;
  down) cmd_down "$@" ;;
  deploy|update) load_env; send "$cmd" "$@" ;;
  watch) load_env; cmd_watch "$@" ;;
  status) load_env; cmd_status ;;
  ground) load_env; ground "$@" ;;
  stop|kill) load_env; [ $# -eq 1 ] || die "$cmd takes ID or ground"; cmd_stop_kill "$cmd" "$1" ;;
  start) load_env; [ $# -eq 1 ] || die "start takes ID or ground"; cmd_start "$1" ;;
  record) load_env; [ $# -ge 1 ] || die "record takes ID [OUT]"; cmd_record "$@" ;;
  loss) load_env; [ $# -eq 1 ] || die "loss takes PERCENT"; cmd_loss "$1" ;;
  link) load_env; [ $# -eq 2 ] || die "link takes ID down|up"; cmd_link "$1" "$2" ;;
  logs) load_env; podman logs "$fleet-$1" ;;
  *) die "unknown command '$cmd' (fleet.sh --help)" ;;
esac
