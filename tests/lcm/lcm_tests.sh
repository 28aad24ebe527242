#!/bin/sh
# Integration tests of the multi-process system over UDP multicast, run by
# ctest inside a private network namespace (netns.sh):
#   lcm_tests.sh CASE BIN_DIR SOURCE_DIR
# CASE: equal | improved | oracle | loss | team_join | team_loss | fuzz | inject |
#       missing | silent | childdies | sigint |
#       resume_int | resume_kill | powerloss | scale | fields | recent |
#       tworuns | covrunkilled | buses | replay | malformed | covlog_invalid | forged | key |
#       java | ...
set -u
CASE=$1; BIN=$2; SRC=$3
# the tests' own programs (covlogcmp, covfuzz, pilcheck): <build>/tests/bin
TBIN="$(dirname "$BIN")/tests/bin"
# the network of the fuzzing cases, given to the run and to covfuzz alike
# (covfuzz never publishes on a default network)
URL="udpm://239.255.76.67:7671?ttl=0&recv_buf_size=4194304"
CFG="$SRC/experiments/exp2-foi.ini"
SHORT="--episodes 80 --set change.episode=40"
W=$(mktemp -d /tmp/covtest-lcm-XXXXXX)
BG=""  # background processes of this test: killed if it ends early
BINDIR=$(cd "$BIN" && pwd -P)
cleanup() {  # only what is still one of this build's programs (not a reused PID)
  for p in $BG; do
    case "$(readlink "/proc/$p/exe" 2>/dev/null)" in "$BINDIR"/*) kill -KILL "$p" 2>/dev/null ;; esac
  done
  rm -rf "$W"
}
trap cleanup EXIT
fail() { echo "FAIL ($CASE): $*" >&2; exit 1; }
# log_size DIR: the bytes of every log segment in DIR so far
log_size() { cat "$1"/log*.lcm 2>/dev/null | wc -c; }
# grow_past DIR BYTES PID: waits (60 s at most) until the log in DIR is past
# BYTES; 1 if PID ended first or the deadline passed
grow_past() {
  deadline=$(( $(date +%s) + 60 ))
  while [ "$(log_size "$1")" -lt "$2" ]; do
    kill -0 "$3" 2>/dev/null || return 1
    [ "$(date +%s)" -lt $deadline ] || return 1
    sleep "$POLL"
  done
}
# kill_as_log_grows DIR PID OUT STOP STEP JITTER VICTIM...: for each VICTIM
# in turn (the k-th), once the log in DIR has grown STEP + k JITTER bytes
# more, kill -9 the first child of PID whose command line matches VICTIM;
# stops when PID ends, the wait's deadline passes or OUT has a line that
# matches STOP (the run's last episodes). Sets kills to the kills made.
kill_as_log_grows() {
  _d=$1; _run=$2; _out=$3; _stop=$4; _step=$5; _jit=$6
  shift 6
  kills=0; _k=0
  for _victim in "$@"; do
    _k=$((_k + 1))
    _size=$(log_size "$_d")
    grow_past "$_d" $(( _size + _step + _k * _jit )) "$_run" || break
    grep -q "$_stop" "$_out" && break
    _pid=$(pgrep -P "$_run" -f "$_victim" | head -n 1)
    [ -n "$_pid" ] || continue
    kill -KILL "$_pid" 2>/dev/null && kills=$((kills + 1))
  done
}

# No fixed delays: every wait is a poll of a condition (a line in a log, a
# file, a process state) under a deadline that only bounds a hang, generous
# for a loaded machine; it does not pace the test.
POLL=0.02     # seconds between two looks at a condition
DEADLINE=60   # seconds before a wait gives up

# state PID: the process's state letter (R, S, T, Z, ...), empty if it is gone
state() { sed -n 's/^State:[[:space:]]*\([A-Za-z]\).*/\1/p' "/proc/$1/status" 2>/dev/null; }
alive() { st=$(state "$1"); [ -n "$st" ] && [ "$st" != Z ] && [ "$st" != X ]; }
none_alive() { for p in "$@"; do alive "$p" && return 1; done; return 0; }
# wait_for [-p PID] WHAT CMD...: polls CMD every $POLL s until it succeeds.
# Returns 1 with a message naming WHAT after $DEADLINE s, or as soon as the
# process PID has ended without CMD succeeding.
wait_for() {
  watch=
  if [ "$1" = -p ]; then watch=$2; shift 2; fi
  what=$1; shift
  end=$(( $(date +%s) + DEADLINE ))
  until "$@"; do
    if [ -n "$watch" ] && ! alive "$watch"; then
      "$@" && return 0
      echo "process $watch ended before $what" >&2; return 1
    fi
    [ "$(date +%s)" -lt "$end" ] || { echo "no $what within $DEADLINE s" >&2; return 1; }
    sleep "$POLL"
  done
}
# evidence that a run is in the middle: the simulator's progress line after
# its 50th episode (covsim prints one every 50 episodes unless --quiet)
mid_run() { grep -q "^covsim: episode 50/" "$1"; }
# covrun_started RUN OUT: waits until the run of covrun RUN (output in OUT)
# is in the middle; then sets kids to its children: the logger, the
# simulator and the 2 drones
covrun_started() {
  wait_for -p "$1" "progress line of the simulator" mid_run "$2" || { cat "$2"; fail "the run did not get going"; }
  kids=$(pgrep -P "$1")
  [ "$(echo $kids | wc -w)" -eq 4 ] || { ps -o pid,stat,cmd --ppid "$1"; fail "expected 4 children of covrun, found: $kids"; }
}

reference() {
  "$BIN/covtrain" "$CFG" $SHORT --out "$W/ref" --quiet >/dev/null || fail "covtrain"
}
same_as_reference() { # DIR [covlogcmp option]
  "$TBIN/covlogcmp" ${2:-} "$W/ref/log.lcm" "$1/log.lcm" || fail "logs differ from covtrain"
  cmp "$W/ref/theta.ckpt" "$1/theta.ckpt" || fail "checkpoints differ from covtrain"
}

case "$CASE" in
equal)
  reference
  "$BIN/covrun" "$CFG" $SHORT --out "$W/mp" --quiet >"$W/out.txt" 2>&1 || { cat "$W/out.txt"; fail "covrun"; }
  same_as_reference "$W/mp"
  "$TBIN/covlogcmp" --count "$W/mp/log.lcm" >"$W/count.txt" || fail "log unreadable"
  # the log describes its run: one COV_RUN from the simulator, the same as covtrain's
  grep -q "^COV_RUN: 1$" "$W/count.txt" || fail "expected exactly one COV_RUN in the log"
  grep -q "^run_message: valid$" "$W/count.txt" || fail "the COV_RUN message is not valid"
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
oracle)
  # the oracles that are not a table: the simulator node computes the same
  # optima as covtrain (the same logs, bit for bit) and covrun's summary
  # counts the same lower bounds: 4 drones by the search per start (every
  # optimum exact), 3 drones on 16x16x8 by the bound (every one a bound)
  for k in four bound; do
    if [ $k = four ]; then
      C="$SRC/experiments/exp7-four-drones.ini"; A="--episodes 8"; want="optimal: exact"
    else
      C="$SRC/experiments/exp6-three-drones.ini"
      A="--episodes 30 --set world.size_x=16 --set world.size_y=16 --set world.size_z=8"
      A="$A --field $SRC/experiments/fields/foi-0.csv --set world.max_steps=200"
      want="optimal: lower_bound"
    fi
    "$BIN/covtrain" "$C" $A --out "$W/ref-$k" --quiet >/dev/null || fail "covtrain ($k)"
    "$BIN/covrun" "$C" $A --out "$W/mp-$k" --quiet >"$W/out.txt" 2>&1 || { cat "$W/out.txt"; fail "covrun ($k)"; }
    "$TBIN/covlogcmp" "$W/ref-$k/log.lcm" "$W/mp-$k/log.lcm" || fail "logs differ from covtrain ($k)"
    grep -qx "$want" "$W/ref-$k/summary.txt" || { cat "$W/ref-$k/summary.txt"; fail "covtrain's summary lacks '$want'"; }
    for key in optimal: optimal_lower_bounds:; do
      a=$(grep "^$key" "$W/ref-$k/summary.txt"); b=$(grep "^$key" "$W/mp-$k/summary.txt")
      [ -n "$a" ] && [ "$a" = "$b" ] || fail "summary ($k): '$a' against '$b'"
    done
  done
  ;;
