#!/usr/bin/env bash
# Fields never seen (method = improved with improved.unseen, field =
# random): a theta trained on a new random field every episode, then
# evaluated greedily (covtrain --eval --ckpt --field F) on fields it never
# saw: held-out random fields (covsim fields with another seed, any field
# one of the training episodes drew left out) and the paper's fields.
# Writes the table results-fields.md into RUNS_DIR, or with --publish into
# docs/.
#
#   bash experiments/fields.sh [--publish] [RUNS_DIR]   (default runs/fields)
#
#   set     configuration             drones  grid          camera  fields never seen
#   two     fields-two.ini              2     7 x 7 x 4     30 deg  held-out; foi-0, foi-1, foi-h2
#   two45   fields-two45.ini            2     7 x 7 x 4     45 deg  held-out; foi-0, foi-2, foi-3
#   four16  fields-four16.ini           4     16 x 16 x 4   30 deg  held-out
#
# RUNS_DIR must be new, empty, or one this script made (marker
# .fields-runs); nothing in it is deleted. A run already trained (its
# summary present) is not trained again, an evaluation already made not
# made again.
# Environment: COV_BUILD_DIR (default build/), COV_SEEDS (default "1 2 3"),
# COV_SEEDS_BIG (of four16, default the first of COV_SEEDS), COV_SETS
# (default "two two45 four16"), COV_HELDOUT (held-out fields per set,
# default 20), COV_STARTS (greedy episodes per field, default 100; four16
# half of it), COV_JOBS (runs at a time, default 2), COV_HELDOUT_SEED (the
# held-out fields' seed, default 1000003: another one draws validation
# fields), COV_ARGS (covtrain arguments added to every training and
# evaluation, e.g. "--set improved.recent=0"; named in the table).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
. "$ROOT/experiments/runs-dir.sh"
runs_args fields "${BASH_SOURCE[0]}" "$ROOT/runs/fields" "$@"
runs_build fields covtrain covsim
COVTRAIN="$BUILD/bin/covtrain"
COVSIM="$BUILD/bin/covsim"
runs_dir_check fields
runs_dir_make fields
SEEDS="${COV_SEEDS:-1 2 3}"
SEEDS_BIG="${COV_SEEDS_BIG:-${SEEDS%% *}}"
seeds_of() { if [ "$1" = four16 ]; then echo "$SEEDS_BIG"; else echo "$SEEDS"; fi; }
starts_of() { if [ "$1" = four16 ]; then echo $(( (STARTS + 1) / 2 )); else echo "$STARTS"; fi; }
SETS="${COV_SETS:-two two45 four16}"
NH="${COV_HELDOUT:-20}"
STARTS="${COV_STARTS:-100}"
JOBS="${COV_JOBS:-2}"
HELDOUT_SEED="${COV_HELDOUT_SEED:-1000003}"
read -r -a XARGS <<<"${COV_ARGS:-}"
case "$HELDOUT_SEED" in ''|*[!0-9]*) echo "fields: COV_HELDOUT_SEED '$HELDOUT_SEED': expected an integer" >&2; exit 2 ;; esac
# the extra arguments, quoted for the jobs' scripts
QARGS=""
for a in ${XARGS[@]+"${XARGS[@]}"}; do QARGS="$QARGS $(printf '%q' "$a")"; done
for v in "$NH" "$STARTS" "$JOBS"; do
  case "$v" in ''|*[!0-9]*|0) echo "fields: '$v': expected a positive integer" >&2; exit 2 ;; esac
done
for s in $SEEDS $SEEDS_BIG; do
  case "$s" in ''|*[!0-9]*) echo "fields: seed '$s': expected an integer" >&2; exit 2 ;; esac
  [ "$s" != "$HELDOUT_SEED" ] || { echo "fields: seed $s is the held-out fields' seed" >&2; exit 2; }
done

# set -> configuration, the paper's fields it is evaluated on
spec() {
  case "$1" in
    two)    echo "fields-two.ini foi-0 foi-1 foi-h2" ;;
    two45)  echo "fields-two45.ini foi-0 foi-2 foi-3" ;;
    four16) echo "fields-four16.ini" ;;
    *) echo "fields: unknown set '$1' (two, two45, four16)" >&2; return 2 ;;
  esac
}
crc_of() { sed -n '1s/.*random-\([0-9a-f]\{8\}\).*/\1/p' "$1"; }

