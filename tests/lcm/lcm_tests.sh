#!/bin/sh
# Integration tests of the multi-process system over UDP multicast, run by
# ctest inside a private network namespace (netns.sh):
#   lcm_tests.sh CASE BIN_DIR SOURCE_DIR
# CASE: equal | improved | loss | fuzz | missing | silent | childdies | sigint | tworuns |
#       covrunkilled | replay | java
set -u
CASE=$1; BIN=$2; SRC=$3
CFG="$SRC/experiments/exp2-foi.ini"
SHORT="--episodes 80 --set change.episode=40"
W=$(mktemp -d /tmp/covtest-lcm-XXXXXX)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL ($CASE): $*" >&2; exit 1; }

reference() {
  "$BIN/covtrain" "$CFG" $SHORT --out "$W/ref" --quiet >/dev/null || fail "covtrain"
}
same_as_reference() { # DIR [covlogcmp option]
  "$BIN/covlogcmp" ${2:-} "$W/ref/log.lcm" "$1/log.lcm" || fail "logs differ from covtrain"
  cmp "$W/ref/theta.ckpt" "$1/theta.ckpt" || fail "checkpoints differ from covtrain"
}

case "$CASE" in
equal)
  reference
  "$BIN/covrun" "$CFG" $SHORT --out "$W/mp" --quiet >"$W/out.txt" 2>&1 || { cat "$W/out.txt"; fail "covrun"; }
  same_as_reference "$W/mp"
  "$BIN/covlogcmp" --count "$W/mp/log.lcm" >"$W/count.txt" || fail "log unreadable"
  for ch in COV_STATE COV_ACTION COV_DIGEST COV_HEARTBEAT COV_THETA; do
    grep -q "^$ch: [1-9]" "$W/count.txt" || fail "no $ch traffic in the log"
  done
  # the theta snapshot parts (< 64 KB each) cover every drone
  grep -q "^COV_THETA: 2$" "$W/count.txt" || fail "expected 2 COV_THETA parts (one per drone)"
  ;;
improved)
  # method = improved (with its optional trace): the multi-process system
  # matches covtrain bit for bit
  SHORT="$SHORT --method improved --set improved.lambda=0.5"  # the trace too
  reference
  "$BIN/covrun" "$CFG" $SHORT --out "$W/mp" --quiet >"$W/out.txt" 2>&1 || { cat "$W/out.txt"; fail "covrun"; }
  same_as_reference "$W/mp"
  ;;
loss)
  reference
  "$BIN/covrun" "$CFG" $SHORT --out "$W/mp" --drop 0.1 >"$W/out.txt" 2>&1 || { cat "$W/out.txt"; fail "covrun --drop 0.1"; }
  grep -q "dropped [1-9][0-9]* on purpose" "$W/out.txt" || { cat "$W/out.txt"; fail "nothing was dropped"; }
  same_as_reference "$W/mp"
  ;;
fuzz)
  reference
  "$BIN/covfuzz" --seconds 2.5 --rate 3000 >"$W/fuzz.txt" 2>&1 &
  FZ=$!
  "$BIN/covrun" "$CFG" $SHORT --out "$W/mp" >"$W/out.txt" 2>&1 || { cat "$W/out.txt"; fail "covrun under fuzzing"; }
  wait $FZ
  grep -q "ignored [1-9][0-9]* malformed" "$W/out.txt" || { cat "$W/out.txt"; fail "no malformed message was counted"; }
  same_as_reference "$W/mp" --garbage-ok
  ;;
missing)
  # drone 1 never starts: the simulator names it and exits; no hang
  "$BIN/covagent" --id 0 "$CFG" --quiet --fail-timeout 20 >/dev/null 2>&1 &
  A0=$!
  start=$(date +%s)
  "$BIN/covsim" run "$CFG" --start-timeout 2 --quiet 2>"$W/err.txt"
  rc=$?
  kill $A0 2>/dev/null; wait $A0 2>/dev/null
  [ $rc -eq 1 ] || fail "covsim exit status $rc, expected 1"
  grep -q "drone(s) 1 never started" "$W/err.txt" || { cat "$W/err.txt"; fail "message"; }
  [ $(( $(date +%s) - start )) -lt 10 ] || fail "took too long"
  ;;
silent)
  # drone 1 falls silent mid-run: reported, then a clear error
  "$BIN/covagent" --id 0 "$CFG" --quiet --fail-timeout 20 >/dev/null 2>&1 &
  A0=$!
  "$BIN/covagent" --id 1 "$CFG" --quiet --fail-timeout 20 >/dev/null 2>&1 &
  A1=$!
  "$BIN/covsim" run "$CFG" --warn-timeout 0.5 --fail-timeout 2 --quiet 2>"$W/err.txt" &
  SIM=$!
  sleep 0.5
  kill -STOP $A1
  wait $SIM
  rc=$?
  kill -KILL $A0 $A1 2>/dev/null; wait 2>/dev/null
  [ $rc -eq 1 ] || { cat "$W/err.txt"; fail "covsim exit status $rc, expected 1"; }
  grep -q "drone 1 silent for" "$W/err.txt" || { cat "$W/err.txt"; fail "no warning naming drone 1"; }
  grep -q "error: drone 1 silent" "$W/err.txt" || { cat "$W/err.txt"; fail "no error naming drone 1"; }
  ;;
