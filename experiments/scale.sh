#!/usr/bin/env bash
# Swarms at scale (method = improved on the coordination graph): teams of
# 2, 3, 8 and 16 drones on random solvable fields nobody tuned for
# (experiments/random_fields.py, made here from their seeds), several seeds
# each. Every run is trained by covtrain, then evaluated twice: the
# configuration's 50 fixed starts (greedy_success / greedy_ratio of its
# summary) and 1,000 fresh starts (another evaluation seed) where a start
# that fails counts at the step cap. Writes the table results-scale.md into
# RUNS_DIR, or with --publish into docs/.
#
#   bash experiments/scale.sh [--publish] [RUNS_DIR]   (default runs/scale)
#
#   set   drones  grid          camera  episodes (default)
#   two     2     16 x 16 x 5   30 deg  2,000
#   three   3      7 x  7 x 4   30 deg  2,000   (the paper's grid)
#   eight   8     32 x 32 x 4   45 deg  COV_EPISODES8 (5,000), on random fields
#   sixteen 16    64 x 64 x 6   45 deg  COV_EPISODES16 (1,000)
#
# The eight set trains on random fields of 4 .. 8 parts (a new one every
# episode: the fields with few parts give the first successes that its own
# field of eight parts never gives, docs/results-scale.md) with the terms of
# a field never seen, and its field is evaluated zero-shot (covtrain --eval
# --ckpt --field): its 50 fixed starts and the 1,000 fresh ones.
# RUNS_DIR must be new, empty, or one this script made (marker
# .scale-runs); nothing in it is deleted (covtrain --force moves a previous
# run's files aside). A run already complete (its summary and fresh
# evaluation present) is not trained again.
# Environment: COV_BUILD_DIR (default build/), COV_FIELDS (fields of the
# 2- and 3-drone sets, default 3), COV_FIELDS_BIG (of the 8- and 16-drone
# sets, default 1), COV_SEEDS (default "1 2 3"), COV_SETS (default
# "two three eight sixteen"), COV_EPISODES8, COV_EPISODES16, COV_FRESH
# (the fresh starts of each evaluation, default 1000), COV_JOBS
# (runs at a time, default 2).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
. "$ROOT/experiments/runs-dir.sh"
runs_args scale "${BASH_SOURCE[0]}" "$ROOT/runs/scale" "$@"
runs_build scale covtrain
COVTRAIN="$BUILD/bin/covtrain"
runs_dir_check scale
runs_dir_make scale
SEEDS="${COV_SEEDS:-1 2 3}"
SETS="${COV_SETS:-two three eight sixteen}"
NF="${COV_FIELDS:-3}"
NFB="${COV_FIELDS_BIG:-1}"
JOBS="${COV_JOBS:-2}"
FRESH="${COV_FRESH:-1000}"
for v in "$NF" "$NFB" "$JOBS" "$FRESH" "${COV_EPISODES8:-1}" "${COV_EPISODES16:-1}"; do
  case "$v" in ''|*[!0-9]*|0) echo "scale: '$v': expected a positive integer" >&2; exit 2 ;; esac
done
for s in $SEEDS; do case "$s" in ''|*[!0-9]*) echo "scale: seed '$s': expected an integer" >&2; exit 2 ;; esac; done

# set -> drones nx ny nz fov episodes max_steps eval_max every gamma alpha tiles fields
#        [parts: trained on random fields of parts .. drones footprints]
spec() {
  case "$1" in
    two)     echo "2 16 16 5 30 2000 2000 200 100 0.95 0.2 3 $NF" ;;
    three)   echo "3 7 7 4 30 2000 2000 100 100 0.95 0.2 3 $NF" ;;
    eight)   echo "8 32 32 4 45 ${COV_EPISODES8:-5000} 500 300 1000 0.95 0.02 3 $NFB 4" ;;
    sixteen) echo "16 64 64 6 45 ${COV_EPISODES16:-1000} 500 400 250 0.95 0.2 3 $NFB" ;;
    *) echo "scale: unknown set '$1' (two, three, eight, sixteen)" >&2; return 2 ;;
  esac
}

