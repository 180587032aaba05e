#!/usr/bin/env bash
# The main job on one machine, over Cyclone DDS on loopback: the onboard process flies the
# in-process simulator for uav1; the ground station deploys a patrol mission (synthesised and
# verified), watches it fly, publishes a Dynamic Controller Update in flight; the vehicle hot-swaps,
# reconfigures its modules and flies the new patrol. The event log is printed and the trajectory
# (old / update / new segments, cells, no-fly cells) written as a PNG whose path is printed.
#
# Mission: the S1 patrol mission (deploy/missions/s1_patrol.json, 13 x 13 grid of 10 m cells, patrol
# A1/B1 -> C1/D1 with the no-fly zones changed), discretised by `ama-ground discretize` into an
# MTSA model and a modules file; the vehicle takes off from its start cell. With
# AMA_DEMO_MISSION=example3 (or when the discretizer is not there): the paper's Example 3
# (tests/dcu/models/example3_surveillance.lts): a 2 x 3 grid (0 1 / 2 3 / 4 5), old patrol 0 and 4
# with the right column forbidden, new patrol 3 and 5 with the left column forbidden, transition on
# the bottom row (UpdBottom). That model has no takeoff: the onboard launches (arms, climbs to the
# grid altitude over cell 0) before it starts the controller (tests/system/data/example3_modules.json).
# With AMA_DEMO_MISSION=example1: the paper's Example 1, a delivery service with the gripper
# (tests/dcu/models/example1_delivery.lts, world sim/worlds/delivery_depots.json: depots of packages
# p1, p3, p2 in A, B, C): old p1 A->C, p3 B->C, p2 C->A; the update (Upd) switches, in flight, to
# p1 A->D, p3 B->D, p2 C->B. The gripper descends to 1 m to pick and drop each package.
# With AMA_DEMO_MISSION=example2: the paper's Example 2 (tests/dcu/models/example2_reconfiguring_delivery.lts,
# world sim/worlds/reconfiguring_delivery.json): patrol 0 and 2 of a 3 x 2 grid, then p4 deliveries
# from D (9) to 6 in a re-discretised workspace, its motion module and the p4 gripper bound at the
# reconfigure in a shared cell.
# With AMA_DEMO_MISSION=s2: scenario S2 from deploy/missions/s2_cover.json (1,251 cells of 60 m at
# 100 m): cover A with the iterator and its region sensor; in flight, the degraded cover of B (half
# of A), sensor B bound and sensor A unbound at the reconfigure; every cell of B, then home.
# With AMA_DEMO_MISSION=s3: scenario S3 from deploy/missions/s3_lookout.json (1,834 cells of 30 m at
# 70 m): look out from the posts of A and B with a spin at each; in flight, cover C with the
# iterator: nothing moves between stopOldSpec and startNewSpec, the iterator reset first, the camera
# pointed down at the reconfigure after startNewSpec; every cell of C, then home.
# With AMA_DEMO_MISSION=s4: scenario S4 from deploy/missions/s4_search.json (48 cells, world
# sim/worlds/s4_search.json, the red object in cell 27): survey every cell at 20 m, then down to
# 4 m, the camera pointed down and the OpenCV red detector bound at the reconfigure, every cell
# looked at until the red object is found, landing on it.
# The missions from mission files (s1 to s4) are drawn with their zones (watch --mission).
#
# Security is on: a fleet PKI is made for the run (deploy/security/make-pki.sh): the onboard, the
# ground station and the watching observer each have their DDS Security identity (authenticated,
# encrypted, access-controlled), and the station signs every package with its Ed25519 key, which
# the vehicle trusts. --insecure runs without DDS Security (packages are still signed) and says so.
#
# usage: deploy/demo.sh [--insecure]   (installs what is missing and builds incrementally first)
# env:   AMA_DEMO_OUT (default build/demo), AMA_DEMO_RATE (simulated time per real second, default 4),
#        AMA_DEMO_MISSION (s1, s2, s3, example3, example1, example2 or s4; default s1 when the discretizer exists),
#        AMA_DDS_DOMAIN (default 17), AMA_BUILD_PRESET (default "default"), AMA_BIN (use these
#        binaries, do not build)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
secure=1
for a in "$@"; do
  case "$a" in
    --insecure) secure=0 ;;
    -h|--help) sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "demo: unknown argument $a (--insecure, --help)"; exit 2 ;;
  esac