# 1. training, one run per set and seed (timed)
JOBFILE="$OUT/jobs.txt"
: >"$JOBFILE"
for set in $SETS; do
  read -r ini _ <<<"$(spec "$set")"
  for s in $(seeds_of "$set"); do
    run="$OUT/$set/seed-$s"
    [ -f "$run/summary.txt" ] && [ -f "$run/seconds.txt" ] && continue
    mkdir -p "$OUT/$set" "$OUT/jobs"
    job="$OUT/jobs/train-$set-$s.sh"
    cat >"$job" <<JOB
t0=\$(date +%s.%N)
'$COVTRAIN' '$ROOT/experiments/$ini' --seed $s$QARGS --out '$run' --force --quiet >'$run.train.txt' 2>&1 ||
  { echo 'fields: run $set seed $s failed: $run.train.txt'; exit 1; }
t1=\$(date +%s.%N)
awk -v a="\$t0" -v b="\$t1" 'BEGIN { printf "%.1f\\n", b - a }' >'$run/seconds.txt'
JOB
    echo "$job" >>"$JOBFILE"
  done
done
[ -s "$JOBFILE" ] && xargs -d '\n' -P "$JOBS" -n 1 bash <"$JOBFILE"

# 2. the fields never seen: covsim fields with the held-out seed, every one
# that a training episode of any seed drew left out
: >"$JOBFILE"
for set in $SETS; do
  read -r ini papers <<<"$(spec "$set")"
  cfg="$ROOT/experiments/$ini"
  episodes=$(sed -n 's/^episodes = //p' "$cfg")
  for s in $(seeds_of "$set"); do
    d="$OUT/$set/train-fields-$s"
    [ -f "$d/.done" ] || { "$COVSIM" fields "$cfg" --seed "$s" --count "$episodes" --out "$d" >/dev/null && touch "$d/.done"; }
  done
  seen="$OUT/$set/train-crcs.txt"
  for s in $(seeds_of "$set"); do for f in "$OUT/$set/train-fields-$s"/field-*.csv; do crc_of "$f"; done; done | sort -u >"$seen"
  all="$OUT/$set/heldout-drawn"
  [ -f "$all/.done" ] || { "$COVSIM" fields "$cfg" --seed $HELDOUT_SEED --count $((NH * 400)) --out "$all" >/dev/null && touch "$all/.done"; }
  mkdir -p "$OUT/$set/heldout"
  k=0
  : >"$OUT/$set/heldout-left-out.txt"
  for f in "$all"/field-*.csv; do
    [ $k -lt "$NH" ] || break
    c=$(crc_of "$f")
    if grep -qx "$c" "$seen"; then echo "$(basename "$f") $c" >>"$OUT/$set/heldout-left-out.txt"; continue; fi
    k=$((k + 1))
    cp -n "$f" "$OUT/$set/heldout/held-$(printf '%02d' $k).csv"
  done
  [ $k -eq "$NH" ] || { echo "fields: set $set: only $k fields of $((NH * 400)) drawn were never seen in training" >&2; exit 1; }
  # how many distinct fields training drew, and how many drawn were left out
  echo "$(wc -l <"$seen") $(wc -l <"$OUT/$set/heldout-left-out.txt") $((k + $(wc -l <"$OUT/$set/heldout-left-out.txt")))" >"$OUT/$set/heldout-counts.txt"
  # 3. every seed's theta on every field never seen
  for s in $(seeds_of "$set"); do
    run="$OUT/$set/seed-$s"
    targets=("$OUT/$set/heldout"/held-*.csv)
    for p in $papers; do targets+=("$ROOT/experiments/fields/$p.csv"); done
    for f in "${targets[@]}"; do
      name=$(basename "$f" .csv)
      res="$run/eval-$name.txt"
      [ -f "$res" ] && continue
      printf '%s\n' "'$COVTRAIN' '$cfg' --seed $s$QARGS --eval $(starts_of "$set") --ckpt '$run/theta.ckpt' --field '$f' --out '$run/eval-$name' --force >'$res.tmp' 2>&1 && mv '$res.tmp' '$res' || { echo 'fields: evaluation $set seed $s on $name failed: $res.tmp'; exit 1; }" >>"$JOBFILE"
    done
  done
