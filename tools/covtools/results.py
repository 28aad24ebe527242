"""Writes docs/results.md from a folder of reproduction runs.

  python -m covtools.results RUNS_DIR -o docs/results.md --figures docs/figures
         [--times T0,T1,T2,T3] [--command CMD]

Called by experiments/reproduce.sh after it trained RUNS_DIR/EXP/seed-NN and
drew the figures; every number written comes from the logs of those runs
alone: their episodes and evaluations, and the COV_RUN message each log
starts with (the configuration, the fields and footprints of each phase, the
seed, the programs' version and git commit). No experiment file, field CSV,
summary.txt or git is read. The wording that compares with the paper follows
the numbers (thresholds below), so a rerun that comes out differently says
so.
"""

import datetime
import math
import os
import platform
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from . import mdtable, metrics, report, runinfo, safeio
from .errors import ArgParser, BadInput, cli

PROG = "covtools.results"
THRESHOLDS = [3.0, 5.0]
AT = [250, 500]
WINDOWS = [(0, 50), (50, 100), (100, 150), (200, 250), (250, 300), (300, 350), (450, 500)]
SPIKE = 1.3          # median length after / before the change above this: a spike
QUICK = 75           # re-convergence (T = 5) within this many episodes: "about 50"
SETTLE, SETTLE_WINDOW = 2.0, 10  # raw-length settling (see extras)
STANDS_OUT = 0.25    # a spike stands out on a linear axis: >= this x the early peak


def parse(argv):
    ap = ArgParser(prog=PROG, description="Writes docs/results.md from reproduction runs.")
    ap.add_argument("runs", metavar="RUNS_DIR")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--figures", default="docs/figures")
    ap.add_argument("--times", default=None, metavar="T0,T1,T2,T3",
                    help="epoch seconds: start, training start, training end, figures end")
    ap.add_argument("--command", default="bash experiments/reproduce.sh")
    ap.add_argument("--force", action="store_true",
                    help="replace an existing output file (never a log or a checkpoint)")
    return ap.parse_args(argv)


def build_of(all_runs):
    """'version V at commit C' of the programs that wrote the logs, from their
    COV_RUN messages (every distinct one, should they differ)."""
    seen = sorted({(r.info.version, r.info.commit) for rs in all_runs.values() for r in rs})
    return "; ".join(f"{v} at commit `{c[:12]}`" for v, c in seen)


def med(values):
    v = [x for x in values if x is not None and not (isinstance(x, float) and math.isnan(x))]
    return metrics.median([float(x) for x in v]) if v else None


def n0(x):
    if x is None:
        return "never"
    return f"{x:.0f}" if float(x).is_integer() else f"{x:.1f}"


def f2(x, d=2):
    return "-" if x is None else f"{x:.{d}f}"


def extras(name, runs):
    """Numbers of one experiment beyond covreport's, from its logs."""
    n = max(r.n for r in runs)
    m = np.full((len(runs), n), np.nan)
    for i, r in enumerate(runs):
        m[i, :r.n] = r.steps
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        curve = np.nanmedian(m, axis=0)
    change = runs[0].change
    out = {"curve": curve, "change": change}
    opt = {0: [], 1: []}
    for r in runs:
        for e, msg in r.episodes.items():
            if msg.optimal_steps >= 0:
                opt[msg.phase].append(msg.optimal_steps)
    out["opt"] = {p: med(v) for p, v in opt.items() if v}
    out["opt_iqr"] = {p: tuple(float(q) for q in np.percentile(v, [25, 75]))
                      for p, v in opt.items() if v}
    out["early_peak"] = float(np.nanmax(curve[:50]))
    # raw length, as one reads the paper's plots: the first episode from which the
    # 10-episode rolling median of the median curve stays within SETTLE x the
    # level of the phase's last 50 episodes
    hi0 = change if change is not None else n
    lvl0 = float(np.nanmedian(curve[max(0, hi0 - 50):hi0]))
    out["level0"] = lvl0
    out["settle0"] = metrics.convergence(curve, 0, hi0, SETTLE * lvl0, SETTLE_WINDOW)
    if change is not None:
        lvl1 = float(np.nanmedian(curve[max(change, n - 50):n]))
        out["level1"] = lvl1
        s1 = metrics.convergence(curve, change, n, SETTLE * lvl1, SETTLE_WINDOW)
        out["settle1"] = None if s1 is None else s1 - change
    first = runs[0].episodes[min(runs[0].episodes)]
    out["fov0"], out["foi0"] = first.fov_deg, first.foi_name
    out["fov1"] = out["foi1"] = None
    if change is None or change + 50 > n:
        return out
    out["peak_before"] = float(np.nanmax(curve[change - 50:change]))
    k = int(np.nanargmax(curve[change:change + 50]))
    out["peak_after"], out["peak_after_ep"] = float(curve[change + k]), change + k
    m1 = runs[0].episodes[change]
    out["fov1"], out["foi1"] = m1.fov_deg, m1.foi_name
    # is the state the drones had learned to reach still a success after the
    # change? (each run's phase-1 field and footprints, from its COV_RUN)
    still, total = 0, 0
    for r in runs:
        ok = [e for e in range(change) if e in r.episodes and r.success[e]]
        if not ok:
            continue
        msg = r.episodes[ok[-1]]
        ph1 = r.info.phases[1]
        if ph1.random:
            continue  # every episode its own field: no one field to test the state on
        drones = list(zip(msg.final_x, msg.final_y, msg.final_z))
        _, cov, ovl = runinfo.look(ph1.foi, drones, ph1.half)
        total += 1
        still += int(cov == ph1.foi_cells and ovl == 0)
    out["still_success"] = (still, total)
    return out


