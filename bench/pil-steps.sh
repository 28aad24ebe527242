#!/usr/bin/env bash
# How fast processor in the loop runs: `covrun --pil 1` on experiment 1 (drone
# 1 as the Cortex-M4F firmware under QEMU) in a private network namespace,
# REPEATS times; per run the env steps per second from the simulator's first
# state to its last episode (covsim's "run:" line), the run's wall time, and
# the serial line's bytes per env step each way (DIR/target.txt); then the
# median steps/s. As root (a network namespace).
#
#   bash bench/pil-steps.sh [BUILD_DIR] [EPISODES] [REPEATS] [covrun options ...]
#       (default build/, 3 episodes, 3 repeats; e.g. --reward shaped)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${1:-$ROOT/build}"
EPISODES="${2:-3}"
REPEATS="${3:-3}"
shift $(( $# < 3 ? $# : 3 ))
RUN="$BUILD/bin/covrun"
[ -x "$RUN" ] || { echo "pil-steps: $RUN is missing: build first" >&2; exit 1; }
[ -f "$BUILD/bin/covpil-m4.elf" ] || { echo "pil-steps: no firmware $BUILD/bin/covpil-m4.elf" >&2; exit 1; }
[ "$(id -u)" = 0 ] || { echo "pil-steps: needs root (a network namespace)" >&2; exit 1; }
if [ "${COV_IN_NETNS:-}" != 1 ]; then
  exec unshare -n env COV_IN_NETNS=1 bash "$0" "$BUILD" "$EPISODES" "$REPEATS" "$@"
fi
ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo
W=$(mktemp -d /tmp/cov-pil-steps-XXXXXX)
trap 'rm -rf "$W"' EXIT
CFG="$ROOT/experiments/exp1-baseline.ini"
echo "pil-steps: $EPISODES episodes of experiment 1 $*, load average $(cut -d' ' -f1-3 /proc/loadavg)"
rates=()
for r in $(seq 1 "$REPEATS"); do
  t0=$(date +%s.%N)
  "$RUN" "$CFG" --episodes "$EPISODES" --pil 1 --out "$W/r$r" --quiet "$@" 2>"$W/err.$r" \
    || { cat "$W/err.$r"; echo "pil-steps: covrun failed" >&2; exit 1; }
  t1=$(date +%s.%N)
  line=$(grep "covsim: run:" "$W/err.$r")
  steps=$(echo "$line" | sed -n 's/.*run: \([0-9]*\) steps in \([0-9.]*\) s.*/\1/p')
  secs=$(echo "$line" | sed -n 's/.*run: \([0-9]*\) steps in \([0-9.]*\) s.*/\2/p')
  rate=$(awk -v n="$steps" -v s="$secs" 'BEGIN { printf "%.0f", n / s }')
  rates+=("$rate")
  T="$W/r$r/target.txt"
  to=$(sed -n 's/^serial_bytes_to_target: .*, \([0-9.]*\) per env step.*/\1/p' "$T")
  from=$(sed -n 's/^serial_bytes_from_target: .*, \([0-9.]*\) per env step.*/\1/p' "$T")
  if [ -z "$to" ]; then # a tree before the link's byte counts
    to="?"; from="?"
  fi
  awk -v r="$r" -v n="$steps" -v s="$secs" -v w="$(awk -v a="$t0" -v b="$t1" 'BEGIN{print b-a}')" \
      -v to="$to" -v from="$from" 'BEGIN {
    printf "run %d: %d env steps in %.2f s: %.0f steps/s (wall %.1f s); serial bytes per env step: %s to the target, %s from it\n",
           r, n, s, n / s, w, to, from }'
done
printf '%s\n' "${rates[@]}" | sort -n | awk '{ v[NR] = $1 } END {
  printf "pil_steps_per_s: %d (median of %d)\n", v[int((NR + 1) / 2)], NR }'
echo "pil-steps: load average after $(cut -d' ' -f1-3 /proc/loadavg)"
