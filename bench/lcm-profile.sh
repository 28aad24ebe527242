#!/usr/bin/env bash
# Where a step over LCM goes: experiment 1 under covrun (3 processes, no
# logger) in a private network namespace, with the hot-path buses (default)
# and with --one-bus, under `perf stat` (CPU and context switches per env
# step) and `perf record` (CPU by process and library, then the top
# symbols). As root; needs perf (Debian: apt-get install linux-perf).
#
#   bash bench/lcm-profile.sh [BUILD_DIR]       (default build/)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${1:-$ROOT/build}"
RUN="$BUILD/bin/covrun"
[ -x "$RUN" ] || { echo "lcm-profile: $RUN is missing: build first" >&2; exit 1; }
command -v perf >/dev/null || { echo "lcm-profile: perf is missing (apt-get install linux-perf)" >&2; exit 1; }
[ "$(id -u)" = 0 ] || { echo "lcm-profile: needs root (a network namespace)" >&2; exit 1; }
if [ "${COV_IN_NETNS:-}" != 1 ]; then
  exec unshare -n env COV_IN_NETNS=1 bash "$0" "$BUILD"
fi
ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo
W=$(mktemp -d /tmp/cov-lcm-profile-XXXXXX)
trap 'rm -rf "$W"' EXIT
CFG="$ROOT/experiments/exp1-baseline.ini"
for mode in buses one-bus; do
  extra=(); [ $mode = one-bus ] && extra=(--one-bus)
  perf stat -x, -e context-switches,cpu-clock -o "$W/stat.$mode" -- \
    "$RUN" "$CFG" --out "$W/$mode" --quiet --no-logger "${extra[@]}" 2>"$W/err.$mode"
  steps=$(sed -n 's/.*covsim: run: \([0-9]*\) steps in \([0-9.]*\) s.*/\1/p' "$W/err.$mode")
  secs=$(sed -n 's/.*covsim: run: \([0-9]*\) steps in \([0-9.]*\) s.*/\2/p' "$W/err.$mode")
  cs=$(awk -F, '$3 == "context-switches" {print $1}' "$W/stat.$mode")
  ms=$(awk -F, '$3 == "cpu-clock" {print $1}' "$W/stat.$mode")
  awk -v m=$mode -v n="$steps" -v s="$secs" -v cs="$cs" -v ms="$ms" 'BEGIN {
    printf "%s: %d steps/s, %.1f context switches and %.1f us of CPU per env step\n",
           m, n / s, cs / n, ms * 1000 / n }'
done
perf record -q -F 4000 -g -o "$W/perf.data" -- \
  "$RUN" "$CFG" --out "$W/rec" --quiet --no-logger 2>/dev/null
echo; echo "CPU by process and library (hot-path buses):"
perf report -i "$W/perf.data" --no-children --sort comm,dso -g none 2>/dev/null |
  grep -v '^#' | grep -v '^$' | head -14
echo; echo "top symbols:"
perf report -i "$W/perf.data" --no-children --sort comm,sym -g none 2>/dev/null |
  grep -v '^#' | grep -v '^$' | head -25
