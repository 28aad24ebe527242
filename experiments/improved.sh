#!/usr/bin/env bash
# method = paper beside method = improved (issue 12): covtrain on the paper's
# five experiments (2 drones) after 500 and 2,000 episodes, and on the 3- and
# 4-drone experiments (exp6 .. exp9), several seeds each; writes the table
# results-improved.md from the runs' summary.txt files, into RUNS_DIR, or
# with --publish into docs/.
#
#   bash experiments/improved.sh [--publish] [RUNS_DIR]   (default runs/improved)
#
# RUNS_DIR must be new, empty, or one this script made before (it holds its
# marker file .improved-runs): a folder with anything else in it is refused,
# and nothing in it is ever deleted (a run done again moves the previous
# one's files aside: covtrain --force).
#
# Environment:
#   COV_BUILD_DIR  C build to use (default build/)
#   COV_SEEDS      seeds of the 2-drone experiments (default "1 2 ... 10")
#   COV_SEEDS3     seeds of the 3-drone experiments (default "1 2 ... 10")
#   COV_SEEDS4     seeds of the 4-drone experiments (default "1 2 ... 10")
#   COV_EPISODES4  episodes of the 4-drone runs (default 5000, the target's)
#   COV_SEEDS_ABL, COV_SEEDS_ABL3, COV_SEEDS_ABL4
#                  seeds of the ablations on 2, 3 and 4 drones (default: the
#                  2-drone seeds, "1 2 3", "1 2 3")
#   COV_OUT_MD     where the table goes (default RUNS_DIR/results-improved.md,
#                  docs/results-improved.md with --publish)
#   COV_TABLE_ONLY 1: no training, only the table from the runs in RUNS_DIR
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
. "$ROOT/experiments/runs-dir.sh"
# (paths given are the caller's: made absolute before moving to the repository)
runs_args improved "${BASH_SOURCE[0]}" "$ROOT/runs/improved" "$@"
runs_build improved covtrain
[ -n "${COV_OUT_MD:-}" ] && COV_OUT_MD="$(abspath "$COV_OUT_MD")"
cd "$ROOT"
COVTRAIN="$BUILD/bin/covtrain"
runs_dir_check improved
SEEDS="${COV_SEEDS:-$(seq -s ' ' 1 10)}"
SEEDS3="${COV_SEEDS3:-$(seq -s ' ' 1 10)}"
SEEDS4="${COV_SEEDS4:-$(seq -s ' ' 1 10)}"
EP4="${COV_EPISODES4:-5000}"
if [ $PUBLISH = 1 ]; then MD="${COV_OUT_MD:-$ROOT/docs/results-improved.md}"; else MD="${COV_OUT_MD:-$OUT/results-improved.md}"; fi
if [ "${COV_TABLE_ONLY:-0}" = 1 ] && [ ! -d "$OUT" ]; then
  echo "improved: COV_TABLE_ONLY=1: no runs folder $OUT (make the runs first)" >&2; exit 2
fi
if [ "${COV_TABLE_ONLY:-0}" != 1 ]; then
runs_dir_make improved

# the step cost first, on a machine the runs do not load yet: covbench ce
# three times (its decision_us_* and step_us_* lines: method = improved),
# for the table
COVBENCH="$BUILD/bin/covbench"
if [ -x "$COVBENCH" ]; then
  [ -f "$OUT/covbench-ce.txt" ] && mv "$OUT/covbench-ce.txt" "$OUT/covbench-ce.txt.~$(date +%Y%m%dT%H%M%S)~"
  for _ in 1 2 3; do
    "$COVBENCH" ce | grep -E '^(decision|step)_us_' >> "$OUT/covbench-ce.txt"
  done
  echo "improved: covbench ce (3 runs)"
fi

# run NAME INI EPISODES METHOD SEEDS...
run() {
  local name=$1 ini=$2 eps=$3 method=$4; shift 4
  for s in "$@"; do
    local d="$OUT/$name/$method/seed-$(printf %02d "$s")"
    mkdir -p "$d"
    "$COVTRAIN" "experiments/$ini.ini" --out "$d" --seed "$s" --episodes "$eps" \
      --method "$method" --quiet --force >/dev/null
  done
  echo "improved: $name $method (seeds $*)"
}

