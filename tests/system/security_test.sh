#!/usr/bin/env bash
# Only the authorised ground station changes what a vehicle flies, with DDS Security on (the
# fleet's PKI from deploy/security/make-pki.sh) and signed, sequence-numbered packages:
#   the authorised station deploys a mission and the vehicle flies it;
#   a participant with no certificate, one with a certificate of another CA (same names) and one
#   with a valid observer certificate each publish a controller, an update, a module and a LAND
#   command, all signed with the authorised station's package key (as if it had been stolen): none
#   of them reaches the vehicle (its own log says nothing of them) and it flies on;
#   the observer watches status and telemetry; the stranger and the other CA's station see nothing;
#   another vehicle's identity cannot publish a status for this one, and a stranger's false status
#   never shows on the ground;
#   a tampered signature is refused with its reason; the update is hot-swapped in flight and the
#   very same update sample, replayed by a wiretap, is refused; LAND by the authorised station is obeyed.
# usage: security_test.sh BIN_DIR TOOLS_DIR SOURCE_DIR
#   With AMA_SECURITY_NETNS=1 (netns_test.sh): $VEHICLE_NS / $GROUND_NS name network namespaces and
#   $VEHICLE_PEERS / $GROUND_PEERS "IFACE ADDR..." the two-host configurations.
set -euo pipefail
bin="$1"; tools="$2"; src="$3"
tmp="$(mktemp -d)"
onboard_pid=""; tap_pid=""
cleanup() {
  [ -n "$onboard_pid" ] && kill "$onboard_pid" 2>/dev/null || true
  [ -n "$tap_pid" ] && kill "$tap_pid" 2>/dev/null || true
  wait 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
domain="${AMA_TEST_DOMAIN:-$((100 + $$ % 100))}"
model="$src/tests/dcu/models/example3_surveillance.lts"
modules="$src/tests/system/data/example3_modules.json"
export AMA_CACHE="$tmp/cache"
vns=(); gns=()
[ -n "${VEHICLE_NS:-}" ] && vns=(ip netns exec "$VEHICLE_NS")
[ -n "${GROUND_NS:-}" ] && gns=(ip netns exec "$GROUND_NS")

"$src/deploy/security/make-pki.sh" "$tmp/pki" --ground ground1 --observer observer1 --vehicle uav1 --vehicle uav2 2>/dev/null
"$src/deploy/security/make-pki.sh" "$tmp/rogue" --ground ground1 --vehicle uav1 2>/dev/null   # another CA, same names
config() {  # PKI_DIR NAME SIDE -> config file
  if [ -n "${VEHICLE_PEERS:-}" ]; then
    local peers; [ "$3" = vehicle ] && peers="$VEHICLE_PEERS" || peers="$GROUND_PEERS"
    # shellcheck disable=SC2086
    "$src/deploy/security/make-config.sh" "$1/$2" peers $peers > "$1/$2/net.xml"
    echo "$1/$2/net.xml"
  else
    echo "$1/$2/cyclonedds.xml"
  fi
}
plain="$src/deploy/cyclonedds/local.xml"
if [ -n "${GROUND_PEERS:-}" ]; then
  # shellcheck disable=SC2086
  "$src/deploy/cyclonedds/make-peers-config.sh" $GROUND_PEERS > "$tmp/plain.xml"; plain="$tmp/plain.xml"
fi
vehicle_cfg="$(config "$tmp/pki" uav1 vehicle)"
ground_cfg="$(config "$tmp/pki" ground1 ground)"
observer_cfg="$(config "$tmp/pki" observer1 ground)"
rogue_cfg="$(config "$tmp/rogue" ground1 ground)"
uav2_cfg="$(config "$tmp/pki" uav2 ground)"
key="$tmp/pki/ground1/package_key.pem"

log="$tmp/onboard.log"
CYCLONEDDS_URI="file://$vehicle_cfg" "${vns[@]}" "$bin/ama-onboard" --vehicle uav1 --state-dir "$tmp/state" \
  --domain "$domain" --sim --rate 8 --trust-key "$tmp/pki/uav1/trusted/ground1.pem" > "$log" 2>&1 &
onboard_pid=$!
fail() { echo "FAIL: $*"; echo "--- onboard log (tail)"; tail -n 80 "$log"; exit 1; }
# Waits up to $1 s until the onboard log, from byte $2 on, has $3 matches of $4.
wait_log() {
  local deadline=$((SECONDS + $1))
  until [ "$(tail -c +"$2" "$log" | grep -c -- "$4" || true)" -ge "$3" ]; do
    [ "$SECONDS" -lt "$deadline" ] || return 1
    kill -0 "$onboard_pid" 2>/dev/null || return 1
    sleep 0.2
  done
}
mark() { echo $(( $(stat -c %s "$log") + 1 )); }
as() {  # CONFIG command...: run in the ground namespace with that configuration
  local cfg="$1"; shift
  CYCLONEDDS_URI="file://$cfg" AMA_SIGNING_KEY="$key" "${gns[@]}" "$@"
}
passed=0
ok() { echo "ok: $*"; passed=$((passed + 1)); }

wait_log 30 1 1 "on DDS domain" || fail "onboard did not start"
grep -q "Error occurred" "$log" && fail "DDS Security did not come up on the vehicle"

# --- The authorised station deploys; the vehicle flies.
set +e
out="$(as "$ground_cfg" "$bin/ama-ground" deploy "$model" --controller OldController --vehicle uav1 \
  --modules "$modules" --domain "$domain" --timeout 60 2>&1)"; rc=$?
set -e
[ "$rc" -eq 0 ] || fail "authorised deploy failed (exit $rc): $out"
wait_log 90 1 2 "event .*arrived\[" || fail "the vehicle does not fly the deployed mission"
ok "authorised station deployed OldController; the vehicle flies it"

# --- Three unauthorised participants, each with the station's package key.
for who in stranger rogue observer; do
  case "$who" in
    stranger) cfg="$plain" ;;
    rogue) cfg="$rogue_cfg" ;;
    observer) cfg="$observer_cfg" ;;
  esac
  m="$(mark)"
  set +e
  out="$(as "$cfg" "$tools/ama_test_publish_raw" attack --vehicle uav1 --domain "$domain" --signing-key "$key" --timeout 8 2>&1)"; rc=$?
  set -e
  echo "$who: $(tr '\n' ';' <<<"$out")"
  [ "$rc" -eq 0 ] || fail "$who: attack tool failed (exit $rc): $out"
  grep -q "answer .*: \(accepted\|rejected\)" <<<"$out" && fail "$who got an answer from the vehicle: $out"
  [ "$(grep -c "^blocked \|: no answer" <<<"$out")" -eq 4 ] || fail "$who: not all four attempts accounted for: $out"
  tail -c +"$m" "$log" | grep -E "(accepted|refused|rejected) (controller|update)|(stored|refused|rejected) module|\]: command |rate limit" \
    && fail "$who reached the vehicle"
  kill -0 "$onboard_pid" || fail "onboard died"
  wait_log 60 "$m" 1 "event .*arrived\[" || fail "the vehicle stopped flying its mission after the $who"
  ok "$who: controller, update, module and LAND never reached the vehicle; it flies on"
