#!/usr/bin/env bash
# Teams that change ([change] drones, method = improved): a drone joins
# (experiment 11: 2 -> 3 drones, foi-b2 -> foi-l3) and a drone is lost
# (experiment 12: 3 -> 2 drones, foi-l3 -> foi-b2) at episode 1,000 of
# 3,000 on the 6 x 6 x 3 grid of experiment 6. Every run is trained by
# covtrain, then evaluated on 1,000 fresh starts of its last phase (another
# evaluation seed; a start that fails counts at the step cap). Beside them
# the new phase's team trained from scratch on its field for the 2,000
# episodes after the change (what the copied estimates save), and the
# checks that a run is the same across the change: resumed before, at and
# after it, with every drone's agent run (--check-replicas), and played by
# covrun (a process per drone over LCM, in a private network namespace:
# scripts/netns.sh, needs root), each compared with the uninterrupted run
# (cmp of the checkpoints, covlogcmp of the logs). Writes results-change.md into RUNS_DIR, or with --publish
# into docs/.
#
#   bash experiments/change.sh [--publish] [RUNS_DIR]   (default runs/change)
#
# RUNS_DIR must be new, empty, or one this script made (marker
# .change-runs); nothing in it is deleted (covtrain --force moves a previous
# run's files aside). A run already complete is not trained again.
# Environment: COV_BUILD_DIR (default build/), COV_SEEDS (default
# "1 2 3 4 5"), COV_JOBS (runs at a time, default 2).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
. "$ROOT/experiments/runs-dir.sh"
runs_args change "${BASH_SOURCE[0]}" "$ROOT/runs/change" "$@"
runs_build change covtrain
COVTRAIN="$BUILD/bin/covtrain"
LOGCMP="$BUILD/tests/bin/covlogcmp"
[ -x "$LOGCMP" ] || { echo "change: $LOGCMP is missing: build the tests (ninja -C build covlogcmp)" >&2; exit 1; }
runs_dir_check change
runs_dir_make change
SEEDS="${COV_SEEDS:-1 2 3 4 5}"
JOBS="${COV_JOBS:-2}"
case "$JOBS" in ''|*[!0-9]*|0) echo "change: COV_JOBS '$JOBS': expected a positive integer" >&2; exit 2 ;; esac
for s in $SEEDS; do case "$s" in ''|*[!0-9]*) echo "change: seed '$s': expected an integer" >&2; exit 2 ;; esac; done
EXP="$ROOT/experiments"

# the new phase's team from scratch: the experiment without [change], its
# world the new phase's, for the episodes after the change
scratch_ini() { # NAME INI DRONES FIELD
  sed -e "1i # experiments/change.sh: $(basename "$2") without its [change], the new phase's team ($3 drones on $4) from scratch" \
      -e '/^\[change\]/,/^$/d' -e "s/^name = .*/name = $1/" -e 's/^episodes = .*/episodes = 2000/' \
      -e "s/^drones = .*/drones = $3/" -e "s|^field = .*|field = $EXP/fields/$4|" "$2" >"$OUT/$1.ini.new"
  if [ -f "$OUT/$1.ini" ] && ! cmp -s "$OUT/$1.ini" "$OUT/$1.ini.new"; then
    echo "change: $OUT/$1.ini differs from what this script would write now: choose a new RUNS_DIR" >&2
    rm -f "$OUT/$1.ini.new"
    exit 2
  fi
  mv "$OUT/$1.ini.new" "$OUT/$1.ini"
}
scratch_ini scratch-join "$EXP/exp11-join.ini" 3 foi-l3.csv
scratch_ini scratch-loss "$EXP/exp12-loss.ini" 2 foi-b2.csv

JOBFILE="$OUT/jobs.txt"
: >"$JOBFILE"
job() { # NAME INI SEED
  local run="$OUT/$1/seed-$3"
  [ -f "$run/summary.txt" ] && [ -f "$run/fresh.txt" ] && return 0
  printf '%s\n' "mkdir -p '$OUT/$1' && '$COVTRAIN' '$2' --seed $3 --out '$run' --force --quiet >'$run.train.txt' 2>&1 && '$COVTRAIN' '$2' --seed $3 --out '$run' --eval 1000 --set evaluation.seed=1000003 >'$run.fresh.tmp' 2>&1 && mv '$run.fresh.tmp' '$run/fresh.txt' || { echo 'change: run $1 seed $3 failed: $run.train.txt'; exit 1; }" >>"$JOBFILE"
}
for s in $SEEDS; do
  job exp11-join "$EXP/exp11-join.ini" "$s"
  job exp12-loss "$EXP/exp12-loss.ini" "$s"
  job scratch-join "$OUT/scratch-join.ini" "$s"
  job scratch-loss "$OUT/scratch-loss.ini" "$s"
