#!/usr/bin/env bash
# Builds the fuzz preset (clang, libFuzzer, ASan + UBSan, LeakSanitizer on)
# and runs each libFuzzer target for SECONDS (default 30), one after the
# other (each on one core), from its seed corpus tests/fuzz/corpus/NAME:
#
#   bash tests/fuzz/run.sh [SECONDS [TARGET ...]]
#
# Prints per target the inputs executed and whether it crashed (ASan, UBSan,
# a signal), leaked (LeakSanitizer), hung (an input over 10 s) or ran out of
# memory (over 2 GB); exit status 1 if any did, 2 if the build failed. A
# longer campaign is the same with a larger SECONDS (e.g. 3600). What a run
# leaves is in build-fuzz/fuzz-runs/TARGET/: log, the corpus it grew, and
# the input of a failure (crash-*, leak-*, timeout-*, oom-*), which
# reproduces with build-fuzz/tests/bin/fuzz_TARGET FILE; add it to the seed corpus
# as a regression once fixed.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$ROOT"
SECS="${1:-30}"
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(simnode dronenode config field ckpt covce runlog frame lcmudpm)
case "$SECS" in ''|*[!0-9]*) echo "run.sh: SECONDS must be a whole number, got '$SECS'" >&2; exit 2;; esac

if ! command -v clang >/dev/null; then
  echo "run.sh: clang is missing (Debian: apt-get install clang libclang-rt-14-dev)" >&2
  exit 2
fi
# the patched LCM (its prefix and its source tree, which lcmudpm compiles)
bash "$ROOT/third_party/lcm/build.sh" || { echo "run.sh: LCM's build failed" >&2; exit 2; }
echo "== fuzz: building the fuzz preset (build-fuzz)"
if ! { cmake --preset fuzz >/dev/null && cmake --build --preset fuzz; }; then
  echo "run.sh: the fuzz build failed" >&2
  exit 2
fi

OUT="$ROOT/build-fuzz/fuzz-runs"
failed=0
printf '%-10s %12s  %s\n' target inputs result
for t in "${TARGETS[@]}"; do
  bin="$ROOT/build-fuzz/tests/bin/fuzz_$t"
  seeds="$ROOT/tests/fuzz/corpus/$t"
  if [ ! -x "$bin" ] || [ ! -d "$seeds" ]; then
    echo "run.sh: no target '$t' (or no tests/fuzz/corpus/$t)" >&2
    exit 2
  fi
  w="$OUT/$t"
  rm -rf "$w"
  mkdir -p "$w/corpus"
  # the first folder receives what the run finds; the seeds stay as they are
  ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=0" \
  UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    "$bin" -max_total_time="$SECS" -timeout=10 -rss_limit_mb=2048 -detect_leaks=1 \
      -print_final_stats=1 -artifact_prefix="$w/" "$w/corpus" "$seeds" \
      </dev/null >"$w/log" 2>&1
  rc=$?
  execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$w/log" | tail -1)"
  [ -n "$execs" ] || execs="$(grep -oE '^#[0-9]+' "$w/log" | tail -1 | tr -d '#')"
  [ -n "$execs" ] || execs=0
  if [ $rc -eq 0 ] && grep -q 'DONE' "$w/log"; then
    result="ok: no crash, leak or hang in ${SECS} s"
  else
    failed=1
    if grep -q 'ERROR: LeakSanitizer' "$w/log"; then
      result="LEAKED"
    elif grep -q 'ERROR: libFuzzer: timeout' "$w/log"; then
      result="HUNG (an input ran over 10 s)"
    elif grep -qE 'out-of-memory|malloc limit' "$w/log"; then
      result="OUT OF MEMORY (over 2 GB)"
    else
      result="CRASHED"
    fi
    why="$(grep -m1 -E '^SUMMARY|runtime error|^fuzz: ' "$w/log")"
    art="$(ls "$w"/crash-* "$w"/leak-* "$w"/timeout-* "$w"/oom-* 2>/dev/null | head -1)"
    result="$result (exit $rc): ${why:-see $w/log}${art:+; input $art}"
  fi
  printf '%-10s %12s  %s\n' "$t" "$execs" "$result"
done
if [ $failed -ne 0 ]; then
  echo "fuzz: FAILED (logs in $OUT)"
  exit 1
fi
echo "fuzz: every target ran ${SECS} s with no crash, leak or hang"
