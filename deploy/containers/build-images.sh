#!/usr/bin/env bash
# Builds the AMA container images offline from Debian packages (no image registry needed):
#   localhost/ama-base:bookworm      Debian 12 from `debootstrap --variant=minbase`, imported into podman
#   localhost/ama-runtime:bookworm   + the runtime packages (deploy/containers/runtime-packages.txt)
#   localhost/ama-ground:TAG         + ama-ground, its picture and station plugins and the
#                                    mission files
#   localhost/ama-onboard:TAG        + ama-onboard and its in-process simulator plugin (--sim)
#   localhost/ama-sim:TAG            + ama-sim (a vehicle link served apart: ama-sim serve)
# The base is made once and kept; the package layer is rebuilt only when the package list changes
# (podman's layer cache), so a rebuild after a code change only copies the new binaries in.
# Before building, it installs the host packages it needs (deploy/containers/host-packages.txt) and
# writes podman's configuration (runtime runc, cgroupfs, vfs storage, ulimits) when it differs.
#
# usage: deploy/containers/build-images.sh [--bin DIR] [--tag TAG] [--rebuild-base] [--no-build]
#   --bin DIR        take the binaries from DIR (default: build them with deploy/build.sh into
#                    build/$AMA_BUILD_PRESET/bin, preset "default")
#   --no-build       do not build; use the binaries already in the preset's bin directory
#   --tag TAG        tag of the three application images (default $AMA_IMAGE_TAG, else "latest")
#   --rebuild-base   run debootstrap again even when the base image exists
#   --base-only      make (or keep) the base image only; no binaries needed
# env: AMA_DEBIAN_MIRROR (default: the host's Debian mirror, else http://deb.debian.org/debian),
#      AMA_DEBIAN_SECURITY_MIRROR (default: the host's, else http://deb.debian.org/debian-security)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
bin=""; build=1; tag="${AMA_IMAGE_TAG:-latest}"; rebuild_base=0; base_only=0
preset="${AMA_BUILD_PRESET:-default}"
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) bin="$2"; build=0; shift 2 ;;
    --tag) tag="$2"; shift 2 ;;
    --rebuild-base) rebuild_base=1; shift ;;
    --no-build) build=0; shift ;;
    --base-only) base_only=1; build=0; shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "build-images: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ "$(id -u)" -eq 0 ] || { echo "build-images: podman is used as root here; run as root" >&2; exit 1; }
t_start=$SECONDS
step() { echo "== build-images [$((SECONDS - t_start)) s] $*"; }

step "host packages (deploy/containers/host-packages.txt)"
"$root/deploy/install-deps.sh" "$here/host-packages.txt"
"$here/podman-config.sh"

