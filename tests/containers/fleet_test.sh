#!/usr/bin/env bash
# End-to-end tests in podman containers (ctest label "containers"): one fleet of a ground station and
# two vehicles (deploy/containers/fleet.sh), brought up once and driven through the scenarios below in
# sequence. Every flight is checked from the vehicle's own record (flight.json) against the mission
# file (ama_test_check_flight); figures go to OUT/figures.txt.
#
# usage: fleet_test.sh STEP BIN_DIR TOOLS_DIR SOURCE_DIR FLEET TAG OUT
#   images          install the host packages, write podman's configuration, build the images
#                   (skipped, with the reason, when podman cannot run containers here)
#   up              the fleet: ground + uav1 + uav2, S1 patrol mission, DDS Security on
#   flights         deploy to both, update both in flight; both records checked
#   loss            20 % then 50 % UDP loss on the ground's link: deploy and update get through
#                   (every deploy goes to a vehicle on the ground: a deploy in flight starts the
#                   controller at its initial state wherever the vehicle is)
#   partition       uav1's link down for 15 s mid-flight: it flies on, status resumes
#   kill            podman kill of uav2 after an update; same volume, START: controller and update resume
#   ground_restart  the ground container killed and made again while uav1 flies: sees it, updates it
#   stranger        a container without credentials on the vehicles' network (ground image, no DDS
#                   Security, the ground's package key): its LAND, deploy and watch reach nothing;
#                   uav1 flies on
#   down            the fleet removed with its volumes; the figures printed
set -euo pipefail
# shellcheck disable=SC2034  # tools: used by fleet_lib.sh (check_record)
step="$1"; bin="$2"; tools="$3"; src="$4"; fleet="$5"; tag="$6"; out="$7"
export AMA_FLEET="$fleet" AMA_IMAGE_TAG="$tag" AMA_FLEET_DIR="$out/fleet" AMA_DDS_DOMAIN=7 AMA_FLEET_TIMEOUT=90
fleet_sh="$src/deploy/containers/fleet.sh"
mission="$src/deploy/missions/s1_patrol.json"
mkdir -p "$out"
skip_file="$out/skipped"
figures="$out/figures.txt"

. "$(dirname "${BASH_SOURCE[0]}")/fleet_lib.sh"
if [ "$step" != images ] && [ -f "$skip_file" ]; then skip "$(cat "$skip_file")"; fi
case "$step" in
  images|up|down) ;;
  *) [ -f "$out/fleet/fleet.env" ] || fail "the fleet is not up (containers_up failed?)"
     . "$out/fleet/fleet.env" ;;
esac