for exp in exp1-baseline exp2-foi exp3-fov exp4-fov-foi2 exp5-fov-foi3 exp10-two-heldout; do
  for m in paper improved; do
    # shellcheck disable=SC2086
    run "$exp-500" "$exp" 500 "$m" $SEEDS
    # the change (if any) stays at episode 250 of 2,000
    # shellcheck disable=SC2086
    run "$exp-2000" "$exp" 2000 "$m" $SEEDS
  done
done
for exp in exp6-three-drones exp8-three-heldout; do
  for m in paper improved; do
    # shellcheck disable=SC2086
    run "$exp" "$exp" 2000 "$m" $SEEDS3
  done
done
for exp in exp7-four-drones exp9-four-heldout; do
  # the paper's method at 4 drones: 6^4 blocks of theta, far too slow here
  # shellcheck disable=SC2086
  run "$exp" "$exp" "$EP4" improved $SEEDS4
done

# ablations: each choice of method = improved against the defaults, on
# experiment 1 (500 episodes) and experiment 6 (3 drones, 2,000 episodes)
# ablate NAME INI EPISODES SEEDS -- OVERRIDES...
ablate() {
  local name=$1 ini=$2 eps=$3 seeds=$4; shift 5
  for s in $seeds; do
    local d="$OUT/ablation/$name/seed-$(printf %02d "$s")"
    mkdir -p "$d"
    "$COVTRAIN" "experiments/$ini.ini" --out "$d" --seed "$s" --episodes "$eps" \
      --method improved --quiet --force "$@" >/dev/null
  done
  echo "improved: ablation $name"
}
A1="${COV_SEEDS_ABL:-$SEEDS}"
A6="${COV_SEEDS_ABL3:-1 2 3}"
ablate exp1:defaults exp1-baseline 500 "$A1" --
ablate exp1:alpha=1 exp1-baseline 500 "$A1" -- --set improved.alpha=1
ablate exp1:alpha=0.2 exp1-baseline 500 "$A1" -- --set improved.alpha=0.2
ablate exp1:epsilon_min=0.01 exp1-baseline 500 "$A1" -- --set improved.epsilon_min=0.01
ablate exp1:epsilon_decay_episodes=50 exp1-baseline 500 "$A1" -- \
  --set improved.epsilon_decay_episodes=50
ablate exp1:epsilon-per-step exp1-baseline 500 "$A1" -- --set improved.epsilon_decay_episodes=0
ablate exp1:lambda=0.5 exp1-baseline 500 "$A1" -- --set improved.lambda=0.5
ablate exp1:share=0 exp1-baseline 500 "$A1" -- --set improved.share=0
ablate exp1:avoid_stay=0 exp1-baseline 500 "$A1" -- --set improved.avoid_stay=0
ablate exp1:step_cost=0 exp1-baseline 500 "$A1" -- --set improved.step_cost=0
ablate exp1-fov45:defaults exp1-baseline 500 "$A1" -- --set world.fov_deg=45
ablate exp1-fov45:2000 exp1-baseline 2000 "$A1" -- --set world.fov_deg=45
ablate exp1-fov45:share=0 exp1-baseline 500 "$A1" -- --set world.fov_deg=45 \
  --set improved.share=0
ablate exp1-fov45:step_cost=0 exp1-baseline 500 "$A1" -- --set world.fov_deg=45 \
  --set improved.step_cost=0
ablate exp1-fov45:avoid_stay=0 exp1-baseline 500 "$A1" -- --set world.fov_deg=45 \
  --set improved.avoid_stay=0
ablate exp1-fov45:view=0 exp1-baseline 500 "$A1" -- --set world.fov_deg=45 \
  --set improved.view=0
ablate exp1-fov45:view=0,2000 exp1-baseline 2000 "$A1" -- --set world.fov_deg=45 \
  --set improved.view=0