# The host's Debian mirror (deb822 or one-line sources), unless given.
host_mirror() {
  local suite="$1"
  grep -hs -A3 '^Types: deb' /etc/apt/sources.list.d/*.sources | awk -v s="$suite" '
    /^URIs:/ {u=$2} /^Suites:/ {for (i = 2; i <= NF; i++) if ($i == s && u ~ /debian/) {print u; exit}}' || true
  grep -hs "^deb .* $suite " /etc/apt/sources.list | awk '$2 ~ /debian/ {print $2; exit}' || true
}
mirror="${AMA_DEBIAN_MIRROR:-$(host_mirror bookworm | head -n 1)}"; mirror="${mirror:-http://deb.debian.org/debian}"
security="${AMA_DEBIAN_SECURITY_MIRROR:-$(host_mirror bookworm-security | head -n 1)}"
security="${security:-http://deb.debian.org/debian-security}"

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

if [ "$rebuild_base" -eq 1 ] || ! podman image exists localhost/ama-base:bookworm; then
  step "base: debootstrap --variant=minbase bookworm from $mirror"
  rootfs="$work/rootfs"
  debootstrap --variant=minbase bookworm "$rootfs" "$mirror" > "$work/debootstrap.log" 2>&1 ||
    { tail -n 20 "$work/debootstrap.log" >&2; echo "build-images: debootstrap failed" >&2; exit 1; }
  cat > "$rootfs/etc/apt/sources.list" <<EOF
deb $mirror bookworm main
deb $mirror bookworm-updates main
deb $security bookworm-security main
EOF
  # Small images: no recommends, no documentation, manuals or translations.
  cat > "$rootfs/etc/apt/apt.conf.d/90ama-minimal" <<'EOF'
APT::Install-Recommends "false";
APT::Install-Suggests "false";
Acquire::Languages "none";
EOF
  cat > "$rootfs/etc/dpkg/dpkg.cfg.d/90ama-nodoc" <<'EOF'
path-exclude=/usr/share/doc/*
path-include=/usr/share/doc/*/copyright
path-exclude=/usr/share/man/*
path-exclude=/usr/share/info/*
path-exclude=/usr/share/locale/*
path-include=/usr/share/locale/locale.alias
EOF
  rm -rf "$rootfs"/var/cache/apt/archives/*.deb "$rootfs"/var/lib/apt/lists/* "$rootfs"/usr/share/man/* \
    "$rootfs"/usr/share/locale/*
  step "base: importing into podman"
  tar -C "$rootfs" -c . | podman import --quiet \
    --change 'CMD ["/bin/bash"]' --change 'LABEL org.opencontainers.image.title=ama-base' \
    --message "debootstrap --variant=minbase bookworm $mirror" - localhost/ama-base:bookworm >/dev/null
else
  step "base: localhost/ama-base:bookworm exists (kept; --rebuild-base to make it again)"
fi

[ "$base_only" -eq 0 ] || { step "done in $((SECONDS - t_start)) s"; exit 0; }
if [ "$build" -eq 1 ]; then
  step "building ama-ground ama-onboard ama-sim (preset $preset)"
  "$root/deploy/build.sh" "$preset" ama-ground ama-onboard ama-sim >/dev/null
fi
[ -n "$bin" ] || bin="$root/build/$preset/bin"
for b in ama-ground ama-onboard ama-sim; do
  [ -x "$bin/$b" ] || { echo "build-images: $bin/$b missing (build it, or pass --bin DIR)" >&2; exit 1; }
done
# The plugins each program loads from beside itself: the ground's pictures (render, watch --png) and
# station (the commands that talk to vehicles or sign: deploy, update, upload, command, watch,
# keygen), the onboard's in-process simulator (--sim).
declare -A plugins=([ground]="libama_viewer_plugin.so libama_station_plugin.so" [onboard]="libama_sim_vehicle.so" [sim]="")
for app in "${!plugins[@]}"; do
  for p in ${plugins[$app]}; do
    [ -f "$bin/$p" ] || { echo "build-images: $bin/$p missing (built with ama-$app)" >&2; exit 1; }
  done
done

step "runtime packages layer (deploy/containers/runtime-packages.txt)"
mkdir -p "$work/runtime"
cp "$here/runtime-packages.txt" "$work/runtime/"
podman build --layers --quiet --network host -f "$here/Containerfile.runtime" -t localhost/ama-runtime:bookworm \
  "$work/runtime" > "$work/runtime.log" 2>&1 || { tail -n 30 "$work/runtime.log" >&2; exit 1; }

# The application images, one after the other (side by side is slower with vfs): the stripped binaries (and, for the ground, the
# picture plugin and the mission files), one layer on top of the runtime image (no intermediate layers: with vfs each one
# is a full copy). Each is checked: every library its binary (and its plugins) and the DDS Security plugins need is
# there, and it runs.
build_app() {
  local app="$1" ctx="$work/ctx-$1" check libs="/usr/local/bin/ama-$1"
  mkdir -p "$ctx"
  strip --strip-unneeded -o "$ctx/ama-$app" "$bin/ama-$app"
  for p in ${plugins[$app]}; do
    strip --strip-unneeded -o "$ctx/$p" "$bin/$p"
    libs="$libs /usr/local/bin/$p"
  done
  [ "$app" != ground ] || cp -r "$root/deploy/missions" "$ctx/missions"
  podman build --layers=false --quiet -f "$here/Containerfile.$app" -t "localhost/ama-$app:$tag" "$ctx" \
    > "$work/$app.log" 2>&1 || { tail -n 30 "$work/$app.log" >&2; return 1; }
  if ! check="$(podman run --rm --network none --entrypoint /bin/sh "localhost/ama-$app:$tag" -c \
      "plugins=\$(ls /usr/lib/*/libddsc0debian/libdds_security_*.so) &&
       ! ldd $libs \$plugins | grep 'not found' && /usr/local/bin/ama-$app --help >/dev/null" 2>&1)"; then
    echo "build-images: ama-$app does not run in its image (missing libraries go in runtime-packages.txt):" >&2
    echo "$check" >&2
    return 1
  fi
}
replaced=()
for app in ground onboard sim; do
  step "ama-$app:$tag"
  old_id="$(podman image inspect -f '{{.Id}}' "localhost/ama-$app:$tag" 2>/dev/null || true)"
  [ -z "$old_id" ] || replaced+=("$old_id")
  build_app "$app"
done
step "images built in $((SECONDS - t_start)) s; removing the ones they replace"
for id in "${replaced[@]}"; do
  # Only the images this run replaced, and only once nothing names them any more.
  [ -n "$(podman image inspect -f '{{.RepoTags}}' "$id" 2>/dev/null | tr -d '[]')" ] || podman rmi -f "$id" >/dev/null 2>&1 || true
done
step "done in $((SECONDS - t_start)) s"
podman image ls --format '{{.Repository}}:{{.Tag}} {{.Size}}' | grep -E '/ama-(base|runtime|ground|onboard|sim):' |
  grep -E ":bookworm |:$tag " | sort