fields)
  # field = random: a new field every episode from the start stream, drawn
  # by the simulator node as by covtrain (the same logs and checkpoints, bit
  # for bit): before the change (the change to foi-1), after it (from
  # foi-0), with a camera the drones infer from the images that widens at
  # the change ([improved] camera = inferred), and a run stopped and resumed
  # (covrun --resume)
  for k in before after camera; do
    case $k in
      before) A="--field random" ;;
      after) A="--set change.field=random" ;;
      camera) A="--field random --set improved.camera=inferred --set change.fov_deg=45" ;;
    esac
    A="$SHORT $A --method improved --set world.max_steps=300 --set evaluation.every=10"
    "$BIN/covtrain" "$CFG" $A --out "$W/ref-$k" --quiet >/dev/null || fail "covtrain ($k)"
    "$BIN/covrun" "$CFG" $A --out "$W/mp-$k" --quiet >"$W/out.txt" 2>&1 || { cat "$W/out.txt"; fail "covrun ($k)"; }
    "$TBIN/covlogcmp" "$W/ref-$k/log.lcm" "$W/mp-$k/log.lcm" || fail "logs differ from covtrain ($k)"
    cmp "$W/ref-$k/theta.ckpt" "$W/mp-$k/theta.ckpt" || fail "checkpoints differ from covtrain ($k)"
    grep -q "^field: random" "$W/mp-$k/summary.txt" || { cat "$W/mp-$k/summary.txt"; fail "covrun's summary lacks field: random ($k)"; }
    grep -q "^field: random" "$W/ref-$k/summary.txt" || fail "covtrain's summary lacks field: random ($k)"
  done
  grep -q "^camera = inferred$" "$W/mp-camera/run.ini" || fail "run.ini lacks camera = inferred"
  LONG="--episodes 300 --field random --method improved --set world.max_steps=300"
  "$BIN/covtrain" "$CFG" $LONG --out "$W/ref" --quiet >/dev/null || fail "covtrain (resume)"
  "$BIN/covrun" "$CFG" $LONG --out "$W/mp" --checkpoint-every 20 >"$W/out1.txt" 2>&1 &
  RUN=$!; BG="$BG $RUN"
  wait_for -p $RUN "episode 50" grep -q "covsim: episode 50/" "$W/out1.txt" || { cat "$W/out1.txt"; fail "no progress"; }
  kill -INT $RUN
  wait $RUN
  rid=$(cat "$W/mp/run.id") || fail "no run.id"
  wait_for "the children to end" sh -c "! pgrep -f '[c]ov(agent|sim|log).*$rid' >/dev/null" || fail "children left behind"
  [ -s "$W/mp/theta.ckpt" ] || { cat "$W/out1.txt"; fail "no checkpoint to resume from"; }
  grep -q "^field = random$" "$W/mp/run.ini" || fail "run.ini lacks field = random"
  "$BIN/covrun" --resume "$W/mp" >"$W/out2.txt" 2>&1 || { cat "$W/out2.txt"; fail "covrun --resume"; }
  cmp "$W/ref/theta.ckpt" "$W/mp/theta.ckpt" || fail "the resumed run's theta differs from covtrain's"
  cat "$W"/mp/log.lcm "$W"/mp/log.[0-9]*.lcm >"$W/joined.lcm"
  "$TBIN/covlogcmp" "$W/ref/log.lcm" "$W/joined.lcm" || fail "the joined log differs from covtrain's"
  # the simulator killed mid-run: started again, it recovers the episode
  # under way, its field replayed from the seed; the result equals covtrain's
  LONG="--episodes 200 --field random --method improved --set world.max_steps=300"
  "$BIN/covtrain" "$CFG" $LONG --out "$W/ref2" --quiet >/dev/null || fail "covtrain (kill)"
  "$BIN/covrun" "$CFG" $LONG --out "$W/mp2" >"$W/out3.txt" 2>&1 &
  RUN=$!; BG="$BG $RUN"
  kill_as_log_grows "$W/mp2" $RUN "$W/out3.txt" "^covsim: episode 150/" 150000 0 "covsim run" "covsim run"
  wait $RUN || { cat "$W/out3.txt"; fail "covrun after $kills kills of the simulator"; }
  [ $kills -ge 1 ] || { cat "$W/out3.txt"; fail "the simulator was never killed"; }
  grep -q "covsim: recovered at episode" "$W/out3.txt" || { cat "$W/out3.txt"; fail "the simulator did not recover an episode"; }
  cmp "$W/ref2/theta.ckpt" "$W/mp2/theta.ckpt" || { cat "$W/out3.txt"; fail "theta differs from covtrain after $kills kills of the simulator"; }
  ;;
recent)
  # [improved] recent (the team's recent path, theta's last entries) on
  # random fields with the unseen terms: covrun equals covtrain bit for bit,
  # with a drone killed several times (started again, it rejoins with the
  # path of the episode under way, or at an episode's first state)
  LONG="--episodes 200 --field random --method improved --set world.max_steps=300"
  LONG="$LONG --set improved.cells=0 --set improved.relative=1 --set improved.unseen=1 --set improved.recent=4"
  "$BIN/covtrain" "$CFG" $LONG --out "$W/ref" --quiet >/dev/null || fail "covtrain (recent)"
  "$BIN/covrun" "$CFG" $LONG --out "$W/mp" >"$W/out.txt" 2>&1 &
  RUN=$!; BG="$BG $RUN"
  kill_as_log_grows "$W/mp" $RUN "$W/out.txt" "^covsim: episode 170/" 60000 9000 \
    "covagent --id 1" "covagent --id 0" "covagent --id 1" "covagent --id 0"
  wait $RUN || { cat "$W/out.txt"; fail "covrun (recent) after $kills kills"; }
  [ $kills -ge 2 ] || { cat "$W/out.txt"; fail "only $kills kills happened"; }
  cmp "$W/ref/theta.ckpt" "$W/mp/theta.ckpt" || { cat "$W/out.txt"; fail "recent: theta differs from covtrain after $kills kills"; }
  grep -aq "^recent = 4$" "$W/mp/run.ini" || fail "run.ini lacks recent = 4"
  grep "rejoined at" "$W/out.txt" || true
  echo "recent: $kills kills, result bit-identical"
  ;;
scale)
  # big teams over LCM: 5, 8 and 16 drone processes (method = improved on
  # the coordination graph; 6^16 joint actions need the 64-bit joint of
  # cov.action_t and cov.state_t) equal covtrain bit for bit
  for spec in "5 12 12 3 30 rand5-12x12x3" "8 32 32 4 45 rand8-32x32x4" "16 32 32 4 45 rand16-32x32x4"; do
    set -- $spec
    printf '%s\n' "[experiment]" "name = lcm-big$1" "episodes = 4" "seed = 3" \
      "[world]" "size_x = $2" "size_y = $3" "size_z = $4" "drones = $1" "fov_deg = $5" \
      "field = $SRC/experiments/fields/$6.csv" "max_steps = 40" \
      "[learning]" "method = improved" "gamma = 0.95" "reward = global" \
      "[improved]" "alpha = 0.2" "tiles = 3" \
      "[evaluation]" "every = 2" "starts = 3" "max_steps = 20" >"$W/big$1.ini"
    "$BIN/covtrain" "$W/big$1.ini" --out "$W/ref-$1" --quiet >/dev/null || fail "covtrain ($1 drones)"
    "$BIN/covrun" "$W/big$1.ini" --out "$W/mp-$1" --quiet >"$W/out.txt" 2>&1 || { cat "$W/out.txt"; fail "covrun ($1 drones)"; }
    "$TBIN/covlogcmp" "$W/ref-$1/log.lcm" "$W/mp-$1/log.lcm" || fail "logs differ from covtrain ($1 drones)"
    cmp "$W/ref-$1/theta.ckpt" "$W/mp-$1/theta.ckpt" || fail "checkpoints differ from covtrain ($1 drones)"
    grep -q "^episodes: 4$" "$W/mp-$1/summary.txt" || { cat "$W/mp-$1/summary.txt"; fail "summary ($1 drones)"; }
  done
  ;;
