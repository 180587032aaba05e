# Helpers of the container tests and benchmark (sourced; needs fleet, fleet_sh, mission, figures).
skip() { echo "SKIPPED: $*"; exit 77; }
fail() { echo "FAIL: $*"; exit 1; }
figure() { echo "$*" | tee -a "$figures"; }
now() { echo "$EPOCHREALTIME"; }
since() { awk -v a="$EPOCHREALTIME" -v b="$1" 'BEGIN { printf "%.1f", a - b }'; }

log_lines() { podman logs "$fleet-$1" 2>&1 | wc -l; }
# Waits up to $2 s until vehicle $1's onboard output, from line $3 on, has $5 lines matching $4.
wait_onboard() {
  local v="$1" deadline=$((SECONDS + $2)) from="$3" what="$4" n="${5:-1}"
  until [ "$(podman logs "$fleet-$v" 2>&1 | tail -n +"$from" | grep -c -- "$what" || true)" -ge "$n" ]; do
    [ "$SECONDS" -lt "$deadline" ] || { podman logs "$fleet-$v" 2>&1 | tail -n 30; fail "$v: no $n x '$what' within $2 s"; }
    sleep 0.5
  done
}
# Cells of a region of the mission file (list of cells in the region's entry).
region_cells() { tr -d ' \n' < "$mission" | grep -o "\"$1\":\[[0-9,]*\]" | sed 's/.*:\[//; s/\]$//' | tr ',' '|'; }
goal_a="$(region_cells A1)"; goal_b="$(region_cells B1)"; goal_c="$(region_cells C1)"; goal_d="$(region_cells D1)"
# The onboard log has the old patrol's far goal reached after line $2 (the vehicle is in flight).
wait_old_patrol() { wait_onboard "$1" 240 "$2" "event .*arrived\[\($goal_b\)\]"; }
# The new patrol: startNewSpec, then both of its goals, after line $2.
wait_new_patrol() {
  wait_onboard "$1" 240 "$2" "startNewSpec"
  local from=$(( $2 + $(podman logs "$fleet-$1" 2>&1 | tail -n +"$2" | grep -n "startNewSpec" | head -n 1 | cut -d: -f1) ))
  wait_onboard "$1" 240 "$from" "event .*arrived\[\($goal_c\)\]"
  wait_onboard "$1" 240 "$from" "event .*arrived\[\($goal_d\)\]"
}
# deploy|update VEHICLE...: runs fleet.sh, checks every vehicle answered, figures the time to ack:
# from the moment the ground has synthesised and verified (it then publishes) to the ack.
send() {
  local what="$1" label="$2"; shift 2
  local o rc=0
  o="$("$fleet_sh" "$what" "$@" 2>&1)" || rc=$?
  echo "$o"
  [ "$rc" -eq 0 ] || fail "$what $* failed"
  local v
  for v in "$@"; do
    local t_ready t_done
    t_ready="$(grep "^$v .*realizable, verified" <<<"$o" | awk '{print $2}' | head -n 1)"
    t_done="$(grep "^$v [0-9.]* exit 0$" <<<"$o" | awk '{print $2}')"
    [ -n "$t_ready" ] && [ -n "$t_done" ] || fail "$v: no timing in the $what output"
    figure "ack_${what}_${label}_$v $(awk -v a="$t_done" -v b="$t_ready" 'BEGIN { printf "%.2f", a - b }') s (command $t_done s)"
  done
  if [ "$what" = update ]; then for v in "$@"; do grep -q "^$v .*hot-swapped .* on $v" <<<"$o" || fail "$v: not hot-swapped"; done; fi
}
# Stops vehicle $1 (its onboard writes flight.json), checks the record with --updates $2, starts it
# again (a fresh simulator: full battery for the next scenario; the state directory stays).
check_record() {
  local v="$1" n="$2" rec="$out/$3-$1-flight.json"
  "$fleet_sh" stop "$v"
  "$fleet_sh" record "$v" "$rec" >/dev/null
  "$tools/ama_test_check_flight" "$mission" "$rec" --updates "$n" || fail "$v: the flight record of $3 fails its checks ($rec)"
  "$fleet_sh" start "$v"
}

# Prints the seconds from $2 (an $EPOCHREALTIME) to the first status line of vehicle $1 that the
# ground prints (watching again and again, up to 60 s); fails if none comes.
status_seen_after() {
  local v="$1" t0="$2" deadline=$((SECONDS + 60)) t=""
  while [ -z "$t" ]; do
    [ "$SECONDS" -lt "$deadline" ] || fail "the ground does not hear $v"
    t="$("$fleet_sh" ground watch --vehicle "$v" --duration 5 --quiet-position 2>&1 |
         while IFS= read -r l; do case "$l" in *status*) echo "$EPOCHREALTIME"; break ;; esac; done || true)"
  done
  awk -v a="$t" -v b="$t0" 'BEGIN { printf "%.1f", a - b }'
}