ablate exp3:view=0 exp3-fov 500 "$A1" -- --set improved.view=0
ablate exp5:view=0 exp5-fov-foi3 500 "$A1" -- --set improved.view=0
ablate exp1:view=0 exp1-baseline 500 "$A1" -- --set improved.view=0
ablate exp6:defaults exp6-three-drones 2000 "$A6" --
ablate exp6:share=0 exp6-three-drones 2000 "$A6" -- --set improved.share=0
ablate exp6:avoid_stay=0 exp6-three-drones 2000 "$A6" -- --set improved.avoid_stay=0
ablate exp6:step_cost=0 exp6-three-drones 2000 "$A6" -- --set improved.step_cost=0
ablate exp6:view=0 exp6-three-drones 2000 "$A6" -- --set improved.view=0
# 4 drones: without the step cost the first success can take over 1,000
# episodes of 2,000 steps (minutes a run): 3 seeds
A7="${COV_SEEDS_ABL4:-1 2 3}"
ablate exp7:defaults exp7-four-drones "$EP4" "$A7" --
ablate exp7:step_cost=0 exp7-four-drones "$EP4" "$A7" -- --set improved.step_cost=0
ablate exp7:share=0 exp7-four-drones "$EP4" "$A7" -- --set improved.share=0
ablate exp7:view=0 exp7-four-drones "$EP4" "$A7" -- --set improved.view=0
fi

python3 - "$OUT" "$MD" "bash experiments/improved.sh${1:+ $1}" <<'EOF'
import pathlib, statistics, sys
out, md, cmd = pathlib.Path(sys.argv[1]), sys.argv[2], sys.argv[3]

def summary(p):
    d = {}
    for line in p.read_text().splitlines():
        k, _, v = line.partition(": ")
        d[k] = v
    return d

def num(v):
    return None if v in (None, "never") else float(v)

def f(x, digits=3):
    """A median for the targets' table: "-" when no seed has it."""
    return "-" if x is None else f"{x:.{digits}f}"

def fmt(xs, worst, digits=3):
    xs = [x for x in xs if x is not None]
    if not xs:
        return "-"
    return f"{statistics.median(xs):.{digits}f} ({worst(xs):.{digits}f})"

rows, abl = [], []
stats = {}
adir = out / "ablation"
if adir.is_dir():
    for run in sorted(adir.iterdir()):
        S = [summary(s / "summary.txt") for s in sorted(run.iterdir()) if s.name.startswith("seed-") and (s / "summary.txt").is_file()]
        if not S:
            continue
        eps = S[0].get("episodes", "?")
        succ = [num(s.get(f"greedy_success_{eps}")) for s in S]
        ratio = [num(s.get(f"greedy_ratio_{eps}")) for s in S]
        ratio = [r if r is not None and r >= 0 else None for r in ratio]
        wall = [num(s.get("wall_s")) for s in S]
        abl.append(f"| {run.name} | {eps} | {len(S)} | {fmt(succ, min)} | {fmt(ratio, max)} | "
                   f"{fmt(wall, max, 2)} |")
for run in sorted(p for p in out.iterdir() if p.is_dir() and p.name != "ablation"):
    for method in ("paper", "improved"):
        d = run / method
        if not d.is_dir():
            continue
        S = [summary(s / "summary.txt") for s in sorted(d.iterdir()) if s.name.startswith("seed-") and (s / "summary.txt").is_file()]
        if not S:
            continue
        eps = S[0].get("episodes", "?")
        succ = [num(s.get(f"greedy_success_{eps}")) for s in S]
        ratio = [num(s.get(f"greedy_ratio_{eps}")) for s in S]
        ratio = [r if r is not None and r >= 0 else None for r in ratio]
        rec = [num(s.get("reconvergence_3")) if "reconvergence_3" in s else None for s in S]
        never = sum(1 for s in S if s.get("reconvergence_3") == "never")
        wall = [num(s.get("wall_s")) for s in S]
        lpf = sum(int(s.get("lp_failures", 0)) for s in S)
        recs = fmt(rec, max, 0) if any("reconvergence_3" in s for s in S) else "n/a"
        if never:
            recs += f", {never} never"
        rows.append(f"| {run.name} | {method} | {eps} | {len(S)} | {fmt(succ, min)} | "
                    f"{fmt(ratio, max)} | {recs} | {fmt(wall, max, 2)} | {lpf} |")
        med = lambda xs: statistics.median([x for x in xs if x is not None]) \
            if any(x is not None for x in xs) else None
        stats[(run.name, method)] = dict(
            eps=int(eps) if eps.isdigit() else None, succ=med(succ), ratio=med(ratio),
            wall=max((w for w in wall if w is not None), default=None),
            rec=med(rec) if any("reconvergence_3" in s for s in S) else None,
            never=never, seeds=len(S))

