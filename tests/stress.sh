#!/usr/bin/env bash
# The integration tests under load: runs `ctest -L integration` N times in a
# row (default 20) while a rebuild of the project into a scratch build folder,
# in a loop, keeps every core busy; then stops the load and prints, per test,
# how many runs passed, failed and were skipped. Exit status 0 only if every
# run of every test passed (a skip is not a pass: the integration tests need
# root for their network namespaces).
#   bash tests/stress.sh [N]
# Build first (bash scripts/test.sh). $COV_BUILD_DIR is the build under test
# (default build/). The logs of every run stay in a temporary folder, named at
# the end.
set -u
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${COV_BUILD_DIR:-$ROOT/build}"
N="${1:-20}"
case "$N" in ''|*[!0-9]*|0) echo "usage: tests/stress.sh [N >= 1]" >&2; exit 2 ;; esac
if [ ! -f "$BUILD/CTestTestfile.cmake" ]; then
  echo "stress: no build in $BUILD (run bash scripts/test.sh first)" >&2
  exit 2
fi
JOBS="$(getconf _NPROCESSORS_ONLN 2>/dev/null || echo 2)"
OUT="$(mktemp -d "${TMPDIR:-/tmp}/covstress-XXXXXX")"
SCRATCH="$OUT/load-build"
LOAD=

# CPU time from /proc/stat: "busy total" in ticks, to show the load was there
cpu_ticks() { awk '/^cpu /{t=0; for(i=2;i<=NF;i++) t+=$i; print t-$5-$6, t}' /proc/stat; }

stop_load() {
  if [ -n "$LOAD" ]; then
    kill -TERM -- "-$LOAD" 2>/dev/null  # its own process group: the loop and the build
    wait "$LOAD" 2>/dev/null
    LOAD=
  fi
  rm -rf "$SCRATCH"
}
trap stop_load EXIT
trap 'echo "stress: interrupted" >&2; exit 130' INT TERM

echo "stress: configuring the load, a rebuild of the project in a loop ($JOBS jobs)"
if ! cmake -S "$ROOT" -B "$SCRATCH" -G Ninja -DCMAKE_BUILD_TYPE=Release >"$OUT/load.log" 2>&1; then
  cat "$OUT/load.log" >&2
  echo "stress: cannot configure the load build" >&2
  exit 2
fi
# job control for this one command: the load gets a process group of its own
set -m
bash -c 'while cmake --build "$1" --clean-first --parallel "$2" >>"$3" 2>&1; do
           echo "stress: load build done" >>"$3"
         done
         echo "stress: load build FAILED" >>"$3"' load "$SCRATCH" "$JOBS" "$OUT/load.log" &
LOAD=$!
set +m

read -r busy0 total0 < <(cpu_ticks)
t0=$SECONDS
: >"$OUT/results.txt"
failed_runs=0
for i in $(seq 1 "$N"); do
  if ! kill -0 "$LOAD" 2>/dev/null; then
    tail -20 "$OUT/load.log" >&2
    echo "stress: the load stopped (see $OUT/load.log): not a run under load" >&2
    exit 2
  fi
  ts=$SECONDS
  (cd "$BUILD" && ctest -L integration --output-on-failure) >"$OUT/run-$i.log" 2>&1
  rc=$?
  # "12/15 Test #16: lcm_childdies ......***Failed  2.41 sec" -> "lcm_childdies Failed"
  sed -n 's/^ *[0-9]*\/[0-9]* *Test *#[0-9]*: \([^ ]*\) [ .]*[*]*\([A-Za-z]*\).*/\1 \2/p' \
    "$OUT/run-$i.log" >"$OUT/run-$i.status"
  bad=$(awk '$2 != "Passed" {printf " %s(%s)", $1, $2}' "$OUT/run-$i.status")
  if [ ! -s "$OUT/run-$i.status" ]; then
    bad=" (no integration test ran)"
  elif [ $rc -ne 0 ] && [ -z "$bad" ]; then
    bad=" (ctest exit status $rc)"
  fi
  awk -v run="$i" '{print run, $1, $2}' "$OUT/run-$i.status" >>"$OUT/results.txt"
  if [ -n "$bad" ]; then
    failed_runs=$((failed_runs + 1))
    echo "stress: run $i/$N: FAILED:$bad ($((SECONDS - ts)) s, log $OUT/run-$i.log)"
  else
    echo "stress: run $i/$N: ok ($((SECONDS - ts)) s)"
  fi
done
read -r busy1 total1 < <(cpu_ticks)
builds=$(grep -c "^stress: load build done" "$OUT/load.log")
stop_load

echo
echo "stress: $N runs of ctest -L integration in $((SECONDS - t0)) s, under $builds complete" \
     "rebuilds; CPU busy $(( 100 * (busy1 - busy0) / (total1 - total0 > 0 ? total1 - total0 : 1) ))%"
printf "%-24s %6s %6s %6s\n" test passed failed skipped
awk '{ if (!($2 in seen)) { seen[$2] = 1; order[++n] = $2 }
       if ($3 == "Passed") p[$2]++; else if ($3 == "Skipped") s[$2]++; else f[$2]++ }
     END { for (k = 1; k <= n; k++) { t = order[k]
             printf "%-24s %6d %6d %6d\n", t, p[t], f[t], s[t] } }' "$OUT/results.txt"
echo "stress: logs in $OUT"
if [ "$failed_runs" -ne 0 ]; then
  echo "stress: $failed_runs of $N runs had a test that did not pass" >&2
  exit 1
fi
echo "stress: every test passed in all $N runs"