loss)
  # half the usual length: every tenth message lost costs a resend each
  SHORT="--episodes 40 --set change.episode=20"
  reference
  "$BIN/covrun" "$CFG" $SHORT --out "$W/mp" --drop 0.1 >"$W/out.txt" 2>&1 || { cat "$W/out.txt"; fail "covrun --drop 0.1"; }
  grep -q "dropped [1-9][0-9]* on purpose" "$W/out.txt" || { cat "$W/out.txt"; fail "nothing was dropped"; }
  same_as_reference "$W/mp"
  ;;
fuzz)
  reference
  # fuzzing for as long as the run lasts (--seconds only bounds a hang)
  "$TBIN/covfuzz" --lcm-url "$URL" --seconds 300 --rate 3000 >"$W/fuzz.txt" 2>&1 &
  FZ=$!; BG="$BG $FZ"
  "$BIN/covrun" "$CFG" $SHORT --lcm-url "$URL" --out "$W/mp" >"$W/out.txt" 2>&1 || { cat "$W/out.txt"; fail "covrun under fuzzing"; }
  alive $FZ || { cat "$W/fuzz.txt"; fail "covfuzz ended before the run"; }
  kill $FZ; wait $FZ 2>/dev/null
  # (counted as ignored, or, failing the MAC check before any decoding, as rejected)
  grep -q "ignored [1-9][0-9]* malformed\|rejected [1-9][0-9]* without a valid MAC" "$W/out.txt" || { cat "$W/out.txt"; fail "no malformed message was counted"; }
  same_as_reference "$W/mp" --garbage-ok
  ;;
team_join|team_loss)
  # [change] drones: a drone joins (experiment 11, 2 -> 3: the third drone
  # process waits, then joins at the change with its teammates' learning
  # state) or is lost (experiment 12, 3 -> 2: the third process ends at the
  # change). covrun equals covtrain (log and checkpoint): plainly; with a
  # drone killed after the change (it rejoins with the new team's learning
  # state); and stopped (Ctrl-C) before and after the change, then resumed
  if [ "$CASE" = team_join ]; then TC="$SRC/experiments/exp11-join.ini"; else TC="$SRC/experiments/exp12-loss.ini"; fi
  T="--episodes 200 --set change.episode=100 --set evaluation.every=50"
  "$BIN/covtrain" "$TC" $T --out "$W/ref" --quiet >/dev/null || fail "covtrain"
  grep -q "^change_drones: " "$W/ref/summary.txt" || fail "covtrain's summary lacks change_drones"
  "$BIN/covrun" "$TC" $T --out "$W/mp" >"$W/out.txt" 2>&1 || { cat "$W/out.txt"; fail "covrun"; }
  same_as_reference "$W/mp"
  a=$(grep "^change_drones: " "$W/ref/summary.txt"); b=$(grep "^change_drones: " "$W/mp/summary.txt")
  [ "$a" = "$b" ] || fail "summary: '$a' against '$b'"
  if [ "$CASE" = team_join ]; then
    grep -q "covagent 2: rejoined at episode 100 step 0" "$W/out.txt" || { cat "$W/out.txt"; fail "drone 2 did not join at the change"; }
  else
    grep -q "covagent 2: done after" "$W/out.txt" || { cat "$W/out.txt"; fail "drone 2 did not end at the change"; }
  fi
  # on random fields (each phase's drawn for its team) with the unseen terms:
  # covrun equals covtrain across the change too
  R="$T --field random --set change.field=random --set improved.cells=0 --set improved.relative=1 --set improved.unseen=1"
  "$BIN/covtrain" "$TC" $R --out "$W/rref" --quiet >/dev/null || fail "covtrain (random fields)"
  "$BIN/covrun" "$TC" $R --out "$W/rmp" >"$W/outrf.txt" 2>&1 || { cat "$W/outrf.txt"; fail "covrun (random fields)"; }
  cmp "$W/rref/theta.ckpt" "$W/rmp/theta.ckpt" || fail "random fields: theta differs from covtrain's"
  "$TBIN/covlogcmp" "$W/rref/log.lcm" "$W/rmp/log.lcm" || fail "random fields: the log differs from covtrain's"
  # a drone killed after the change rejoins the new team
  "$BIN/covrun" "$TC" $T --out "$W/mk" >"$W/outk.txt" 2>&1 &
  RUN=$!; BG="$BG $RUN"
  wait_for -p $RUN "episode 150" grep -q "covsim: episode 150/" "$W/outk.txt" || { cat "$W/outk.txt"; fail "no progress"; }
  A1=$(pgrep -P $RUN -f "covagent --id 1") || fail "no covagent 1 child"
  kill -KILL $A1
  wait $RUN || { cat "$W/outk.txt"; fail "covrun with a drone killed after the change"; }
  grep -q "covagent 1 was killed by signal 9; restarting it" "$W/outk.txt" || { cat "$W/outk.txt"; fail "drone 1 was not restarted"; }
  same_as_reference "$W/mk"
  # stopped before (episode 50) and after (episode 150) the change, resumed
  for at in 50 150; do
    "$BIN/covrun" "$TC" $T --out "$W/mr$at" --checkpoint-every 10 >"$W/outr.txt" 2>&1 &
    RUN=$!; BG="$BG $RUN"
    wait_for -p $RUN "episode $at" grep -q "covsim: episode $at/" "$W/outr.txt" || { cat "$W/outr.txt"; fail "no progress"; }
    kill -INT $RUN
    wait $RUN
    rid=$(cat "$W/mr$at/run.id") || fail "no run.id"
    wait_for "the children to end" sh -c "! pgrep -f '[c]ov(agent|sim|log).*$rid' >/dev/null" || fail "children left behind"
    [ -s "$W/mr$at/theta.ckpt" ] || { cat "$W/outr.txt"; fail "no checkpoint to resume from ($at)"; }
    "$BIN/covrun" --resume "$W/mr$at" >"$W/outr2.txt" 2>&1 || { cat "$W/outr2.txt"; fail "covrun --resume ($at)"; }
    cmp "$W/ref/theta.ckpt" "$W/mr$at/theta.ckpt" || fail "the run resumed after episode $at: theta differs from covtrain's"
    cat "$W"/mr$at/log.lcm "$W"/mr$at/log.[0-9]*.lcm >"$W/joined.lcm"
    "$TBIN/covlogcmp" "$W/ref/log.lcm" "$W/joined.lcm" || fail "the run resumed after episode $at: the joined log differs"
  done
  ;;
resume_int|resume_kill)
  # covrun stopped mid-run (Ctrl-C, or SIGKILL of covrun itself: its children
  # get SIGTERM and drone 0 writes the checkpoint of the last episode
  # boundary); covrun --resume DIR continues: theta, the joined log and the
  # summary's figures equal an uninterrupted run. resume_kill runs method =
  # improved with non-default [improved] keys: --resume DIR reads them back
  # from DIR/run.ini alone
  LONG="--episodes 400 --set change.episode=200"
  [ "$CASE" = resume_kill ] && LONG="$LONG --method improved --set improved.alpha=0.4 --set improved.share=0"
  "$BIN/covtrain" "$CFG" $LONG --out "$W/ref" --quiet >/dev/null || fail "covtrain"
  "$BIN/covrun" "$CFG" $LONG --out "$W/mp" --checkpoint-every 20 >"$W/out1.txt" 2>&1 &
  RUN=$!; BG="$BG $RUN"
  wait_for -p $RUN "episode 50" grep -q "covsim: episode 50/" "$W/out1.txt" || { cat "$W/out1.txt"; fail "no progress"; }
  if [ "$CASE" = resume_int ]; then kill -INT $RUN; else kill -KILL $RUN; fi
  wait $RUN
  # the children end too (SIGTERM from the kernel when covrun dies)
  rid=$(cat "$W/mp/run.id") || fail "no run.id"
  # ([c] keeps pgrep from finding this very command line)
  wait_for "the children to end" sh -c "! pgrep -f '[c]ov(agent|sim|log).*$rid' >/dev/null" || fail "children left behind"
  [ -s "$W/mp/theta.ckpt" ] || { cat "$W/out1.txt"; fail "no checkpoint to resume from"; }
  "$BIN/covrun" --resume "$W/mp" >"$W/out2.txt" 2>&1 || { cat "$W/out2.txt"; fail "covrun --resume"; }
  cmp "$W/ref/theta.ckpt" "$W/mp/theta.ckpt" || fail "the resumed run's theta differs from covtrain's"
  cat "$W"/mp/log.lcm "$W"/mp/log.[0-9]*.lcm >"$W/joined.lcm"
  "$TBIN/covlogcmp" "$W/ref/log.lcm" "$W/joined.lcm" || fail "the joined log differs from covtrain's"
  for k in episodes: convergence_5: reconvergence_5: greedy_success_400:; do
    a=$(grep "^$k" "$W/ref/summary.txt"); b=$(grep "^$k" "$W/mp/summary.txt")
    [ "$a" = "$b" ] || fail "summary: '$a' against '$b'"
  done
  ;;