JOBFILE="$OUT/jobs.txt"
: >"$JOBFILE"
for set in $SETS; do
  read -r n nx ny nz fov eps maxs evmax every gamma alpha tiles nfields parts <<<"$(spec "$set")"
  if [ -n "$parts" ]; then
    # trained once per seed on random fields (field 1's experiment with
    # --field random: the others differ only in their name and field), then
    # every target field zero-shot, each with its own experiment: its 50
    # fixed starts and 1,000 fresh ones (one job per seed)
    for f in $(seq 1 "$nfields"); do
      random_field_ini scale "$set" "$f" "$n" "$nx" "$ny" "$nz" "$fov" "$eps" "$maxs" "$gamma" "$alpha" "$tiles" "$every" "$evmax" "$parts"
    done
    for s in $SEEDS; do
      run="$OUT/$set-1/seed-$s"
      job="mkdir -p '$OUT/$set-1' && { [ -f '$run/summary.txt' ] || '$COVTRAIN' '$OUT/$set-1.ini' --seed $s --field random --set fields.parts_min=$parts --out '$run' --force --quiet >'$run.train.txt' 2>&1; }"
      todo=0
      for f in $(seq 1 "$nfields"); do
        dir="$OUT/$set-$f/seed-$s"
        [ -f "$dir/fixed.txt" ] && [ -f "$dir/fresh.txt" ] && continue
        todo=1
        z="'$COVTRAIN' '$OUT/$set-$f.ini' --seed $s --ckpt '$run/theta.ckpt'"
        job="$job && mkdir -p '$dir' && { [ $f = 1 ] || cp '$run/summary.txt' '$dir/summary.txt'; } && $z --eval 50 >'$dir.fixed.tmp' 2>&1 && mv '$dir.fixed.tmp' '$dir/fixed.txt' && $z --eval $FRESH --set evaluation.seed=1000003 >'$dir.fresh.tmp' 2>&1 && mv '$dir.fresh.tmp' '$dir/fresh.txt'"
      done
      [ $todo = 1 ] && printf '%s\n' "$job || { echo 'scale: run $set seed $s failed: $run.train.txt'; exit 1; }" >>"$JOBFILE"
    done
    continue
  fi
  for f in $(seq 1 "$nfields"); do
    random_field_ini scale "$set" "$f" "$n" "$nx" "$ny" "$nz" "$fov" "$eps" "$maxs" "$gamma" "$alpha" "$tiles" "$every" "$evmax"
    ini=$INI
    for s in $SEEDS; do
      run="$OUT/$set-$f/seed-$s"
      [ -f "$run/summary.txt" ] && [ -f "$run/fresh.txt" ] && continue
      printf '%s\n' "mkdir -p '$OUT/$set-$f' && '$COVTRAIN' '$ini' --seed $s --out '$run' --force --quiet >'$run.train.txt' 2>&1 && '$COVTRAIN' '$ini' --seed $s --out '$run' --eval $FRESH --set evaluation.seed=1000003 >'$run.fresh.tmp' 2>&1 && mv '$run.fresh.tmp' '$run/fresh.txt' || { echo 'scale: run $set-$f seed $s failed: $run.train.txt'; exit 1; }" >>"$JOBFILE"
    done
  done
done
run_jobs "$JOBFILE" "$JOBS"

if [ $PUBLISH = 1 ]; then MD="$ROOT/docs/results-scale.md"; else MD="$OUT/results-scale.md"; fi
python3 - "$OUT" "$MD" "$SETS" "$SEEDS" "$RAN" "$FRESH" <<'PY'
import re, statistics, sys
from pathlib import Path
out, md, sets, seeds, ran = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3].split(), sys.argv[4].split(), sys.argv[5]
nfresh, nfresh_arg = f"{int(sys.argv[6]):,}", int(sys.argv[6])
def key(p, k):
    m = re.search(rf"^{re.escape(k)}: (\S+)", p.read_text(), re.M)
    return m.group(1) if m else None