done
run_jobs "$JOBFILE" "$JOBS"

if [ $PUBLISH = 1 ]; then MD="$ROOT/docs/results-fields.md"; else MD="$OUT/results-fields.md"; fi
SPECS=""
for set in $SETS; do SPECS="$SPECS$set:$(seeds_of "$set" | tr ' ' '+'):$(starts_of "$set"):$(spec "$set" | tr ' ' ',');"; done
python3 - "$OUT" "$MD" "$SPECS" "$SEEDS" "$NH" "$STARTS" "$HELDOUT_SEED" "${COV_ARGS:-}" <<'PY'
import re, statistics, sys
from pathlib import Path
out, md, specs, seeds, nh, starts = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3], sys.argv[4].split(), sys.argv[5], sys.argv[6]
hseed, xargs = sys.argv[7], sys.argv[8].strip()
EV = re.compile(r"^eval: .*phase 0 \((\S+), (\S+) deg\): (\d+) greedy episodes, success ([0-9.]+)%, "
                r"mean steps/optimal of successes (-?[0-9.]+)", re.M)
def ev(p):
    m = EV.search(p.read_text())
    if not m:
        sys.exit(f"fields: {p}: no evaluation line")
    r = float(m.group(5))
    return float(m.group(4)) / 100.0, (r if r > 0 else None)
def fmt(v, nd=2):
    return "-" if v is None else f"{v:.{nd}f}"
root = Path(out)
lines = []
A = lines.append
A("# Fields never seen: results")
A("")
env = " ".join(([f"COV_HELDOUT_SEED={hseed}"] if hseed != "1000003" else []) +
               ([f"COV_ARGS='{xargs}'"] if xargs else []))
A(f"Generated by `{env + ' ' if env else ''}bash experiments/fields.sh{' --publish' if Path(md).parent.name == 'docs' else ''}` (the commands below); every figure is")
A("measured by that script on this machine. A theta is trained with `field = random` (a new")
A("field of interest every episode, the drones' map forgotten at each episode's end, method =")
A("improved without the cells' tables, `improved.unseen = 1`, each drone's recent path")
A("`improved.recent = 6`: docs/design.md, \"Fields never seen\", \"A memory of the episode's")
A("path\"), then evaluated greedily on fields it never saw: `covtrain CONFIG --eval "
  f"{starts} --ckpt THETA --field F`")
A("(the optimum knows the field, the drones do not: they start every greedy episode with an")
A(f"empty map). Held-out fields: {nh} per set drawn by `covsim fields CONFIG --seed {hseed}`, any")
A("field that one of the training episodes of any seed drew left out (by its CRC, which")
A("`covsim fields` names: the same fields the training runs drew). Success: the share of the")
A(f"{starts} greedy episodes (random starts, at most [evaluation] max_steps steps) that cover the")
A("field without overlap; steps/optimal: the mean over the successes of steps over the")
A("field-aware optimum. Medians over fields and seeds, the worst beside (in parentheses).")
A("On 16 x 16 x 4 with 4 drones the optimum is the oracle's admissible lower bound (no table")
A("fits), so steps/optimal there is an upper bound of the true ratio.")
A("")
A("| set | drones, grid, camera | episodes | seeds | starts per field | training s, median (worst) | held-out fields: success, median (worst field) | steps/optimal, median (worst) |")
A("|---|---|---:|---|---:|---:|---:|---:|")
paper_rows = []
counts = []
for item in specs.strip(";").split(";"):
    name, sseeds, sstarts, rest = item.split(":")
    parts = rest.split(",")
    set_seeds = sseeds.split("+")
    papers = parts[1:]
    secs, succ, ratio = [], [], []
    for s in set_seeds:
        run = root / name / f"seed-{s}"
        secs.append(float((run / "seconds.txt").read_text()))
        for f in sorted((root / name / "heldout").glob("held-*.csv")):
            r, q = ev(run / f"eval-{f.stem}.txt")
            succ.append(r)
            if q is not None:
                ratio.append(q)
    summ = (root / name / f"seed-{set_seeds[0]}" / "summary.txt").read_text()
    eps = re.search(r"^episodes: (\d+)", summ, re.M)
    eps = eps.group(1) if eps else "?"
    world = {"two": "2, 7 x 7 x 4, 30 deg", "two45": "2, 7 x 7 x 4, 45 deg",
             "four16": "4, 16 x 16 x 4, 30 deg"}.get(name, name)
    seen, left, drawn = (root / name / "heldout-counts.txt").read_text().split()
    counts.append(f"{name}: training drew {seen} distinct fields; of the first {drawn} held-out "
                  f"candidates {left} had been drawn in training and were left out")
    A(f"| {name} | {world} | {eps} | {' '.join(set_seeds)} | {sstarts} | {statistics.median(secs):.1f} ({max(secs):.1f}) | "
      f"{statistics.median(succ):.2f} ({min(succ):.2f}) | "
      f"{fmt(statistics.median(ratio) if ratio else None)} ({fmt(max(ratio) if ratio else None)}) |")
    for p in papers:
        ps, pq = [], []
        for s in set_seeds:
            r, q = ev(root / name / f"seed-{s}" / f"eval-{p}.txt")
            ps.append(r)
            if q is not None:
                pq.append(q)
        paper_rows.append(f"| {name} | {p} | {statistics.median(ps):.2f} ({min(ps):.2f}) | "
                          f"{fmt(statistics.median(pq) if pq else None)} ({fmt(max(pq) if pq else None)}) |")