powerloss)
  # Power loss: covrun and every child stopped at once (SIGSTOP), then
  # killed (SIGKILL), a checkpoint every episode, at three moments (once
  # the simulator's journal, DIR/episodes.lcm, holds 30, 65 and 90
  # episodes), each followed by covrun --resume DIR. At the second the
  # recorder has been stopped since episode 60 (descheduled, behind: what
  # was sent to it meanwhile dies with it), so the checkpoint passes
  # episodes the log lacks. Those are published again from the journal:
  # the log holds every episode summary, once (a repeat only where a cut
  # came between an episode's summary and the checkpoint after it: at most
  # one a cut), the summary lacks none, theta and the log equal covtrain's.
  P="--episodes 120 --set change.episode=60 --set world.max_steps=100"
  "$BIN/covtrain" "$CFG" $P --out "$W/ref" --quiet >/dev/null || fail "covtrain"
  "$BIN/covrun" "$CFG" $P --out "$W/mp" --checkpoint-every 1 --quiet >"$W/out0.txt" 2>&1 &
  RUN=$!; BG="$BG $RUN"
  EPB=187  # bytes of one episode's event in the journal (about)
  journal_past() { [ "$(cat "$W/mp/episodes.lcm" 2>/dev/null | wc -c)" -gt "$1" ]; }
  for k in 1 2 3; do
    at=$((30 * k))
    if [ $k = 2 ]; then
      wait_for -p $RUN "the journal past 60 episodes" journal_past $((60 * EPB)) \
        || { cat "$W/out1.txt"; fail "the run did not get to episode 60"; }
      kill -STOP "$(pgrep -P $RUN -f "[c]ovlog")" || fail "no recorder to stop"
      at=65
    fi
    wait_for -p $RUN "the journal past $at episodes" journal_past $((at * EPB)) \
      || { cat "$W/out$((k - 1)).txt"; fail "the run did not get to cut $k"; }
    # covrun first (it must not see a child go), the children killed before
    # it: a stopped child outliving it would be an orphaned process group's
    # and be continued by the kernel (SIGCONT), as no power loss does
    kids=$(pgrep -P $RUN | tr '\n' ' ')
    pids="$RUN $kids"
    # shellcheck disable=SC2086  # pids holds several
    kill -STOP $pids 2>/dev/null
    # shellcheck disable=SC2086
    kill -KILL $kids $RUN 2>/dev/null
    wait $RUN 2>/dev/null
    # shellcheck disable=SC2086
    wait_for "the processes of cut $k to end" none_alive $pids || fail "processes left after cut $k"
    [ -s "$W/mp/theta.ckpt" ] || fail "no checkpoint at cut $k"
    "$BIN/covrun" --resume "$W/mp" --checkpoint-every 1 --quiet >"$W/out$k.txt" 2>&1 &
    RUN=$!; BG="$BG $RUN"
  done
  wait $RUN || { cat "$W/out3.txt"; fail "the last covrun --resume"; }
  grep -q "log lacks" "$W/out3.txt" && { cat "$W/out3.txt"; fail "the resumed run's log lacks episodes"; }
  grep -q "^episodes: 120$" "$W/mp/summary.txt" || { cat "$W/mp/summary.txt"; fail "the summary does not count 120 episodes"; }
  grep -q "^log_missing_episodes" "$W/mp/summary.txt" && fail "the summary lists missing episodes"
  cmp "$W/ref/theta.ckpt" "$W/mp/theta.ckpt" || fail "the resumed run's theta differs from covtrain's"
  "$TBIN/covlogcmp" --segments "$W/ref/log.lcm" "$W/mp/log.lcm" || fail "the log's segments differ from covtrain's log"
  "$TBIN/covlogcmp" --count --segments "$W/mp/log.lcm" >"$W/count.txt" || fail "a segment is unreadable"
  grep -q "^COV_EPISODE_distinct: 120$" "$W/count.txt" || { cat "$W/count.txt"; fail "not every episode summary is in the log"; }
  rep=$(sed -n 's/^COV_EPISODE_repeated: //p' "$W/count.txt")
  [ "${rep:-9}" -le 3 ] || fail "$rep episode summaries repeated (at most one a cut)"
  grep "published again" "$W/out2.txt" || { cat "$W/out2.txt" "$W/count.txt"; fail "nothing published again after the cut with the recorder behind (the test proves nothing)"; }
  ;;
replaylive)
  # an lcm-logplayer replay of another run's log on the same network, during
  # a live run: the live run's summary and log comparison only count its own
  # messages (every summary carries the run id)
  "$BIN/covtrain" "$CFG" --seed 5 --out "$W/other" --quiet >/dev/null || fail "covtrain"
  reference
  "$BIN/covrun" "$CFG" $SHORT --out "$W/mp" >"$W/out.txt" 2>&1 &
  RUN=$!; BG="$BG $RUN"
  wait_for -p $RUN "the recorder's log" test -s "$W/mp/log.lcm" || { cat "$W/out.txt"; fail "no log"; }
  "$BIN/lcm-logplayer" -s 0 "$W/other/log.lcm" >/dev/null 2>&1 &
  LP=$!; BG="$BG $LP"
  wait $RUN
  rc=$?
  kill $LP 2>/dev/null
  [ $rc -eq 0 ] || { cat "$W/out.txt"; fail "covrun exit status $rc during a replay"; }
  "$TBIN/covlogcmp" --count "$W/mp/log.lcm" >"$W/count.txt"
  # the replay reached the recorder: recorded (a run without a key), or
  # rejected by the recorder for want of the run's MAC
  grep -q "^COV_EPISODE: \(8[1-9]\|9[0-9]\|[1-9][0-9][0-9]\)" "$W/count.txt" ||
    grep -q "^covlog: rejected [1-9][0-9]* message(s) without a valid MAC" "$W/out.txt" || { cat "$W/count.txt" "$W/out.txt"; fail "the replay did not reach the log (the test proves nothing)"; }
  same_as_reference "$W/mp"
  "$BIN/covtrain" "$CFG" $SHORT --out "$W/ref2" --quiet >/dev/null
  for k in episodes: convergence_5: greedy_success_80:; do
    a=$(grep "^$k" "$W/ref2/summary.txt"); b=$(grep "^$k" "$W/mp/summary.txt")
    [ "$a" = "$b" ] || fail "summary: '$a' against '$b' (another run's messages counted)"
  done
  ;;
