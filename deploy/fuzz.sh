#!/usr/bin/env bash
# Builds the fuzz preset (clang-14, libFuzzer, ASan + UBSan) and runs every fuzz target of tests/fuzz
# for a bounded time. usage: deploy/fuzz.sh [TARGET...]
#   AMA_FUZZ_SECONDS  time per target (default 15)
# Corpus: the kept inputs (tests/fuzz/seeds, tests/fuzz/regressions), the repository's own models,
# missions, modules and worlds, and ../shared/corpus beside the checkout; what the fuzzer adds goes
# to build/fuzz/corpus/<target>. A crash, a leak, a timeout or running out of memory fails the target;
# its input is in build/fuzz/artifacts/<target>/ — keep it in tests/fuzz/regressions/<target>/
# (fuzz_replay_test replays it) and fix the cause.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${AMA_FUZZ_SECONDS:-15}"
all=(fsp mission modules world controller_file wire_controller wire_update wire_module wire_command)
if [ $# -gt 0 ]; then targets=("$@"); else targets=("${all[@]}"); fi
cd "$root"
"$root/deploy/build.sh" fuzz ama_fuzz_all
bin="$root/build/fuzz/bin"
shared="$root/../shared/corpus"

# Extra corpus directories (read only) of each target.
sources() {
  case "$1" in
    fsp) echo "tests/spec tests/dcu/models tests/system/models"; [ -d "$shared" ] && echo "$shared" ;;
    mission) echo "deploy/missions" ;;
    modules) echo "tests/system/data" ;;
    world) echo "sim/worlds" ;;
  esac
}
max_len() {
  case "$1" in
    fsp) echo 8192 ;;
    wire_*) echo 4096 ;;
    *) echo 16384 ;;
  esac
}

passed=0
failed=0
failures=()
for t in "${targets[@]}"; do
  corpus="$root/build/fuzz/corpus/$t"
  artifacts="$root/build/fuzz/artifacts/$t"
  mkdir -p "$corpus" "$artifacts"
  dirs=("$corpus")
  for d in "tests/fuzz/seeds/$t" "tests/fuzz/regressions/$t" $(sources "$t"); do
    [ -d "$d" ] && dirs+=("$d")
  done
  log="$root/build/fuzz/$t.log"
  echo "== fuzz $t: ${seconds} s"
  set +e
  ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:allocator_may_return_null=1" \
  UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    "$bin/ama_fuzz_$t" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -max_len="$(max_len "$t")" \
      -print_final_stats=1 -artifact_prefix="$artifacts/" "${dirs[@]}" >"$log" 2>&1
  rc=$?
  set -e
  runs="$(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}')"
  rate="$(grep -E '^stat::average_exec_per_sec' "$log" | awk '{print $2}')"
  if [ "$rc" -eq 0 ]; then
    passed=$((passed + 1))
    echo "   passed: ${runs:-?} runs, ${rate:-?} runs/s"
  else
    failed=$((failed + 1))
    failures+=("$t")
    echo "   FAILED (exit $rc): input in $artifacts/, log $log"
    grep -E "ERROR: |SUMMARY: |runtime error|invariant broken" "$log" | head -5 | sed 's/^/   /'
  fi
done
echo "fuzz: $passed passed, $failed failed${failures:+ (${failures[*]})}"
[ "$failed" -eq 0 ]
