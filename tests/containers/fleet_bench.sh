#!/usr/bin/env bash
# Benchmark of the container fleet (docs/deploy.md, "Figures"): a fleet of a ground and two vehicles
# (deploy/containers/fleet.sh, S1 patrol at 10 x real time) brought up RUNS times and measured:
#   fleet up           fleet.sh up until the ground hears both vehicles
#   time to ack        deploy and update of both vehicles at 0, 20 and 50 % UDP loss on the ground's
#                      link: from "synthesised and verified" (the ground starts publishing) to the ack
#   partition resume   uav1's link down 15 s mid-flight, then up: until the next line the ground prints
#   ground restart     the ground container killed and made again: until it hears uav1
#   kill recovery      podman kill of uav2 after an update, new container on the same volume, START:
#                      until the ground hears it; from START to the stored update hot-swapped again
# Prints the median, minimum and maximum of each (wall-clock seconds; CPU is shared with the host).
# usage: tests/containers/fleet_bench.sh [RUNS] [BUILD_DIR]   (default 3, build/default; images built
#        with deploy/containers/build-images.sh --tag bench first, from BUILD_DIR/bin)
set -euo pipefail
src="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
runs="${1:-3}"; build="${2:-$src/build/default}"
tools="$build/tests"; out="$build/containers-bench"
export AMA_FLEET=amabench AMA_IMAGE_TAG=bench AMA_FLEET_DIR="$out/fleet" AMA_DDS_DOMAIN=9 AMA_FLEET_TIMEOUT=90
fleet="$AMA_FLEET"; fleet_sh="$src/deploy/containers/fleet.sh"; mission="$src/deploy/missions/s1_patrol.json"
rm -rf "$out"; mkdir -p "$out"; figures="$out/samples.txt"
. "$src/tests/containers/fleet_lib.sh"
"$src/deploy/containers/build-images.sh" --bin "$build/bin" --tag bench | tail -n 6
"$fleet_sh" down --volumes >/dev/null 2>&1 || true
trap '"$fleet_sh" down --volumes >/dev/null 2>&1 || true' EXIT

for run in $(seq 1 "$runs"); do
  echo "== run $run of $runs"
  o="$("$fleet_sh" up --vehicles 2 --mission "$mission" --rate 10)"
  figure "fleet_up $(sed -n 's/.* up in \([0-9.]*\) s.*/\1/p' <<<"$o")"
  . "$out/fleet/fleet.env"
  for pct in 0 20 50; do
    "$fleet_sh" loss "$pct" >/dev/null
    m1=$(log_lines uav1); m2=$(log_lines uav2)
    send deploy "loss$pct" uav1 uav2 >/dev/null
    wait_onboard uav1 120 "$m1" "event .*arrived\["; wait_onboard uav2 120 "$m2" "event .*arrived\["
    send update "loss$pct" uav1 uav2 >/dev/null
  done
  "$fleet_sh" loss 0 >/dev/null
  # Ground container killed and made again.
  t0=$(now)
  "$fleet_sh" kill ground >/dev/null; "$fleet_sh" start ground >/dev/null
  figure "ground_container $(since "$t0")"
  figure "ground_seen_uav1 $(status_seen_after uav1 "$t0")"
  # Partition of uav1 while the ground watches it.
  ( "$fleet_sh" ground watch --vehicle uav1 --duration 30 --position-period 1 2>&1 |
      while IFS= read -r l; do printf '%s %s\n' "$EPOCHREALTIME" "$l"; done > "$out/watch.log" ) >/dev/null 2>&1 &
  watch_pid=$!
  sleep 3
  "$fleet_sh" link uav1 down >/dev/null; sleep 15; "$fleet_sh" link uav1 up >/dev/null; t_up=$(now)
  deadline=$((SECONDS + 30)); t_resume=""
  until [ -n "$t_resume" ] || [ "$SECONDS" -ge "$deadline" ]; do
    sleep 0.2; t_resume="$(awk -v t="$t_up" '$1 > t {print $1; exit}' "$out/watch.log")"
  done
  [ -n "$t_resume" ] || fail "status did not resume after the partition"
  figure "partition_resume $(awk -v a="$t_resume" -v b="$t_up" 'BEGIN { printf "%.2f", a - b }')"
  wait "$watch_pid" || true
  # Kill of uav2 (flying the update), new container, START.
  t0=$(now)
  "$fleet_sh" kill uav2 >/dev/null; "$fleet_sh" start uav2 >/dev/null
  figure "kill_container $(since "$t0")"
  figure "kill_seen $(status_seen_after uav2 "$t0")"
  m2=$(log_lines uav2)
  t0=$(now)
  "$fleet_sh" ground command start --vehicle uav2 --timeout 60 >/dev/null
  wait_onboard uav2 60 "$m2" "hot_swap"
  figure "kill_start_to_swap $(since "$t0")"
  "$fleet_sh" down --volumes >/dev/null
done

echo "== figures over $runs runs (median [min, max] in seconds, both vehicles pooled)"
for k in $(awk '{ k = $1; sub(/_uav[0-9]+$/, "", k); print k }' "$figures" | sort -u); do
  mapfile -t x < <(awk -v k="$k" '{ n = $1; sub(/_uav[0-9]+$/, "", n); if (n == k) print $2 }' "$figures" | sort -g)
  n=${#x[@]}
  if [ $((n % 2)) -eq 1 ]; then med="${x[$((n / 2))]}"; else med="$(awk -v a="${x[$((n / 2 - 1))]}" -v b="${x[$((n / 2))]}" 'BEGIN { print (a + b) / 2 }')"; fi
  printf '%-24s %7.2f  [%.2f, %.2f]  n=%d\n' "$k" "$med" "${x[0]}" "${x[$((n - 1))]}" "$n"
done