def verdicts():
    out = ["| target | run | median | met |", "|---|---|---|---|"]
    def row(target, run, ok, what, *need):
        # a target whose figures no seed has is "no data", not met or missed
        if any(x is None for x in need):
            ok = None
        met = "no data" if ok is None else "yes" if ok else "NO"
        out.append(f"| {target} | {run} | {what} | {met} |")
    def get(run):
        return stats.get((run, "improved"))
    for exp in ("exp1-baseline", "exp2-foi", "exp3-fov", "exp4-fov-foi2", "exp5-fov-foi3",
                "exp10-two-heldout"):
        for eps, smin, rmax in ((500, 0.95, 1.3), (2000, 0.99, 1.15)):
            st = get(f"{exp}-{eps}")
            if not st:
                continue
            ok = st["succ"] is not None and st["succ"] >= smin and st["ratio"] is not None \
                and st["ratio"] <= rmax
            row(f"2 drones, {eps} episodes: success >= {smin}, <= {rmax} x optimal",
                f"{exp}-{eps}", ok, f"{f(st['succ'])} at {f(st['ratio'])}", st["succ"])
        st = get(f"{exp}-2000")
        if st and (st["rec"] is not None or st["never"]):
            ok = st["rec"] is not None and st["rec"] <= 50 and st["never"] == 0
            row("back under 3 x optimal within 50 episodes of the change", f"{exp}-2000", ok,
                f"{f(st['rec'], 0)} episodes" + (f", {st['never']} never" if st["never"] else ""))
    for exp in ("exp6-three-drones", "exp8-three-heldout"):
        st = get(exp)
        if st:
            ok = st["eps"] is not None and st["eps"] >= 2000 and st["succ"] is not None \
                and st["succ"] >= 0.95 and st["ratio"] is not None and st["ratio"] <= 1.5
            row("3 drones, 2,000 episodes: success >= 0.95, <= 1.5 x optimal", exp, ok,
                f"{f(st['succ'])} at {f(st['ratio'])}", st["succ"])
            row("3 drones: a run under 30 s with the oracle (slowest seed)", exp,
                st["wall"] is not None and st["wall"] < 30, f"{f(st['wall'], 1)} s", st["wall"])
    for exp in ("exp7-four-drones", "exp9-four-heldout"):
        st = get(exp)
        if st:
            row(f"4 drones, 5,000 episodes: success >= 0.9 (run: {st['eps']})", exp,
                st["eps"] is not None and st["eps"] >= 5000 and st["succ"] is not None
                and st["succ"] >= 0.9, f(st["succ"]), st["succ"])
            row("4 drones: a run under 60 s (slowest seed)", exp,
                st["wall"] is not None and st["wall"] < 60, f"{f(st['wall'], 1)} s", st["wall"])
    st = bench.get("step_us_n4")
    row("4 drones: one env step <= 20 us (covbench ce step_us_n4)",
        "exp7-four-drones", st is not None and statistics.median(st) <= 20,
        f"{statistics.median(st):.2f} us ({len(st)} runs)" if st else "-", st)
    return out

# covbench ce's figures (name -> the values of its runs)
bench = {}
bf = out / "covbench-ce.txt"
if bf.is_file():
    for line in bf.read_text().splitlines():
        k, _, v = line.partition(": ")
        if not k.startswith(("decision_us_", "step_us_")):
            continue  # (decision_us alone is the paper's method's)
        try:
            x = float(v)
        except ValueError:
            continue  # not a figure
        bench.setdefault(k, []).append(x)
steps = ["| figure | median | runs |", "|---|---|---|"] + [
    f"| `{k}` | {statistics.median(v):.3f} us | {', '.join(f'{x:.3f}' for x in v)} |"
    for k, v in sorted(bench.items())]

