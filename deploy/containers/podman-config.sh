#!/usr/bin/env bash
# Writes podman's configuration for AMA's containers as measured to work on Debian 12 hosts run as
# root: OCI runtime runc, cgroup manager cgroupfs, storage driver vfs, default ulimits nofile=20000
# and nproc=4096, events and logs in files (no systemd journal needed). A file that differs is kept
# as FILE.ama-backup before it is replaced; a file already right is left alone.
# usage: deploy/containers/podman-config.sh [DIR]   (default /etc/containers)
set -euo pipefail
dir="${1:-/etc/containers}"
mkdir -p "$dir"
write() {  # write FILE CONTENT
  local file="$1" content="$2"
  if [ -f "$file" ] && [ "$(cat "$file")" = "$content" ]; then return 0; fi
  if [ -f "$file" ]; then
    cp -p "$file" "$file.ama-backup"
    echo "podman-config: $file replaced (previous one kept as $file.ama-backup)" >&2
  else
    echo "podman-config: $file written" >&2
  fi
  printf '%s\n' "$content" > "$file.tmp"
  mv "$file.tmp" "$file"
}
write "$dir/containers.conf" '# Written by deploy/containers/podman-config.sh (AMA).
[containers]
default_ulimits = ["nofile=20000:20000", "nproc=4096:4096"]
log_driver = "k8s-file"

[engine]
runtime = "runc"
cgroup_manager = "cgroupfs"
events_logger = "file"'
write "$dir/storage.conf" '# Written by deploy/containers/podman-config.sh (AMA).
[storage]
driver = "vfs"
runroot = "/run/containers/storage"
graphroot = "/var/lib/containers/storage"'