forged)
  # issue 22's attack and its kin during a live run, on every bus: a live
  # COV_STATE with its episode + 5 and its CRC recomputed (bare, under its
  # old MAC, under a random one with a fresh stamp), replays of captured
  # valid messages, random MACs, newer stamps under old MACs (covfuzz
  # --forge). Every process stays alive (no restart), the run ends by itself
  # with exit 0, equals covtrain bit for bit, and the summary counts what
  # the nodes rejected
  SHORT="--episodes 300 --set change.episode=150"
  reference
  "$TBIN/covfuzz" --lcm-url "$URL" --forge --seconds 600 --rate 2000 >"$W/fuzz.txt" 2>&1 &
  FZ=$!; BG="$BG $FZ"
  "$BIN/covrun" "$CFG" $SHORT --lcm-url "$URL" --out "$W/mp" >"$W/out.txt" 2>&1 &
  RUN=$!; BG="$BG $RUN"
  wait $RUN
  rc=$?
  kill $FZ 2>/dev/null
  [ $rc -eq 0 ] || { cat "$W/out.txt"; fail "covrun exit status $rc under forged messages"; }
  if grep -q "restarting\|killed by\|did not finish" "$W/out.txt"; then cat "$W/out.txt"; fail "a process died or stalled under forged messages"; fi
  same_as_reference "$W/mp"
  n=$(sed -n 's/^rejected_messages: //p' "$W/mp/summary.txt")
  [ -n "$n" ] && [ "$n" -gt 100 ] || { cat "$W/mp/summary.txt"; fail "the summary counts $n rejected messages"; }
  grep -q "covsim: .*rejected [1-9][0-9]* without a valid MAC or replayed" "$W/out.txt" || { cat "$W/out.txt"; fail "covsim's figures count no rejected message"; }
  grep -q "covagent 1: done .*rejected [1-9][0-9]* without a valid MAC or replayed" "$W/out.txt" || { cat "$W/out.txt"; fail "a drone's figures count no rejected message"; }
  grep -q "covlog: rejected [0-9]* message(s) without a valid MAC and [1-9][0-9]* replayed" "$W/out.txt" || { cat "$W/out.txt"; fail "the recorder rejected no replay"; }
  for k in episodes: convergence_5: reconvergence_5: greedy_success_150: greedy_success_300:; do
    a=$(grep "^$k" "$W/ref/summary.txt"); b=$(grep "^$k" "$W/mp/summary.txt")
    [ "$a" = "$b" ] || fail "summary: '$a' against '$b'"
  done
  echo "forged: $n rejected messages in the summary"
  ;;
key)
  # the run's key file: made fresh and private by covrun (mode 0600 in a
  # 0700 folder), only its path on the children's command lines, removed at
  # the end; --key FILE refused (exit 2, naming the file) when its group or
  # others may read it, when it has another size or is missing, by covrun
  # and by every node program; a run on a key made by hand equals covtrain
  reference
  "$BIN/covrun" "$CFG" --episodes 3000 --out "$W/live" --quiet >"$W/live.txt" 2>&1 &
  RUN=$!; BG="$BG $RUN"
  wait_for -p $RUN "the simulator" pgrep -P $RUN -f "covsim run" >/dev/null || { cat "$W/live.txt"; fail "no simulator"; }
  sim=$(pgrep -P $RUN -f "covsim run")
  kf=$(tr '\0' '\n' </proc/$sim/cmdline | sed -n '/^--key$/{n;p}')
  [ -n "$kf" ] && [ -f "$kf" ] || fail "the simulator has no --key FILE"
  [ "$(stat -c %a "$kf")" = 600 ] || fail "key file mode $(stat -c %a "$kf")"
  [ "$(stat -c %a "$(dirname "$kf")")" = 700 ] || fail "key folder mode $(stat -c %a "$(dirname "$kf")")"
  [ "$(stat -c %s "$kf")" = 16 ] || fail "key file of $(stat -c %s "$kf") bytes"
  hex=$(od -An -tx1 "$kf" | tr -d ' \n')
  for p in $RUN $(pgrep -P $RUN); do
    tr '\0' ' ' </proc/$p/cmdline | od -An -tx1 | tr -d ' \n' | grep -q "$hex" && fail "the key's bytes on the command line of $p"
    tr '\0' ' ' </proc/$p/environ | od -An -tx1 | tr -d ' \n' | grep -q "$hex" && fail "the key's bytes in the environment of $p"
  done
  kill -INT $RUN; wait $RUN
  [ -e "$kf" ] && fail "covrun left its key file $kf behind"
  [ -e "$(dirname "$kf")" ] && fail "covrun left its key folder behind"
  # refused key files
  (umask 077; head -c 16 /dev/urandom >"$W/good.key"; head -c 32 /dev/urandom >"$W/long.key")
  cp "$W/good.key" "$W/open.key"; chmod 644 "$W/open.key"
  for bad in open long none; do
    for prog in "covrun $CFG --out $W/k" "covsim run $CFG" "covagent --id 0 $CFG" "covlog $W/k.lcm"; do
      set -- $prog
      b=$1; shift
      "$BIN/$b" "$@" --key "$W/$bad.key" >"$W/k.txt" 2>&1
      rc=$?
      [ $rc -eq 2 ] || { cat "$W/k.txt"; fail "$b --key $bad.key: exit status $rc, expected 2"; }
      grep -q "$W/$bad.key" "$W/k.txt" || { cat "$W/k.txt"; fail "$b: the message does not name the key file"; }
    done
  done
  "$BIN/covrun" "$CFG" --key "$W/open.key" --out "$W/k" >"$W/k.txt" 2>&1
  grep -q "group or others" "$W/k.txt" || { cat "$W/k.txt"; fail "no reason for the open key file"; }
  "$BIN/covrun" "$CFG" --key "$W/long.key" --out "$W/k" >"$W/k.txt" 2>&1
  grep -q "32 bytes, a key is exactly 16" "$W/k.txt" || { cat "$W/k.txt"; fail "no reason for the long key file"; }
  [ -e "$W/k" ] && fail "a refused covrun made its output folder"
  # a key made by hand (several hosts): the run equals covtrain, and the key stays
  "$BIN/covrun" "$CFG" $SHORT --key "$W/good.key" --out "$W/mp" --quiet >"$W/out.txt" 2>&1 || { cat "$W/out.txt"; fail "covrun --key"; }
  same_as_reference "$W/mp"
  [ -f "$W/good.key" ] || fail "covrun removed a key file it was given"
  ;;
inject)
  # a whole run under a steady stream of corrupted copies of its own messages
  # (bits flipped, random tails, cut short, re-sealed as another run's) and of
  # malformed messages on every channel: the same episode log and theta as
  # covtrain, and no process's memory grows
  # (1,500 episodes: the run goes on well after the second memory sample at
  # episode 450, so every process is still there to be sampled)
  "$BIN/covtrain" "$CFG" --episodes 1500 --out "$W/ref" --quiet >/dev/null || fail "covtrain"
  "$TBIN/covfuzz" --lcm-url "$URL" --mirror --seconds 300 --rate 3000 >"$W/fuzz.txt" 2>&1 &
  FZ=$!; BG="$BG $FZ"
  "$BIN/covrun" "$CFG" --episodes 1500 --lcm-url "$URL" --out "$W/mp" >"$W/out.txt" 2>&1 &
  RUN=$!; BG="$BG $RUN"
  wait_for -p $RUN "episode 50" grep -q "covsim: episode 50/" "$W/out.txt" || { cat "$W/out.txt"; fail "no progress"; }
  rss() { for p in $(pgrep -P $RUN -f "covsim run|covagent"); do echo "$p $(awk '/^VmRSS/ {print $2}' /proc/$p/status 2>/dev/null)"; done; }
  rss >"$W/rss1.txt"
  wait_for -p $RUN "episode 450" grep -q "covsim: episode 450/" "$W/out.txt" || { cat "$W/out.txt"; fail "no progress"; }
  rss >"$W/rss2.txt"
  wait $RUN
  rc=$?
  kill $FZ 2>/dev/null
  [ $rc -eq 0 ] || { cat "$W/out.txt"; fail "covrun exit status $rc under injection"; }
  # (counted as ignored, or, failing the MAC check before any decoding, as rejected)
  grep -q "ignored [1-9][0-9]* malformed\|rejected [1-9][0-9]* without a valid MAC" "$W/out.txt" || { cat "$W/out.txt"; fail "no malformed message was counted"; }
  same_as_reference "$W/mp" --garbage-ok
  # memory: the same processes, none grown by more than 1 MB between the two samples
  [ "$(wc -l <"$W/rss1.txt")" -ge 3 ] || { cat "$W/rss1.txt"; fail "not every process was sampled"; }
  while read -r pid kb; do
    kb2=$(awk -v p="$pid" '$1 == p {print $2}' "$W/rss2.txt")
    [ -n "$kb2" ] || fail "process $pid gone before the second sample"
    [ $((kb2 - kb)) -le 1024 ] || fail "process $pid grew from $kb kB to $kb2 kB under injection"
    echo "inject: process $pid: $kb kB -> $kb2 kB"
  done <"$W/rss1.txt"
  ;;
