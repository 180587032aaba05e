#!/usr/bin/env bash
# Ground and onboard on two hosts: two network namespaces joined by a veth pair, Cyclone DDS with
# unicast peers (deploy/cyclonedds/make-peers-config.sh). A good controller is accepted, a corrupted
# one rejected with its reason, and the onboard keeps running with the first one. Then the adaptive
# flight across the two hosts: ama-onboard --sim deployed from the ground host, the link cut (veth
# down) for 15 s mid-flight while the vehicle flies on, healed (status resumes; the time from link
# up to the first new sample at the ground is printed), the update hot-swapped, and the ground's
# watch shows every event of the flight exactly once, in order, with no hole.
# Finally the same with DDS Security across the two hosts (tests/system/security_test.sh): only the
# authorised station changes what the vehicle flies; strangers, another CA and an observer do not.
# usage: netns_test.sh BIN_DIR TOOLS_DIR SOURCE_DIR
set -euo pipefail
bin="$1"; tools="$2"; src="$3"
tag="$$"
probe="ama-probe-$tag"
if [ "$(id -u)" -ne 0 ] || ! ip netns add "$probe" 2>/dev/null; then
  echo "SKIPPED: network namespaces cannot be created here (needs root and iproute2); two-host test not run"
  exit 77
fi
ip netns del "$probe"