done
if [ -n "${AMA_BIN:-}" ]; then
  bin="$AMA_BIN"   # binaries built elsewhere: no build step
else
  preset="${AMA_BUILD_PRESET:-default}"
  "$root/deploy/build.sh" "$preset" ama-onboard ama-ground >/dev/null
  bin="$root/build/$preset/bin"
fi
out="${AMA_DEMO_OUT:-$root/build/demo}"
rate="${AMA_DEMO_RATE:-4}"
mkdir -p "$out"
work="$(mktemp -d)"
export AMA_DDS_DOMAIN="${AMA_DDS_DOMAIN:-17}"
export AMA_CACHE="$work/cache"
onboard_pid=""; watch_pid=""
cleanup() {
  [ -n "$watch_pid" ] && kill "$watch_pid" 2>/dev/null
  [ -n "$onboard_pid" ] && kill "$onboard_pid" 2>/dev/null
  wait 2>/dev/null
  rm -rf "$work"
}
trap cleanup EXIT

# Who is who on the wire: the vehicle, the ground station (also the package signer) and an observer.
if [ "$secure" -eq 1 ]; then
  echo "== security: fleet PKI for this run (ground1, observer1, uav1) in $work/pki"
  "$root/deploy/security/make-pki.sh" "$work/pki" --ground ground1 --observer observer1 --vehicle uav1 2>/dev/null
  vehicle_uri="file://$work/pki/uav1/cyclonedds.xml"
  ground_uri="file://$work/pki/ground1/cyclonedds.xml"
  observer_uri="file://$work/pki/observer1/cyclonedds.xml"
  export AMA_SIGNING_KEY="$work/pki/ground1/package_key.pem"
  trust="$work/pki/uav1/trusted/ground1.pem"
else
  echo "WARNING: --insecure: DDS Security is OFF. Any process that reaches this DDS domain can read"
  echo "WARNING: the vehicle's status and telemetry and spoof what the ground sees; only the package"
  echo "WARNING: signatures stand between it and the vehicle. Do not fly like this."
  vehicle_uri="file://$root/deploy/cyclonedds/local.xml"; ground_uri="$vehicle_uri"; observer_uri="$vehicle_uri"
  "$bin/ama-ground" keygen "$work/ground.pem" >/dev/null 2>&1
  export AMA_SIGNING_KEY="$work/ground.pem"
  trust="$work/ground.pem.pub"
fi
export CYCLONEDDS_URI="$ground_uri"

# Waits (up to $2 s) until file $1 contains $3.
wait_for() {
  local deadline=$((SECONDS + $2))
  until grep -q -- "$3" "$1" 2>/dev/null; do
    [ "$SECONDS" -lt "$deadline" ] || { echo "demo: timed out waiting for '$3' in $1"; exit 1; }
    sleep 0.2
  done
}

# The mission: model, modules, controller names, launch point, no-fly and goal cells (goals are
# the indices of $goal_event actions: arrivals at cells for the patrols, releases for the delivery).
mission="${AMA_DEMO_MISSION:-}"
goal_event=arrived; world=""; done_event=""; mission_file=""
if [ -z "$mission" ]; then
  if "$bin/ama-ground" discretize --help >/dev/null 2>&1 && [ -f "$root/deploy/missions/s1_patrol.json" ]; then
    mission=s1
  else
    mission=example3
  fi