done
run_jobs "$JOBFILE" "$JOBS"

# the same run across the change: seed 1 of each experiment resumed from
# its checkpoint after 900, 1,000 and 1,100 episodes (evaluation points,
# so that the shortened run's last evaluation is one of the whole run's),
# and with --check-replicas, against the uninterrupted run
SAME="$OUT/same.txt"
: >"$SAME.new"
s1=${SEEDS%% *}
for e in exp11-join exp12-loss; do
  # the reference made again here, by the build of the runs it is compared
  # with (the run message names the build's commit)
  ref="$OUT/same/$e-ref"
  mkdir -p "$OUT/same"
  "$COVTRAIN" "$EXP/$e.ini" --seed "$s1" --out "$ref" --force --quiet >"$ref.txt" 2>&1
  for k in 900 1000 1100; do
    run="$OUT/same/$e-resume-$k"
    mkdir -p "$OUT/same"
    "$COVTRAIN" "$EXP/$e.ini" --seed "$s1" --out "$run" --episodes $k --force --quiet >"$run.txt" 2>&1
    "$COVTRAIN" "$EXP/$e.ini" --seed "$s1" --out "$run" --resume "$run/theta.ckpt" --quiet >>"$run.txt" 2>&1
    ck=different; cmp -s "$run/theta.ckpt" "$ref/theta.ckpt" && ck=identical
    lg=$("$LOGCMP" "$run/log.lcm" "$ref/log.lcm" 2>&1 | tr '\n' ';' | sed 's/;$//') || lg="DIFFERENT: $lg"
    echo "$e|resumed after $k episodes|$ck|$lg" >>"$SAME.new"
  done
  # the multi-process system (one process per drone over LCM, in a private
  # network namespace: scripts/netns.sh, root): the same run
  run="$OUT/same/$e-covrun"
  rc=0
  sh "$ROOT/scripts/netns.sh" "$BUILD/bin/covrun" "$EXP/$e.ini" --seed "$s1" --out "$run" --force \
    --quiet >"$run.txt" 2>&1 || rc=$?
  if [ $rc = 77 ]; then
    echo "$e|covrun, a process per drone over LCM|not run|no network namespace here (needs root)" >>"$SAME.new"
  else
    [ $rc = 0 ] || { cat "$run.txt" >&2; echo "change: covrun ($e) failed: $run.txt" >&2; exit 1; }
    ck=different; cmp -s "$run/theta.ckpt" "$ref/theta.ckpt" && ck=identical
    lg=$("$LOGCMP" "$ref/log.lcm" "$run/log.lcm" 2>&1 | tr '\n' ';' | sed 's/;$//') || lg="DIFFERENT: $lg"
    echo "$e|covrun, a process per drone over LCM|$ck|$lg" >>"$SAME.new"
  fi
  run="$OUT/same/$e-replicas"
  "$COVTRAIN" "$EXP/$e.ini" --seed "$s1" --out "$run" --check-replicas --force --quiet >"$run.txt" 2>&1
  ck=different; cmp -s "$run/theta.ckpt" "$ref/theta.ckpt" && ck=identical
  lg=$("$LOGCMP" "$run/log.lcm" "$ref/log.lcm" 2>&1 | tr '\n' ';' | sed 's/;$//') || lg="DIFFERENT: $lg"
  echo "$e|every drone's agent run (--check-replicas)|$ck|$lg" >>"$SAME.new"
done
mv "$SAME.new" "$SAME"

if [ $PUBLISH = 1 ]; then MD="$ROOT/docs/results-change.md"; else MD="$OUT/results-change.md"; fi
python3 - "$OUT" "$MD" "$SEEDS" "$RAN" "$s1" <<'PY'
import re, statistics, sys
from pathlib import Path
out, md, seeds, ran, s1 = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3].split(), sys.argv[4], sys.argv[5]
med = statistics.median
def key(p, k):
    m = re.search(rf"^{re.escape(k)}: (\S+)", p.read_text(), re.M)
    return m.group(1) if m else None
def fresh(p):
    m = re.search(r"success ([0-9.]+)%, mean steps/optimal of successes (-?[0-9.]+), of every start "
                  r"\(a failure at the cap of (\d+) steps\) (-?[0-9.]+)", p.read_text())
    return float(m.group(1)) / 100, float(m.group(2)), float(m.group(4))
