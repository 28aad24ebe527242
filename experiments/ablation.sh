#!/usr/bin/env bash
# Long horizons and the first success: each of method = improved's choices
# for them switched off (or to the paper's) one at a time, on random
# solvable fields nobody tuned for (experiments/random_fields.py, made here
# from their seeds), several fields and seeds each. Every run is trained by
# covtrain; the table gives per variant the greedy success and steps/optimal
# of the 50 fixed starts after the last episode, the first training episode
# that succeeded, the episode from which the rolling median of steps/optimal
# stays <= 5 (convergence_5 of the summary) and the wall time. Writes
# results-ablation.md into RUNS_DIR, or with --publish into docs/.
#
#   bash experiments/ablation.sh [--publish] [RUNS_DIR]   (default runs/ablation)
#
#   set    drones  grid          camera  episodes  (scale.sh's settings)
#   two      2     16 x 16 x 5   30 deg  2,000     (long horizons: optimum 10-25)
#   three    3      7 x  7 x 4   30 deg  2,000     (the paper's grid)
#
#   variant       what changes (the rest: scale.sh's alpha 0.2, gamma 0.95,
#                 tiles 3, the gap term, step cost 0.01, epsilon per episode)
#   full          nothing
#   no-tiles      improved.tiles = 0: no coarse tilings of the cells' tables
#   no-gap        improved.view = 0: no map, no gap term (the dense term)
#   lambda-0.7    improved.lambda = 0.7: multi-step returns (Watkins Q(lambda))
#   no-step-cost  improved.step_cost = 0: tried actions do not look worse
#   eq5-epsilon   improved.epsilon_decay_episodes = 0: Eq. 5's per step decay
#   gamma-0.9     learning.gamma = 0.9: the paper's discount
#
# RUNS_DIR must be new, empty, or one this script made (marker
# .ablation-runs); nothing in it is deleted (covtrain --force moves a
# previous run's files aside). A run already complete is not trained again.
# Environment: COV_BUILD_DIR (default build/), COV_FIELDS (fields per set,
# default 3), COV_SEEDS (default "1 2 3"), COV_SETS (default "two three"),
# COV_VARIANTS (default: all of them), COV_JOBS (runs at a time, default 2).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
. "$ROOT/experiments/runs-dir.sh"
runs_args ablation "${BASH_SOURCE[0]}" "$ROOT/runs/ablation" "$@"
runs_build ablation covtrain
COVTRAIN="$BUILD/bin/covtrain"
PY="$ROOT/.venv/bin/python"
[ -x "$PY" ] || { echo "ablation: $PY is missing (it reads the logs): run 'bash scripts/setup.sh' first" >&2; exit 1; }
runs_dir_check ablation
SEEDS="${COV_SEEDS:-1 2 3}"
SETS="${COV_SETS:-two three}"
NF="${COV_FIELDS:-3}"
JOBS="${COV_JOBS:-2}"
ALL_VARIANTS="full no-tiles no-gap lambda-0.7 no-step-cost eq5-epsilon gamma-0.9"
VARIANTS="${COV_VARIANTS:-$ALL_VARIANTS}"
for v in "$NF" "$JOBS"; do
  case "$v" in ''|*[!0-9]*|0) echo "ablation: '$v': expected a positive integer" >&2; exit 2 ;; esac
done
for s in $SEEDS; do case "$s" in ''|*[!0-9]*) echo "ablation: seed '$s': expected an integer" >&2; exit 2 ;; esac; done
[ -n "${SEEDS// }" ] || { echo "ablation: COV_SEEDS is empty" >&2; exit 2; }

spec() {
  case "$1" in
    two)   echo "2 16 16 5 30 2000 2000 200 100" ;;
    three) echo "3 7 7 4 30 2000 2000 100 100" ;;
    *) echo "ablation: unknown set '$1' (two, three)" >&2; return 2 ;;
  esac
}
# the variant's overrides (one covtrain --set each)
sets_of() {
  case "$1" in
    full) echo "" ;;
    no-tiles) echo "improved.tiles=0" ;;
    no-gap) echo "improved.view=0" ;;
    lambda-0.7) echo "improved.lambda=0.7" ;;
    no-step-cost) echo "improved.step_cost=0" ;;
    eq5-epsilon) echo "improved.epsilon_decay_episodes=0" ;;
    gamma-0.9) echo "learning.gamma=0.9" ;;
    *) echo "ablation: unknown variant '$1' ($ALL_VARIANTS)" >&2; return 2 ;;
  esac
}
for set in $SETS; do spec "$set" >/dev/null; done
for v in $VARIANTS; do sets_of "$v" >/dev/null; done
runs_dir_make ablation