fi
# Cells of region $2 in model $1 (the fluent In_<region> of the discretized model), comma-separated.
region_cells() { grep "^fluent In_$2 " "$1" | sed 's/}.*//' | grep -o 'arrived\[[0-9]*\]' | tr -dc '0-9\n' | paste -sd, -; }
# Cells of every region named by properties or asserts "<prefix><region>" in model $1.
regions_cells() {
  local r out=""
  for r in $(grep -o "$2[A-Za-z0-9_]*" "$1" | sed "s/^$2//" | sort -u); do out="$out,$(region_cells "$1" "$r")"; done
  echo "${out#,}"
}
case "$mission" in
  s1)
    echo "== ground: discretize deploy/missions/s1_patrol.json"
    "$bin/ama-ground" discretize "$root/deploy/missions/s1_patrol.json" -o "$work/s1" | tee "$work/discretize.txt"
    model="$work/s1/model.lts"; modules="$work/s1/modules.json"; mission_file="$root/deploy/missions/s1_patrol.json"
    old_name="$(sed -n 's/.*(controller \([^,)]*\), update \([^)]*\)).*/\1/p' "$work/discretize.txt")"
    upd_name="$(sed -n 's/.*(controller \([^,)]*\), update \([^)]*\)).*/\2/p' "$work/discretize.txt")"
    start="$(grep -o 'takeoff_done -> AT[0-9]*' "$model" | head -n 1 | grep -o '[0-9]*$')"
    home="$(tr -d ' \n' < "$modules" | awk -v cell="$start" '{
      match($0, /"cell_size":[0-9.]+/); size = substr($0, RSTART + 12, RLENGTH - 12)
      match($0, /"columns":[0-9]+/); cols = substr($0, RSTART + 10, RLENGTH - 10)
      match($0, /"origin":\[[-0-9.]+,[-0-9.]+\]/); o = substr($0, RSTART + 10, RLENGTH - 11); split(o, xy, ",")
      printf "%g,%g", xy[1] + (cell % cols + 0.5) * size, xy[2] + (int(cell / cols) + 0.5) * size }')"
    no_fly_old="$(regions_cells "$model" "OldSpec_NoFly_")"; no_fly_new="$(regions_cells "$model" "NewSpec_NoFly_")"
    old_goals=(); for r in $(grep -o 'OldSpec_Visit_[A-Za-z0-9]*' "$model" | sed 's/^OldSpec_Visit_//' | sort -u); do old_goals+=("$(region_cells "$model" "$r")"); done
    new_goals=(); for r in $(grep -o 'NewSpec_Visit_[A-Za-z0-9]*' "$model" | sed 's/^NewSpec_Visit_//' | sort -u); do new_goals+=("$(region_cells "$model" "$r")"); done
    rate="${AMA_DEMO_RATE:-10}"
    ;;
  example3)
    model="$root/tests/dcu/models/example3_surveillance.lts"; modules="$root/tests/system/data/example3_modules.json"
    old_name=OldController; upd_name=UpdBottom; home="0,0"
    no_fly_old="1,3,5"; no_fly_new="0,2,4"; old_goals=(0 4); new_goals=(3 5)
    ;;
  example1)
    model="$root/tests/dcu/models/example1_delivery.lts"; modules="$root/tests/system/data/example1_modules.json"
    old_name=OldController; upd_name=Upd; home="-3,-3"; world="$root/sim/worlds/delivery_depots.json"
    no_fly_old=""; no_fly_new=""; goal_event=release; old_goals=(1 2 3); new_goals=(1 2 3)
    rate="${AMA_DEMO_RATE:-10}"
    ;;
  example2)
    model="$root/tests/dcu/models/example2_reconfiguring_delivery.lts"; modules="$root/tests/system/data/example2_modules.json"
    old_name=OldController; upd_name=Upd; home="-2,-2"; world="$root/sim/worlds/reconfiguring_delivery.json"
    no_fly_old=""; no_fly_new=""; old_goals=(0 2); new_goals=(6 9)
    rate="${AMA_DEMO_RATE:-10}"
    ;;
  s4)
    echo "== ground: discretize deploy/missions/s4_search.json"
    "$bin/ama-ground" discretize "$root/deploy/missions/s4_search.json" -o "$work/s4" | tee "$work/discretize.txt"
    model="$work/s4/model.lts"; modules="$work/s4/modules.json"; mission_file="$root/deploy/missions/s4_search.json"
    old_name=Patrol; upd_name=Rescue; home="0,0"; world="$root/sim/worlds/s4_search.json"
    no_fly_old=""; no_fly_new=""; old_goals=(0 47); new_goals=(27); done_event="landed"
    rate="${AMA_DEMO_RATE:-20}"
    ;;
  s2)
    echo "== ground: discretize deploy/missions/s2_cover.json"
    "$bin/ama-ground" discretize "$root/deploy/missions/s2_cover.json" -o "$work/s2" | tee "$work/discretize.txt"
    model="$work/s2/model.lts"; modules="$work/s2/modules.json"; mission_file="$root/deploy/missions/s2_cover.json"
    old_name=CoverA; upd_name=Degrade; home="30,30"
    no_fly_old=""; no_fly_new=""; goal_event=cover; old_goals=(6); new_goals=(); done_event="landed"
    rate="${AMA_DEMO_RATE:-20}"
    ;;
  s3)
    echo "== ground: discretize deploy/missions/s3_lookout.json"
    "$bin/ama-ground" discretize "$root/deploy/missions/s3_lookout.json" -o "$work/s3" | tee "$work/discretize.txt"
    model="$work/s3/model.lts"; modules="$work/s3/modules.json"; mission_file="$root/deploy/missions/s3_lookout.json"
    old_name=Lookout; upd_name=Fire; home="15,15"
    # The lookout posts (the cells of the model's set Posts), then C covered until the landing.
    read -r -a old_goals <<<"$(grep '^set Posts' "$model" | grep -o '[0-9]\+' | paste -sd' ' -)"
    no_fly_old=""; no_fly_new=""; new_goals=(); done_event="landed"
    rate="${AMA_DEMO_RATE:-20}"
    ;;
  *) echo "demo: unknown mission '$mission' (s1, s2, s3, example3, example1, example2 or s4)"; exit 2 ;;
