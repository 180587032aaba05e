#!/usr/bin/env bash
# Installs what is missing, checks the sources' formatting (deploy/format.sh), builds
# incrementally and runs the whole test suite with ctest.
# usage: deploy/test.sh [PRESET...]   (default: "default"; AMA_TEST_PRESETS="default asan" for both)
# Then a bounded fuzz stage: every fuzz target of tests/fuzz for AMA_FUZZ_SECONDS (default 15) each
# under ASan + UBSan (deploy/fuzz.sh); AMA_FUZZ_SECONDS=0 leaves it out.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ $# -gt 0 ]; then
  presets=("$@")
else
  read -r -a presets <<<"${AMA_TEST_PRESETS:-default}"
fi
"$root/deploy/install-deps.sh"
status=0
echo "== formatting (clang-format, .clang-format)"
"$root/deploy/format.sh" || status=1
for preset in "${presets[@]}"; do
  echo "== building preset $preset"
  "$root/deploy/build.sh" "$preset"
  echo "== testing preset $preset"
  (cd "$root" && ctest --preset "$preset") || status=1
done
if [ "${AMA_FUZZ_SECONDS:-15}" != 0 ]; then
  echo "== fuzzing (${AMA_FUZZ_SECONDS:-15} s per target)"
  AMA_FUZZ_SECONDS="${AMA_FUZZ_SECONDS:-15}" "$root/deploy/fuzz.sh" || status=1
fi
exit $status
