#!/usr/bin/env bash
# method = improved on random solvable fields nobody tuned for
# (experiments/random_fields.py): 2 drones at 30 and 45 degrees (500
# episodes, experiment 1's settings), 3 drones at 30 and 45 degrees (2,000,
# experiment 6's), 4 drones at 30 degrees (5,000, experiment 7's); several
# fields and seeds each; prints the median (worst seed) greedy success and
# steps / optimal per field.
#
#   bash experiments/random-fields.sh [RUNS_DIR]   (default runs/random-fields)
#
# RUNS_DIR must be new or empty, or one this script made (marker
# .random-fields-runs); nothing in it is deleted (covtrain --force moves a
# previous run's files aside).
# Environment: COV_BUILD_DIR (default build/), COV_FIELDS (fields per kind,
# default 6), COV_SEEDS (default "1 2 3 4 5").
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
case "${1:-}" in -h|--help) sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | grep '^#' | sed 's/^# \{0,1\}//'; exit 0 ;; -*) echo "random-fields: unknown option '$1'" >&2; exit 2 ;; esac
OUT="${1:-$ROOT/runs/random-fields}"
case "$OUT" in /*) ;; *) OUT="$PWD/$OUT" ;; esac
BUILD="${COV_BUILD_DIR:-$ROOT/build}"
case "$BUILD" in /*) ;; *) BUILD="$PWD/$BUILD" ;; esac
COVTRAIN="$BUILD/bin/covtrain"
[ -x "$COVTRAIN" ] || { echo "random-fields: $COVTRAIN is missing: build first" >&2; exit 1; }
if [ -e "$OUT" ] && { [ ! -d "$OUT" ] || { [ ! -f "$OUT/.random-fields-runs" ] && [ -n "$(ls -A "$OUT")" ]; }; }; then
  echo "random-fields: $OUT holds files this script did not make: choose a new or empty folder" >&2
  exit 2
fi
mkdir -p "$OUT"
touch "$OUT/.random-fields-runs"
FIELDS="${COV_FIELDS:-6}"
SEEDS="${COV_SEEDS:-1 2 3 4 5}"
cd "$ROOT/experiments"

# kind INI EPISODES DRONES NX NY NZ FOV SEED0
kind() {
  local name=$1 ini=$2 eps=$3 n=$4 nx=$5 ny=$6 nz=$7 fov=$8 s0=$9
  for f in $(seq 1 "$FIELDS"); do
    local d="$OUT/$name/field$f"
    mkdir -p "$d"
    python3 random_fields.py $((s0 + f)) "$n" "$nx" "$ny" "$nz" "$fov" > "$d/field.csv"
    for s in $SEEDS; do
      "$COVTRAIN" "$ini" --method improved --set "world.field=$d/field.csv" \
        --set "world.fov_deg=$fov" --episodes "$eps" --seed "$s" --out "$d/seed-$s" \
        --quiet --force >/dev/null
    done
  done
}
kind two-30 exp1-baseline.ini 500 2 7 7 4 30 0
kind two-45 exp1-baseline.ini 500 2 7 7 4 45 10
kind three-30 exp6-three-drones.ini 2000 3 6 6 3 30 0
kind three-45 exp6-three-drones.ini 2000 3 6 6 3 45 20
kind four-30 exp7-four-drones.ini 5000 4 6 6 3 30 30

python3 - "$OUT" <<'PY'
import pathlib, statistics, sys
out = pathlib.Path(sys.argv[1])
print("| fields | field | seeds | greedy success | steps / optimal |")
print("|---|---|---|---|---|")
for k in sorted(p for p in out.iterdir() if p.is_dir()):
    for f in sorted(p for p in k.iterdir() if p.is_dir()):
        S, R = [], []
        for s in sorted(f.glob("seed-*/summary.txt")):
            d = dict(l.split(": ", 1) for l in s.read_text().splitlines() if ": " in l)
            ep = d["episodes"]
            S.append(float(d[f"greedy_success_{ep}"]))
            r = float(d[f"greedy_ratio_{ep}"])
            if r >= 0:
                R.append(r)
        if S:
            rr = f"{statistics.median(R):.3f} ({max(R):.3f})" if R else "-"
            print(f"| {k.name} | {f.name} | {len(S)} | {statistics.median(S):.2f} ({min(S):.2f}) | {rr} |")
PY