case "$step" in
  images)
    rm -f "$skip_file" "$figures"
    if [ "$(id -u)" -ne 0 ]; then echo "podman runs as root here; not root" > "$skip_file"; skip "$(cat "$skip_file")"; fi
    if ldd "$bin/ama-onboard" | grep -c 'libasan\|libubsan' >/dev/null; then
      echo "sanitizer build: the images take binaries without the sanitizer runtimes (the default preset runs these tests)" > "$skip_file"
      skip "$(cat "$skip_file")"
    fi
    if ! "$src/deploy/install-deps.sh" "$src/deploy/containers/host-packages.txt"; then
      echo "the container host packages (deploy/containers/host-packages.txt) cannot be installed" > "$skip_file"
      skip "$(cat "$skip_file")"
    fi
    "$src/deploy/containers/podman-config.sh"
    if ! podman info >/dev/null 2>"$out/podman-info.err"; then
      echo "podman cannot run here: $(tail -n 1 "$out/podman-info.err")" > "$skip_file"; skip "$(cat "$skip_file")"
    fi
    t0=$(now)
    "$src/deploy/containers/build-images.sh" --base-only
    if ! podman run --rm --network none localhost/ama-base:bookworm true 2>"$out/podman-run.err"; then
      echo "podman cannot run a container here: $(tail -n 1 "$out/podman-run.err")" > "$skip_file"
      skip "$(cat "$skip_file")"
    fi
    "$src/deploy/containers/build-images.sh" --bin "$bin" --tag "$tag" | tee "$out/images.txt"
    figure "images_build $(since "$t0") s"
    grep -E "^localhost/ama-(base|runtime|ground|onboard|sim):" "$out/images.txt" | sed 's/^localhost\//image_size /' | tee -a "$figures"
    ;;

  up)
    "$fleet_sh" down --volumes >/dev/null 2>&1 || true
    o="$("$fleet_sh" up --vehicles 2 --mission "$mission" --rate 10)"
    echo "$o"
    figure "fleet_up $(sed -n 's/.* up in \([0-9.]*\) s.*/\1/p' <<<"$o") s (ground + 2 vehicles, seen by the ground)"
    ;;

  flights)
    m1=$(log_lines uav1); m2=$(log_lines uav2)
    send deploy loss0 uav1 uav2
    wait_old_patrol uav1 "$m1"; wait_old_patrol uav2 "$m2"
    send update loss0 uav1 uav2
    wait_new_patrol uav1 "$m1"; wait_new_patrol uav2 "$m2"
    check_record uav1 1 flights
    check_record uav2 1 flights
    echo "containers flights: 2 passed, 0 failed"
    ;;

  loss)
    # Each round ends with both records checked and both vehicles started again on the ground: a
    # deploy goes to a vehicle on the ground, never to one flying another mission.
    for pct in 20 50; do
      "$fleet_sh" loss "$pct"
      m1=$(log_lines uav1); m2=$(log_lines uav2)
      send deploy "loss$pct" uav1 uav2
      wait_old_patrol uav1 "$m1"; wait_old_patrol uav2 "$m2"
      send update "loss$pct" uav1 uav2
      wait_new_patrol uav1 "$m1"; wait_new_patrol uav2 "$m2"
      check_record uav1 1 "loss$pct"
      check_record uav2 1 "loss$pct"
    done
    "$fleet_sh" loss 0
    echo "containers loss: 4 passed, 0 failed"
    ;;

  partition)
    m1=$(log_lines uav1)
    send deploy part uav1
    wait_old_patrol uav1 "$m1"
    # The ground watches uav1 throughout; each line it prints is stamped on arrival.
    t0=$(now)
    ( "$fleet_sh" ground watch --vehicle uav1 --duration 40 --position-period 1 2>&1 |
        while IFS= read -r l; do printf '%s %s\n' "$EPOCHREALTIME" "$l"; done > "$out/partition-watch.log" ) >/dev/null 2>&1 &
    watch_pid=$!
    trap 'kill $watch_pid 2>/dev/null || true' EXIT
    sleep 3
    grep -q "status" "$out/partition-watch.log" || fail "the ground does not watch uav1 before the partition"
    "$fleet_sh" link uav1 down
    t_down=$(now); mark=$(log_lines uav1)
    sleep 15
    "$fleet_sh" link uav1 up
    t_up=$(now)
    flown="$(podman logs "$fleet-uav1" 2>&1 | tail -n +"$mark" | grep -c "event .*arrived\[" || true)"
    podman logs "$fleet-uav1" 2>&1 | tail -n +"$mark" | grep -c "ground link lost" >/dev/null || fail "uav1 did not notice the partition"
    [ "$flown" -ge 2 ] || fail "uav1 did not fly on during the partition ($flown arrivals)"
    figure "partition_arrivals_on_board $flown (15 s link down)"
    # Status resumes: the first line the ground prints after the link came back.
    deadline=$((SECONDS + 60)); t_resume=""
    while [ -z "$t_resume" ]; do
      t_resume="$(awk -v t="$t_up" '$1 > t {print $1; exit}' "$out/partition-watch.log")"
      [ -n "$t_resume" ] || { [ "$SECONDS" -lt "$deadline" ] || fail "status did not resume within 60 s"; sleep 0.2; }
    done
    gap="$(awk -v t="$t_down" -v u="$t_up" '$1 > t + 0.5 && $1 < u {n++} END {print n + 0}' "$out/partition-watch.log")"
    [ "$gap" -eq 0 ] || echo "note: $gap lines arrived while the link was down (buffered before it went down)"
    figure "partition_resume $(awk -v a="$t_resume" -v b="$t_up" 'BEGIN { printf "%.2f", a - b }') s (link up to the next status at the ground)"
    wait_onboard uav1 60 "$mark" "ground link back"
    send update part uav1
    wait_new_patrol uav1 "$m1"
    wait "$watch_pid" || true
    check_record uav1 1 partition
    echo "containers partition: 1 passed, 0 failed"
    ;;

  kill)
    m2=$(log_lines uav2)
    send deploy kill uav2
    wait_old_patrol uav2 "$m2"
    send update kill uav2
    wait_onboard uav2 120 "$m2" "startNewSpec"
    vol="$(podman volume inspect -f '{{.Mountpoint}}' "$fleet-uav2")/uav2"
    (cd "$vol" && find . -type f ! -name 'flight*.json' ! -name 'flight*.jsonl' -print0 | sort -z | xargs -0 sha256sum) > "$out/kill-before.sha256"
    grep -q "update.bin" "$out/kill-before.sha256" || fail "no stored update before the kill"
    t0=$(now)
    "$fleet_sh" kill uav2
    "$fleet_sh" start uav2
    t_container=$(since "$t0")
    (cd "$vol" && sha256sum --quiet -c "$out/kill-before.sha256") || fail "the state directory changed across the kill"
    (cd "$vol" && find . -type f ! -name 'flight*.json' ! -name 'flight*.jsonl' | sort | sed 's/^/  /')
    t_seen=$(status_seen_after uav2 "$t0")
    o="$("$fleet_sh" ground watch --vehicle uav2 --duration 3 --quiet-position 2>&1)"
    grep -q "status" <<<"$o" || fail "the restarted uav2 is not seen: $o"
    grep -q "load error\|ignored" <<<"$o" && fail "the restarted onboard reports a load problem: $o"
    m2=$(log_lines uav2)
    t_start=$(now)
    ack="$("$fleet_sh" ground command start --vehicle uav2 --timeout 60 2>&1)" || fail "START not accepted: $ack"
    echo "$ack"
    grep -q "resumed update" <<<"$ack" || fail "START does not resume the stored update: $ack"
    wait_onboard uav2 120 "$m2" "hot_swap\|hot-swap"
    t_resumed=$(since "$t_start")
    wait_new_patrol uav2 "$m2"
    figure "kill_recovery $t_container s to a new onboard container on the volume, $t_seen s to it heard by the ground; START to the stored update hot-swapped again $t_resumed s"
    check_record uav2 1 kill
    echo "containers kill: 1 passed, 0 failed"
    ;;

  ground_restart)
    m1=$(log_lines uav1)
    send deploy ground uav1
    wait_old_patrol uav1 "$m1"
    t0=$(now)
    "$fleet_sh" kill ground
    "$fleet_sh" start ground
    t_container=$(since "$t0")
    seen=""
    for v in $VEHICLES; do seen+=" $v $(status_seen_after "$v" "$t0") s"; done
    figure "ground_restart $t_container s to a new ground container on its volume; heard again:$seen"
    send update ground uav1
    wait_new_patrol uav1 "$m1"
    check_record uav1 1 ground_restart
    echo "containers ground_restart: 1 passed, 0 failed"
    ;;

  stranger)
    # A container without credentials on the vehicles' network (the ground image, a configuration
    # without DDS Security, and the ground's package key as if it had been stolen): it cannot
    # change what uav1 flies nor read its status or telemetry. The fleet's own ground still can.
    [ "${SECURE:-0}" = 1 ] || fail "the fleet runs without DDS Security"
    m1=$(log_lines uav1)
    send deploy stranger uav1
    wait_old_patrol uav1 "$m1"
    sdir="$out/stranger"; rm -rf "$sdir"; mkdir -p "$sdir"
    # Unicast peers: itself, the ground (.10) and every vehicle (.11, ...), as fleet.sh numbers them.
    peers=("$NET_PREFIX.60" "$NET_PREFIX.10"); i=11
    for v in $VEHICLES; do peers+=("$NET_PREFIX.$i"); i=$((i + 1)); done
    "$src/deploy/cyclonedds/make-peers-config.sh" "$NET_PREFIX.60" "${peers[@]}" > "$sdir/plain.xml"
    cp "$out/fleet/dds/tuning.xml" "$out/fleet/model.lts" "$out/fleet/modules.json" "$sdir/"
    cp "$out/fleet-pki/ground/package_key.pem" "$sdir/"
    chmod -R a+rX "$sdir"
    stranger() {
      podman run --rm --name "$fleet-stranger" --network "$fleet-air:ip=$NET_PREFIX.60" -v "$sdir:/etc/ama/stranger:ro" \
        --env "AMA_DDS_DOMAIN=$DOMAIN" --env "CYCLONEDDS_URI=file:///etc/ama/stranger/plain.xml,file:///etc/ama/stranger/tuning.xml" \
        --env AMA_SIGNING_KEY=/etc/ama/stranger/package_key.pem --env AMA_CACHE=/tmp/cache "localhost/ama-ground:$TAG" "$@" 2>&1
    }
    mark=$(log_lines uav1)
    set +e
    o_land="$(stranger command land --vehicle uav1 --timeout 8)"; rc_land=$?
    o_deploy="$(stranger deploy /etc/ama/stranger/model.lts --controller "$OLD_CONTROLLER" --vehicle uav1 \
                 --modules /etc/ama/stranger/modules.json --timeout 8)"; rc_deploy=$?
    o_watch="$(stranger watch --vehicle uav1 --duration 8)"; rc_watch=$?
    set -e
    echo "stranger land: exit $rc_land: $o_land"; echo "stranger deploy: exit $rc_deploy: $(tail -n 3 <<<"$o_deploy")"
    echo "stranger watch: exit $rc_watch: $o_watch"
    [ "$rc_land" -eq 4 ] || fail "the stranger's LAND: exit $rc_land, expected 4 (no answer)"
    [ "$rc_deploy" -eq 4 ] || fail "the stranger's deploy: exit $rc_deploy, expected 4 (no answer)"
    [ "$rc_watch" -eq 4 ] || fail "the stranger's watch: exit $rc_watch, expected 4 (nothing seen)"
    grep -qE "^ *[0-9.]+ (status |position \(|event )" <<<"$o_watch" && fail "the stranger reads uav1"
    podman logs "$fleet-uav1" 2>&1 | tail -n +"$mark" |
      grep -E "(accepted|refused|rejected) (controller|update)|(stored|refused|rejected) module|\]: command |rate limit" &&
      fail "the stranger reached uav1"
    wait_onboard uav1 120 "$mark" "event .*arrived\[" 2
    o="$("$fleet_sh" ground watch --vehicle uav1 --duration 4 --quiet-position 2>&1)"
    grep -q "status   running controller $OLD_CONTROLLER@" <<<"$o" || fail "the fleet's ground does not see uav1 fly $OLD_CONTROLLER: $o"
    check_record uav1 0 stranger
    echo "containers stranger: 1 passed, 0 failed"
    ;;

  down)
    "$fleet_sh" down --volumes || true
    [ -f "$figures" ] && { echo "== figures"; cat "$figures"; }
    if podman ps -a --format "{{.Names}}" | grep -c "^$fleet-" >/dev/null; then fail "containers of $fleet left"; fi
    ;;
  *) echo "unknown step $step"; exit 2 ;;
esac