def describe_change(info):
    """The change of a run, from its COV_RUN message."""
    if info.change is None:
        return "none (static)"
    p0, p1 = info.phases
    parts = []
    if p0.name != p1.name or not np.array_equal(p0.foi, p1.foi):
        parts.append(f"FOI {p0.name} -> {p1.name}")
    if p0.fov_deg != p1.fov_deg:
        parts.append(f"FOV {p0.fov_deg:g} -> {p1.fov_deg:g} deg")
    return f"at episode {info.change}: " + ", ".join(parts)


PAPER = {
    "exp1-baseline": "Converges like Pham et al.: long episodes at first, then after "
                     "approximately 100 episodes the environment is solved in a very low "
                     "number of steps (Figure 3).",
    "exp2-foi": "Same pattern for the first 249 episodes (converged after around 100); at "
                "episode 250 a small spike in episode length, then after approximately 50 "
                "more episodes converged again (Figure 4).",
    "exp3-fov": "Widening the FOV to 45 deg does not appear to affect convergence: no spike "
                "at episode 250 (Figure 5).",
    "exp4-fov-foi2": "FOV 45 deg and alternate FOI 1: no discernible change in episode length "
                     "at episode 250 (Figure 6).",
    "exp5-fov-foi3": "FOV 45 deg and alternate FOI 2: the largest effect, a very large spike at "
                     "episode 250, then after approximately 50 additional episodes solved in few "
                     "steps again (Figure 7).",
}


def conv_phrase(c, t, word, unit=""):
    """'<= T from episode M (worst W, k/n seeds)', or the never case."""
    worst = f"worst {n0(c['worst'])}, " if c["median"] is not None else ""
    if c["median"] is None:
        return f"<= {t}: not the median seed ({c['converged']}/{c['of']} seeds get there)"
    return f"<= {t} {word} {n0(c['median'])}{unit} ({worst}{c['converged']}/{c['of']} seeds)"


