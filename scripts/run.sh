#!/usr/bin/env bash
# The README's main job: installs and builds what is missing, then trains the
# paper's experiment 1 (baseline) and says where the log and checkpoint went.
#   bash scripts/run.sh [CONFIG] [--seed S] [--episodes N] [...covtrain options]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash scripts/setup.sh >/dev/null

CONFIG="experiments/exp1-baseline.ini"
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then CONFIG="$1"; shift; fi
NAME="$(basename "$CONFIG" .ini)"
OUT="runs/$NAME-$(date -u +%Y%m%dT%H%M%SZ)"
mkdir -p runs
build/bin/covtrain "$CONFIG" --out "$OUT" "$@"
echo "run: log $OUT/log.lcm, checkpoint $OUT/theta.ckpt, summary $OUT/summary.txt"
