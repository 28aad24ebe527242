"""Which runs may be aggregated as seeds of one experiment.

Two runs are seeds of the same experiment when their resolved configuration
(the COV_RUN message's INI text, every key after every override) is the
same except for [experiment] seed, when they saw the same worlds (each
phase's field cells, camera half-angle and footprints: the field's path is
not compared, only its cells) and when both are trained from scratch (a run
resumed from a checkpoint, or greedy episodes of covtrain --eval, is its own
kind). Anything else is a different configuration.

A configuration is named by its experiment and its overrides, the seed
left out: "exp1-baseline" for the plain experiment,
"exp1-baseline [learning.alpha=0.2]" for a run made with
--set learning.alpha=0.2, so that such a run never reports itself as the
plain experiment.
"""

import hashlib

from .errors import BadInput

SEED_KEYS = ("experiment.seed",)
PATH_KEYS = {("world", "field"), ("change", "field")}


def _override_key(o):
    return o.split("=", 1)[0].strip()


def overrides(info):
    """The run's overrides, the seed left out, in the order given."""
    return [o for o in info.overrides if _override_key(o) not in SEED_KEYS]


def key(info):
    """A hashable key equal for runs that are seeds of one configuration."""
    cp = info.config
    items = []
    for sec in cp.sections():
        for k, v in cp.items(sec):
            if f"{sec}.{k}" in SEED_KEYS or (sec, k) in PATH_KEYS:
                continue
            items.append((sec, k, v))
    h = hashlib.sha256()
    for p in info.phases:
        h.update(p.name.encode() + b"\0" + repr(p.fov_deg).encode() + b"\0"
                 + repr(p.half).encode() + b"\0" + p.foi.astype("u1").tobytes() + b"\0")
    resumed = info.kind != "train" or bool(info.checkpoint) or info.first_episode != 0
    return (tuple(sorted(items)), h.hexdigest(), info.kind, resumed)


def label(info):
    """The configuration's name: the experiment and its overrides."""
    ov = overrides(info)
    s = info.name + (f" [{' '.join(ov)}]" if ov else "")
    if info.kind != "train":
        s += f" ({info.kind} of {info.checkpoint or 'a checkpoint'})"
    elif info.checkpoint or info.first_episode != 0:
        s += f" (resumed at episode {info.first_episode})"
    return s


def differences(a, b):
    """The keys in which two runs' configurations differ, for a message."""
    out = []
    ka, kb = dict(((s, k), v) for s, k, v in key(a)[0]), dict(((s, k), v) for s, k, v in key(b)[0])
    for sk in sorted(set(ka) | set(kb)):
        if ka.get(sk) != kb.get(sk):
            out.append(f"{sk[0]}.{sk[1]} {ka.get(sk, '(none)')} vs {kb.get(sk, '(none)')}")
    if key(a)[1] != key(b)[1] and not out:
        out.append("the fields of interest")
    if key(a)[2:] != key(b)[2:]:
        out.append(f"{label(a)} vs {label(b)}")
    return out


def split(runs):
    """[(label, [runs])] grouped by configuration, in the order first seen;
    labels made unique (a suffix #2, #3 ...) when two configurations share a name."""
    groups = {}
    for r in runs:
        groups.setdefault(key(r.info), []).append(r)
    out, seen = [], {}
    for rs in groups.values():
        name = label(rs[0].info)
        seen[name] = seen.get(name, 0) + 1
        if seen[name] > 1:
            name = f"{name} #{seen[name]}"
        out.append((name, rs))
    return out


def one_configuration(where, runs, mixed=False, prog="covtools"):
    """(label, runs) when every run has one configuration. Else BadInput
    naming the configurations found, unless mixed: then the runs are kept
    together and the label says they are mixed."""
    parts = split(runs)
    if len(parts) == 1:
        return parts[0]
    if mixed:
        names = "; ".join(f"{n} ({len(rs)} runs)" for n, rs in parts)
        return f"mixed: {names}", runs
    a, b = parts[0][1][0], parts[1][1][0]
    diff = ", ".join(differences(a.info, b.info)[:3])
    desc = "; ".join(f"{n}: {len(rs)} run(s), e.g. {rs[0].path}" for n, rs in parts)
    raise BadInput(f"{where}: runs of {len(parts)} different configurations, not seeds of one "
                   f"experiment ({desc}; they differ in {diff}): give one configuration per "
                   f"folder, or --mixed to aggregate them anyway")