def ours(name, agg, ex, first):
    w = agg["windows"]
    c5, c3 = agg["conv"]["5.0"], agg["conv"]["3.0"]
    strict = f"steps/optimal {conv_phrase(c5, 5, 'from episode')}, {conv_phrase(c3, 3, 'from')}"
    if ex["change"] is None:
        return (f"Median length {n0(w['0-50']['median_steps'])} steps in episodes 0-49, "
                f"{n0(w['50-100']['median_steps'])} in 50-99, "
                f"{n0(w['100-150']['median_steps'])} in 100-149, "
                f"{n0(w['200-250']['median_steps'])} in 200-249, "
                f"{n0(w['450-500']['median_steps'])} in 450-499 "
                f"({f2(w['450-500']['median_ratio'])} x optimal). The median curve settles "
                f"at episode {n0(ex['settle0'])}. Strict: {strict}.")
    r5, r3 = agg["reconv"]["5.0"], agg["reconv"]["3.0"]
    factor = w["250-300"]["median_steps"] / w["200-250"]["median_steps"]
    s = (f"Up to episode {ex['change'] - 1}: the same runs as {first}; strict before the "
         f"change: {strict}. ")
    s += (f"At the change the median curve jumps to {n0(ex['peak_after'])} steps (episode "
          f"{ex['peak_after_ep']}; at most {n0(ex['peak_before'])} in the 50 episodes before, "
          f"{n0(ex['early_peak'])} in the first 50). Median length "
          f"{n0(w['250-300']['median_steps'])} steps in 250-299 against "
          f"{n0(w['200-250']['median_steps'])} in 200-249 (x{factor:.1f}; steps/optimal "
          f"{f2(w['200-250']['median_ratio'])} -> {f2(w['250-300']['median_ratio'])}), "
          f"{n0(w['300-350']['median_steps'])} in 300-349. The median curve settles again "
          f"{n0(ex['settle1'])} episodes after the change. Strict re-convergence: "
          f"{conv_phrase(r5, 5, 'after', ' episodes')}, {conv_phrase(r3, 3, 'after')}.")
    return s


def verdict(name, agg, ex, ref):
    """A few words on agreement with the paper's claim, from the numbers."""
    if ex["change"] is None:
        s = ex["settle0"]
        return ("agrees" if s is not None and s <= 150 else
                f"differs: settles only at episode {n0(s)}")
    spike = ex["peak_after"] >= 2 * ex["peak_before"]
    stands_out = ex["peak_after"] >= STANDS_OUT * ex["early_peak"]
    quick = ex["settle1"] is not None and ex["settle1"] <= QUICK
    if name in ("exp3-fov", "exp4-fov-foi2"):
        if not spike:
            return "agrees"
        if stands_out:
            return "differs: a clear spike"
        return (f"differs: a spike (peak {n0(ex['peak_after'])} steps"
                + (f", experiment 2: {n0(ref['peak_after'])}" if ref else "")
                + "), small on a linear axis")
    if name == "exp5-fov-foi3":
        if spike and stands_out:
            return "agrees" if quick else f"spike agrees; settles after {n0(ex['settle1'])}"
        return "differs: no large spike"
    if name == "exp2-foi":
        if spike and quick:
            return "agrees"
        return "differs: " + ("no spike" if not spike else
                              f"settles after {n0(ex['settle1'])} episodes")
    return "-"