gnd="ama-gnd-$tag"; veh="ama-veh-$tag"
if_g="ag$tag"; if_v="av$tag"
net="10.$((200 + tag % 50)).$(( (tag / 50) % 250 ))"
tmp="$(mktemp -d)"
onboard_pid=""
flyer_pid=""
watch_pid=""
# Stops a process and waits for it (SIGKILL after 15 s): before the namespaces go, so that no
# process outlives the test.
stop_pid() {
  [ -n "$1" ] || return 0
  kill "$1" 2>/dev/null || return 0
  for _ in $(seq 75); do kill -0 "$1" 2>/dev/null || return 0; sleep 0.2; done
  kill -9 "$1" 2>/dev/null || true
}
cleanup() {
  stop_pid "$watch_pid"
  stop_pid "$onboard_pid"
  stop_pid "$flyer_pid"
  ip netns del "$gnd" 2>/dev/null || true
  ip netns del "$veh" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT

ip netns add "$gnd"; ip netns add "$veh"
ip link add "$if_g" type veth peer name "$if_v"
ip link set "$if_g" netns "$gnd"; ip link set "$if_v" netns "$veh"
ip -n "$gnd" addr add "$net.1/24" dev "$if_g"; ip -n "$veh" addr add "$net.2/24" dev "$if_v"
for ns in "$gnd" "$veh"; do ip -n "$ns" link set lo up; done
ip -n "$gnd" link set "$if_g" up; ip -n "$veh" link set "$if_v" up

"$src/deploy/cyclonedds/make-peers-config.sh" "$if_g" "$net.1" "$net.2" > "$tmp/ground.xml"
"$src/deploy/cyclonedds/make-peers-config.sh" "$if_v" "$net.1" "$net.2" > "$tmp/vehicle.xml"

"$bin/ama-ground" keygen "$tmp/ground.pem" >/dev/null 2>&1
export AMA_SIGNING_KEY="$tmp/ground.pem"
"$tools/ama_test_make_controller" 12 "$tmp/good.json"
"$tools/ama_test_make_controller" 12 "$tmp/bad.json" --corrupt

CYCLONEDDS_URI="file://$tmp/vehicle.xml" ip netns exec "$veh" \
  "$bin/ama-onboard" --vehicle uav1 --state-dir "$tmp/state" --domain 5 --trust-key "$tmp/ground.pem.pub" > "$tmp/onboard.log" 2>&1 &
onboard_pid=$!

ground() { CYCLONEDDS_URI="file://$tmp/ground.xml" ip netns exec "$gnd" "$bin/ama-ground" "$@"; }
fail() { echo "FAIL: $*"; echo "--- onboard log"; cat "$tmp/onboard.log"; exit 1; }

set +e
out_good="$(ground upload "$tmp/good.json" --vehicle uav1 --domain 5 --timeout 30 2>&1)"; rc_good=$?
out_bad="$(ground upload "$tmp/bad.json" --vehicle uav1 --domain 5 --timeout 30 --unchecked 2>&1)"; rc_bad=$?
set -e
echo "$out_good"; echo "$out_bad"
[ "$rc_good" -eq 0 ] || fail "good controller not accepted (exit $rc_good)"
[ "$rc_bad" -eq 3 ] || fail "corrupted controller not rejected (exit $rc_bad)"
grep -q "rejected by uav1: hash mismatch" <<<"$out_bad" || fail "rejection reason missing"
kill -0 "$onboard_pid" 2>/dev/null || fail "onboard died"
good_hash="$(grep -o '"hash": "[^"]*"' "$tmp/good.json" | sed 's/.*: "\(.*\)"/\1/')"
# The stored controller (binary) holds its hash as text.
grep -qa "$good_hash" "$tmp/state/controller.bin" || fail "onboard no longer holds the first controller"
# Prove the two hosts are separate: the vehicle namespace cannot see the ground's address locally.
ip -n "$veh" addr show | grep -q "$net.1" && fail "namespaces are not separate hosts"
kill -TERM "$onboard_pid"; wait "$onboard_pid"; rc_onboard=$?; onboard_pid=""
[ "$rc_onboard" -eq 0 ] || fail "onboard did not shut down cleanly (exit $rc_onboard)"

# --- The adaptive flight across the two hosts.
model="$src/tests/dcu/models/example3_surveillance.lts"
modules="$src/tests/system/data/example3_modules.json"
export AMA_CACHE="$tmp/cache"
CYCLONEDDS_URI="file://$tmp/vehicle.xml" ip netns exec "$veh" \
  "$bin/ama-onboard" --vehicle uav2 --state-dir "$tmp/state2" --domain 5 --sim --rate 8 \
  --trust-key "$tmp/ground.pem.pub" > "$tmp/flyer.log" 2>&1 &
flyer_pid=$!
flyfail() { echo "FAIL: $*"; echo "--- flying onboard log"; tail -n 60 "$tmp/flyer.log"; exit 1; }
# Waits up to $1 s until the flying onboard's log, from byte $2 on, has $3 matches of $4.
wait_log() {
  local deadline=$((SECONDS + $1))
  until [ "$(tail -c +"$2" "$tmp/flyer.log" | grep -c -- "$4" || true)" -ge "$3" ]; do
    [ "$SECONDS" -lt "$deadline" ] || return 1
    sleep 0.2
  done
}
wait_log 30 1 1 "on DDS domain" || flyfail "onboard did not start"
set +e
out_deploy="$(ground deploy "$model" --controller OldController --vehicle uav2 --modules "$modules" --domain 5 --timeout 60 2>&1)"; rc=$?
set -e
echo "$out_deploy" | tail -n 2
[ "$rc" -eq 0 ] || flyfail "deploy across hosts failed (exit $rc)"
wait_log 60 1 2 "event .*arrived\[" || flyfail "the vehicle does not fly the old patrol"
# The ground watches the whole flight; the link is cut for 15 s (longer than the DDS lease, so
# the two hosts lose each other and must rediscover) while the vehicle flies on.
CYCLONEDDS_URI="file://$tmp/ground.xml" ip netns exec "$gnd" \
  "$bin/ama-ground" watch --vehicle uav2 --domain 5 --position-period 0.5 > "$tmp/watch.log" 2>&1 &
watch_pid=$!
deadline=$((SECONDS + 30))
until grep -q "position" "$tmp/watch.log"; do
  [ "$SECONDS" -lt "$deadline" ] || flyfail "the ground watch hears nothing"
  sleep 0.1
done
ip -n "$veh" link set "$if_v" down
mark=$(( $(stat -c %s "$tmp/flyer.log") + 1 ))
sleep 15
wait_log 60 "$mark" 3 "event .*arrived\[" || flyfail "the vehicle did not fly on with the link down"
kill -0 "$flyer_pid" 2>/dev/null || flyfail "onboard died with the link down"
seen=$(stat -c %s "$tmp/watch.log")
ip -n "$veh" link set "$if_v" up
up_ns=$(date +%s%N)
deadline=$((SECONDS + 60))
until [ "$(stat -c %s "$tmp/watch.log")" -gt "$seen" ]; do
  [ "$SECONDS" -lt "$deadline" ] || flyfail "nothing reached the ground within 60 s of the link coming back"
  sleep 0.01
done
resume_ms=$(( ($(date +%s%N) - up_ns) / 1000000 ))
echo "resume after heal: $resume_ms ms (link up to the first new sample at the ground)"
grep -o "ground link .*" "$tmp/flyer.log" | tail -n 2 || true
set +e
out_update="$(ground update "$model" --controller UpdBottom --vehicle uav2 --modules "$modules" --domain 5 --timeout 60 2>&1)"; rc=$?
set -e
echo "$out_update" | tail -n 1
[ "$rc" -eq 0 ] || flyfail "update across hosts failed (exit $rc): $out_update"
grep -q "hot-swapped .* on uav2: old state [0-9]* of OldController@" <<<"$out_update" || flyfail "no state mapping reported"
mark=$(( $(stat -c %s "$tmp/flyer.log") + 1 ))
wait_log 120 1 1 "startNewSpec" || flyfail "the update did not start the new mission"
sleep 2
kill -TERM "$watch_pid"; wait "$watch_pid" || true; watch_pid=""
grep -q "status   running controller OldController@" "$tmp/watch.log" || flyfail "status did not resume: $(tail -n 20 "$tmp/watch.log")"
grep -q " gap " "$tmp/watch.log" && flyfail "the watch reports lost events: $(grep ' gap ' "$tmp/watch.log")"
# Every event number from the first to the last seen, exactly once, in order (the vehicle's
# own log says how many it published up to the last one the ground saw).
numbers="$(grep -o 'event    #[0-9]*' "$tmp/watch.log" | grep -o '[0-9]*$')"
first=$(head -n 1 <<<"$numbers"); last=$(tail -n 1 <<<"$numbers"); count=$(wc -l <<<"$numbers")
[ "$(seq "$first" "$last")" = "$numbers" ] || flyfail "the watch's event numbers have holes or repeats: $(tr '\n' ' ' <<<"$numbers")"
during=$(tail -c +"$mark" "$tmp/flyer.log" | grep -c "event .*arrived\[" || true)
echo "watch saw events #$first..#$last ($count, each once, in order; $during arrivals flown during and after the 15 s cut)"
[ "$count" -ge 10 ] || flyfail "too few events watched ($count)"
echo "two-host slice: 3 passed, 0 failed"

stop_pid "$flyer_pid"; flyer_pid=""

# --- DDS Security across the two hosts.
unset AMA_SIGNING_KEY
AMA_TEST_DOMAIN=6 VEHICLE_NS="$veh" GROUND_NS="$gnd" VEHICLE_PEERS="$if_v $net.1 $net.2" GROUND_PEERS="$if_g $net.1 $net.2" \
  bash "$src/tests/system/security_test.sh" "$bin" "$tools" "$src"