rows = []
for set_ in sets:
    for ini in sorted(out.glob(f"{set_}-*.ini")):
        f = ini.stem
        txt = ini.read_text()
        get = lambda k: re.search(rf"^{k} = (\S+)", txt, re.M).group(1)
        succ, ratio, wall, fs, fr, fc = [], [], [], [], [], []
        eps = get("episodes")
        for s in seeds:
            run = out / f / f"seed-{s}"
            sm, fresh = run / "summary.txt", run / "fresh.txt"
            if not sm.is_file() or not fresh.is_file():
                continue
            pat = (r"success ([0-9.]+)%, mean steps/optimal of successes (-?[0-9.]+), of every start "
                   r"\(a failure at the cap of (\d+) steps\) (-?[0-9.]+)")
            fixed = run / "fixed.txt"
            if fixed.is_file():  # trained on random fields: its field zero-shot
                m = re.search(pat, fixed.read_text())
                if not m:
                    continue
                succ.append(float(m.group(1)) / 100)
                r = float(m.group(2))
            else:
                succ.append(float(key(sm, f"greedy_success_{eps}")))
                r = float(key(sm, f"greedy_ratio_{eps}"))
            ratio.append(r if r > 0 else float("inf"))
            wall.append(float(key(sm, "wall_s")))
            m = re.search(pat, fresh.read_text())
            if m:
                fs.append(float(m.group(1)) / 100)
                fr.append(float(m.group(2)) if float(m.group(2)) > 0 else float("inf"))
                fc.append(float(m.group(4)))
        if not succ:
            continue
        med = statistics.median
        fmt = lambda v: "-" if v == float("inf") else f"{v:.3f}"
        m = re.search(r"^# trained on random fields of (\d+ \.\. \d+) parts", txt, re.M)
        if m:
            f += f" (zero-shot: trained on random fields of {m.group(1)} parts)"
        rows.append(f"| {set_} | {get('drones')} | {get('size_x')} x {get('size_y')} x {get('size_z')} | "
                    f"{get('fov_deg')} | {f} | {eps} | {len(succ)} | {med(succ):.3f} ({min(succ):.3f}) | "
                    f"{fmt(med(ratio))} ({fmt(max(ratio))}) | "
                    f"{med(fs):.3f} ({min(fs):.3f}) | {fmt(med(fr))} | {fmt(med(fc))} ({fmt(max(fc))}) | "
                    f"{med(wall):.1f} ({max(wall):.1f}) |")
head = f"""# Swarms at scale: results

Made by `bash experiments/scale.sh{' --publish' if md.parent.name == 'docs' else ''}` (sets {', '.join(sets)};
seeds {' '.join(seeds)}; {ran}). method = improved (coordination graph, global reward,
shared tables) on random solvable fields (`experiments/random_fields.py SEED N NX NY NZ
FOV`, field k from seed k). Each cell is the median over seeds with the worst seed in
brackets. *fixed*: the 50 fixed starts of the configuration's evaluation after the last
episode (greedy_success, greedy_ratio = steps / optimal of the successes; optimal exact
from a table or an admissible lower bound, see the summaries). *fresh*: {nfresh} other
starts (`covtrain CONFIG --eval {nfresh_arg} --set evaluation.seed=1000003`);
"capped" counts a failed start at the evaluation's step cap. "-": no success. A
*zero-shot* row's team was trained once per seed on random fields (`covtrain CONFIG
--field random --set fields.parts_min=P`, a new field of P .. n footprints every episode,
the terms of a field never seen), never on the row's field: its fixed and fresh starts
are `covtrain CONFIG --ckpt THETA --eval N` on that field (a failure capped at the
world's max_steps), its wall time the training's.

| set | drones | grid | fov | field | episodes | seeds | fixed success | fixed steps/opt | fresh success | fresh steps/opt | fresh capped | wall s |
|---|---|---|---|---|---|---|---|---|---|---|---|---|
"""
md.write_text(head + "\n".join(rows) + "\n")
print(f"scale: wrote {md}")
PY