def build_text(a, res, ex, all_runs, times):
    names = list(res)
    infos = {n: all_runs[n][0].info for n in names}
    info0 = infos[names[0]]
    seeds = res[names[0]]["aggregate"]["seeds"]
    now = time.time()
    L = []
    add = L.append
    add("# Reproduction of the paper's experiments")
    add("")
    add(f"Generated by `{a.command}` on "
        f"{datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')} "
        "(do not edit by hand: rerun the command). The paper is Czyzycki, *An Analysis of "
        "Robustness for Multi-Agent Reinforcement Learning in UAV Field Coverage*; its "
        "experiments are in section 4.3, its results in section 5.")
    add("")
    add("## How it was run")
    add("")
    add("```")
    add(a.command)
    add("```")
    add("")
    nruns = sum(len(v) for v in all_runs.values())
    sd = [s["seed"] for s in res[names[0]]["seeds"]]
    add(f"- {len(names)} experiments x {seeds} seeds "
        f"({', '.join(str(x) for x in sd[:3])}, ... {sd[-1]}), one `covtrain "
        f"experiments/EXP.ini --out {a.runs}/EXP/seed-NN --seed N` each, run by `covsweep` "
        f"(tools/covtools/sweep.py) over the machine's cores.")
    if times:
        t0, t1, t2, t3 = times
        add(f"- Wall time: training {t2 - t1:.1f} s for the {nruns} runs "
            f"({(t2 - t1) / nruns:.3f} s per run on average); figures {t3 - t2:.1f} s; the "
            f"whole command {now - t0:.1f} s up to writing this file, on a "
            f"{os.cpu_count()}-core machine.")
    add(f"- covtrain {build_of(all_runs)}, as the logs' COV_RUN messages record it (the "
        "commit the build was configured at; uncommitted changes are not recorded); "
        f"Python {platform.python_version()}, the tools in `tools/` (covplot, covshow, "
        "covreport).")
    cp0 = info0.config
    add(f"- Settings (section 4.3, the configuration as the logs' COV_RUN messages record "
        f"it): grid {cp0.get('world', 'size_x')}x{cp0.get('world', 'size_y')}x"
        f"{cp0.get('world', 'size_z')}, {cp0.get('world', 'drones')} drones, "
        f"FOV {cp0.get('world', 'fov_deg')} deg, gamma {cp0.get('learning', 'gamma')}, alpha "
        f"{cp0.get('learning', 'alpha')}, epsilon {cp0.get('learning', 'epsilon_max')} -> "
        f"{cp0.get('learning', 'epsilon_min')} with lambda "
        f"{cp0.get('learning', 'epsilon_decay')} steps, at most "
        f"{cp0.get('world', 'max_steps')} steps per episode, "
        f"{cp0.get('experiment', 'episodes')} episodes, reward "
        f"{cp0.get('learning', 'reward')} (Eq. 1). Greedy evaluation every "
        f"{cp0.get('evaluation', 'every')} episodes from {cp0.get('evaluation', 'starts')} "
        f"fixed starts, {cp0.get('evaluation', 'max_steps')} steps each.")
    add("")
    add(mdtable.table(["experiment", "change"], [[n, describe_change(infos[n])] for n in names]))
    add("")
    add("With the same seed, the five experiments are identical up to the change (same starts, "
        "same exploration), so their phase-0 columns below are the same numbers.")
    add("")
    add("## Convergence table")
    add("")
    add(f"`covreport {a.runs} --details --windows "
        f"{','.join(f'{lo}-{hi}' for lo, hi in WINDOWS)}` (a per-seed table is in "
        f"`{a.runs}/report.md`):")
    add("")
    add(report.markdown(res, THRESHOLDS, AT, True, False, WINDOWS).rstrip())
    add("")
    add("Convergence is measured on steps/optimal, where optimal is the exact minimum number "
        "of joint steps from the episode's start state; convergence columns for experiment 1 "
        "span all 500 episodes, for the others the 250 before the change.")
    add("")
    add("## Side by side with the paper (section 5)")
    add("")
    ref = ex.get("exp2-foi")
    add(mdtable.table(["experiment", "the paper", "this reproduction (medians over seeds)",
                       "verdict"],
                      [[n, PAPER.get(n, "-"), ours(n, res[n]["aggregate"], ex[n], names[0]),
                        verdict(n, res[n]["aggregate"], ex[n], ref)] for n in names]))
    add("")
    add(f"\"Settles\": the first episode from which the 10-episode rolling median of the "
        f"median curve (the line in the figures) stays within {SETTLE:g} x its level in the "
        "phase's last 50 episodes, a reading of raw length like the paper's. \"Strict\": "
        "covreport's convergence on steps/optimal. The verdicts follow from the numbers: a "
        "spike is a peak after the change at least twice the highest of the 50 episodes "
        f"before; it stands out on a linear axis when it reaches {STANDS_OUT:g} x the peak "
        f"of the first 50 episodes; \"about 50 episodes\" is settling within {QUICK}.")
    add("")
    add("## Figures")
    add("")
    figrel = os.path.relpath(Path(a.figures).resolve(), Path(a.output).resolve().parent)
    for n in names:
        add(f"### {n}")
        add("")
        add(f"![{n}: episode length, median and interquartile band over seeds]"
            f"({figrel}/{n}.png)")
        add("")
        add(f"![{n}: the field before and after the change, seed 1]({figrel}/{n}-field.png)")
        add("")
    add("### All experiments")
    add("")
    add(f"![all experiments, linear scale]({figrel}/all-linear.png)")
    add("")
    add(f"![steps over optimal]({figrel}/all-ratio.png)")
    add("")
    add(f"![greedy success]({figrel}/all-greedy.png)")
    add("")
    add("Episode-length figures: median over the seeds per episode (line) and 25th-75th "
        "percentile (band), log scale; the dashed line is the change (in the figures of "
        "all experiments, where experiment 1 has none, a triangle marks it on each curve "
        "that changes). Field figures: "
        "`covshow --converged` on seed 1, one panel per phase, each the phase's successful "
        "episode with the lowest steps/optimal among its last 50; green = FOI, squares = the "
        "drones' camera footprints at the final state, red = overlap, dotted = FOI not seen.")
    add("")
    add(differences(names, res, ex, infos))
    return "\n".join(L) + "\n"