missing)
  # drone 1 never starts: the simulator names it and exits; no hang
  "$BIN/covagent" --id 0 "$CFG" --quiet --fail-timeout 20 >/dev/null 2>&1 &
  A0=$!; BG="$BG $A0"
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
  # not --quiet: its progress lines tell that the run is under way
  "$BIN/covsim" run "$CFG" --warn-timeout 0.5 --fail-timeout 2 2>"$W/err.txt" &
  SIM=$!; BG="$BG $A0 $A1 $SIM"
  wait_for -p $SIM "progress line of the simulator" mid_run "$W/err.txt" || { cat "$W/err.txt"; fail "the run did not get going"; }
  kill -STOP $A1
  wait_for "covagent 1 stopped (state T)" eval '[ "$(state $A1)" = T ]' || fail "SIGSTOP did not stop covagent 1"
  wait $SIM
  rc=$?
  kill -KILL $A0 $A1 2>/dev/null; wait 2>/dev/null
  [ $rc -eq 1 ] || { cat "$W/err.txt"; fail "covsim exit status $rc, expected 1"; }
  grep -q "drone 1 silent for" "$W/err.txt" || { cat "$W/err.txt"; fail "no warning naming drone 1"; }
  grep -q "error: drone 1 silent" "$W/err.txt" || { cat "$W/err.txt"; fail "no error naming drone 1"; }
  ;;
childdies)
  # with no restarts allowed, a drone that dies ends the run: the others
  # are stopped, exit status 1, no process left behind
  "$BIN/covrun" "$CFG" --out "$W/mp" --max-restarts 0 >"$W/out.txt" 2>&1 &
  RUN=$!; BG="$BG $RUN"
  covrun_started $RUN "$W/out.txt"
  A1=$(pgrep -P $RUN -f "covagent --id 1") || fail "no covagent 1 child"
  kill -KILL $A1
  wait $RUN
  rc=$?
  [ $rc -eq 1 ] || { cat "$W/out.txt"; fail "covrun exit status $rc, expected 1"; }
  grep -q "covagent 1 was killed by signal 9; restarting it" "$W/out.txt" && { cat "$W/out.txt"; fail "restarted with --max-restarts 0"; }
  grep -q "covagent 1 was killed by signal 9, with no restart left (--max-restarts 0 a minute); giving up" "$W/out.txt" || { cat "$W/out.txt"; fail "message"; }
  for p in $kids; do kill -0 $p 2>/dev/null && fail "process $p left behind"; done
  ;;
killany)
  # kill -9 of any child of covrun (a drone, the simulator, the recorder),
  # several times at moments drawn from a seed: every process is started
  # again and rejoins; the result equals covtrain bit for bit
  LONG="--episodes 300 --set change.episode=150"
  "$BIN/covtrain" "$CFG" $LONG --out "$W/ref" --quiet >/dev/null || fail "covtrain"
  "$BIN/covrun" "$CFG" $LONG --out "$W/mp" >"$W/out.txt" 2>&1 &
  RUN=$!
  seed=${COV_KILL_SEED:-$$}
  echo "killany: seed $seed"
  kills=0
  for k in 1 2 3 4 5 6; do
    seed=$(( (seed * 1103515245 + 12345) % 2147483648 ))
    who=$(( seed / 65536 % 4 ))
    step=$(( 100000 + seed / 8 % 400000 ))
    size=$(log_size "$W/mp")
    grow_past "$W/mp" $(( size + step )) $RUN || break
    # not in the run's last episodes: a recorder that dies after the run's
    # end loses its last messages, which is the run's error (test recorder_end)
    grep -q "^covsim: episode 250/" "$W/out.txt" && break
    case $who in
      0) victim="covagent --id 0" ;; 1) victim="covagent --id 1" ;;
      2) victim="covsim run" ;; *) victim="covlog" ;;
    esac
    pid=$(pgrep -P $RUN -f "$victim" | head -n 1)
    [ -n "$pid" ] || continue
    kill -KILL "$pid" 2>/dev/null && kills=$((kills + 1))
  done
  wait $RUN
  rc=$?
  [ $rc -eq 0 ] || { cat "$W/out.txt"; fail "covrun exit status $rc after $kills kills, expected 0"; }
  [ $kills -ge 3 ] || { cat "$W/out.txt"; fail "only $kills kills happened"; }
  cmp "$W/ref/theta.ckpt" "$W/mp/theta.ckpt" || { cat "$W/out.txt"; fail "theta differs from covtrain after $kills kills"; }
  grep -q "^episodes: 300$" "$W/mp/summary.txt" || grep -q "^log_missing_episodes:" "$W/mp/summary.txt" || fail "the summary neither has every episode nor names the missing ones"
  echo "killany: $kills kills, result bit-identical"
  ;;
recorder_end)
  # a recorder that cannot record the run's end (stopped from mid-run, so
  # that covrun can neither stop nor restart it cleanly) is the run's error:
  # exit status 1, said
  "$BIN/covrun" "$CFG" --episodes 120 --out "$W/mp" >"$W/out.txt" 2>&1 &
  RUN=$!; BG="$BG $RUN"
  covrun_started $RUN "$W/out.txt"
  BG="$BG $kids"
  lg=$(pgrep -P $RUN -f covlog) || fail "no covlog child"
  kill -STOP "$lg"
  wait $RUN
  rc=$?
  [ $rc -eq 1 ] || { cat "$W/out.txt"; fail "covrun exit status $rc with a stopped recorder at the end, expected 1"; }
  grep -q "the recorder .* at the end of the run: .* may lack its last messages" "$W/out.txt" || { cat "$W/out.txt"; fail "no message about the recorder"; }
  ;;
sigint)
  "$BIN/covrun" "$CFG" --out "$W/mp" >"$W/out.txt" 2>&1 &
  RUN=$!; BG="$BG $RUN"
  covrun_started $RUN "$W/out.txt"
  kill -INT $RUN
  wait $RUN
  rc=$?
  [ $rc -eq 130 ] || { cat "$W/out.txt"; fail "covrun exit status $rc, expected 130"; }
  for p in $kids; do kill -0 $p 2>/dev/null && fail "process $p left behind"; done
  "$TBIN/covlogcmp" --count "$W/mp/log.lcm" >"$W/count.txt" || { cat "$W/count.txt"; fail "log not intact"; }
  grep -q "^COV_EPISODE: [1-9]" "$W/count.txt" || { cat "$W/out.txt" "$W/count.txt"; fail "no episode in the log"; }
  grep -q "^undecodable_summaries: 0$" "$W/count.txt" || { cat "$W/count.txt"; fail "a corrupt summary in the log"; }
  ;;
