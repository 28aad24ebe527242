#!/bin/sh
# The swarm target's vectors: port/vectors/swarm8.h, replayed by covswarm-m7
# (port/fw/fw_swarm.c) in the preset cortex-m7-swarm. covswarmvec
# (port/host/covswarmvec.c) writes them from a real training run of
# port/vectors/swarm8.ini (8 drones, 32 x 32 x 4, method = improved, global
# reward): TRAIN episodes, then ARRIVALS states as they arrive at drone 0.
# It must be a host build at the preset's maxima, which set theta's layout
# (COV_IMP_PCELL_MAX, COV_IMP_LEVELS, COV_REL_MAX): this script configures
# one with the cache variables of the preset (CMakePresets.json, read with
# python3), but the host's graph pool (COV_GRAPH_POOL=131072, 4 MB): the
# vectors hold the exact decisions of a team trained on a host, and the
# target, with its pool of 4,096 entries, must make the same ones (a window
# decision that does not fit its pool takes joint action 0 and fails the
# test).
#
#   port/vectors/regenerate-swarm.sh BUILD_DIR [CMAKE_ARGS ...]
#       configures BUILD_DIR (a host build, Release, the preset's COV_*
#       variables, then CMAKE_ARGS, e.g. -DCOV_LCM_PREFIX=...), builds
#       covswarmvec there and rewrites port/vectors/swarm8.h
#   port/vectors/regenerate-swarm.sh --check BUILD_DIR [CMAKE_ARGS ...]
#       the same into BUILD_DIR/swarm8.h; fails if the committed header
#       differs
# The generator also prints the graph pool's peak over the run, and the
# decisions that did not fit the pool (docs/porting.md, "A big team").
set -eu
HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
TRAIN=2000
ARRIVALS=200
CHECK=0
if [ "${1:-}" = "--check" ]; then
    CHECK=1
    shift
fi
[ $# -ge 1 ] || { echo "usage: $0 [--check] BUILD_DIR [CMAKE_ARGS ...]" >&2; exit 2; }
BUILD="$1"
shift
VARS="$(python3 - "$ROOT/CMakePresets.json" <<'PY'
import json, sys
presets = {p["name"]: p for p in json.load(open(sys.argv[1]))["configurePresets"]}
def cache(name):
    p = presets[name]
    v = {}
    parents = p.get("inherits", [])
    for parent in [parents] if isinstance(parents, str) else parents:
        v.update(cache(parent))
    v.update(p.get("cacheVariables", {}))
    return v
for k, val in sorted(cache("cortex-m7-swarm").items()):
    if k.startswith("COV_") and k != "COV_CORE_ONLY":
        print("-D%s=%s" % (k, val))
PY
)"
# shellcheck disable=SC2086  # one -D argument per line, no spaces in them
cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release $VARS -DCOV_GRAPH_POOL=131072 "$@" \
    >/dev/null
cmake --build "$BUILD" --target covswarmvec
if [ "$CHECK" -eq 1 ]; then
    OUT="$BUILD/swarm8.h"
else
    OUT="$HERE/swarm8.h"
fi
(cd "$ROOT" && "$BUILD/bin/covswarmvec" port/vectors/swarm8.ini --train "$TRAIN" \
    --arrivals "$ARRIVALS" --out "$OUT.tmp")
mv "$OUT.tmp" "$OUT"
if [ "$CHECK" -eq 1 ]; then
    if cmp -s "$OUT" "$HERE/swarm8.h"; then
        echo "port/vectors/swarm8.h: current"
    else
        echo "port/vectors/swarm8.h: DIFFERS from what the code generates now ($OUT):" \
             "if intended, run port/vectors/regenerate-swarm.sh BUILD_DIR and rerun the" \
             "target tests (preset cortex-m7-swarm)" >&2
        exit 1
    fi
else
    echo "wrote $OUT"
fi
