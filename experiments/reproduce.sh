#!/usr/bin/env bash
# Reproduces the paper's five experiments (section 4.3) with 20 seeds each
# (100 covtrain runs, a sweep over the machine's cores) and writes the report:
# results.md, report.md and the figures.
#
#   bash experiments/reproduce.sh [--publish] [RUNS_DIR]   (default runs/reproduce)
#
# RUNS_DIR (and COV_BUILD_DIR, COV_VENV) relative to the folder it is run
# from; the default runs/reproduce is the repository's.
#
# Runs land in RUNS_DIR/EXPERIMENT/seed-NN/ (log.lcm, summary.txt,
# theta.ckpt, manifest.json), the layout covreport reads, by covsweep
# (tools/covtools/sweep.py). RUNS_DIR must be new, empty, or a previous
# reproduction's (its sweep.json, written at the start, is the marker): a
# folder of anything else is refused, and nothing is ever deleted. An
# interrupted reproduction (Ctrl-C) continues where it stopped when the same
# command is given again; a run cut off is moved into RUNS_DIR/partial/.
#
# Without --publish everything the report makes stays in RUNS_DIR:
# RUNS_DIR/results.md, RUNS_DIR/report.md, RUNS_DIR/figures/*.png. With
# --publish the tracked docs/results.md and docs/figures/*.png are rewritten
# from these runs (and step 4 below runs), which is how they were made.
#
# Environment:
#   COV_BUILD_DIR  C build to use (default: build/, made by scripts/setup.sh,
#                  which this script then runs first)
#   COV_VENV       the tools' virtual environment (default .venv)
#   COV_SEEDS      seeds (default "1 2 ... 20")
#   COV_JOBS       runs at a time (default: the number of cores)
#   COV_IMPROVED   1 to run step 4: method = paper beside method = improved
#                  (experiments/improved.sh, into RUNS_DIR/improved; its table
#                  goes to docs/results-improved.md with --publish, else to
#                  RUNS_DIR/results-improved.md). Default 1 with --publish, else 0.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
CALLER="$PWD"
# a path the caller gives is the caller's: relative to the folder it runs from
mine() { case "$1" in /*|"") printf '%s' "$1" ;; *) printf '%s/%s' "$CALLER" "$1" ;; esac; }
[ -n "${COV_BUILD_DIR:-}" ] && COV_BUILD_DIR="$(mine "$COV_BUILD_DIR")"
[ -n "${COV_VENV:-}" ] && COV_VENV="$(mine "$COV_VENV")"
cd "$ROOT"
now() { date +%s.%N; }
T0=$(now)

PUBLISH=0
ARGS=()
for a in "$@"; do
  case "$a" in
    --publish) PUBLISH=1 ;;
    -h|--help) awk 'NR > 1 && !/^#/ {exit} NR > 1 {sub(/^# ?/, ""); print}' \
                 "$ROOT/experiments/reproduce.sh"; exit 0 ;;
    -*) echo "reproduce: unknown option $a (see --help)" >&2; exit 2 ;;
    *) ARGS+=("$a") ;;
  esac
done
if [ ${#ARGS[@]} -gt 1 ]; then
  echo "reproduce: one RUNS_DIR at most (see --help)" >&2; exit 2
fi
OUT="${ARGS[0]:-runs/reproduce}"  # the default: in the repository
if [ ${#ARGS[@]} -eq 1 ] && [ "$CALLER" != "$ROOT" ]; then OUT="$(mine "$OUT")"; fi

if [ -z "${COV_BUILD_DIR:-}" ]; then
  bash scripts/setup.sh >&2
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
tool() { "$PY" -m "covtools.$1" "${@:2}"; }

SEEDS="${COV_SEEDS:-$(seq -s ' ' 1 20)}"
EXPS=(exp1-baseline exp2-foi exp3-fov exp4-fov-foi2 exp5-fov-foi3)
JOBS=(); [ -n "${COV_JOBS:-}" ] && JOBS=(--jobs "$COV_JOBS")

# 1. train: 5 experiments x 20 seeds, a sweep over the cores (resumable;
#    refuses a RUNS_DIR that is not new, empty or this sweep's)
T1=$(now)
inis=(); for exp in "${EXPS[@]}"; do inis+=("experiments/$exp.ini"); done
set +e
tool sweep "$OUT" "${inis[@]}" --seeds "$(echo $SEEDS | tr ' ' ,)" \
  --covtrain "$COVTRAIN" --no-figure "${JOBS[@]}" > /dev/null
rc=$?
set -e
if [ $rc -ne 0 ]; then
  echo "reproduce: the sweep did not complete (exit $rc)" >&2
  exit $rc
fi
T2=$(now)

if [ $PUBLISH = 1 ]; then FIG=docs/figures; MD=docs/results.md; else FIG="$OUT/figures"; MD="$OUT/results.md"; fi
mkdir -p "$FIG"

# 2. figures
declare -A TITLE=(
  [exp1-baseline]="Experiment 1 (baseline): FOV and FOI stay the same"
  [exp2-foi]="Experiment 2: FOI moves (foi-0 -> foi-1) at episode 250"
  [exp3-fov]="Experiment 3: FOV widens to 45 deg at episode 250"
  [exp4-fov-foi2]="Experiment 4: FOV 45 deg and FOI foi-2 at episode 250"
  [exp5-fov-foi3]="Experiment 5: FOV 45 deg and FOI foi-3 at episode 250")
nseeds=$(echo $SEEDS | wc -w)
for exp in "${EXPS[@]}"; do
  tool plot "$OUT/$exp" --log -o "$FIG/$exp.png" --size 1000x560 \
    --label "median of $nseeds seeds, interquartile band" \
    --title "${TITLE[$exp]}: episode length"
  first="$(printf 'seed-%02d' "$(echo $SEEDS | cut -d' ' -f1)")"
  tool show "$OUT/$exp/$first" --converged \
    -o "$FIG/$exp-field.png" --title "${TITLE[$exp]}: $first, late successful episodes"
done
dirs=(); for exp in "${EXPS[@]}"; do dirs+=("$OUT/$exp"); done
labels=(); for exp in "${EXPS[@]}"; do labels+=(--label "$exp"); done
tool plot "${dirs[@]}" "${labels[@]}" --linear -o "$FIG/all-linear.png" --size 1000x560 \
  --title "All experiments, linear scale as in the paper's figures (median over seeds)"
tool plot "${dirs[@]}" "${labels[@]}" --ratio --log --smooth 10 -o "$FIG/all-ratio.png" \
  --size 1000x560 --title "Steps / optimal, rolling median of 10 episodes (median over seeds)"
tool plot "${dirs[@]}" "${labels[@]}" --greedy -o "$FIG/all-greedy.png" --size 1000x560 \
  --title "Greedy evaluation during training (median over seeds)"
T3=$(now)

# 3. the tables (RUNS_DIR is this sweep's: its own report files are replaced)
tool report "$OUT" --details --per-seed -o "$OUT/report.md" --force
cmdline="bash experiments/reproduce.sh"
[ $PUBLISH = 1 ] && cmdline+=" --publish"
[ ${#ARGS[@]} -eq 1 ] && cmdline+=" ${ARGS[0]}"
tool results "$OUT" -o "$MD" --figures "$FIG" --force \
  --times "$T0,$T1,$T2,$T3" --command "$cmdline"
echo "reproduce: wrote $MD, $FIG/*.png and $OUT/report.md" \
     "($("$PY" -c "import sys, time; print(f'{time.time() - float(sys.argv[1]):.1f}')" "$T0") s)"

# 4. method = paper beside method = improved (its own seeds: see the script)
if [ $PUBLISH = 1 ]; then IMD=docs/results-improved.md; else IMD="$OUT/results-improved.md"; fi
if [ "${COV_IMPROVED:-$PUBLISH}" != 0 ]; then
  COV_BUILD_DIR="$COV_BUILD_DIR" COV_OUT_MD="$IMD" bash experiments/improved.sh "$OUT/improved"
fi
if [ -f "$IMD" ]; then  # made now, or (published) before
  printf '\n## method = improved\n\nThe paper'"'"'s method beside the improved one (issue 12), and 3 and 4 drones: [%s](%s) (`bash experiments/improved.sh`).\n' \
    "$(basename "$IMD")" "$(basename "$IMD")" >> "$MD"
fi