def conv(v):
    return float("inf") if v in (None, "never") else float(v)
f3 = lambda v: f"{v:.3f}"
fc = lambda v: "never" if v == float("inf") else f"{v:.0f}"
rows = []
for exp, scratch, what in (("exp11-join", "scratch-join", "2 -> 3 (foi-b2 -> foi-l3)"),
                           ("exp12-loss", "scratch-loss", "3 -> 2 (foi-l3 -> foi-b2)")):
    b, a, r, fs, fcap, rc3, wall, sc3 = [], [], [], [], [], [], [], []
    for s in seeds:
        run = out / exp / f"seed-{s}"
        sm = run / "summary.txt"
        b.append(float(key(sm, "greedy_success_1000")))
        a.append(float(key(sm, "greedy_success_3000")))
        r.append(float(key(sm, "greedy_ratio_3000")))
        x = fresh(run / "fresh.txt")
        fs.append(x[0])
        fcap.append(x[2])
        rc3.append(conv(key(sm, "reconvergence_3")))
        wall.append(float(key(sm, "wall_s")))
        sc3.append(conv(key(out / scratch / f"seed-{s}" / "summary.txt", "convergence_3")))
    rows.append(f"| {exp} | {what} | {len(seeds)} | {f3(med(b))} ({f3(min(b))}) | "
                f"{f3(med(a))} ({f3(min(a))}) | {f3(med(r))} ({f3(max(r))}) | "
                f"{f3(med(fs))} ({f3(min(fs))}) | {f3(med(fcap))} ({f3(max(fcap))}) | "
                f"{fc(med(rc3))} ({fc(max(rc3))}) | {fc(med(sc3))} ({fc(max(sc3))}) | "
                f"{med(wall):.1f} ({max(wall):.1f}) |")
same = []
for line in (out / "same.txt").read_text().splitlines():
    e, how, ck, lg = line.split("|", 3)
    same.append(f"| {e} | {how} | {ck} | {lg.replace(';', '; ')} |")
pub = " --publish" if md.parent.name == "docs" else ""
head = f"""# Teams that change: results

Made by `bash experiments/change.sh{pub}` (seeds {' '.join(seeds)}; {ran}).
method = improved (coordination graph, global reward, shared tables: docs/design.md, "Teams that change")
on the 6 x 6 x 3 grid of experiment 6 at 30 degrees, 3,000 episodes, the team changing at
episode 1,000 (`[change] drones`, with the new phase's field):

    build/bin/covtrain experiments/exp11-join.ini --seed S --out DIR   # 2 -> 3 drones
    build/bin/covtrain experiments/exp12-loss.ini --seed S --out DIR   # 3 -> 2 drones

Each cell is the median over the seeds with the worst seed in brackets. *before*: greedy
success on the 50 fixed starts after episode 1,000, the old team on the old field; *final*:
after episode 3,000, the new team on the new field, and its steps / optimal (of the
successes; the oracle's exact optimum). *fresh*: 1,000 other starts of the new phase
(`covtrain CONFIG --seed S --out DIR --eval 1000 --set evaluation.seed=1000003`); "capped"
counts a failed start at the evaluation's step cap of 100. *reconverged*: episodes after
the change until the rolling median of steps / optimal is at most 3 (reconvergence_3 of the
summary). *scratch*: the new team trained from nothing on the new field (the experiment
without `[change]`, 2,000 episodes): its convergence_3, the episodes it needs without the
copied estimates. *wall s*: covtrain's whole run.

| experiment | team (field) | seeds | before | final | final steps/opt | fresh success | fresh capped | reconverged | scratch | wall s |
|---|---|---|---|---|---|---|---|---|---|---|
"""
tail = f"""

## The same run across the change

Seed {s1}: the run shortened to the given episodes with `--episodes K`, then resumed from its
checkpoint (`covtrain CONFIG --out DIR --resume DIR/theta.ckpt`); the run with every
drone's agent (`--check-replicas`); and the multi-process system, a process per drone over
LCM (`covrun CONFIG --seed {s1} --out DIR`, in a private network namespace:
`sh scripts/netns.sh build/bin/covrun ...`; the joining drone's process waits and joins at
the change with its teammates' learning state, the lost one's ends there), each against the
uninterrupted covtrain run: the final checkpoints compared with `cmp`, the logs with
`build/tests/bin/covlogcmp`.

| experiment | run | final checkpoint | log |
|---|---|---|---|
""" + "\n".join(same) + "\n"
md.write_text(head + "\n".join(rows) + tail)
print(f"change: wrote {md}")
PY