text = f"""# method = paper beside method = improved

Generated by `{cmd}` from the runs' `summary.txt` (covtrain, one process).
Each cell: the median over the seeds, the worst seed in brackets (lowest
success, highest ratio, slowest re-convergence or run). Greedy success and
ratio: the final greedy evaluation (50 fixed starts, at most 100 steps;
ratio = mean steps / optimal of the successful starts; for 4 drones the
"optimal" was an admissible lower bound when these runs were made; the
exact optimum of today's search per start is the same on all but 4 of the
100,000 training starts of experiments 7 and 9, one step more there, and on
every evaluation start). reconv_3: episodes after the change
until the rolling median of steps / optimal stays under 3 (failed episodes
count as infinitely long). wall_s includes the oracle: for 3 drones the
first seed of a run folder computed its table (about 7 s then, 0.05 s
now) and kept it there (`oracle-<digest>.dist`), the other seeds read it.

| run | method | episodes | seeds | greedy success | steps / optimal | reconv_3 | wall_s | lp_failures |
|---|---|---|---|---|---|---|---|---|
""" + "\n".join(rows) + """

## Ablations: each choice of method = improved, measured

The defaults (`[improved]` alpha 0.5, epsilon_min 0.05,
epsilon_decay_episodes 100, lambda 0, q_init 0, step_cost 0.01, share 1,
avoid_stay 1, view 1) against one change at a time. share = 0 gives every
drone and every pair tables of their own (the layout before sharing);
avoid_stay = 0 lets a greedy decision stand still; step_cost = 0 drops the
cost per step; view = 0 drops the map of the field and its gap term. The
features: Q is a factored value of the joint AFTERSTATE (own cell after the
own action, the pair's offset and the pair's joint cells after both
actions) plus, with view, a learned value of the afterstate's GAP: the
cells of the drones' map of the field (built from the camera images every
state carries) that no footprint covers, plus twice the cells two
footprints share; 0 exactly when the footprints would cover the mapped
field without overlap, one value per gap 0 .. 6 and one for 7 or more. The
gap tells the drones where goals are before they have visited them: the
many goal placements of the 45-degree world of experiments 3-5 (starts a
median 2 steps from one), which without it are learned one visit at a time
(exp1-fov45:view=0: 1.46 x optimal after 500 episodes, 1.36 after 2,000).
Measured while choosing the number of gap values (10 seeds, covtrain): 16
values gave the 2-drone runs 1.12-1.17 x optimal after 500 episodes but let
Q-learning diverge on 5 of 10 seeds of experiment 6 (theta past 1e12 within
10 episodes of the first success); 2 or 4 values were stable but weaker
(experiment 5 after 500 episodes: 1.36 and 1.29); a gap term fixed rather
than learned (-0.003 or -0.01 per cell) 1.27-1.34; 8 values are stable on
every seed of every experiment here. The earlier features (own cell per own
action, offset per pair of actions, the pair's FSR) are in the table of
commit 7b15c3f (`git show 7b15c3f:docs/results-improved.md`: exp1 500
episodes 0.96 at 1.73 x optimal, 2,000 episodes 0.99 at 1.59). A
least-squares fit of those earlier features to the exact Q* solved 100 % of
the evaluation starts at 1.04 x optimal, but Q-learning with them stayed at
1.5-1.9 whatever alpha, epsilon, optimism or replay (measured during the
change): the TD fixed point, not the features' reach, was the limit.
"exp1-fov45" is experiment 1's world at 45 degrees from the start (the
world experiments 3-5 change to), to separate learning the new world from
re-learning after the change.

| variant | episodes | seeds | greedy success | steps / optimal | wall_s |
|---|---|---|---|---|---|
""" + "\n".join(abl) + """

## The step cost

`covbench ce`, run three times before the trainings (`covbench-ce.txt` in
the runs folder): the greedy decision (`decision_us_*`) and one whole
training env step as covtrain runs it (`step_us_*`: observation, decision,
world step, TD errors; an episode's end and the next start left out), for
2 drones (experiment 1, after 500 episodes), 3 (`_n3`, experiment 6, after
300), 4 (`_n4`, experiment 7 after 3,000 episodes, epsilon at its floor;
`_n4_explore` after 20). Microseconds on this machine, which other jobs
share.

""" + "\n".join(steps) + """

## The issue's targets

Computed from the medians of the rows above (method = improved):

""" + "\n".join(verdicts()) + """
"""
pathlib.Path(md).write_text(text)
print(f"improved: wrote {md}")
EOF
