#!/usr/bin/env bash
# ama_test_check_flight on hand-made flight records of the S1 mission (deploy/missions/s1_patrol.json,
# 10 m cells from (0, 0), 13 columns): a good flight passes; entering a no-fly cell of the mission in
# force, missing a new goal or having no update fails, each with its reason.
# usage: check_flight_test.sh TOOLS_DIR SOURCE_DIR
set -euo pipefail
tools="$1"; src="$2"
mission="$src/deploy/missions/s1_patrol.json"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
passed=0; failed=0
entry() { printf '{"time": %s, "kind": "%s", "label": "%s", "controller": "c", "from": 0, "to": 0, "position": [%s, 1.5]}' "$@"; }
sample() { printf '{"time": %s, "position": [%s, 1.5], "segment": "old_mission"}' "$@"; }
# record NAME LOG_ENTRIES... -- SAMPLES...
record() {
  local name="$1" part=log first=1; shift
  { echo '{"vehicle": "uav1", "log": ['
    for x in "$@"; do
      if [ "$x" = -- ]; then echo '], "trajectory": ['; first=1; continue; fi
      [ "$first" -eq 1 ] || echo ','; first=0; echo "$x"
    done
    echo ']}'; } > "$tmp/$name.json"
}
expect() {  # expect NAME EXIT TEXT
  local out rc=0
  out="$("$tools/ama_test_check_flight" "$mission" "$tmp/$1.json" 2>&1)" || rc=$?
  if [ "$rc" -eq "$2" ] && grep -q -- "$3" <<<"$out"; then passed=$((passed + 1)); else
    failed=$((failed + 1)); echo "FAIL: $1: exit $rc, expected $2 with '$3':"; echo "$out"; fi
}
deployed="$(entry 0 deployed Patrol 15,15)"
stopped="$(entry 5 phase old_stopped 115,15)"
started="$(entry 6 phase new_started 115,15)"
at_c="$(entry 7 event 'arrived[24]' 115,15)"
at_d="$(entry 9 event 'arrived[144]' 15,115)"
# (5, 75) is cell 91 of NoF2: allowed under the old mission, forbidden in the transition and the new one.
record good "$deployed" "$stopped" "$started" "$at_c" "$at_d" -- "$(sample 1 15,15)" "$(sample 2 5,75)" "$(sample 8 65,15)"
expect good 0 "never entered; the new goals reached"
# (45, 45) is cell 56 of NoF1, a no-fly zone of the old mission.
record old_nofly "$deployed" "$stopped" "$started" "$at_c" "$at_d" -- "$(sample 1 15,15)" "$(sample 2 45,45)"
expect old_nofly 1 "cell 56, a no-fly cell of the old mission"
record transition_nofly "$deployed" "$stopped" "$started" "$at_c" "$at_d" -- "$(sample 5.5 5,75)"
expect transition_nofly 1 "cell 91, a no-fly cell of the transition"
record new_nofly "$deployed" "$stopped" "$started" "$at_c" "$at_d" -- "$(sample 8 5,75)"
expect new_nofly 1 "cell 91, a no-fly cell of the new mission"
record logged_nofly "$deployed" "$stopped" "$started" "$at_c" "$at_d" "$(entry 10 event 'arrived[91]' 5,75)" -- "$(sample 1 15,15)"
expect logged_nofly 1 "logged position at t=10 s in cell 91"
record goal_missed "$deployed" "$stopped" "$started" "$at_c" -- "$(sample 1 15,15)"
expect goal_missed 1 "new goal D1 not reached"
record goal_before_update "$deployed" "$(entry 3 event 'arrived[144]' 15,115)" "$stopped" "$started" "$at_c" -- "$(sample 1 15,15)"
expect goal_before_update 1 "new goal D1 not reached"
record no_update "$deployed" -- "$(sample 1 15,15)"
expect no_update 1 "only 0 update(s) started"
echo "check_flight: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