def differences(names, res, ex, infos):
    base = res[names[0]]["aggregate"]
    e0 = ex[names[0]]
    L = ["## Where we differ, and why", ""]
    info0 = infos[names[0]]
    lam = float(info0.setting("learning", "epsilon_decay"))
    env = {n: res[n]["aggregate"]["env_steps"] for n in names}
    late0 = base["late"]["phase0"]
    changed = [n for n in names if ex[n]["change"] is not None]
    eps250 = res[changed[0]]["aggregate"]["late"]["phase0"]["epsilon"] if changed else None
    eps_end = [res[n]["aggregate"]["late"].get("phase1", res[n]["aggregate"]["late"]["phase0"])
               ["epsilon"] for n in names]
    q25, q75 = e0["opt_iqr"][0]
    ev_starts, ev_steps = info0.eval_starts, info0.eval_max_steps
    c3x = res[changed[0]]["aggregate"]["conv"]["3.0"] if changed else None
    L.append(
        "1. **Our convergence criterion is stricter than reading a plot.** The paper judges "
        "convergence from a plot of raw episode length; covreport reports the episode from "
        f"which the {metrics.WINDOW}-episode rolling median of steps/optimal stays at or below "
        "3 (or 5). By "
        "raw length the reproduction agrees with the paper: the median episode is "
        f"{n0(base['windows']['0-50']['median_steps'])} steps long in episodes 0-49 and "
        f"{n0(base['windows']['100-150']['median_steps'])} in 100-149, and the median curve "
        f"settles at episode {n0(e0['settle0'])}. But the optimum is only "
        f"{n0(q25)}-{n0(q75)} steps (interquartile range over all episodes; median "
        f"{n0(e0['opt'].get(0))}), so a few extra steps double the ratio while hardly "
        "showing in a plot of raw length. Reaching 3 x optimal takes the median seed of "
        f"experiment 1 until episode {n0(base['conv']['3.0']['median'])} "
        f"({base['conv']['3.0']['converged']}/{base['conv']['3.0']['of']} seeds within "
        f"{e0['curve'].size} episodes)"
        + (f", and within the {ex[changed[0]]['change']} episodes before a change only "
           f"{c3x['converged']}/{c3x['of']} seeds get there" if c3x else "") + ".")
    if lam:
        e_k = [math.exp(-env[n] / lam) for n in names]
        L.append("")
        L.append(
            "2. **Epsilon stays high.** Eq. 5 decays epsilon with the number k of environment "
            f"steps and lambda = {lam:.0f}, but a whole run is only "
            f"{n0(min(env.values()))} to {n0(max(env.values()))} steps (median per experiment), "
            f"so e^(-k/lambda) only falls to {min(e_k):.2f}-{max(e_k):.2f}: epsilon is still "
            f"{f2(eps250, 3)} at episode 250 and {f2(min(eps_end), 3)}-{f2(max(eps_end), 3)} "
            "at the end (medians over seeds), i.e. about one joint action in "
            f"{1 / max(eps_end):.0f} to {1 / min(eps_end):.0f} is random until the last "
            "episode. That keeps training episodes above the optimum (experiment 1, last 50 "
            f"episodes: median {n0(late0['median_steps'])} steps, "
            f"{f2(late0['median_ratio'])} x optimal) even where the greedy policy is good. "
            "The paper uses the same schedule, so its late training episodes carry the same "
            "exploration; its linear plots do not resolve a few steps.")
    g = base["greedy"]
    L.append("")
    L.append(
        "3. **The greedy policy is not optimal everywhere.** Evaluated without exploration "
        f"(COV_EVAL: the same {ev_starts} fixed starts each time, epsilon 0, at most "
        f"{ev_steps} steps), "
        f"experiment 1 solves a median {f2(g['250']['success_rate'])} of the starts after "
        f"250 episodes and {f2(g['500']['success_rate'])} after 500, in "
        f"{f2(g['250']['mean_ratio'])} and {f2(g['500']['mean_ratio'])} x the optimum on "
        "those it solves. The FSR Q-function is linear in one-hot features of each drone's "
        "x, y and z separately (Eq. 2-4): Q(S, A) is a sum of per-coordinate terms, so it "
        "cannot express values that depend on a combination of coordinates (the right x "
        "only at the right y and z, or relative to the other drone). In general no theta gives "
        "the optimal action values in every state; TD learning settles on a compromise that is "
        "good from most starts and wrong from some. The paper reports episode length only, "
        "not a greedy evaluation.")
    fov = [n for n in changed if ex[n]["fov1"] is not None and ex[n]["fov1"] != ex[n]["fov0"]]
    if fov:
        f1 = ex[fov[0]]["fov1"]
        # the footprints the simulator used, from the run message
        h0, h1 = (p.half for p in infos[fov[0]].phases)
        hw = ", ".join(f"z={z}: {2 * h0[z] + 1}x{2 * h0[z] + 1} -> "
                       f"{2 * h1[z] + 1}x{2 * h1[z] + 1}" for z in range(1, len(h0)))
        still = "; ".join(
            f"{n}{'' if n in fov else ' (FOI moved only)'} "
            f"{ex[n]['still_success'][0]}/{ex[n]['still_success'][1]}"
            for n in changed if "still_success" in ex[n])
        opt = "; ".join(f"{n} {n0(ex[n]['opt'].get(0))} -> {n0(ex[n]['opt'].get(1))}"
                        for n in changed)
        peaks = "; ".join(f"{n} {n0(ex[n]['peak_after'])}" for n in changed)
        out = [n for n in changed if ex[n]["peak_after"] >= STANDS_OUT * ex[n]["early_peak"]]
        r3 = res["exp3-fov"]["aggregate"] if "exp3-fov" in res else None
        L.append("")
        L.append(
            f"4. **Widening the FOV is a real change here (experiments 3 and 4).** The paper "
            f"sees no effect of the {f1:g} deg FOV. In our simulator a camera sees a square "
            f"of half-width floor(z tan(FOV)) cells, which grows ({hw}), so the placement "
            "learned before the change now overlaps or covers the field differently. In how "
            "many seeds the last successful final state before the change is still a success "
            f"after it: {still}. The optimum shrinks too (median optimal steps before -> "
            f"after: {opt}), so steps/optimal jumps more than raw length does"
            + (f"; experiment 3 needs a median {n0(r3['reconv']['5.0']['median'])} episodes to "
               f"get back to 5 x optimal ({r3['reconv']['5.0']['converged']}/"
               f"{r3['reconv']['5.0']['of']} seeds)" if r3 else "")
            + ". In raw length, the median curve's peak right after the change is "
            f"{peaks} steps, against {n0(e0['early_peak'])} in the first episodes: on a "
            "linear axis like the paper's (the linear-scale figure above) "
            + (f"only {', '.join(out)} stands out" if out else "none stands out")
            + (f", the others ({', '.join(n for n in changed if n not in out)}) are thin "
               "blips" if len(out) < len(changed) else "")
            + ". So the paper's \"no discernible change\" for 3 and 4 is plausible as a "
            "reading of a linear plot, but the change is there on a log axis and in the "
            "table"
            + (", and here it is not smaller than experiment 2's"
               if "exp2-foi" in ex and all(ex[n]["peak_after"] >= ex["exp2-foi"]["peak_after"]
                                           for n in ("exp3-fov", "exp4-fov-foi2") if n in ex)
               else "") + ".")
    L.append("")
    L.append(
        "5. **Seeds.** The paper shows one run per experiment; we show the median and "
        f"interquartile range of {base['seeds']}. Medians hide the slow seeds: the worst-seed "
        "numbers show runs that never meet the strict criterion, and the per-seed table in "
        "the runs folder lists each one.")
    return "\n".join(L)


@cli(PROG)
def main(argv=None):
    a = parse(sys.argv[1:] if argv is None else argv)
    times = None
    if a.times:
        try:
            times = [float(x) for x in a.times.split(",")]
            assert len(times) == 4
        except (ValueError, AssertionError):
            raise BadInput(f"--times '{a.times}': expected four epoch times T0,T1,T2,T3") \
                from None
    safeio.check_target(a.output, a.force)
    all_runs = report.collect(a.runs)
    res = report.build(a.runs, THRESHOLDS, AT, WINDOWS, collected=all_runs)
    ex = {name: extras(name, runs) for name, runs in all_runs.items()}
    text = build_text(a, res, ex, all_runs, times)
    safeio.write_text(a.output, text, a.force)
    return 0


if __name__ == "__main__":
    sys.exit(main())