esac
# Whether the watch log, from the line matching $1 on, has an arrival in each comma-separated cell set of $2...
# (a cover mission: at least $2 arrivals at the iterator's locations).
visited_all() {
  local from="$1" set c hit; shift
  if [ "$goal_event" = cover ]; then
    [ "$#" -eq 0 ] || [ "$(sed -n "/$from/,\$p" "$out/watch.log" | grep -c "arrived\.next")" -ge "$1" ]
    return
  fi
  for set in "$@"; do
    hit=0
    for c in ${set//,/ }; do
      if sed -n "/$from/,\$p" "$out/watch.log" | grep -q "$goal_event\[$c\]"; then hit=1; break; fi
    done
    [ "$hit" -eq 1 ] || return 1
  done
}
wait_visits() {
  local deadline=$((SECONDS + $1)) from="$2"; shift 2
  until visited_all "$from" "$@"; do
    [ "$SECONDS" -lt "$deadline" ] || { echo "demo: timed out waiting for the patrol to reach $*"; exit 1; }
    sleep 0.2
  done
}

echo "== onboard: uav1 on the in-process simulator at ${rate}x real time, launch point ($home)"
world_args=(); [ -n "$world" ] && world_args=(--world "$world")
CYCLONEDDS_URI="$vehicle_uri" "$bin/ama-onboard" --vehicle uav1 --state-dir "$work/uav1" --sim --rate "$rate" \
  --home "$home" --trust-key "$trust" "${world_args[@]}" > "$out/onboard.log" 2>&1 &
onboard_pid=$!
wait_for "$out/onboard.log" 60 "on DDS domain"

echo "== ground: watching uav1$([ "$secure" -eq 1 ] && echo " as observer1") (event log in $out/watch.log)"
# The picture's frame: the mission file's grid and zones, else the modules' grid and the no-fly cells.
picture=(--modules "$modules" --no-fly-old "$no_fly_old" --no-fly-new "$no_fly_new")
[ -z "$mission_file" ] || picture=(--mission "$mission_file")
CYCLONEDDS_URI="$observer_uri" "$bin/ama-ground" watch --vehicle uav1 --duration 110 --position-period 5 --png "$out/trajectory.png" \
  "${picture[@]}" > "$out/watch.log" 2>&1 &
watch_pid=$!

echo "== ground: deploy $old_name (mission: $mission)"
"$bin/ama-ground" deploy "$model" --controller "$old_name" --vehicle uav1 --modules "$modules"

# Let it fly the old patrol: every patrol goal reached, then the first one again.
wait_for "$out/watch.log" 60 "event "
wait_visits 100 "event " "${old_goals[@]}"
[ "$goal_event" = cover ] || wait_visits 100 "$goal_event\[\(${old_goals[-1]//,/\\|}\)\]" "${old_goals[0]}"

echo "== ground: update $upd_name in flight"
"$bin/ama-ground" update "$model" --controller "$upd_name" --vehicle uav1 --modules "$modules"

# Fly the new patrol: every new goal reached after startNewSpec.
wait_for "$out/watch.log" 100 "startNewSpec"
wait_visits 100 "startNewSpec" "${new_goals[@]}"
[ -n "$done_event" ] && wait_for "$out/watch.log" 100 "$done_event"
kill -INT "$watch_pid"; wait "$watch_pid" || true; watch_pid=""

echo "== event log (ground view)"
grep -E "status|event" "$out/watch.log"
kill -TERM "$onboard_pid"; wait "$onboard_pid" || true; onboard_pid=""
cp "$work/uav1/flight.json" "$out/flight.json" 2>/dev/null || true
grep "trajectory picture" "$out/watch.log" || true
echo "== trajectory picture: $out/trajectory.png"
echo "   onboard log: $out/onboard.log, onboard flight record: $out/flight.json"