A("")
A("The paper's fields (experiments/fields/), never drawn in training as such (zero-shot), each")
A(f"over the seeds {' '.join(seeds)}: success and steps/optimal, median over seeds (worst seed):")
A("")
A("| set | field | success | steps/optimal |")
A("|---|---|---:|---:|")
lines += paper_rows
A("")
A("Commands (per set and seed S; CONFIG is experiments/fields-SET.ini):")
A("")
A("```")
if xargs:
    A(f"# every covtrain command below with {xargs} added")
A("covtrain CONFIG --seed S --out RUN --quiet                     # training, timed")
A("covsim fields CONFIG --seed S --count EPISODES --out TRAIN     # the training episodes' fields")
A(f"covsim fields CONFIG --seed {hseed} --count {int(nh) * 400} --out DRAWN  # held-out candidates")
A(f"covtrain CONFIG --seed S --eval {starts} --ckpt RUN/theta.ckpt --field F --out RUN/eval-F")
A("```")
A("")
A("Without the recent path (`COV_ARGS='--set improved.recent=0' bash experiments/fields.sh`,")
A("the configurations before it; measured on this machine): two 0.94 (0.76) at 1.92 (2.52) x")
A("optimal, foi-0 0.92 (0.85) at 1.80; two45 0.90 (0.41) at 1.75 (2.19); four16 0.71 (0.02)")
A("at 3.15 (6.31). Every failed start of a traced field there was a greedy cycle that lasted to")
A("the step cap; with the path those starts succeed after a detour, which is what raises")
A("steps/optimal (a mean over the successes) while success rises. W = 6 was chosen on")
A("validation fields of another stream, never on the held-out ones (the sweep and its command:")
A("docs/design.md, \"A memory of the episode's path\").")
A("")
A("Tried and not kept: `epsilon_min = 0.02` (two 0.94 (0.77) at 2.00 x, two45 0.86 (0.21),")
A("four16 0.54 (0.00), without the path). Prototypes on validation fields, not kept (their")
A("code is not in the tree, so no figures here): per-cell visit counts over the whole episode")
A("in place of the recent path (every validation field solved, but more slowly: a cycle is")
A("left only once its cells' counts are high), a pairwise count of the pair's joint cells")
A("revisited, and distances to the nearest never-seen and open cells beside the path (a")
A("small gain at 30 degrees, none at 45). The hyperparameters (gamma, alpha) were chosen on")
A("random fields of other streams, with foi-0 looked at too.")
A("")
A("The held-out fields are those of the held-out stream that no training episode drew (the")
A("small grids have few fields: most draws repeat one a training run met):")
A("")
for c in counts:
    A(f"- {c}.")
Path(md).write_text("\n".join(lines) + "\n")
print(f"fields: wrote {md}")
PY