tworuns)
  # a second run on the same LCM network is a configuration error for the
  # run that started later: it refuses (exit 2, naming the other run and
  # --lcm-url); the run that was there first goes on and equals covtrain;
  # a third run on the URL the message suggests runs beside the first
  "$BIN/covrun" "$CFG" --episodes 3000 --out "$W/a" >"$W/a.txt" 2>&1 &
  RA=$!; BG="$BG $RA"
  deadline=$(( $(date +%s) + 60 ))
  until grep -q "covsim: episode 50/" "$W/a.txt"; do
    kill -0 $RA 2>/dev/null || { cat "$W/a.txt"; fail "run a ended before run b started"; }
    [ $(date +%s) -lt $deadline ] || fail "run a made no progress"
    sleep "${POLL:-0.05}"
  done
  "$BIN/covrun" "$CFG" --seed 2 --out "$W/b" --quiet >"$W/b.txt" 2>&1
  rb=$?
  [ $rb -eq 2 ] || { cat "$W/b.txt"; fail "the later run exited $rb, expected 2"; }
  grep -q "another run (run id [0-9]*, its simulator up for" "$W/b.txt" || { cat "$W/b.txt"; fail "no message naming the other run"; }
  grep -q -- "--lcm-url" "$W/b.txt" || { cat "$W/b.txt"; fail "the message does not name --lcm-url"; }
  url=$(sed -n "s/.*e\.g\. --lcm-url '\([^']*\)'.*/\1/p" "$W/b.txt")
  [ -n "$url" ] || { cat "$W/b.txt"; fail "the message suggests no URL"; }
  reference
  "$BIN/covrun" "$CFG" $SHORT --lcm-url "$url" --out "$W/c" --quiet >"$W/c.txt" 2>&1 || { cat "$W/c.txt"; fail "the run on the suggested URL $url failed"; }
  kill -0 $RA 2>/dev/null || fail "run a ended before run c did: they did not overlap"
  same_as_reference "$W/c"
  wait $RA; ra=$?
  [ $ra -eq 0 ] || { cat "$W/a.txt"; fail "the earlier run was disturbed (exit $ra)"; }
  "$BIN/covtrain" "$CFG" --episodes 3000 --out "$W/refa" --quiet >/dev/null || fail "covtrain"
  cmp "$W/refa/theta.ckpt" "$W/a/theta.ckpt" || fail "the earlier run's result differs from covtrain"
  ;;
covrunkilled)
  # covrun killed outright: its children go with it
  "$BIN/covrun" "$CFG" --out "$W/mp" >"$W/out.txt" 2>&1 &
  RUN=$!; BG="$BG $RUN"
  covrun_started $RUN "$W/out.txt"
  kill -KILL $RUN
  wait $RUN 2>/dev/null
  BG="$BG $kids"
  wait_for "end of every child of the killed covrun" none_alive $kids || { ps -o pid,stat,cmd -p "$(echo $kids | tr ' ' ,)"; fail "process(es) left behind"; }
  ;;
buses)
  # the hot path is off the main bus: a one-bus recorder of the URL hears the
  # heartbeats and summaries of a run but none of its states and actions;
  # with --one-bus everything is on the URL and the run still equals covtrain
  reference
  "$BIN/covlog" --one-bus "$W/main.lcm" &
  LG=$!; BG="$BG $LG"
  wait_for -p $LG "the recorder's log file" test -f "$W/main.lcm" || fail "covlog did not start"
  "$BIN/covrun" "$CFG" $SHORT --out "$W/mp" --quiet --no-logger >"$W/out.txt" 2>&1 || { cat "$W/out.txt"; fail "covrun"; }
  kill -INT $LG; wait $LG || fail "covlog exit status"
  "$TBIN/covlogcmp" --count "$W/main.lcm" >"$W/count.txt" || fail "log unreadable"
  for ch in COV_HEARTBEAT COV_EPISODE COV_DIGEST; do
    grep -q "^$ch: [1-9]" "$W/count.txt" || { cat "$W/count.txt"; fail "no $ch on the main bus"; }
  done
  for ch in COV_STATE COV_ACTION; do
    ! grep -q "^$ch: [1-9]" "$W/count.txt" || { cat "$W/count.txt"; fail "$ch on the main bus"; }
  done
  cmp "$W/ref/theta.ckpt" "$W/mp/theta.ckpt" || fail "checkpoints differ from covtrain"
  "$BIN/covrun" "$CFG" $SHORT --out "$W/one" --quiet --one-bus >"$W/out.txt" 2>&1 || { cat "$W/out.txt"; fail "covrun --one-bus"; }
  same_as_reference "$W/one"
  "$TBIN/covlogcmp" --count "$W/one/log.lcm" >"$W/count.txt" || fail "log unreadable"
  for ch in COV_STATE COV_ACTION; do
    grep -q "^$ch: [1-9]" "$W/count.txt" || fail "no $ch in the --one-bus log"
  done
  ;;
replay)
  # lcm-logplayer replays covtrain's log; covlog records it; the same messages
  reference
  "$BIN/covlog" "$W/replayed.lcm" &
  LG=$!; BG="$BG $LG"
  # covlog creates its log once it listens
  wait_for -p $LG "log file of covlog" test -e "$W/replayed.lcm" || fail "covlog did not start"
  "$BIN/lcm-logplayer" -s 0 "$W/ref/log.lcm" || fail "lcm-logplayer"
  # same events, same sizes: the log is complete when it is as long as the
  # original (covlog flushes every 100 ms)
  wait_for -p $LG "whole replay in covlog's log" eval '[ $(wc -c <"$W/replayed.lcm") -ge $(wc -c <"$W/ref/log.lcm") ]' \
    || fail "covlog recorded $(wc -c <"$W/replayed.lcm") of $(wc -c <"$W/ref/log.lcm") bytes"
  kill -INT $LG; wait $LG || fail "covlog"
  "$TBIN/covlogcmp" "$W/ref/log.lcm" "$W/replayed.lcm" || fail "the replay differs"
  ;;
lock)
  # a run folder is locked while its run lives: covrun --resume DIR, covrun
  # DIR --force and covtrain into DIR refuse at once (exit 2, naming the live
  # process) and leave the folder as it was; once the run is gone (kill -9:
  # its lock file names a dead process) the next command takes it over with
  # a note
  "$BIN/covrun" "$CFG" --episodes 100000 --out "$W/live" >"$W/out.txt" 2>&1 &
  RUN=$!; BG="$BG $RUN"
  covrun_started $RUN "$W/out.txt"
  BG="$BG $kids"
  ls -A "$W/live" >"$W/before.txt"
  for cmd in "$BIN/covrun --resume $W/live" "$BIN/covrun $CFG --out $W/live --force" \
             "$BIN/covtrain $CFG --out $W/live --force" "$BIN/covtrain $CFG --episodes 90 --out $W/live --resume $W/live/theta.ckpt"; do
    $cmd >"$W/o.txt" 2>"$W/e.txt"; rc=$?
    [ $rc -eq 2 ] || { cat "$W/e.txt"; fail "'$cmd' on a live run exited $rc, expected 2"; }
    grep -q "in use by a live run (covrun, process $RUN)" "$W/e.txt" || { cat "$W/e.txt"; fail "'$cmd': the live process is not named"; }
  done
  ls -A "$W/live" | grep -v '^log' >"$W/after.txt"
  grep -v '^log' "$W/before.txt" | diff - "$W/after.txt" || fail "a refused command changed the live folder"
  alive $RUN || fail "the live run ended"
  kill -KILL $RUN; wait $RUN 2>/dev/null
  wait_for "end of every child of the killed covrun" none_alive $kids || fail "process(es) left behind"
  grep -q "^covrun $RUN$" "$W/live/.lock" || { cat "$W/live/.lock"; fail "the lock does not name covrun $RUN"; }
  "$BIN/covrun" "$CFG" $SHORT --out "$W/live" --force >"$W/o.txt" 2>"$W/e.txt" || { cat "$W/e.txt"; fail "covrun after the dead run"; }
  grep -q "lock named process $RUN, which is gone: taking the folder over" "$W/e.txt" || { cat "$W/e.txt"; fail "no note of the stale lock"; }
  ;;
