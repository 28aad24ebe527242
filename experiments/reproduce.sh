#!/usr/bin/env bash
# Reproduces the paper's five experiments (section 4.3) with 20 seeds each and
# regenerates the report: docs/results.md and docs/figures/*.png.
#
#   bash experiments/reproduce.sh [RUNS_DIR]      (default runs/reproduce)
#
# Runs land in RUNS_DIR/EXPERIMENT/seed-NN/ (log.lcm, summary.txt,
# theta.ckpt), the layout covreport reads. Every number in docs/results.md
# comes from these runs.
#
# Environment:
#   COV_BUILD_DIR  C build to use (default: build/, made by scripts/setup.sh,
#                  which this script then runs first)
#   COV_VENV       the tools' virtual environment (default .venv)
#   COV_SEEDS      seeds (default "1 2 ... 20")
#   COV_IMPROVED   0 to skip step 4: method = paper beside method = improved
#                  on experiments 1-5 and the 3- and 4-drone experiments 6-9
#                  (experiments/improved.sh -> docs/results-improved.md)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
now() { date +%s.%N; }
T0=$(now)

if [ -z "${COV_BUILD_DIR:-}" ]; then
  bash scripts/setup.sh >/dev/null
  export COV_BUILD_DIR="$ROOT/build"
elif [ -f "$COV_BUILD_DIR/CMakeCache.txt" ]; then
  # bring the given build up to date, so that the numbers are the tree's
  cmake --build "$COV_BUILD_DIR" -j 2 --target covtrain cov_lcmtypes_py >/dev/null
fi
VENV="${COV_VENV:-$ROOT/.venv}"
COVTRAIN="$COV_BUILD_DIR/bin/covtrain"
PY="$VENV/bin/python"
for f in "$COVTRAIN" "$PY"; do
  if [ ! -x "$f" ]; then
    echo "reproduce: $f is missing: run 'bash scripts/setup.sh' (or set COV_BUILD_DIR / COV_VENV)" >&2
    exit 1
  fi
done
export COV_BUILD_DIR

OUT="${1:-runs/reproduce}"
SEEDS="${COV_SEEDS:-$(seq -s ' ' 1 20)}"
EXPS=(exp1-baseline exp2-foi exp3-fov exp4-fov-foi2 exp5-fov-foi3)
FIG=docs/figures

# 1. train: 5 experiments x 20 seeds, one covtrain each (one core at a time)
rm -rf "$OUT"
mkdir -p "$OUT" "$FIG"
T1=$(now)
for exp in "${EXPS[@]}"; do
  mkdir -p "$OUT/$exp"
  for s in $SEEDS; do
    "$COVTRAIN" "experiments/$exp.ini" --out "$OUT/$exp/seed-$(printf %02d "$s")" \
      --seed "$s" --quiet --force >/dev/null
  done
  echo "reproduce: trained $exp (seeds $SEEDS)"
done
T2=$(now)

# 2. figures
tool() { "$PY" -m "covtools.$1" "${@:2}"; }
declare -A TITLE=(
  [exp1-baseline]="Experiment 1 (baseline): FOV and FOI stay the same"
  [exp2-foi]="Experiment 2: FOI moves (foi-0 -> foi-1) at episode 250"
  [exp3-fov]="Experiment 3: FOV widens to 45 deg at episode 250"
  [exp4-fov-foi2]="Experiment 4: FOV 45 deg and FOI foi-2 at episode 250"
  [exp5-fov-foi3]="Experiment 5: FOV 45 deg and FOI foi-3 at episode 250")
for exp in "${EXPS[@]}"; do
  tool plot "$OUT/$exp" --log -o "$FIG/$exp.png" --size 1000x560 \
    --label "median of $(ls "$OUT/$exp" | wc -l) seeds, interquartile band" \
    --title "${TITLE[$exp]}: episode length"
  tool show "$OUT/$exp/seed-01" --converged --config "experiments/$exp.ini" \
    -o "$FIG/$exp-field.png" --title "${TITLE[$exp]}: seed 1, late successful episodes"
done
dirs=(); for exp in "${EXPS[@]}"; do dirs+=("$OUT/$exp"); done
labels=(); for exp in "${EXPS[@]}"; do labels+=(--label "$exp"); done
tool plot "${dirs[@]}" "${labels[@]}" -o "$FIG/all-linear.png" --size 1000x560 \
  --title "All experiments, linear scale as in the paper's figures (median over seeds)"
tool plot "${dirs[@]}" "${labels[@]}" --ratio --log --smooth 10 -o "$FIG/all-ratio.png" \
  --size 1000x560 --title "Steps / optimal, rolling median of 10 episodes (median over seeds)"
tool plot "${dirs[@]}" "${labels[@]}" --greedy -o "$FIG/all-greedy.png" --size 1000x560 \
  --title "Greedy evaluation during training (median over seeds)"
T3=$(now)

# 3. the table and docs/results.md
tool report "$OUT" --details --per-seed -o "$OUT/report.md"
tool results "$OUT" -o docs/results.md --figures "$FIG" \
  --times "$T0,$T1,$T2,$T3" --command "bash experiments/reproduce.sh${1:+ $1}"
echo "reproduce: wrote docs/results.md, $FIG/*.png and $OUT/report.md" \
     "($("$PY" -c "import sys, time; print(f'{time.time() - float(sys.argv[1]):.1f}')" "$T0") s)"

# 4. method = paper beside method = improved (its own seeds: see the script)
if [ "${COV_IMPROVED:-1}" != 0 ]; then
  COV_BUILD_DIR="$COV_BUILD_DIR" bash experiments/improved.sh "$OUT-improved"
  printf '\n## method = improved\n\nThe paper'"'"'s method beside the improved one (issue 12), and 3 and 4 drones: [results-improved.md](results-improved.md) (`bash experiments/improved.sh`).\n' >> docs/results.md
fi