done
grep -q "Evil" "$log" && fail "a foreign controller shows in the vehicle's log"

# --- Who can watch: the observer yes, the stranger and the other CA no.
set +e
out_obs="$(as "$observer_cfg" "$bin/ama-ground" watch --vehicle uav1 --domain "$domain" --duration 6 --position-period 0.5 2>&1)"; rc_obs=$?
out_str="$(as "$plain" "$bin/ama-ground" watch --vehicle uav1 --domain "$domain" --duration 6 2>&1)"; rc_str=$?
out_rog="$(as "$rogue_cfg" "$bin/ama-ground" watch --vehicle uav1 --domain "$domain" --duration 6 2>&1)"; rc_rog=$?
set -e
[ "$rc_obs" -eq 0 ] || fail "observer cannot watch (exit $rc_obs): $out_obs"
grep -q "status   running controller OldController@" <<<"$out_obs" || fail "observer sees no status: $out_obs"
grep -q "position (" <<<"$out_obs" || fail "observer sees no telemetry: $out_obs"
[ "$rc_str" -eq 4 ] || fail "stranger watch: exit $rc_str, expected 4 (nothing seen): $out_str"
grep -qE "^ *[0-9.]+ (status |position \(|event )" <<<"$out_str" && fail "the stranger reads the vehicle: $out_str"
[ "$rc_rog" -eq 4 ] || fail "other-CA watch: exit $rc_rog, expected 4: $out_rog"
grep -qE "^ *[0-9.]+ (status |position \(|event )" <<<"$out_rog" && fail "the other CA's station reads the vehicle: $out_rog"
ok "observer watches status and telemetry; a stranger and another CA's station read nothing"