JOBFILE="$OUT/jobs.txt"
: >"$JOBFILE"
for set in $SETS; do
  read -r n nx ny nz fov eps maxs evmax every <<<"$(spec "$set")"
  for f in $(seq 1 "$NF"); do
    random_field_ini ablation "$set" "$f" "$n" "$nx" "$ny" "$nz" "$fov" "$eps" "$maxs" 0.95 0.2 3 "$every" "$evmax"
    ini=$INI
    for v in $VARIANTS; do
      over=""
      for kv in $(sets_of "$v"); do over="$over --set $kv"; done
      for s in $SEEDS; do
        run="$OUT/$v/$set-$f/seed-$s"
        [ -f "$run/summary.txt" ] && continue
        printf '%s\n' "mkdir -p '$OUT/$v/$set-$f' && '$COVTRAIN' '$ini'$over --seed $s --out '$run' --force --quiet >'$run.train.txt' 2>&1 || { echo 'ablation: run $v $set-$f seed $s failed: $run.train.txt'; exit 1; }" >>"$JOBFILE"
      done
    done
  done
done
run_jobs "$JOBFILE" "$JOBS"

if [ $PUBLISH = 1 ]; then MD="$ROOT/docs/results-ablation.md"; else MD="$OUT/results-ablation.md"; fi
PYTHONPATH="$ROOT/tools${PYTHONPATH:+:$PYTHONPATH}" "$PY" - "$OUT" "$MD" "$SETS" "$SEEDS" "$VARIANTS" "$NF" "$RAN" "$PUBLISH" <<'PY'
import re, statistics, sys
from pathlib import Path
import numpy as np
from covtools.logs import read_log
out, md = Path(sys.argv[1]), Path(sys.argv[2])
sets, seeds, variants = sys.argv[3].split(), sys.argv[4].split(), sys.argv[5].split()
nf, trained, publish = int(sys.argv[6]), sys.argv[7], sys.argv[8] == "1"
WHAT = {
    "full": "nothing switched off",
    "no-tiles": "`improved.tiles = 0`",
    "no-gap": "`improved.view = 0`",
    "lambda-0.7": "`improved.lambda = 0.7`",
    "no-step-cost": "`improved.step_cost = 0`",
    "eq5-epsilon": "`improved.epsilon_decay_episodes = 0`",
    "gamma-0.9": "`learning.gamma = 0.9`",
}
def key(text, k):
    m = re.search(rf"^{re.escape(k)}: (\S+)", text, re.M)
    if not m:
        sys.exit(f"ablation: no '{k}' in a summary")
    return m.group(1)
med = statistics.median
INF = float("inf")
def fmt(v, nd=3):
    return "-" if v == INF else (f"{v:.{nd}f}" if isinstance(v, float) else str(v))
rows = []
total = 0.0
for set_ in sets:
    for v in variants:
        succ, ratio, first, conv, wall = [], [], [], [], []
        for f in range(1, nf + 1):
            for s in seeds:
                run = out / v / f"{set_}-{f}" / f"seed-{s}"
                sm = run / "summary.txt"
                if not sm.is_file():
                    sys.exit(f"ablation: {sm} is missing")
                t = sm.read_text()
                ep = key(t, "episodes")
                succ.append(float(key(t, f"greedy_success_{ep}")))
                r = float(key(t, f"greedy_ratio_{ep}"))
                ratio.append(r if r > 0 else INF)
                c = key(t, "convergence_5")
                conv.append(INF if c == "never" else int(c))
                wall.append(float(key(t, "wall_s")))
                total += wall[-1]
                lg = read_log(run / "log.lcm")
                first.append(int(np.argmax(lg.success)) if lg.success.any() else INF)
        rows.append(f"| {set_} | {v} | {len(succ)} | {med(succ):.3f} ({min(succ):.3f}) | "
                    f"{fmt(med(ratio))} ({fmt(max(ratio))}) | {fmt(med(first))} ({fmt(max(first))}) | "
                    f"{fmt(med(conv))} ({fmt(max(conv))}) | {med(wall):.1f} ({max(wall):.1f}) |")
pub = " --publish" if publish else ""
head = f"""# Long horizons and the first success: ablations

Made by `bash experiments/ablation.sh{pub}` (sets {', '.join(sets)}; {nf} fields per set,
seeds {' '.join(seeds)}; the runs' training took {total:.0f} s in all, the sum of their
wall_s; {trained}). method = improved (coordination graph, global reward, shared tables) with
experiments/scale.sh's settings (alpha 0.2, gamma 0.95, tiles 3, the gap term of the drones'
map, step cost 0.01, epsilon per episode), on random solvable fields
(`experiments/random_fields.py SEED N NX NY NZ FOV`, field k from seed k): *two*, 2 drones on
16 x 16 x 5 at 30 degrees (optimum 10-25 steps), *three*, 3 drones on 7 x 7 x 4 at 30
degrees; 2,000 episodes each. Each variant switches one choice off (or to the paper's):
{'; '.join(f'*{v}*: {WHAT[v]}' for v in variants)}.
Each cell is the median over fields and seeds, the worst in brackets. Success and
steps/optimal: the 50 fixed starts of the configuration's evaluation after the last episode
(greedy_success, greedy_ratio of the summary). First success: the first training episode
that covered the field. Converged: convergence_5 (the episode from which the rolling median
of steps/optimal stays <= 5). "-": never.

| set | variant | runs | greedy success | steps/optimal | first success (episode) | converged (episode) | wall s |
|---|---|---|---|---|---|---|---|
"""
md.write_text(head + "\n".join(rows) + "\n")
print(f"ablation: wrote {md}")
PY
