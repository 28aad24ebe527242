#!/bin/sh
# A policy for fields never seen (method = improved, unseen): covtrain on
# random fields, then --eval --ckpt on field files it never saw (zero-shot:
# success and steps/optimal printed); a checkpoint trained on one field is
# still refused on another, and a random-field checkpoint does not resume
# on a field file; the map forgotten at every episode keeps resume exact
# (a run resumed from its checkpoint equals the run straight through);
# [improved] recent (the team's recent path in theta): zero-shot, refused
# under another W, resume exact.
#   zeroshot.sh BIN_DIR SOURCE_DIR
set -u
BIN=$1; SRC=$2
W=$(mktemp -d /tmp/covtest-zeroshot-XXXXXX)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
E1="$SRC/experiments/exp1-baseline.ini"
F="$SRC/experiments/fields"
BLIND="--method improved --set improved.cells=0 --set improved.relative=1 --set improved.unseen=1"

# train briefly on random fields
"$BIN/covtrain" "$E1" $BLIND --field random --episodes 300 --seed 3 --out "$W/r" \
  >"$W/out" 2>"$W/err" || { cat "$W/err"; fail "covtrain --field random"; }
grep -q "^field: random" "$W/r/summary.txt" || fail "summary does not say field: random"

# zero-shot on the paper's foi-0 and on foi-1: success and steps/optimal
for f in foi-0 foi-1; do
  "$BIN/covtrain" "$E1" $BLIND --field "$F/$f.csv" --eval 40 --ckpt "$W/r/theta.ckpt" \
    --out "$W/z-$f" >"$W/out" 2>"$W/err" || { cat "$W/err"; fail "zero-shot eval on $f"; }
  grep -q "^eval: .*after 300 training episodes, phase 0 ($f, 30 deg): 40 greedy episodes, success [0-9.]*%, mean steps/optimal of successes" \
    "$W/out" || { cat "$W/out"; fail "no zero-shot result on $f"; }
done
# the same evaluation twice: the same figures (the map of each greedy
# episode starts empty: nothing carries over from one to the next)
"$BIN/covtrain" "$E1" $BLIND --field "$F/foi-0.csv" --eval 40 --ckpt "$W/r/theta.ckpt" \
  --out "$W/z-again" >"$W/out2" 2>"$W/err" || { cat "$W/err"; fail "zero-shot eval again"; }
"$BIN/covtrain" "$E1" $BLIND --field "$F/foi-0.csv" --eval 40 --ckpt "$W/r/theta.ckpt" \
  --out "$W/z-foi-0" --force >"$W/out1" 2>"$W/err" || { cat "$W/err"; fail "zero-shot eval"; }
sed 's/z-again/X/' "$W/out2" >"$W/a"; sed 's/z-foi-0/X/' "$W/out1" >"$W/b"
cmp -s "$W/a" "$W/b" || { diff "$W/a" "$W/b"; fail "zero-shot evaluations differ"; }
# the issue's own command: no --out, printed only (the same figures), no file
mkdir "$W/here"
(cd "$W/here" && "$BIN/covtrain" "$E1" $BLIND --field "$F/foi-0.csv" --eval 40 \
  --ckpt "$W/r/theta.ckpt") >"$W/out3" 2>"$W/err" || { cat "$W/err"; fail "zero-shot eval without --out"; }
cmp -s "$W/out3" "$W/out1" || { diff "$W/out3" "$W/out1"; fail "the eval without --out printed other figures"; }
[ -z "$(ls -A "$W/here")" ] || { ls -la "$W/here"; fail "the eval without --out wrote files"; }
"$BIN/covtrain" "$E1" $BLIND --eval 40 >"$W/out" 2>"$W/err" && fail "--eval without --out or --ckpt accepted"
grep -q "needs --ckpt" "$W/err" || { cat "$W/err"; fail "no clear error for --eval without --out or --ckpt"; }

# the method's default representation (cells, no unseen) trained on random
# fields evaluates zero-shot too (its agent gets the workspace random
# fields need)
"$BIN/covtrain" "$E1" --method improved --field random --episodes 50 --out "$W/d" \
  >"$W/out" 2>"$W/err" || { cat "$W/err"; fail "covtrain --field random (defaults)"; }
"$BIN/covtrain" "$E1" --method improved --field "$F/foi-0.csv" --eval 10 --ckpt "$W/d/theta.ckpt" \
  --out "$W/zd" >"$W/out" 2>"$W/err" || { cat "$W/err"; fail "zero-shot eval (defaults)"; }
grep -q "^eval: .*(foi-0, 30 deg): 10 greedy episodes, success" "$W/out" ||
  { cat "$W/out"; fail "no zero-shot result (defaults)"; }