childdies)
  "$BIN/covrun" "$CFG" --out "$W/mp" --quiet >"$W/out.txt" 2>&1 &
  RUN=$!
  sleep 0.7
  A1=$(pgrep -P $RUN -f "covagent --id 1") || fail "no covagent 1 child"
  kids=$(pgrep -P $RUN)
  kill -KILL $A1
  wait $RUN
  rc=$?
  [ $rc -eq 1 ] || { cat "$W/out.txt"; fail "covrun exit status $rc, expected 1"; }
  grep -q "covagent 1 was killed by signal 9; stopping the others" "$W/out.txt" || { cat "$W/out.txt"; fail "message"; }
  for p in $kids; do kill -0 $p 2>/dev/null && fail "process $p left behind"; done
  ;;
sigint)
  "$BIN/covrun" "$CFG" --out "$W/mp" --quiet >"$W/out.txt" 2>&1 &
  RUN=$!
  sleep 0.8
  kids=$(pgrep -P $RUN)
  [ -n "$kids" ] || fail "no children"
  kill -INT $RUN
  wait $RUN
  rc=$?
  [ $rc -eq 130 ] || { cat "$W/out.txt"; fail "covrun exit status $rc, expected 130"; }
  for p in $kids; do kill -0 $p 2>/dev/null && fail "process $p left behind"; done
  "$BIN/covlogcmp" --count "$W/mp/log.lcm" >"$W/count.txt" || { cat "$W/count.txt"; fail "log not intact"; }
  grep -q "^COV_EPISODE: [1-9]" "$W/count.txt" || fail "no episode in the log"
  grep -q "^undecodable_summaries: 0$" "$W/count.txt" || fail "a corrupt summary in the log"
  ;;
tworuns)
  # a second run on the same LCM network is a configuration error for the
  # run that started later: it refuses (exit 2, naming the other run and
  # --lcm-url); the run that was there first goes on and equals covtrain
  "$BIN/covrun" "$CFG" --out "$W/a" >"$W/a.txt" 2>&1 &
  RA=$!
  deadline=$(( $(date +%s) + 60 ))
  until grep -q "covsim: episode 50/" "$W/a.txt"; do
    kill -0 $RA 2>/dev/null || { cat "$W/a.txt"; fail "run a ended before run b started"; }
    [ $(date +%s) -lt $deadline ] || fail "run a made no progress"
    sleep "${POLL:-0.05}"
  done
  "$BIN/covrun" "$CFG" --seed 2 --out "$W/b" --quiet >"$W/b.txt" 2>&1
  rb=$?
  wait $RA; ra=$?
  [ $rb -eq 2 ] || { cat "$W/b.txt"; fail "the later run exited $rb, expected 2"; }
  grep -q "another run (run id [0-9]*, its simulator up for" "$W/b.txt" || { cat "$W/b.txt"; fail "no message naming the other run"; }
  grep -q -- "--lcm-url" "$W/b.txt" || { cat "$W/b.txt"; fail "the message does not name --lcm-url"; }
  [ $ra -eq 0 ] || { cat "$W/a.txt"; fail "the earlier run was disturbed (exit $ra)"; }
  "$BIN/covtrain" "$CFG" --out "$W/refa" --quiet >/dev/null || fail "covtrain"
  cmp "$W/refa/theta.ckpt" "$W/a/theta.ckpt" || fail "the earlier run's result differs from covtrain"
  ;;
covrunkilled)
  # covrun killed outright: its children go with it
  "$BIN/covrun" "$CFG" --out "$W/mp" --quiet >"$W/out.txt" 2>&1 &
  RUN=$!
  sleep 0.8
  kids=$(pgrep -P $RUN)
  [ -n "$kids" ] || fail "no children"
  kill -KILL $RUN
  wait $RUN 2>/dev/null
  sleep 1
  for p in $kids; do
    st=$(ps -o stat= -p $p 2>/dev/null)
    case "$st" in ""|Z*) ;; *) ps -o pid,stat,cmd -p $p; fail "process $p left behind" ;; esac
  done
  ;;
replay)
  # lcm-logplayer replays covtrain's log; covlog records it; the same messages
  reference
  "$BIN/covlog" "$W/replayed.lcm" &
  LG=$!
  sleep 0.3
  lcm-logplayer -s 0 "$W/ref/log.lcm" || fail "lcm-logplayer"
  sleep 0.5
  kill -INT $LG; wait $LG || fail "covlog"
  "$BIN/covlogcmp" "$W/ref/log.lcm" "$W/replayed.lcm" || fail "the replay differs"
  ;;
java)
  "$BIN/covrun" "$CFG" $SHORT --out "$W/mp" --quiet >"$W/out.txt" 2>&1 || { cat "$W/out.txt"; fail "covrun"; }
  "$COV_JAVA" -cp "$COV_JAVA_CP" DecodeLog "$W/mp/log.lcm" 80 || fail "the Java types do not decode the log"
  ;;
*)
  fail "unknown case"
  ;;
esac
echo "ok ($CASE)"