exitcodes)
  # one exit-code rule for every program: 2 when an input is refused (a
  # checkpoint of another configuration, of another real size or with a NaN
  # theta; a run name with a control character; a NUL byte or a hexadecimal
  # number in the configuration); a refused covrun --resume leaves no file
  # behind
  "$BIN/covrun" "$CFG" --episodes 20 --out "$W/r" --quiet >"$W/o.txt" 2>&1 || { cat "$W/o.txt"; fail "covrun"; }
  patch_ckpt() { # SRC DST what: a copy of checkpoint SRC with one change, its CRC made good
    /usr/bin/python3 - "$1" "$2" "$3" <<'PY'
import struct, sys, zlib
src, dst, what = sys.argv[1:]
d = bytearray(open(src, "rb").read())
hbytes = struct.unpack_from("<I", d, 12)[0]
if what == "nan":
    struct.pack_into("<I", d, hbytes, 0x7fc00000)
elif what == "real":
    struct.pack_into("<I", d, 16, 8)
struct.pack_into("<I", d, len(d) - 4, zlib.crc32(bytes(d[:-4])))
open(dst, "wb").write(bytes(d))
PY
  }
  refused() { # WHAT CMD...: exit status 2, one message
    what=$1; shift
    "$@" >"$W/o.txt" 2>"$W/e.txt" </dev/null; rc=$?
    [ $rc -eq 2 ] || { cat "$W/o.txt" "$W/e.txt"; fail "$what: '$*' exited $rc, expected 2"; }
  }
  OTHER="$SRC/experiments/exp6-three-drones.ini"
  for kind in other nan real; do
    mkdir -p "$W/$kind"; cp "$W/r/run.ini" "$W/r/run.id" "$W/r/log.lcm" "$W/$kind/"
    if [ $kind = other ]; then cp "$W/r/theta.ckpt" "$W/$kind/"; C="$OTHER"; else patch_ckpt "$W/r/theta.ckpt" "$W/$kind/theta.ckpt" $kind; C="$CFG"; fi
    ls -A "$W/$kind" >"$W/before.txt"
    refused "checkpoint ($kind)" "$BIN/covtrain" "$C" --episodes 30 --resume "$W/$kind/theta.ckpt" --out "$W/t-$kind"
    refused "checkpoint ($kind)" "$BIN/covrun" "$C" --episodes 30 --resume "$W/$kind"
    ls -A "$W/$kind" | diff "$W/before.txt" - || fail "the refused covrun --resume ($kind) left a file behind"
  done
  tab=$(printf 'a\tb')
  refused "name with a tab" "$BIN/covtrain" "$CFG" --episodes 5 --set "experiment.name=$tab" --out "$W/tab1"
  refused "name with a tab" "$BIN/covrun" "$CFG" --episodes 5 --set "experiment.name=$tab" --out "$W/tab2"
  printf '[experiment]\nname = hex\n[world]\nfov_deg = 0x10\n' >"$W/hex.ini"
  printf '[experiment]\nname = nul\0x\n' >"$W/nul.ini"
  for bad in hex nul; do
    for prog in covtrain covrun; do
      refused "$bad.ini" "$BIN/$prog" "$W/$bad.ini" --out "$W/$prog-$bad"
    done
    refused "$bad.ini" "$BIN/covsim" check "$W/$bad.ini"
  done
  # (a run that fails exits 1: the storage_* tests, a full or read-only disk,
  # and childdies, a drone that exits with an error)
  ;;
malformed)
  # the datagrams that killed every process of a run on LCM 1.3.1 (a
  # fragment whose offset wraps past the bounds check, a fragment 0 with no
  # channel, a short message whose channel has no NUL, an empty channel
  # name) and the rest of their family (covdgram --list), raw, on the run's
  # three buses for as long as it lasts. Measured against Debian's liblcm
  # 1.3.1 (third_party/lcm/README.md, docs/design.md): its lcm-logger dies
  # of SIGSEGV (exit 139) on the first two, records the empty channel as an
  # event of channel length 0, and got data_size -5 for the third. Here every
  # process lives (nothing restarted, one log segment), covlog names what it
  # did not record, and the log and checkpoint equal covtrain's bit for bit
  reference
  "$TBIN/covdgram" --seconds 300 --interval-ms 2 >"$W/dg.txt" 2>&1 &
  DG=$!; BG="$BG $DG"
  wait_for -p $DG "covdgram's first round" grep -q "^covdgram: round 1 sent" "$W/dg.txt" || { cat "$W/dg.txt"; fail "covdgram sent nothing"; }
  "$BIN/covrun" "$CFG" $SHORT --out "$W/mp" >"$W/out.txt" 2>&1 || { cat "$W/out.txt"; fail "covrun under malformed datagrams"; }
  alive $DG || { cat "$W/dg.txt"; fail "covdgram ended before the run did"; }
  kill $DG; wait $DG 2>/dev/null
  cat "$W/dg.txt"
  ! grep -q "was killed by signal\|restarting\|exited with" "$W/out.txt" || { cat "$W/out.txt"; fail "a process of the run died"; }
  [ ! -e "$W/mp/log.1.lcm" ] || { cat "$W/out.txt"; fail "the recorder was restarted (a second log segment)"; }
  # the channels LCM delivers but no log may hold reached covlog, which kept them out
  grep -q "^covlog: ignored [1-9][0-9]* malformed message(s)" "$W/out.txt" || { cat "$W/out.txt"; fail "covlog ignored nothing: did the datagrams arrive?"; }
  same_as_reference "$W/mp"
  ;;
covlog_invalid)
  # covlog records only well-formed events: messages on a channel with a
  # control character or with UTF-8 that is not ASCII (LCM delivers them)
  # are counted and named, never written; well-formed ones after them are.
  # (A channel that is not UTF-8 matches no subscription in LCM: it never
  # reaches covlog; the empty one the patched LCM drops.)
  "$BIN/covlog" "$W/log.lcm" 2>"$W/err.txt" &
  LG=$!; BG="$BG $LG"
  wait_for -p $LG "covlog's log file" test -e "$W/log.lcm" || fail "covlog did not start"
  "$TBIN/covdgram" --once --kind channel-control-char --kind channel-not-ascii \
    --kind channel-not-utf8 --kind short-empty-channel --kind ok-short >"$W/dg.txt" 2>&1 || { cat "$W/dg.txt"; fail "covdgram"; }
  # ok-short goes last on each of the three buses: once the three are in
  # the log, covlog has handled everything before them
  hb3() { "$TBIN/covlogcmp" --count "$W/log.lcm" 2>/dev/null | grep -q "^COV_HEARTBEAT: 3$"; }
  wait_for -p $LG "the 3 well-formed messages in the log" hb3 || { "$TBIN/covlogcmp" --count "$W/log.lcm"; cat "$W/err.txt"; fail "covlog did not record them"; }
  kill -INT $LG; wait $LG || { cat "$W/err.txt"; fail "covlog exit status"; }
  "$TBIN/covlogcmp" --count "$W/log.lcm" >"$W/count.txt" || fail "log unreadable"
  grep -q "^events: 3$" "$W/count.txt" || { cat "$W/count.txt"; fail "the log holds more than the 3 well-formed messages"; }
  grep -q '^covlog: ignored a malformed message on a channel name that is not printable ASCII (channel "\(COV\\001HEARTBEAT\|COV_\\303\\251T\)", 4 bytes): not recorded' "$W/err.txt" ||
    { cat "$W/err.txt"; fail "covlog did not name the first malformed message"; }
  grep -q "^covlog: ignored 6 malformed message(s) (not recorded in $W/log.lcm)$" "$W/err.txt" || { cat "$W/err.txt"; fail "expected 6 ignored (2 kinds on 3 buses)"; }
  # exactly the 3 events, back to back: header, channel, data
  [ "$(wc -c <"$W/log.lcm")" -eq $((3 * (28 + 13 + 10))) ] || fail "log of $(wc -c <"$W/log.lcm") bytes, expected 3 events of 51"
  ;;
java_malformed)
  # LCM's Java bindings (lcm.jar, lcm-spy's receive path) hear every
  # malformed kind on the URL, then a well-formed message: they must still
  # receive it (LCM 1.3.1's reader thread ended at the first bad fragment)
  url='udpm://239.255.76.67:7667?ttl=0'
  "$COV_JAVA" -Djava.net.preferIPv4Stack=true -cp "$COV_JAVA_CP" JavaListen "$url" 60 >"$W/java.txt" 2>&1 &
  JV=$!; BG="$BG $JV"
  wait_for -p $JV "the Java listener" grep -q "^java: listening" "$W/java.txt" || { cat "$W/java.txt"; fail "JavaListen did not start"; }
  "$TBIN/covdgram" --lcm-url "$url" --once >"$W/dg.txt" 2>&1 || { cat "$W/dg.txt"; fail "covdgram"; }
  "$TBIN/covdgram" --lcm-url "$url" --once --kind ok-short >>"$W/dg.txt" 2>&1 || { cat "$W/dg.txt"; fail "covdgram ok-short"; }
  wait $JV || { cat "$W/java.txt"; fail "the Java bindings received nothing after the malformed datagrams"; }
  cat "$W/java.txt"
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