# refused: a checkpoint of one field on another (exit 2, one message)
"$BIN/covtrain" "$E1" $BLIND --episodes 20 --out "$W/f" >"$W/out" 2>"$W/err" ||
  { cat "$W/err"; fail "covtrain on foi-0"; }
"$BIN/covtrain" "$E1" $BLIND --field "$F/foi-1.csv" --eval 5 --ckpt "$W/f/theta.ckpt" \
  --out "$W/zf" >"$W/out" 2>"$W/err"
rc=$?
[ $rc -eq 2 ] || { cat "$W/err"; fail "a one-field checkpoint on another field exited $rc"; }
grep -q "trained on another field of interest (world.field)" "$W/err" ||
  { cat "$W/err"; fail "no reason for the refusal"; }
grep -q "only a checkpoint trained on random fields" "$W/err" ||
  { cat "$W/err"; fail "the refusal does not say what would be accepted"; }
# refused: resuming a random-field checkpoint on a field file
"$BIN/covtrain" "$E1" $BLIND --episodes 400 --resume "$W/r/theta.ckpt" --out "$W/rr" \
  >"$W/out" 2>"$W/err"
rc=$?
[ $rc -eq 2 ] || { cat "$W/err"; fail "resuming a random-field checkpoint on foi-0 exited $rc"; }
grep -q "field" "$W/err" || { cat "$W/err"; fail "the resume refusal names no field"; }

# resume exact across the forgetting: 300 straight = 150 + 150 resumed
"$BIN/covtrain" "$E1" $BLIND --field random --episodes 150 --seed 3 --out "$W/h" \
  >"$W/out" 2>"$W/err" || { cat "$W/err"; fail "covtrain 150"; }
"$BIN/covtrain" "$E1" $BLIND --field random --episodes 300 --seed 3 --resume "$W/h/theta.ckpt" \
  --out "$W/h" >"$W/out" 2>"$W/err" || { cat "$W/err"; fail "covtrain --resume"; }
cmp "$W/h/theta.ckpt" "$W/r/theta.ckpt" || fail "resumed random-field run differs from the straight one"
echo "zeroshot: ok"

# [improved] recent = 4: zero-shot figures, the same twice; a checkpoint of
# W = 4 refused under W = 0 (exit 2, the key named); resume exact
REC="$BLIND --set improved.recent=4"
"$BIN/covtrain" "$E1" $REC --field random --episodes 300 --seed 5 --out "$W/p" \
  >"$W/out" 2>"$W/err" || { cat "$W/err"; fail "covtrain --field random, recent = 4"; }
grep -aq "^recent = 4$" "$W/p/log.lcm" || fail "the run's configuration in its log lacks recent = 4"
for k in 1 2; do
  "$BIN/covtrain" "$E1" $REC --field "$F/foi-0.csv" --eval 40 --ckpt "$W/p/theta.ckpt" \
    >"$W/rec$k" 2>"$W/err" || { cat "$W/err"; fail "zero-shot eval, recent = 4"; }
done
grep -q "^eval: .*(foi-0, 30 deg): 40 greedy episodes, success [0-9.]*%" "$W/rec1" ||
  { cat "$W/rec1"; fail "no zero-shot result with recent = 4"; }
cmp -s "$W/rec1" "$W/rec2" || { diff "$W/rec1" "$W/rec2"; fail "zero-shot evaluations with recent differ"; }
"$BIN/covtrain" "$E1" $BLIND --field "$F/foi-0.csv" --eval 5 --ckpt "$W/p/theta.ckpt" \
  >"$W/out" 2>"$W/err"
rc=$?
[ $rc -eq 2 ] || { cat "$W/err"; fail "a recent = 4 checkpoint under recent = 0 exited $rc"; }
grep -q "trained with improved.recent = 4; the configuration has 0" "$W/err" ||
  { cat "$W/err"; fail "no reason for the recent refusal"; }
"$BIN/covtrain" "$E1" $REC --field random --episodes 150 --seed 5 --out "$W/ph" \
  >"$W/out" 2>"$W/err" || { cat "$W/err"; fail "covtrain 150, recent = 4"; }
"$BIN/covtrain" "$E1" $REC --field random --episodes 300 --seed 5 --resume "$W/ph/theta.ckpt" \
  --out "$W/ph" >"$W/out" 2>"$W/err" || { cat "$W/err"; fail "covtrain --resume, recent = 4"; }
cmp "$W/ph/theta.ckpt" "$W/p/theta.ckpt" || fail "resumed run with recent differs from the straight one"
