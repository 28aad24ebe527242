#!/usr/bin/env bash
# The README's main job: installs and builds what is missing, then trains the
# paper's experiment 1 (baseline) as the real system (covrun: the simulator
# node, one process per drone and the logger, over LCM), says where the log
# and the checkpoint went, and draws the convergence figure.
#   bash scripts/run.sh [CONFIG] [covrun options, e.g. --seed S --episodes N --out DIR]
# Without --out the run goes to runs/NAME-TIMESTAMP/ of the repository. The
# figure is DIR/convergence.png, whatever DIR is. CONFIG, --out DIR and every
# other path are the caller's: relative to the folder it is run from.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh" >&2   # its progress on stderr, so that it shows

CONFIG="$ROOT/experiments/exp1-baseline.ini"
[ "$PWD" = "$ROOT" ] && CONFIG="experiments/exp1-baseline.ini"
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then CONFIG="$1"; shift; fi
NAME="$(basename "$CONFIG" .ini)"

# the run folder: covrun's --out if given (the last one wins, as in covrun)
OUT=""
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do
  case "${args[$i]}" in
    --) break ;;
    --out) OUT="${args[$((i + 1))]:-}" ;;
    --out=*) OUT="${args[$i]#--out=}" ;;
  esac
done
if [ -z "$OUT" ]; then
  RUNS="$ROOT/runs"; [ "$PWD" = "$ROOT" ] && RUNS="runs"
  OUT="$RUNS/$NAME-$(date -u +%Y%m%dT%H%M%SZ)"
  mkdir -p "$RUNS"
  set -- --out "$OUT" "$@"
fi

# UDP multicast needs a route. Without one (a container, a host with no
# network), the run goes into a private network namespace, where nothing
# leaves this host; covmonitor then watches from inside it (the command is
# printed: nsenter into the namespace of the run's covrun process).
if ip route get 239.255.76.67 >/dev/null 2>&1; then
  MON=.venv/bin/covmonitor; [ "$PWD" = "$ROOT" ] || MON="$ROOT/$MON"
  echo "run: watch it from another terminal: $MON"
  "$ROOT/build/bin/covrun" "$CONFIG" "$@"
else
  echo "run: no multicast route on this host: running in a private network namespace"
  bash "$ROOT/scripts/netns.sh" sh -c '
    echo "run: watch it from another terminal (as root): nsenter --net=/proc/$$/ns/net '"$ROOT"'/.venv/bin/covmonitor"
    exec "$@"' sh "$ROOT/build/bin/covrun" "$CONFIG" "$@"
fi
echo "run: log $OUT/log.lcm, checkpoint $OUT/theta.ckpt, summary $OUT/summary.txt"
if [ -x "$ROOT/.venv/bin/covplot" ]; then
  "$ROOT/.venv/bin/covplot" "$OUT/log.lcm" --log --optimal --beside-ratio --size 1400x560 \
    -o "$OUT/convergence.png"
  echo "run: convergence figure $OUT/convergence.png"
fi