# --- False status: another vehicle's identity, and a stranger, claim uav1 runs Evil.
set +e
out_uav2="$(as "$uav2_cfg" "$tools/ama_test_publish_raw" spoof-status --vehicle uav1 --domain "$domain" --timeout 3 2>&1)"
as "$plain" "$tools/ama_test_publish_raw" spoof-status --vehicle uav1 --domain "$domain" --timeout 12 > "$tmp/spoof.log" 2>&1 &
spoof_pid=$!
out_watch="$(as "$ground_cfg" "$bin/ama-ground" watch --vehicle uav1 --domain "$domain" --duration 6 --quiet-position 2>&1)"
wait "$spoof_pid"
set -e
grep -q "^blocked: create writer: Not Allowed By Security" <<<"$out_uav2" || fail "uav2 could publish uav1's status: $out_uav2"
grep -q "published" "$tmp/spoof.log" || fail "the stranger's spoof did not run: $(cat "$tmp/spoof.log")"
grep -q "status   running controller OldController@" <<<"$out_watch" || fail "ground sees no status: $out_watch"
grep -q "Evil" <<<"$out_watch" && fail "a false status shows on the ground: $out_watch"
ok "another vehicle cannot publish uav1's status; a stranger's false status never shows"

# --- A tampered signature from an authenticated station.
set +e
out="$(as "$ground_cfg" "$tools/ama_test_publish_raw" tampered --vehicle uav1 --domain "$domain" --signing-key "$key" --timeout 20 2>&1)"
set -e
grep -q "answer tampered seq [0-9]*: rejected: bad signature" <<<"$out" || fail "tampered package not refused: $out"
grep -q "refused controller 'Tampered@[^']*': bad signature" "$log" || fail "vehicle log lacks the refusal"
ok "tampered signature refused with its reason"

# --- The update in flight, wiretapped and replayed. The station follows the update until its new
# mission started (--follow), so that it lives through the transition: a wiretap whose DDS Security
# handshake with it is slow (a loaded machine) still matches it and gets the update (transient-local).
as "$ground_cfg" "$tools/ama_test_publish_raw" replay-update --vehicle uav1 --domain "$domain" --timeout 300 > "$tmp/tap.log" 2>&1 &
tap_pid=$!
deadline=$((SECONDS + 120))
until grep -q "listening for an update" "$tmp/tap.log"; do
  [ "$SECONDS" -lt "$deadline" ] || fail "wiretap did not start: $(cat "$tmp/tap.log")"; sleep 0.2
done
set +e
out="$(as "$ground_cfg" "$bin/ama-ground" update "$model" --controller UpdBottom --vehicle uav1 --modules "$modules" \
  --domain "$domain" --timeout 60 --follow 120 2>&1)"; rc=$?
set -e
[ "$rc" -eq 0 ] || fail "authorised update failed (exit $rc): $out"
grep -q "hot-swapped .* on uav1" <<<"$out" || fail "no hot-swap reported: $out"
grep -q "phase new_started at vehicle time" <<<"$out" || fail "--follow did not see the new mission start: $out"
wait "$tap_pid" || fail "wiretap failed: $(cat "$tmp/tap.log")"; tap_pid=""
cat "$tmp/tap.log"
grep -q "answer original seq [0-9]*: accepted" "$tmp/tap.log" || fail "wiretap did not see the update accepted"
grep -q "answer replay seq [0-9]*: rejected: replayed or stale" "$tmp/tap.log" || fail "replayed update not refused"
wait_log 120 1 1 "startNewSpec" || fail "the update did not start the new mission"
ok "update hot-swapped in flight; the same update replayed was refused"

# --- LAND from the authorised station is obeyed.
set +e
out="$(as "$ground_cfg" "$bin/ama-ground" command land --vehicle uav1 --domain "$domain" --timeout 20 2>&1)"; rc=$?
set -e
[ "$rc" -eq 0 ] || fail "authorised LAND not accepted (exit $rc): $out"
ok "authorised LAND accepted"

kill -TERM "$onboard_pid"; wait "$onboard_pid"; rc=$?; onboard_pid=""
[ "$rc" -eq 0 ] || fail "onboard did not shut down cleanly (exit $rc)"
grep -q '"Evil' "$tmp/state/flight.json" && fail "the flight record names a foreign controller"
echo "security: $passed passed, 0 failed"
