#!/usr/bin/env bash
# Three vehicles in one simulated world (sim/worlds/fleet.json, `ama-sim serve --vehicle
# uav1,uav2,uav3`), each with its own onboard process behind the DDS vehicle link and its own
# mission from one ground station (deploy/missions/fleet/): uav1 patrols at 10 m, uav2 patrols at
# 15 m and is updated in flight, uav3 covers a block at 20 m and lands at home. Checked from the
# vehicles' own flight records (the mission's cells reached, uav2's new patrol after startNewSpec,
# uav3 landed at home) and drawn in one picture with all three (render of the three records).
#
# usage: fleet_world_test.sh BIN_DIR SOURCE_DIR OUT_DIR
set -euo pipefail
bin="$1"; src="$2"; out="$3"
domain=41
tmp="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; for f in "$tmp"/*.log; do echo "--- $f"; tail -n 20 "$f"; done; exit 1; }
ok() { echo "ok: $*"; }
wait_for() {  # FILE SECONDS PATTERN
  local deadline=$((SECONDS + $2))
  until grep -q -- "$3" "$1" 2>/dev/null; do
    [ "$SECONDS" -lt "$deadline" ] || fail "timed out waiting for '$3' in $1"
    sleep 0.2
  done
}
mkdir -p "$out"
export AMA_CACHE="$tmp/cache"
"$bin/ama-ground" keygen "$tmp/ground.pem" >/dev/null
export AMA_SIGNING_KEY="$tmp/ground.pem"

declare -A mission=([uav1]=uav1_patrol [uav2]=uav2_patrol_update [uav3]=uav3_cover)
declare -A controller=([uav1]=PatrolWE [uav2]=PatrolN [uav3]=CoverNE)
for v in uav1 uav2 uav3; do
  "$bin/ama-ground" discretize "$src/deploy/missions/fleet/${mission[$v]}.json" -o "$tmp/$v-mission" > /dev/null
done

"$bin/ama-sim" serve --world "$src/sim/worlds/fleet.json" --vehicle uav1,uav2,uav3 --domain "$domain" --rate 8 \
  > "$tmp/sim.log" 2>&1 &
pids+=($!)
wait_for "$tmp/sim.log" 60 "serving vehicles uav1 (large_quad), uav2 (large_quad), uav3 (large_quad)"
for v in uav1 uav2 uav3; do
  "$bin/ama-onboard" --vehicle "$v" --state-dir "$tmp/$v" --domain "$domain" --vehicle-link dds \
    --trust-key "$tmp/ground.pem.pub" > "$tmp/$v.log" 2>&1 &
  pids+=($!)
done
for v in uav1 uav2 uav3; do wait_for "$tmp/$v.log" 60 "on DDS domain"; done
ok "one world, three vehicles, three onboard processes"

for v in uav1 uav2 uav3; do
  "$bin/ama-ground" deploy "$tmp/$v-mission/model.lts" --controller "${controller[$v]}" --vehicle "$v" \
    --modules "$tmp/$v-mission/modules.json" --domain "$domain" --timeout 60 > "$tmp/deploy-$v.log" 2>&1 ||
    fail "deploy to $v failed: $(cat "$tmp/deploy-$v.log")"
done
ok "three missions deployed from one ground station"

# uav2 reaches both goals of its first patrol, then is updated in flight.
wait_for "$tmp/uav2.log" 120 "arrived\[38\]"
"$bin/ama-ground" update "$tmp/uav2-mission/model.lts" --controller Shift --vehicle uav2 \
  --modules "$tmp/uav2-mission/modules.json" --domain "$domain" --timeout 60 --follow 120 > "$tmp/update.log" 2>&1 ||
  fail "update of uav2 failed: $(cat "$tmp/update.log")"
grep -q "phase new_started" "$tmp/update.log" || fail "uav2's new mission did not start: $(cat "$tmp/update.log")"
ok "uav2 updated in flight: $(grep -m1 'hot-swapped' "$tmp/update.log")"
wait_for "$tmp/uav2.log" 240 "arrived\[47\]"
wait_for "$tmp/uav2.log" 240 "arrived\[40\]"
wait_for "$tmp/uav3.log" 300 "landed"
wait_for "$tmp/uav1.log" 60 "arrived\[21\]"
ok "uav2 flies its new patrol, uav3 covered its block and landed, uav1 patrols on"

for p in "${pids[@]:1}"; do kill -INT "$p" 2>/dev/null || true; done
for p in "${pids[@]:1}"; do wait "$p" 2>/dev/null || true; done
for v in uav1 uav2 uav3; do [ -s "$tmp/$v/flight.json" ] || fail "$v wrote no flight record"; done
# The records: each vehicle flew its own mission at its own height; uav2's update is in its record.
python3 - "$tmp" <<'PY' || fail "flight records do not match the missions"
import json, sys
tmp = sys.argv[1]
def rec(v): return json.load(open(f"{tmp}/{v}/flight.json"))
def arrivals(r): return {e["label"] for e in r["log"] if e["kind"] == "event" and e["label"].startswith("arrived[")}
heights = {"uav1": 10, "uav2": 15, "uav3": 20}
for v, h in heights.items():
    r = rec(v)
    assert r["vehicle"] == v, v
    # At its own height wherever it arrived (the return to launch climbs to its own safe height).
    zs = [e["position"][2] for e in r["log"] if e["kind"] == "event" and e["label"].startswith("arrived")]
    assert zs and all(abs(z - h) < 2.5 for z in zs), f"{v} arrived at heights {sorted(set(round(z) for z in zs))}, not {h} m"
assert {"arrived[16]", "arrived[21]"} <= arrivals(rec("uav1")), "uav1 patrol"
u2 = rec("uav2")
kinds = [e["kind"] for e in u2["log"]]
assert "hot_swap" in kinds, "uav2 has no hot swap"
started = next(i for i, e in enumerate(u2["log"]) if e["kind"] == "phase" and e["label"] in ("new_started", "started_new"))
after = {e["label"] for e in u2["log"][started:] if e["kind"] == "event"}
assert {"arrived[40]", "arrived[47]"} <= after, "uav2's new patrol"
u3 = rec("uav3")
assert any(e["label"] == "landed" for e in u3["log"]), "uav3 did not land"
last = u3["trajectory"][-1]["position"]
assert abs(last[0] - 20) < 3 and abs(last[1]) < 3, f"uav3 landed at {last}, not at home (20, 0)"
PY
ok "the three flight records match their missions"
"$bin/ama-ground" render "$tmp/uav1/flight.json" "$tmp/uav2/flight.json" "$tmp/uav3/flight.json" \
  --mission "$src/deploy/missions/fleet/uav2_patrol_update.json" -o "$out/fleet.png" > "$tmp/render.log" 2>&1 ||
  fail "render: $(cat "$tmp/render.log")"
[ "$(stat -c %s "$out/fleet.png")" -gt 20000 ] || fail "the fleet picture is too small"
ok "the fleet in one picture: $out/fleet.png"
echo "fleet world: 3 passed, 0 failed"
