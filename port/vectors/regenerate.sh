#!/bin/sh
# The agent-core test vectors replayed by the target firmware (port/fw/),
# written by covvectors (port/host/covvectors.c) from real training runs:
#   exp1_baseline.h  experiment 1 as configured (global reward, Eq. 1):
#                    200 steps from step 19000 of its 500 episodes
#   exp1_shaped.h    experiment 1 with learning.reward=shaped (shaping 0.05), whose payoffs
#                    differ per drone so the LP path runs: 200 steps from
#                    step 12000
# Each generation also runs the real trainer (cov_train) for the same
# episodes and requires it to end in the generator's exact state.
# A host built with COV_LP_FLOAT=ON decides with the single-precision LP
# (covvectors --lp says which): its vectors live in port/vectors/lp-float/,
# replayed by the target builds with COV_LP_FLOAT=ON (preset cortex-m4-lpf).
#
#   port/vectors/regenerate.sh BUILD_DIR
#       rewrites port/vectors/NAME.h (port/vectors/lp-float/NAME.h) with
#       BUILD_DIR/bin/covvectors (a host build with port/host added, e.g. the
#       release preset's build/)
#   port/vectors/regenerate.sh --check COVVECTORS OUTDIR
#       regenerates into OUTDIR and fails if a committed header differs (the
#       host test port_vectors_current)
set -eu
HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
CFG="$ROOT/experiments/exp1-baseline.ini"

if [ "${1:-}" = "--check" ]; then
    [ $# -eq 3 ] || { echo "usage: $0 --check COVVECTORS OUTDIR" >&2; exit 2; }
    GEN="$2"
    OUT="$3"
    CHECK=1
else
    [ $# -eq 1 ] || { echo "usage: $0 BUILD_DIR | --check COVVECTORS OUTDIR" >&2; exit 2; }
    GEN="$1/bin/covvectors"
    OUT="$HERE"
    CHECK=0
fi
[ -x "$GEN" ] || { echo "$0: $GEN: not an executable (build the covvectors target)" >&2; exit 2; }
LP="$("$GEN" --lp)"
case "$LP" in
    double) REF="$HERE" ;;
    single) REF="$HERE/lp-float" ;;
    *) echo "$0: $GEN --lp: unexpected answer '$LP'" >&2; exit 2 ;;
esac
[ "$CHECK" -eq 1 ] || OUT="$REF"
mkdir -p "$OUT"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT INT TERM

# name, skip, steps, overrides: one line per header
gen() {
    name="$1"; skip="$2"; steps="$3"; shift 3
    "$GEN" "$CFG" --name "$name" --skip "$skip" --steps "$steps" "$@" \
        --check-trainer "$TMP/$name" --out "$OUT/$name.h.tmp"
    mv "$OUT/$name.h.tmp" "$OUT/$name.h"
}
gen exp1_baseline 19000 200
gen exp1_shaped 12000 200 --set learning.reward=shaped --set learning.shaping=0.05

if [ "$CHECK" -eq 1 ]; then
    status=0
    for h in exp1_baseline exp1_shaped; do
        rel="port/vectors/${REF#"$HERE"}"
        rel="${rel%/}/$h.h"
        rel="$(echo "$rel" | sed 's#//*#/#g')"
        if cmp -s "$OUT/$h.h" "$REF/$h.h"; then
            echo "$rel: current ($LP LP)"
        else
            echo "$rel: DIFFERS from what the code generates now ($OUT/$h.h):" \
                 "the agent core, the simulator, the trainer or experiment 1 changed;" \
                 "if intended, run port/vectors/regenerate.sh BUILD_DIR and rerun the target tests" >&2
            status=1
        fi
    done
    exit $status
fi
echo "wrote $OUT/exp1_baseline.h $OUT/exp1_shaped.h ($LP LP)"
