#!/usr/bin/env bash
# The README's main job: installs and builds what is missing, then trains the
# paper's experiment 1 (baseline) as the real system (covrun: the simulator
# node, one process per drone and the logger, over LCM), says where the log
# and the checkpoint went, and draws the convergence figure.
#   bash scripts/run.sh [CONFIG] [covrun options, e.g. --seed S --episodes N]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash scripts/setup.sh >/dev/null

CONFIG="experiments/exp1-baseline.ini"
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then CONFIG="$1"; shift; fi
NAME="$(basename "$CONFIG" .ini)"
OUT="runs/$NAME-$(date -u +%Y%m%dT%H%M%SZ)"
mkdir -p runs

# UDP multicast needs a route. Without one (a container, a host with no
# network), the run goes into a private network namespace, where nothing
# leaves this host.
if ip route get 239.255.76.67 >/dev/null 2>&1; then
  build/bin/covrun "$CONFIG" --out "$OUT" "$@"
else
  echo "run: no multicast route on this host: running in a private network namespace"
  bash scripts/netns.sh build/bin/covrun "$CONFIG" --out "$OUT" "$@"
fi
echo "run: log $OUT/log.lcm, checkpoint $OUT/theta.ckpt, summary $OUT/summary.txt"
if [ -x .venv/bin/covplot ]; then
  .venv/bin/covplot "$OUT/log.lcm" --log -o "$OUT/convergence.png"
  echo "run: convergence figure $OUT/convergence.png"
fi
